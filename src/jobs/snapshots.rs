//! VTK snapshots of the charge for ParaView: every `every_s` seconds of simulated time, one
//! XML UnstructuredGrid file of the grains (`snapshots/grains_NNNNN.vtu`: vertex cells with
//! their fields; ParaView's Point Gaussian view draws them as spheres scaled by `radius_m`) and
//! one of the container and the track (`snapshots/walls_NNNNN.vtu`: line segments), and after each
//! the collection `snapshots.pvd`, rewritten, that names both with their times, so ParaView
//! opens the run as an animation (parts 0 and 1) even when it stopped early. Beside them,
//! `dissipation_map.csv`: the rates binned over the cross-section (24 x 24 squares over the
//! container's inner diameter, relative to its axis, in the track frame) and averaged over the
//! snapshots so far. Coordinates are the track frame T in m: x along the sway,
//! y up, z along the container's axis.
//!
//! Point fields of the grains, SI: `radius_m`, `velocity_m_s`, `spin_rad_s`, `speed_m_s`,
//! `contacts` (grain-grain plus wall), `dissipation_normal_w`, `dissipation_tangential_w`,
//! `dissipation_rolling_w`, `dissipation_w` (their sum): the rates at the snapshot's instant
//! ([`crate::dem::report`]).
//!
//! Written with quick-xml (the maintained XML crate gsa already uses); vtkio, the Rust VTK
//! crate, was tried and left out: its release pulls nom 3 and quick-xml 0.22, which the
//! compiler flags as code a future Rust will reject. UnstructuredGrid rather than PolyData so
//! that meshio, the independent reader of the tests, reads the files too.

use crate::absorber::{Absorber, ChargeView};
use super::output::io;
use crate::error::Result;
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use std::path::{Path, PathBuf};

/// Columns of `dissipation_map.csv`: the bin's centre relative to the container's axis in the
/// track frame, then the rate of the simulated grains in it, averaged over the snapshots.
pub const MAP_COLUMNS: [&str; 6] = [
    "x_m",
    "y_m",
    "dissipation_normal_w",
    "dissipation_tangential_w",
    "dissipation_rolling_w",
    "dissipation_w",
];

/// Writes snapshots of one run into a folder.
pub struct SnapshotWriter {
    out: PathBuf,
    every_s: f64,
    next: u64,
    /// (time s, grains file, walls file), relative to `out`.
    frames: Vec<(f64, String, String)>,
    map: DissipationMap,
}

/// The dissipation rate over the container's cross-section, averaged over the snapshots: the
/// rates of the grains whose centres lie in each square bin, relative to the container's axis
/// in the track frame (it moves with the container, it does not turn with it).
struct DissipationMap {
    /// Bins per side over [-R, R] (R the inner radius, m).
    n: usize,
    radius: f64,
    /// Summed rates by kind per bin, over the snapshots (W).
    sums: Vec<[f64; 3]>,
    snapshots: u64,
}

impl DissipationMap {
    const BINS: usize = 24;

    fn add(&mut self, v: &ChargeView) {
        self.radius = v.inner_radius_m;
        self.sums.resize(self.n * self.n, [0.0; 3]);
        let w = 2.0 * self.radius / self.n as f64;
        for (p, r) in v.grains.pos.iter().zip(&v.report) {
            let d = p - v.centre;
            let (i, j) = (((d.x + self.radius) / w).floor(), ((d.y + self.radius) / w).floor());
            if (0.0..self.n as f64).contains(&i) && (0.0..self.n as f64).contains(&j) {
                let b = &mut self.sums[j as usize * self.n + i as usize];
                for (a, x) in b.iter_mut().zip(r.dissipation_w) {
                    *a += x;
                }
            }
        }
        self.snapshots += 1;
    }

    /// Rows x_m, y_m (bin centre), then the mean rates by kind and their sum (W).
    fn rows(&self) -> Vec<Vec<f64>> {
        let w = 2.0 * self.radius / self.n as f64;
        let k = 1.0 / self.snapshots.max(1) as f64;
        let mut rows = Vec::new();
        for j in 0..self.n {
            for i in 0..self.n {
                let s = self.sums.get(j * self.n + i).copied().unwrap_or_default();
                let c = |q: usize| -self.radius + (q as f64 + 0.5) * w;
                rows.push(vec![c(i), c(j), s[0] * k, s[1] * k, s[2] * k, (s[0] + s[1] + s[2]) * k]);
            }
        }
        rows
    }
}

type W = Writer<Vec<u8>>;

fn ev(w: &mut W, e: Event) {
    w.write_event(e).expect("writes to memory")
}

