//! VTK snapshots of the charge for ParaView: every `every_s` seconds of simulated time, one
//! XML UnstructuredGrid file of the grains (`snapshots/grains_NNNNN.vtu`: vertex cells with
//! their fields; ParaView's Point Gaussian view draws them as spheres scaled by `radius_m`) and
//! one of the container and the track (`snapshots/walls_NNNNN.vtu`: line segments), and after each
//! the collection `snapshots.pvd`, rewritten, that names both with their times, so ParaView
//! opens the run as an animation (parts 0 and 1) even when it stopped early. Coordinates are
//! the track frame T in m: x along the sway, y up, z along the container's axis.
//!
//! Beside them, rewritten after each snapshot so a run cut short keeps its figures:
//! - `dissipation_map.csv` and `dissipation_map_container.csv`: the snapshots' rates binned
//!   over the cross-section (24 x 24 squares over the container's inner diameter, relative to
//!   its axis) and averaged, in the track frame and in the container's turning frame;
//! - `dissipation_map_speeds.csv` under a prescribed spin (the drum): one track-frame map per
//!   speed asked for (the first snapshot, at rest before the first speed, makes the 0 rad/s
//!   one), its first column the speed;
//! - `dissipation_rate.csv`: the mean rate between consecutive snapshots from the energy books
//!   (whole container), grain-grain and grain-wall by kind.
//!
//! [`SnapshotWriter::finish`] draws them as PNG and SVG charts.
//!
//! Each grains file carries, as field data, `TIME` (s), `container_angle_rad` (the container's
//! turn since the start, the container frame of the maps) and `inner_radius_m`. Point fields
//! of the grains, SI: `radius_m`, `velocity_m_s`, `spin_rad_s`, `speed_m_s`,
//! `contacts` (grain-grain plus wall), `dissipation_normal_w`, `dissipation_tangential_w`,
//! `dissipation_rolling_w`, `dissipation_w` (their sum): the rates at the snapshot's instant
//! ([`crate::dem::report`]). Superquadric grains add `orientation` (unit quaternion w, x, y, z,
//! body to track axes), `half_axes_m`, `blockiness` (n1, n2) and `shape_tensor_m`
//! (R diag(a, b, c) R^T, for ParaView's Tensor Glyph); their `radius_m` is the bounding
//! radius.
//!
//! Written with quick-xml (the maintained XML crate gsa already uses); vtkio, the Rust VTK
//! crate, was tried and left out: its release pulls nom 3 and quick-xml 0.22, which the
//! compiler flags as code a future Rust will reject. UnstructuredGrid rather than PolyData so
//! that meshio, the independent reader of the tests, reads the files too.

use crate::absorber::{Absorber, Books, ChargeView};
use super::output::io;
use crate::error::Result;
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use std::path::{Path, PathBuf};

/// Columns of the dissipation maps (`dissipation_map.csv` in the track frame,
/// `dissipation_map_container.csv` in the container frame): the bin's centre relative to the
/// container's axis, then the rate of the simulated grains in it, averaged over the snapshots.
pub const MAP_COLUMNS: [&str; 6] = [
    "x_m",
    "y_m",
    "dissipation_normal_w",
    "dissipation_tangential_w",
    "dissipation_rolling_w",
    "dissipation_w",
];

/// Columns of `dissipation_rate.csv`: each interval between two snapshots, and the mean rate
/// over it from the energy books (whole container, the slice scaled), grain-grain and
/// grain-wall by kind, and the container's rolling loss on the track.
pub const RATE_COLUMNS: [&str; 10] = [
    "t_start_s",
    "t_end_s",
    "grain_grain_normal_w",
    "grain_grain_tangential_w",
    "grain_grain_rolling_w",
    "grain_wall_normal_w",
    "grain_wall_tangential_w",
    "grain_wall_rolling_w",
    "track_w",
    "total_w",
];

/// Writes snapshots of one run into a folder.
pub struct SnapshotWriter {
    out: PathBuf,
    every_s: f64,
    next: u64,
    /// (time s, grains file, walls file), relative to `out`.
    frames: Vec<(f64, String, String)>,
    /// Over every snapshot: the track frame (moves with the container, does not turn with it)
    /// and the container frame (turns with it).
    track_map: DissipationMap,
    container_map: DissipationMap,
    /// Under a prescribed spin (the drum): one track-frame map per target speed (rad/s).
    speed_maps: Vec<(f64, DissipationMap)>,
    /// The books at the last snapshot and the rates between snapshots.
    books: Option<(f64, Books)>,
    rates: Vec<Vec<f64>>,
}

