//! `gsa view RUN_DIR`: one self-contained HTML page (`RUN_DIR/view.html`) that animates the
//! charge's cross-section from a run's VTK snapshots, with no network and no server at view
//! time. It reads back what [`super::snapshots`] wrote (`snapshots.pvd`, the grain and wall
//! files) and the run's time series (`decay.csv`, `run.csv` or `drum.csv`, or their
//! `.partial.csv`), so a run cut short can be viewed too.
//!
//! The page draws every grain as a disc of its radius, seen along the container's axis
//! (nearer grains over farther ones), coloured by a chosen field (speed in m/s, dissipation
//! rate in W on a log scale, contact count), with the container's wall and the track's centre
//! path, in the track frame, following the container or over the whole run; below it the structure's displacement (or the drum's spin) and
//! the absorber's force over time with a cursor at the frame's time; play, pause, scrub and a
//! colour bar with units. Frames are packed as bytes (positions to 1/65535 of the view,
//! fields to 1/255 of their range) and decoded when first shown, so 20 000 grains over a few
//! hundred frames load at once.

use super::output::io;
use crate::error::{Error, Result};
use quick_xml::Reader;
use quick_xml::events::Event;
use std::collections::HashMap;
use std::path::Path;

/// The page's file name inside the run folder.
pub const PAGE: &str = "view.html";

/// A run's frames as the page shows them.
struct Frame {
    t: f64,
    /// Grain centres (m), x, y, z interleaved.
    pos: Vec<f64>,
    radius: Vec<f64>,
    /// speed (m/s), dissipation (W), contacts, normal and tangential dissipation (W).
    fields: [Vec<f64>; 5],
    /// Container axis (m) and inner radius (m).
    centre: (f64, f64),
    wall_radius: f64,
    /// The track's centre path (m).
    path: Vec<(f64, f64)>,
    /// Superquadric grains: each one's ellipse in the x-y plane (the outline of the ellipsoid
    /// of its half-axes seen along z), as semi-axes (m) and the major axis's angle from x (rad).
    ellipses: Option<Vec<(f64, f64, f64)>>,
}

/// The outline seen along z of the ellipsoid R diag(a, b, c) u, |u| <= 1, from its shape
/// tensor M = R diag(a, b, c) R^T (row-major): the x-y block of M M = R diag(a^2, b^2, c^2) R^T
/// is the outline's matrix, whose eigenvalues are its semi-axes squared.
fn outline(m: &[f64]) -> (f64, f64, f64) {
    let row = |r: usize| (m[3 * r], m[3 * r + 1], m[3 * r + 2]);
    let ((a0, a1, a2), (b0, b1, b2)) = (row(0), row(1));
    let (e11, e22, e12) = (
        a0 * a0 + a1 * a1 + a2 * a2,
        b0 * b0 + b1 * b1 + b2 * b2,
        a0 * b0 + a1 * b1 + a2 * b2,
    );
    let (mean, half) = (
        0.5 * (e11 + e22),
        (0.25 * (e11 - e22).powi(2) + e12 * e12).sqrt(),
    );
    (
        (mean + half).sqrt(),
        (mean - half).max(0.0).sqrt(),
        0.5 * (2.0 * e12).atan2(e11 - e22),
    )
}

/// Fields the page can colour by: (key, label with unit, log scale).
const FIELDS: [(&str, &str, bool); 5] = [
    ("speed", "speed (m/s)", false),
    ("dissipation", "dissipation rate (W)", true),
    ("contacts", "contacts", false),
    ("dissipation_normal", "normal dissipation rate (W)", true),
    ("dissipation_tangential", "tangential dissipation rate (W)", true),
];

fn bad(path: &Path, why: impl std::fmt::Display) -> Error {
    Error::Parse {
        path: path.display().to_string(),
        message: why.to_string(),
    }
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| io(path, e))
}