fn open(w: &mut W, name: &str, attrs: &[(&str, String)]) {
    let mut b = BytesStart::new(name);
    for (k, v) in attrs {
        b.push_attribute((*k, v.as_str()));
    }
    ev(w, Event::Start(b));
}

/// `w` with the XML declaration and the opening of a VTKFile of type `kind` and its `kind`
/// element.
fn vtk_file(mut w: W, kind: &str, version: &str) -> W {
    ev(&mut w, Event::Decl(BytesDecl::new("1.0", None, None)));
    let attrs = [("type", kind.into()), ("version", version.into()), ("byte_order", "LittleEndian".into())];
    open(&mut w, "VTKFile", &attrs);
    open(&mut w, kind, &[]);
    w
}

fn close(w: &mut W, name: &str) {
    ev(w, Event::End(BytesEnd::new(name)));
}

/// A DataArray of `components`-tuples, ASCII, shortest round-trip decimals.
fn array(w: &mut W, name: &str, ty: &str, components: usize, values: impl Iterator<Item = String>) {
    open(
        w,
        "DataArray",
        &[
            ("type", ty.into()),
            ("Name", name.into()),
            ("NumberOfComponents", components.to_string()),
            ("format", "ascii".into()),
        ],
    );
    let text: Vec<String> = values.collect();
    ev(w, Event::Text(BytesText::new(&text.join(" "))));
    close(w, "DataArray");
}

fn v3s(v: &[crate::V3]) -> impl Iterator<Item = String> + '_ {
    v.iter()
        .flat_map(|p| [p.x, p.y, p.z])
        .map(|x| x.to_string())
}

/// One UnstructuredGrid file: `points`, as vertex cells (`lines` None) or as polylines (point
/// index ranges) cut into line segments, with `fields` (name, type, components, values) on the
/// points.
fn grid(
    points: &[crate::V3],
    lines: Option<&[std::ops::Range<usize>]>,
    fields: Vec<(&str, &str, usize, Vec<String>)>,
) -> Vec<u8> {
    // VTK cell types: 1 vertex, 3 line (segments rather than one polyline cell, type 4, which
    // meshio does not read).
    let (ty, cells): (u8, Vec<std::ops::Range<usize>>) = match lines {
        None => (1, (0..points.len()).map(|i| i..i + 1).collect()),
        Some(l) => (
            3,
            l.iter()
                .flat_map(|r| (r.start..r.end.saturating_sub(1)).map(|i| i..i + 2))
                .collect(),
        ),
    };
    let mut w = vtk_file(Writer::new(Vec::new()), "UnstructuredGrid", "1.0");
    open(
        &mut w,
        "Piece",
        &[
            ("NumberOfPoints", points.len().to_string()),
            ("NumberOfCells", cells.len().to_string()),
        ],
    );
    open(&mut w, "PointData", &[]);
    for (name, ty, c, values) in fields {
        array(&mut w, name, ty, c, values.into_iter());
    }
    close(&mut w, "PointData");
    open(&mut w, "Points", &[]);
    array(&mut w, "Points", "Float64", 3, v3s(points));
    close(&mut w, "Points");
    open(&mut w, "Cells", &[]);
    array(
        &mut w,
        "connectivity",
        "Int64",
        1,
        cells.iter().flat_map(|r| r.clone()).map(|i| i.to_string()),
    );
    array(
        &mut w,
        "offsets",
        "Int64",
        1,
        cells.iter().map(|r| r.end.to_string()),
    );
    array(
        &mut w,
        "types",
        "UInt8",
        1,
        cells.iter().map(|_| ty.to_string()),
    );
    close(&mut w, "Cells");
    close(&mut w, "Piece");
    close(&mut w, "UnstructuredGrid");
    close(&mut w, "VTKFile");
    w.into_inner()
}

/// The grains of `v` as vertices with their fields.
fn grains_file(v: &ChargeView) -> Vec<u8> {
    let g = v.grains;
    let f = |x: f64| x.to_string();
    let rate = |k: usize| v.report.iter().map(|r| f(r.dissipation_w[k])).collect();
    let fields = vec![
        (
            "radius_m",
            "Float64",
            1,
            g.radius.iter().map(|&r| f(r)).collect(),
        ),
        ("velocity_m_s", "Float64", 3, v3s(&g.vel).collect()),
        ("spin_rad_s", "Float64", 3, v3s(&g.omega).collect()),
        (
            "speed_m_s",
            "Float64",
            1,
            g.vel.iter().map(|u| f(u.norm())).collect(),
        ),
        (
            "contacts",
            "Int32",
            1,
            v.report
                .iter()
                .map(|r| (r.contacts + r.wall_contacts).to_string())
                .collect(),
        ),
        (
            "dissipation_normal_w",
            "Float64",
            1,
            rate(crate::dem::NORMAL),
        ),
        (
            "dissipation_tangential_w",
            "Float64",
            1,
            rate(crate::dem::TANGENTIAL),
        ),
        (
            "dissipation_rolling_w",
            "Float64",
            1,
            rate(crate::dem::ROLLING),
        ),
        (
            "dissipation_w",
            "Float64",
            1,
            v.report
                .iter()
                .map(|r| f(r.dissipation_w.iter().sum()))
                .collect(),
        ),
    ];
    grid(&g.pos, None, fields)
}