/// The dissipation rate over the container's cross-section, averaged over the snapshots: the
/// rates of the grains whose centres lie in each square bin, relative to the container's axis.
#[derive(Clone)]
pub struct DissipationMap {
    /// Bins per side over [-R, R] (R the inner radius, m).
    pub n: usize,
    /// The container's inner radius R (m).
    pub radius: f64,
    /// Summed rates by kind per bin (row j, column i at j n + i), over the snapshots (W).
    pub sums: Vec<[f64; 3]>,
    /// Snapshots added.
    pub snapshots: u64,
}

impl DissipationMap {
    const BINS: usize = 24;

    fn new() -> Self {
        DissipationMap {
            n: Self::BINS,
            radius: 0.0,
            sums: vec![[0.0; 3]; Self::BINS * Self::BINS],
            snapshots: 0,
        }
    }

    /// Adds one snapshot of `v`, its grains turned by -`turn` (rad) about the axis: 0 for the
    /// track frame, the container's angle for the container frame.
    fn add(&mut self, v: &ChargeView, turn: f64) {
        self.radius = v.inner_radius_m;
        let w = 2.0 * self.radius / self.n as f64;
        let (sn, cs) = turn.sin_cos();
        for (p, r) in v.grains.pos.iter().zip(&v.report) {
            let d = p - v.centre;
            let (x, y) = (cs * d.x + sn * d.y, -sn * d.x + cs * d.y);
            let (i, j) = (((x + self.radius) / w).floor(), ((y + self.radius) / w).floor());
            if (0.0..self.n as f64).contains(&i) && (0.0..self.n as f64).contains(&j) {
                let b = &mut self.sums[j as usize * self.n + i as usize];
                for (a, x) in b.iter_mut().zip(r.dissipation_w) {
                    *a += x;
                }
            }
        }
        self.snapshots += 1;
    }

    /// Bin width (m).
    pub fn bin_m(&self) -> f64 {
        2.0 * self.radius / self.n as f64
    }

    /// The mean rate of kind `k` ([`crate::dem::NORMAL`], ...; 3 for the sum) in bin (i, j) (W).
    pub fn mean(&self, i: usize, j: usize, k: usize) -> f64 {
        let s = self.sums[j * self.n + i];
        let x = if k < 3 { s[k] } else { s.iter().sum() };
        x / self.snapshots.max(1) as f64
    }

    /// Rows x_m, y_m (bin centre), then the mean rates by kind and their sum (W).
    fn rows(&self) -> Vec<Vec<f64>> {
        let w = self.bin_m();
        let c = |q: usize| -self.radius + (q as f64 + 0.5) * w;
        let mut rows = Vec::new();
        for j in 0..self.n {
            for i in 0..self.n {
                let mut r = vec![c(i), c(j)];
                r.extend((0..4).map(|k| self.mean(i, j, k)));
                rows.push(r);
            }
        }
        rows
    }
}