/// (time, grains file, walls file) of each snapshot in `snapshots.pvd`.
fn collection(dir: &Path) -> Result<Vec<(f64, String, String)>> {
    let path = dir.join("snapshots.pvd");
    let text = read(&path)?;
    let mut r = Reader::from_str(&text);
    let mut parts: [Vec<(f64, String)>; 2] = [Vec::new(), Vec::new()];
    loop {
        match r.read_event().map_err(|e| bad(&path, e))? {
            Event::Eof => break,
            Event::Empty(e) | Event::Start(e) if e.name().as_ref() == "DataSet" => {
                let mut a: HashMap<String, String> = HashMap::new();
                for at in e.attributes().flatten() {
                    let v = at
                        .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                        .map_err(|e| bad(&path, e))?
                        .into_owned();
                    a.insert(at.key.as_ref().to_string(), v);
                }
                let t: f64 = a.get("timestep").and_then(|t| t.parse().ok()).ok_or_else(|| bad(&path, "a DataSet without a timestep"))?;
                let file = a.get("file").cloned().ok_or_else(|| bad(&path, "a DataSet without a file"))?;
                match a.get("part").map(String::as_str) {
                    Some("0") => parts[0].push((t, file)),
                    Some("1") => parts[1].push((t, file)),
                    _ => return Err(bad(&path, "a DataSet whose part is not 0 (grains) or 1 (walls)")),
                }
            }
            _ => {}
        }
    }
    let [g, w] = parts;
    if g.is_empty() || g.len() != w.len() {
        return Err(bad(&path, format!("{} grain and {} wall files: a run writes one of each per snapshot", g.len(), w.len())));
    }
    Ok(g.into_iter().zip(w).map(|((t, gf), (_, wf))| (t, gf, wf)).collect())
}

/// The named DataArrays of a VTU file written by gsa (ASCII), as numbers.
fn arrays(path: &Path) -> Result<HashMap<String, Vec<f64>>> {
    let text = read(path)?;
    let mut r = Reader::from_str(&text);
    let mut out = HashMap::new();
    let mut name: Option<String> = None;
    loop {
        match r.read_event().map_err(|e| bad(path, e))? {
            Event::Eof => break,
            Event::Start(e) if e.name().as_ref() == "DataArray" => {
                name = e
                    .try_get_attribute("Name")
                    .map_err(|e| bad(path, e))?
                    .map(|a| a.value.into_owned());
                out.entry(name.clone().unwrap_or_default()).or_insert_with(Vec::new);
            }
            Event::Text(t) => {
                if let Some(n) = &name {
                    let s = t.xml_content(quick_xml::XmlVersion::Implicit1_0);
                    let v = out.entry(n.clone()).or_insert_with(Vec::new);
                    for w in s.split_ascii_whitespace() {
                        v.push(w.parse::<f64>().map_err(|_| bad(path, format!("{n}: '{w}' is not a number")))?);
                    }
                }
            }
            Event::End(e) if e.name().as_ref() == "DataArray" => name = None,
            _ => {}
        }
    }
    Ok(out)
}

fn frame(dir: &Path, t: f64, gf: &str, wf: &str) -> Result<Frame> {
    let (gp, wp) = (dir.join(gf), dir.join(wf));
    let mut g = arrays(&gp)?;
    let mut take = |k: &str, p: &Path| g.remove(k).ok_or_else(|| bad(p, format!("no {k} array")));
    let pos = take("Points", &gp)?;
    let radius = take("radius_m", &gp)?;
    let fields = [
        take("speed_m_s", &gp)?,
        take("dissipation_w", &gp)?,
        take("contacts", &gp)?,
        take("dissipation_normal_w", &gp)?,
        take("dissipation_tangential_w", &gp)?,
    ];
    let n = radius.len();
    let shape = g.remove("shape_tensor_m");
    if pos.len() != 3 * n
        || fields.iter().any(|f| f.len() != n)
        || shape.as_ref().is_some_and(|s| s.len() != 9 * n)
    {
        return Err(bad(&gp, "arrays of different lengths"));
    }
    let ellipses = shape.map(|s| s.chunks(9).map(outline).collect());
    // The walls file: the inner circle at z = 0 (73 points, the first repeated at the end),
    // the same at the far end, then the track's centre path.
    let w = arrays(&wp)?.remove("Points").ok_or_else(|| bad(&wp, "no Points array"))?;
    if w.len() < 3 * 146 + 6 {
        return Err(bad(&wp, "too few wall points"));
    }
    let ring: Vec<(f64, f64)> = (0..72).map(|k| (w[3 * k], w[3 * k + 1])).collect();
    let centre = (
        ring.iter().map(|p| p.0).sum::<f64>() / 72.0,
        ring.iter().map(|p| p.1).sum::<f64>() / 72.0,
    );
    let wall_radius = ((ring[0].0 - centre.0).powi(2) + (ring[0].1 - centre.1).powi(2)).sqrt();
    let path = w[3 * 146..].chunks(3).map(|c| (c[0], c[1])).collect();
    Ok(Frame {
        t,
        pos,
        radius,
        fields,
        centre,
        wall_radius,
        path,
        ellipses,
    })
}