/// The container (its inner circle at both ends of the grain space) and the track's centre
/// path, as polylines.
fn walls_file(v: &ChargeView) -> Vec<u8> {
    let mut pts = Vec::new();
    let mut lines = Vec::new();
    for z in [0.0, v.length_m] {
        let a = pts.len();
        for k in 0..=72 {
            let t = k as f64 / 72.0 * std::f64::consts::TAU;
            pts.push(
                v.centre
                    + crate::V3::new(v.inner_radius_m * t.cos(), v.inner_radius_m * t.sin(), z),
            );
        }
        lines.push(a..pts.len());
    }
    let a = pts.len();
    pts.extend(v.path.iter().copied());
    lines.push(a..pts.len());
    grid(&pts, Some(&lines), Vec::new())
}

impl SnapshotWriter {
    /// A writer into `out` (its `snapshots/` folder and `snapshots.pvd`), one snapshot every
    /// `every_s` seconds of simulated time, the first at t = 0.
    pub fn new(out: &Path, every_s: f64) -> Result<Self> {
        if !(every_s.is_finite() && every_s > 0.0) {
            return Err(crate::error::ConfigError::new(
                "snapshots",
                every_s,
                "must be a positive number of seconds",
            )
            .into());
        }
        let dir = out.join("snapshots");
        std::fs::create_dir_all(&dir).map_err(|e| io(&dir, e))?;
        Ok(SnapshotWriter {
            out: out.to_path_buf(),
            every_s,
            next: 0,
            frames: Vec::new(),
            map: DissipationMap {
                n: DissipationMap::BINS,
                radius: 0.0,
                sums: Vec::new(),
                snapshots: 0,
            },
        })
    }

    /// Writes a snapshot of `a` when its time has reached the next snapshot time (within
    /// half a microsecond, so steps that land on it count).
    pub fn offer(&mut self, a: &Absorber) -> Result<()> {
        let t = a.time();
        if t + 5e-7 < self.next as f64 * self.every_s {
            return Ok(());
        }
        let k = self.frames.len();
        let (gf, wf) = (
            format!("snapshots/grains_{k:05}.vtu"),
            format!("snapshots/walls_{k:05}.vtu"),
        );
        let v = a.view();
        for (name, bytes) in [(&gf, grains_file(&v)), (&wf, walls_file(&v))] {
            let p = self.out.join(name);
            std::fs::write(&p, bytes).map_err(|e| io(&p, e))?;
        }
        self.frames.push((t, gf, wf));
        self.map.add(&v);
        // The next time on the grid after t: a long step skips none in between silently.
        self.next = (t / self.every_s + 1e-9).floor() as u64 + 1;
        self.write_collection()?;
        super::output::write_csv(&self.out.join("dissipation_map.csv"), &MAP_COLUMNS, self.map.rows())
    }

    /// Rewrites `snapshots.pvd` with every snapshot so far: a run cut short still opens.
    fn write_collection(&self) -> Result<()> {
        let mut w = vtk_file(Writer::new_with_indent(Vec::new(), b' ', 2), "Collection", "0.1");
        for (t, gf, wf) in &self.frames {
            for (part, file) in [(0, gf), (1, wf)] {
                let mut b = BytesStart::new("DataSet");
                b.push_attribute(("timestep", t.to_string().as_str()));
                b.push_attribute(("group", ""));
                b.push_attribute(("part", part.to_string().as_str()));
                b.push_attribute(("file", file.as_str()));
                ev(&mut w, Event::Empty(b));
            }
        }
        close(&mut w, "Collection");
        close(&mut w, "VTKFile");
        let p = self.out.join("snapshots.pvd");
        std::fs::write(&p, w.into_inner()).map_err(|e| io(&p, e))
    }

    /// Snapshots written so far.
    pub fn count(&self) -> usize {
        self.frames.len()
    }
}
