//! Line charts as PNG and SVG, drawn with plotters and one bundled font (DejaVu Sans), so text
//! renders on any machine: the bitmap and SVG backends find no system font by themselves. Every
//! chart of gsa (the demo's decay, the study charts) goes through [`render`]. Axis labels carry
//! their SI units.

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A line or a set of points.
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Colour index.
    pub colour: usize,
    /// Dashed (the TMD) rather than solid.
    pub dashed: bool,
    /// Markers at the points.
    pub markers: bool,
}

/// One chart.
pub struct Chart {
    /// File stem (`<stem>.png`, `<stem>.svg`).
    pub stem: String,
    /// Title.
    pub title: String,
    /// x axis, with unit.
    pub x_label: String,
    /// y axis, with unit.
    pub y_label: String,
    /// What it shows.
    pub series: Vec<Series>,
    /// One line for the index page.
    pub caption: String,
}

const FONT: &[u8] = include_bytes!("charts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bitmap backend has no system fonts: it draws text with this one (DejaVu Sans,
        // its licence beside it).
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 0),
];

fn bounds(c: &Chart) -> Option<(f64, f64, f64, f64)> {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in &c.series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
    }
    if !x0.is_finite() {
        return None;
    }
    let (dx, dy) = ((x1 - x0).max(1e-12), (y1 - y0).max(1e-12 + 0.1 * y1.abs()));
    Some((
        x0 - 0.03 * dx,
        x1 + 0.03 * dx,
        y0 - 0.08 * dy,
        y1 + 0.08 * dy,
    ))
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    c: &Chart,
) -> std::result::Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let Some((x0, x1, y0, y1)) = bounds(c) else {
        return Ok(());
    };
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&c.title, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(c.x_label.as_str())
        .y_desc(c.y_label.as_str())
        .label_style(("sans-serif", 14))
        .draw()?;
    for s in &c.series {
        let col = COLOURS[s.colour % COLOURS.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let style = col.stroke_width(2);
        let anno = if s.dashed {
            chart.draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style))?
        } else {
            chart.draw_series(LineSeries::new(pts.clone(), style))?
        };
        anno.label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
        if s.markers {
            let filled = !s.dashed;
            chart.draw_series(pts.iter().map(|&p| {
                Circle::new(
                    p,
                    4,
                    if filled {
                        col.filled()
                    } else {
                        col.stroke_width(2)
                    },
                )
            }))?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(e.to_string()),
    }
}

/// Draws `c` as `<dir>/<stem>.png` and `<dir>/<stem>.svg`; false (nothing drawn) when it has
/// no finite point.
pub fn render(dir: &Path, c: &Chart) -> Result<bool> {
    if bounds(c).is_none() {
        return Ok(false);
    }
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    register_font();
    let png = dir.join(format!("{}.png", c.stem));
    let svg = dir.join(format!("{}.svg", c.stem));
    draw(BitMapBackend::new(&png, (1000, 600)).into_drawing_area(), c)
        .map_err(|e| io_err(&png, e))?;
    draw(SVGBackend::new(&svg, (1000, 600)).into_drawing_area(), c).map_err(|e| io_err(&svg, e))?;
    Ok(true)
}

/// One panel of a [`Heatmap`]: values on a square grid of cells over [-half, half]^2 (m).
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// Cells per side.
    pub n: usize,
    /// Half the side (m).
    pub half_m: f64,
    /// Cell values, row j (from -y) then column i (from -x): `values[j * n + i]`.
    pub values: Vec<f64>,
}

/// Maps side by side on one colour scale (from 0 to the largest value; cells of 0 white), with a
/// colour bar, and a circle of radius `half_m` (the container's wall) on each.
pub struct Heatmap {
    /// File stem (`<stem>.png`, `<stem>.svg`).
    pub stem: String,
    /// Title.
    pub title: String,
    /// The colour bar's quantity, with unit.
    pub unit: String,
    /// The panels.
    pub panels: Vec<Panel>,
}

/// Viridis-like colour ramp, `t` in [0, 1] (the same stops as the viewer's).
pub fn ramp(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 } * (STOPS.len() - 1) as f64;
    let k = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn draw_heatmap<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    h: &Heatmap,
) -> std::result::Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let root = root.titled(&h.title, ("sans-serif", 20))?;
    let top = h
        .panels
        .iter()
        .flat_map(|p| p.values.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max)
        .max(f64::MIN_POSITIVE);
    let (w, _) = root.dim_in_pixel();
    let (maps, bar) = root.split_horizontally(w.saturating_sub(130));
    for (area, p) in maps.split_evenly((1, h.panels.len().max(1))).into_iter().zip(&h.panels) {
        let r = p.half_m;
        let mut c = ChartBuilder::on(&area)
            .caption(&p.title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(-r * 1e3..r * 1e3, -r * 1e3..r * 1e3)?;
        c.configure_mesh()
            .disable_mesh()
            .x_desc("x (mm)")
            .y_desc("y (mm)")
            .label_style(("sans-serif", 13))
            .draw()?;
        let cell = 2.0 * r * 1e3 / p.n as f64;
        c.draw_series((0..p.n * p.n).map(|q| {
            let (i, j) = ((q % p.n) as f64, (q / p.n) as f64);
            let (x0, y0) = (-r * 1e3 + i * cell, -r * 1e3 + j * cell);
            let v = p.values.get(q).copied().unwrap_or(0.0);
            // Bins where nothing dissipated stay white: the charge's extent shows.
            let c = if v > 0.0 { ramp(v / top) } else { WHITE };
            Rectangle::new([(x0, y0), (x0 + cell, y0 + cell)], c.filled())
        }))?;
        c.draw_series(std::iter::once(PathElement::new(
            (0..=96)
                .map(|k| {
                    let t = k as f64 / 96.0 * std::f64::consts::TAU;
                    (r * 1e3 * t.cos(), r * 1e3 * t.sin())
                })
                .collect::<Vec<_>>(),
            BLACK.stroke_width(2),
        )))?;
    }
    let mut c = ChartBuilder::on(&bar)
        .margin_top(40)
        .margin_bottom(50)
        .margin_right(10)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, 0.0..top)?;
    c.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(h.unit.as_str())
        .label_style(("sans-serif", 12))
        .draw()?;
    c.draw_series((0..100).map(|k| {
        let (a, b) = (k as f64 / 100.0 * top, (k + 1) as f64 / 100.0 * top);
        Rectangle::new([(0.0, a), (1.0, b)], ramp((k as f64 + 0.5) / 100.0).filled())
    }))?;
    root.present()?;
    Ok(())
}

/// Draws `h` as `<dir>/<stem>.png` and `<dir>/<stem>.svg` (width grows with the panels).
pub fn render_heatmap(dir: &Path, h: &Heatmap) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    register_font();
    let size = (130 + 420 * h.panels.len().max(1) as u32, 470);
    let png = dir.join(format!("{}.png", h.stem));
    let svg = dir.join(format!("{}.svg", h.stem));
    draw_heatmap(BitMapBackend::new(&png, size).into_drawing_area(), h).map_err(|e| io_err(&png, e))?;
    draw_heatmap(SVGBackend::new(&svg, size).into_drawing_area(), h).map_err(|e| io_err(&svg, e))?;
    Ok(())
}
