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