/// (grain-grain by kind, grain-wall by kind, track) of the books (J).
fn book_parts(b: &Books) -> [f64; 7] {
    let (g, w) = (&b.grain_grain, &b.grain_wall);
    [g.normal, g.tangential, g.rolling, w.normal, w.tangential, w.rolling, b.track]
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
    field_data: &[(&str, f64)],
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
    if !field_data.is_empty() {
        open(&mut w, "FieldData", &[]);
        for (name, x) in field_data {
            open(
                &mut w,
                "DataArray",
                &[
                    ("type", "Float64".into()),
                    ("Name", (*name).into()),
                    ("NumberOfTuples", "1".into()),
                    ("format", "ascii".into()),
                ],
            );
            ev(&mut w, Event::Text(BytesText::new(&x.to_string())));
            close(&mut w, "DataArray");
        }
        close(&mut w, "FieldData");
    }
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
    let mut fields = fields;
    if let Some(sh) = &g.shapes {
        // Superquadric grains: orientation (w, x, y, z; body to these axes), half-axes and
        // exponents, and the shape tensor R diag(a, b, c) R^T, whose eigenvectors are the body
        // axes and eigenvalues the half-axes: ParaView's Tensor Glyph draws each grain from it.
        let q = sh.rot.iter().flat_map(|r| [r.q.w, r.q.i, r.q.j, r.q.k]).map(f).collect();
        let tensor = sh
            .rot
            .iter()
            .zip(&sh.shape)
            .flat_map(|(r, s)| {
                let m = r.q.to_rotation_matrix().into_inner();
                let t = m * nalgebra::Matrix3::from_diagonal(&s.half_axes) * m.transpose();
                (0..3).flat_map(move |i| (0..3).map(move |j| t[(i, j)])).collect::<Vec<_>>()
            })
            .map(f)
            .collect();
        fields.push(("orientation", "Float64", 4, q));
        fields.push((
            "half_axes_m",
            "Float64",
            3,
            sh.shape.iter().flat_map(|s| [s.half_axes.x, s.half_axes.y, s.half_axes.z]).map(f).collect(),
        ));
        fields.push(("blockiness", "Float64", 2, sh.shape.iter().flat_map(|s| s.blockiness).map(f).collect()));
        fields.push(("shape_tensor_m", "Float64", 9, tensor));
    }
    // TIME is the name ParaView reads as the dataset's time.
    let whole = [
        ("TIME", v.time_s),
        ("container_angle_rad", v.container_angle_rad),
        ("inner_radius_m", v.inner_radius_m),
    ];
    grid(&g.pos, None, fields, &whole)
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
    grid(&pts, Some(&lines), Vec::new(), &[("TIME", v.time_s)])
}

impl SnapshotWriter {
    /// A writer into `out` (its `snapshots/` folder and `snapshots.pvd`), one snapshot every
    /// `every_s` seconds of simulated time, the first at t = 0.
    pub fn new(out: &Path, every_s: f64) -> Result<Self> {
        super::positive("snapshots", every_s)?;
        let dir = out.join("snapshots");
        std::fs::create_dir_all(&dir).map_err(|e| io(&dir, e))?;
        Ok(SnapshotWriter {
            out: out.to_path_buf(),
            every_s,
            next: 0,
            frames: Vec::new(),
            track_map: DissipationMap::new(),
            container_map: DissipationMap::new(),
            speed_maps: Vec::new(),
            books: None,
            rates: Vec::new(),
        })
    }

    /// The writer a co-simulation slave's `snapshots_s` parameter asks for (s; none at 0, or
    /// for a model without a charge), into `out`, with its first snapshot written at once: the
    /// one way the FMU and the bridge start their snapshots.
    pub fn for_slave(slave: &crate::cosim::Slave, out: &Path) -> Result<Option<Self>> {
        let every = slave.info().by_name("snapshots_s").map_or(0.0, |(k, _)| slave.get(k));
        let Some(a) = slave.absorber().filter(|_| every > 0.0) else {
            return Ok(None);
        };
        let mut w = Self::new(out, every)?;
        w.offer(a)?;
        Ok(Some(w))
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
        self.track_map.add(&v, 0.0);
        self.container_map.add(&v, v.container_angle_rad);
        if let Some(w) = a.drive_target() {
            if self.speed_maps.last().is_none_or(|m| m.0 != w) {
                self.speed_maps.push((w, DissipationMap::new()));
            }
            if let Some(m) = self.speed_maps.last_mut() {
                m.1.add(&v, 0.0);
            }
        }
        let books = a.state().books.clone();
        if let Some((t0, b0)) = self.books.replace((t, books.clone())) {
            let (p0, p1) = (book_parts(&b0), book_parts(&books));
            let dt = (t - t0).max(f64::MIN_POSITIVE);
            let mut r = vec![t0, t];
            r.extend(p0.iter().zip(p1).map(|(a, b)| (b - a) / dt));
            r.push(r[2..].iter().sum());
            self.rates.push(r);
        }
        // The next time on the grid after t: a long step skips none in between silently.
        self.next = (t / self.every_s + 1e-9).floor() as u64 + 1;
        self.write_collection()?;
        self.write_tables()
    }