/// The run's time series for the plot: (time, first quantity, force), with labels.
fn series(dir: &Path) -> Result<Option<serde_json::Value>> {
    let Some(path) = ["decay", "run", "drum"]
        .iter()
        .flat_map(|n| [format!("{n}.csv"), format!("{n}.partial.csv")])
        .map(|f| dir.join(f))
        .find(|p| p.exists())
    else {
        return Ok(None);
    };
    let text = read(&path)?;
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = |k: &str| head.iter().position(|h| *h == k);
    let (Some(t), Some(f)) = (col("t_s"), col("f_x_n")) else {
        return Ok(None);
    };
    let (a, a_label, a_scale) = match col("floor_displacement_m") {
        Some(i) => (i, "structure displacement (mm)", 1e3),
        None => match col("spin_rad_s") {
            Some(i) => (i, "container spin (rad/s)", 1.0),
            None => return Ok(None),
        },
    };
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect())
        .filter(|r: &Vec<f64>| r.len() == head.len())
        .collect();
    let stride = rows.len().div_ceil(2000).max(1);
    let pick = |i: usize, k: f64| -> Vec<f64> { rows.iter().step_by(stride).map(|r| round(r[i] * k)).collect() };
    Ok(Some(serde_json::json!({
        "file": path.file_name().map(|f| f.to_string_lossy().into_owned()),
        "t": pick(t, 1.0),
        "a": { "label": a_label, "values": pick(a, a_scale) },
        "b": { "label": "absorber force on the structure, x (N)", "values": pick(f, 1.0) },
    })))
}

fn round(x: f64) -> f64 {
    if x.is_finite() { (x * 1e6).round() / 1e6 } else { 0.0 }
}

/// Percentile `q` (0..1) of the finite, positive-or-zero values.
fn percentile(mut v: Vec<f64>, q: f64) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return 0.0;
    }
    let k = ((v.len() - 1) as f64 * q).round() as usize;
    *v.select_nth_unstable_by(k, |a, b| a.total_cmp(b)).1
}

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            s.push(if k <= c.len() { A[(n >> (18 - 6 * k) & 63) as usize] as char } else { '=' });
        }
    }
    s
}

/// What `gsa view` wrote.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ViewSummary {
    /// The page.
    pub page: String,
    /// Frames in it.
    pub frames: usize,
    /// Grains per frame.
    pub grains: usize,
    /// Page size (bytes).
    pub bytes: usize,
    /// The time series plotted under the section, if the run folder has one.
    pub series: Option<String>,
}