    /// Rewrites the maps and the rates (CSV) with every snapshot so far.
    fn write_tables(&self) -> Result<()> {
        use super::output::write_csv as csv;
        csv(&self.out.join("dissipation_map.csv"), &MAP_COLUMNS, self.track_map.rows())?;
        csv(
            &self.out.join("dissipation_map_container.csv"),
            &MAP_COLUMNS,
            self.container_map.rows(),
        )?;
        if !self.speed_maps.is_empty() {
            let mut cols = vec!["spin_rad_s"];
            cols.extend(MAP_COLUMNS);
            let rows = self.speed_maps.iter().flat_map(|(w, m)| {
                m.rows()
                    .into_iter()
                    .map(move |r| std::iter::once(*w).chain(r).collect::<Vec<f64>>())
            });
            csv(&self.out.join("dissipation_map_speeds.csv"), &cols, rows)?;
        }
        csv(&self.out.join("dissipation_rate.csv"), &RATE_COLUMNS, self.rates.iter().cloned())
    }

    /// The maps so far: track frame, container frame, and per drum speed (rad/s).
    pub fn maps(&self) -> (&DissipationMap, &DissipationMap, &[(f64, DissipationMap)]) {
        (&self.track_map, &self.container_map, &self.speed_maps)
    }

    /// Rows of `dissipation_rate.csv` so far ([`RATE_COLUMNS`]).
    pub fn rates(&self) -> &[Vec<f64>] {
        &self.rates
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

    /// Draws the maps and the rate over time as PNG and SVG charts beside the CSV files
    /// (`dissipation_map_track`, `dissipation_map_container`, `dissipation_map_speed_NN` for
    /// each drum speed, `dissipation_rate`); call once the run has ended, cut short or not.
    /// Without the `charts` feature it draws nothing: the CSV files hold the same figures.
    pub fn finish(&self) -> Result<()> {
        #[cfg(feature = "charts")]
        {
            use crate::charts::{Chart, Heatmap, Panel, Series, render, render_heatmap};
            if self.frames.is_empty() {
                return Ok(());
            }
            let heat = |stem: String, title: String, m: &DissipationMap| -> Result<()> {
                let panel = |k: usize, name: &str| Panel {
                    title: name.into(),
                    n: m.n,
                    half_m: m.radius,
                    values: (0..m.n * m.n).map(|q| m.mean(q % m.n, q / m.n, k) * 1e3).collect(),
                };
                render_heatmap(
                    &self.out,
                    &Heatmap {
                        stem,
                        title,
                        unit: format!("mean rate per {:.1} mm bin (mW)", m.bin_m() * 1e3),
                        panels: vec![
                            panel(crate::dem::NORMAL, "normal"),
                            panel(crate::dem::TANGENTIAL, "tangential"),
                            panel(crate::dem::ROLLING, "rolling"),
                        ],
                    },
                )
            };
            let n = self.track_map.snapshots;
            heat(
                "dissipation_map_track".into(),
                format!("Dissipation over the cross-section, track frame ({n} snapshots)"),
                &self.track_map,
            )?;
            heat(
                "dissipation_map_container".into(),
                format!("Dissipation over the cross-section, container frame ({n} snapshots)"),
                &self.container_map,
            )?;
            for (k, (w, m)) in self.speed_maps.iter().enumerate() {
                heat(
                    format!("dissipation_map_speed_{k:02}"),
                    format!("Dissipation, drum at {w} rad/s, track frame ({} snapshots)", m.snapshots),
                    m,
                )?;
            }
            let line = |label: &str, colour: usize, f: &dyn Fn(&[f64]) -> f64| Series {
                label: label.into(),
                points: self.rates.iter().map(|r| (0.5 * (r[0] + r[1]), f(r))).collect(),
                colour,
                dashed: false,
                markers: false,
            };
            render(
                &self.out,
                &Chart {
                    stem: "dissipation_rate".into(),
                    title: "Dissipation rate between snapshots (energy books, whole container)".into(),
                    x_label: "t (s)".into(),
                    y_label: "dissipation rate (W)".into(),
                    series: vec![
                        line("grain-grain", 0, &|r| r[2] + r[3] + r[4]),
                        line("grain-wall", 1, &|r| r[5] + r[6] + r[7]),
                        line("total (with the track)", 7, &|r| r[9]),
                    ],
                    caption: String::new(),
                },
            )?;
        }
        Ok(())
    }

    /// The run folder the snapshots go into.
    pub fn dir(&self) -> &Path {
        &self.out
    }

    /// Snapshots written so far.
    pub fn count(&self) -> usize {
        self.frames.len()
    }
}