/// Writes `dir/view.html` from the run in `dir`.
pub fn write_view(dir: &Path) -> Result<ViewSummary> {
    let list = collection(dir)?;
    let frames: Vec<Frame> = list.iter().map(|(t, g, w)| frame(dir, *t, g, w)).collect::<Result<_>>()?;
    let n = frames[0].radius.len();
    if let Some((f, _)) = frames.iter().zip(&list).find(|(f, _)| f.radius.len() != n) {
        return Err(bad(&dir.join(&list[0].1), format!("{} grains here, {} at t = {} s: a run keeps its grains", n, f.radius.len(), f.t)));
    }
    // The view box: every grain and wall of every frame, and the track near them.
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    let mut grow = |x: f64, y: f64| {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    };
    for f in &frames {
        grow(f.centre.0 - f.wall_radius * 1.15, f.centre.1 - f.wall_radius * 1.15);
        grow(f.centre.0 + f.wall_radius * 1.15, f.centre.1 + f.wall_radius * 1.15);
    }
    let (zmin, zmax) = frames
        .iter()
        .flat_map(|f| f.pos.chunks(3).map(|p| p[2]))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| (a.min(z), b.max(z)));
    // Field ranges over the whole run: linear from 0 to the 99.5th percentile, log over four
    // decades below it.
    let ranges: Vec<(f64, f64)> = FIELDS
        .iter()
        .enumerate()
        .map(|(k, (_, _, log))| {
            let all: Vec<f64> = frames.iter().flat_map(|f| f.fields[k].iter().copied()).collect();
            let top = percentile(all, 0.995).max(if *log { 1e-12 } else { 1e-9 });
            if *log { (top * 1e-4, top) } else { (0.0, top) }
        })
        .collect();
    let q16 =
        |x: f64, a: f64, b: f64| (((x - a) / (b - a)).clamp(0.0, 1.0) * 65535.0).round() as u16;
    // Drawn as their outlines when every frame has them.
    let shaped = frames.iter().all(|f| f.ellipses.is_some());
    let mut packed = Vec::with_capacity(frames.len());
    for f in &frames {
        // Per grain: x, y (u16 each, little-endian), z (u8), then one u8 per field.
        let mut b = Vec::with_capacity(n * (5 + FIELDS.len()));
        for i in 0..n {
            let (x, y, z) = (f.pos[3 * i], f.pos[3 * i + 1], f.pos[3 * i + 2]);
            b.extend(q16(x, x0, x1).to_le_bytes());
            b.extend(q16(y, y0, y1).to_le_bytes());
            b.push((((z - zmin) / (zmax - zmin).max(1e-12)).clamp(0.0, 1.0) * 255.0).round() as u8);
        }
        for (k, (_, _, log)) in FIELDS.iter().enumerate() {
            let (a, top) = ranges[k];
            for &v in &f.fields[k] {
                let u = if *log {
                    if v > a { (v / a).log10() / (top / a).log10() } else { 0.0 }
                } else {
                    v / top
                };
                b.push((u.clamp(0.0, 1.0) * 255.0).round() as u8);
            }
        }
        // Superquadric grains: each one's outline, its semi-axes as shares of its bounding
        // radius (which holds them) and its angle over [-pi/2, pi/2] (u8 each).
        if let Some(e) = f.ellipses.as_ref().filter(|_| shaped) {
            for (i, &(r1, r2, phi)) in e.iter().enumerate() {
                let share =
                    |r: f64| ((r / f.radius[i].max(1e-12)).clamp(0.0, 1.0) * 255.0).round() as u8;
                b.push(share(r1));
                b.push(share(r2));
                b.push(((phi / std::f64::consts::PI + 0.5).clamp(0.0, 1.0) * 255.0).round() as u8);
            }
        }
        packed.push(base64(&b));
    }
    let series = series(dir)?;
    let series_file = series.as_ref().and_then(|s| s["file"].as_str().map(String::from));
    let meta = serde_json::json!({
        "run": dir.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default(),
        "grains": n,
        "box_m": [x0, x1, y0, y1],
        "shaped": shaped,
        "radius_m": frames[0].radius.iter().map(|r| (r * 1e9).round() / 1e9).collect::<Vec<_>>(),
        "fields": FIELDS.iter().zip(&ranges).map(|((k, l, log), (a, b))| serde_json::json!({"key": k, "label": l, "log": log, "min": a, "max": b})).collect::<Vec<_>>(),
        "frames": frames.iter().map(|f| serde_json::json!({
            "t": f.t,
            "centre": [f.centre.0, f.centre.1],
            "wall_radius_m": f.wall_radius,
            "path": f.path.iter().step_by(4).map(|p| [round(p.0), round(p.1)]).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "series": series,
    });
    let data = format!(
        "const META = {};\nconst FRAMES = [\n{}\n];\n",
        meta,
        packed.iter().map(|p| format!("\"{p}\"")).collect::<Vec<_>>().join(",\n")
    );
    // Inside a script element no text may close it.
    let page = TEMPLATE.replace("/*GSA_DATA*/", &data.replace("</", "<\\/"));
    let out = dir.join(PAGE);
    std::fs::write(&out, &page).map_err(|e| io(&out, e))?;
    Ok(ViewSummary {
        page: out.display().to_string(),
        frames: frames.len(),
        grains: n,
        bytes: page.len(),
        series: series_file,
    })
}

const TEMPLATE: &str = include_str!("view.html");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_standard_alphabet_and_padding() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(base64(&[0xff, 0xfe, 0x00]), "//4A");
    }
}
