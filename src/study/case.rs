//! One study case: its job, the metrics it yields, and the linear TMD it is compared with.
//! A case runs the same way wherever it runs (locally or on a `gsa worker`), and its result
//! holds no wall time, so the study table depends on the configuration alone. SI units.
//!
//! The equivalent TMD. A container rolling on a circular track, centre offset u along the
//! track from its lowest point, obeys B u'' + (m_tot g / L) u = -m_tot a_floor and pushes
//! F = -m_tot (a_floor + u'') on the floor, with B = m_c + I_c / R_o^2 + m_s the rolling mass
//! (charge sliding). A linear TMD of mass m_d on a rigid mass m_r pushes
//! F = -(m_r + m_d) a_floor - m_d z'' with z'' + omega^2 z = -a_floor. The two are the same
//! device when u = (m_tot / B) z: m_d = m_tot^2 / B and m_r = m_tot - m_d. The rolling inertia
//! therefore lowers the damper mass below m_tot; the rest rides on the floor as dead mass.

use super::decay::{self, Envelope};
use super::tmd::{self, Tuning};
use crate::config::{AbsorberConfig, StructureConfig};
use crate::coupling::Sample;
use crate::error::Result;
use crate::ground_motion::GroundConfig;
use crate::jobs::{self, DecayJob, Response, RunJob};
use crate::structure::{AttachedTmd, Structure};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What a case runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum CaseJob {
    /// Free decay from an initial displacement.
    Decay(DecayJob),
    /// Ground motion (harmonic, sweep, record, white noise).
    Forced(RunJob),
}

/// A case as handed to whoever runs it: the job plus its place in the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// Values of the study's keys, in column order.
    pub values: Vec<f64>,
    /// Initial displacement of a free decay (m); None for forced cases.
    pub amplitude_m: Option<f64>,
    /// The full job.
    pub job: CaseJob,
}

/// Free-decay metrics of the absorber floor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DecayMetrics {
    /// Damping ratio of the exponential envelope fit (-); NaN when no envelope fits.
    #[serde(with = "nan_as_null")]
    pub zeta_envelope: f64,
    /// Damping ratio from the first peak pair (-); NaN without two peaks.
    #[serde(with = "nan_as_null")]
    pub zeta_first_cycle: f64,
    /// The lab's figures: log decrement over the first 1, 2, 3 cycles from the release, on
    /// the release's side (positive peaks) and on the other (negative peaks) (-).
    pub first_cycles: crate::analysis::FirstCycles,
    /// The envelope is closer to linear (friction-like) than exponential.
    pub friction_like: bool,
    /// A peak rises more than 5 % of the initial amplitude above an earlier one: energy
    /// swings between structure and absorber.
    pub beats: bool,
    /// Time after which every positive peak stays below 10 % of the first (s); None when the
    /// run ends first.
    pub settling_time_s: Option<f64>,
    /// Damping ratio against amplitude from successive peak pairs: (amplitude m, zeta -).
    pub zeta_vs_amplitude: Vec<(f64, f64)>,
    /// Structural energy lost per cycle against amplitude: (amplitude m, J), the first mode's
    /// strain energy k x^2 / 2 at successive peaks.
    pub energy_per_cycle_j: Vec<(f64, f64)>,
}

/// JSON has no NaN: a missing figure is written as null and read back as NaN, so that a
/// result survives the cache and the wire bit for bit.
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_nan() {
            s.serialize_none()
        } else {
            s.serialize_f64(*x)
        }
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

/// Forced-response metrics of the absorber floor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ForcedMetrics {
    /// Peak and RMS displacement and absolute acceleration.
    pub response: Response,
    /// 1 - peak displacement / bare (-).
    pub peak_displacement_reduction: f64,
    /// 1 - RMS displacement / bare (-).
    pub rms_displacement_reduction: f64,
    /// 1 - peak absolute acceleration / bare (-).
    pub peak_acceleration_reduction: f64,
    /// 1 - RMS absolute acceleration / bare (-).
    pub rms_acceleration_reduction: f64,
    /// Largest stroke of the device relative to the floor (m): distance along the track, or
    /// the TMD's relative displacement.
    pub max_stroke_m: f64,
    /// Largest |track angle| (rad); the granular absorber only.
    pub max_track_angle_rad: Option<f64>,
    /// Time spent centrifuging, spin^2 R_i >= g (s); the granular absorber only.
    pub centrifuging_time_s: Option<f64>,
    /// Steady amplitude against frequency, (Hz, m): the largest |x| over the second half of
    /// each dwell of a sweep, or of the run of a sine; empty for other motions.
    pub frf: Vec<(f64, f64)>,
}

/// Metrics of one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Metrics {
    /// Free decay.
    Decay(DecayMetrics),
    /// Ground motion.
    Forced(ForcedMetrics),
}

impl Metrics {
    /// The decay metrics, if a decay.
    pub fn decay(&self) -> Option<&DecayMetrics> {
        match self {
            Metrics::Decay(d) => Some(d),
            Metrics::Forced(_) => None,
        }
    }
    /// The forced metrics, if forced.
    pub fn forced(&self) -> Option<&ForcedMetrics> {
        match self {
            Metrics::Forced(f) => Some(f),
            Metrics::Decay(_) => None,
        }
    }
}

/// The linear TMD that stands beside a case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TmdCase {
    /// Which tuning rule (Den Hartog, Warburton, Sadek et al.).
    pub rule: String,
    /// Its frequency ratio and damping ratio.
    pub tuning: Tuning,
    /// Its mass ratio m_d / (M_1 + m_r), M_1 the first mode's mass at the absorber floor (-).
    pub mass_ratio: f64,
    /// Spring, dashpot and masses.
    pub device: AttachedTmd,
    /// Its metrics under the same loading.
    pub metrics: Metrics,
}

/// Decimated time histories of a case (at most `HISTORY_POINTS` samples).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct History {
    /// Time (s).
    pub t_s: Vec<f64>,
    /// Absorber floor displacement with the granular absorber (m).
    pub with_absorber_m: Vec<f64>,
    /// The same with the equivalent TMD (m).
    pub with_tmd_m: Vec<f64>,
    /// The bare structure (m).
    pub bare_m: Vec<f64>,
}

/// Samples kept per history.
pub const HISTORY_POINTS: usize = 800;

/// The result of one case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// Values of the study's keys, in column order.
    pub values: Vec<f64>,
    /// Initial displacement of a free decay (m).
    pub amplitude_m: Option<f64>,
    /// Absorber mass m_tot over the structure's mass (-).
    pub mass_ratio: f64,
    /// Absorber mass m_tot (kg).
    pub absorber_mass_kg: f64,
    /// Grains simulated.
    pub particles: usize,
    /// The granular absorber.
    pub absorber: Metrics,
    /// The bare structure under the same loading.
    pub bare: Metrics,
    /// The equivalent linear TMD.
    pub tmd: TmdCase,
    /// Time histories.
    pub history: History,
    /// The case's folder of snapshots, maps and viewer, relative to the study's output, when
    /// the study asked for snapshots (not cached: set by the sweep).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub snapshots: Option<String>,
}

/// Free-decay metrics from the floor's displacement history; `k_modal` (N/m) is the first
/// mode's stiffness at the absorber floor.
pub fn decay_metrics(t: &[f64], x: &[f64], k_modal: f64) -> DecayMetrics {
    let peaks = decay::peaks(t, x);
    let env = decay::envelope(&peaks);
    let dva = decay::damping_vs_amplitude(&peaks);
    let first = peaks.first().map_or(0.0, |p| p.1);
    let mut lowest = f64::INFINITY;
    let mut beats = false;
    for p in &peaks {
        if p.1 > lowest + 0.05 * first {
            beats = true;
        }
        lowest = lowest.min(p.1);
    }
    let settling_time_s = match peaks.iter().rposition(|p| p.1 >= 0.1 * first) {
        Some(i) if i + 1 < peaks.len() => Some(peaks[i + 1].0),
        _ => None,
    };
    DecayMetrics {
        zeta_envelope: env.map_or(f64::NAN, |e| e.zeta),
        zeta_first_cycle: dva.first().map_or(f64::NAN, |d| d.zeta),
        first_cycles: crate::analysis::first_cycles(t, x),
        friction_like: env.is_some_and(|e| e.kind == Envelope::Linear),
        beats,
        settling_time_s,
        zeta_vs_amplitude: dva.iter().map(|d| (d.amplitude, d.zeta)).collect(),
        energy_per_cycle_j: peaks
            .windows(2)
            .map(|w| {
                (
                    0.5 * (w[0].1 + w[1].1),
                    0.5 * k_modal * (w[0].1 * w[0].1 - w[1].1 * w[1].1),
                )
            })
            .collect(),
    }
}

/// Steady amplitude at each sweep step (or over the second half of a sine's run): (Hz, m).
pub fn frf(ground: &GroundConfig, duration: f64, s: &[Sample]) -> Vec<(f64, f64)> {
    let steps = match ground {
        GroundConfig::Harmonic { frequency_hz, .. } => vec![(*frequency_hz, 0.0, duration)],
        g => g.sweep_steps(),
    };
    steps
        .iter()
        .map(|&(f, t0, t1)| {
            let from = t0 + 0.5 * (t1 - t0);
            let amp = s
                .iter()
                .filter(|p| p.t_s >= from && p.t_s <= t1)
                .fold(0.0, |m: f64, p| m.max(p.floor_displacement_m.abs()));
            (f, amp)
        })
        .collect()
}

fn reduction(x: f64, bare: f64) -> f64 {
    if bare > 0.0 { 1.0 - x / bare } else { 0.0 }
}

fn forced_metrics(
    s: &[Sample],
    bare: &Response,
    ground: &GroundConfig,
    duration: f64,
    stroke: f64,
) -> ForcedMetrics {
    let r = jobs::response(s);
    ForcedMetrics {
        peak_displacement_reduction: reduction(r.peak_displacement_m, bare.peak_displacement_m),
        rms_displacement_reduction: reduction(r.rms_displacement_m, bare.rms_displacement_m),
        peak_acceleration_reduction: reduction(
            r.peak_acceleration_m_s2,
            bare.peak_acceleration_m_s2,
        ),
        rms_acceleration_reduction: reduction(r.rms_acceleration_m_s2, bare.rms_acceleration_m_s2),
        response: r,
        max_stroke_m: stroke,
        max_track_angle_rad: None,
        centrifuging_time_s: None,
        frf: frf(ground, duration, s),
    }
}

/// Damping ratio of the structure's first mode (-), as configured.
fn structure_damping(s: &StructureConfig) -> f64 {
    // A given damping matrix has no one ratio: tune as for an undamped structure.
    s.damping_ratio().unwrap_or(0.0)
}

/// The equivalent linear TMD of an absorber of mass `m_tot` and rolling mass `b` (kg) on
/// `structure`, tuned by the rule for the loading (`ground` None: free decay).
pub fn equivalent_tmd(
    structure: &StructureConfig,
    m_tot: f64,
    b: f64,
    ground: Option<&GroundConfig>,
) -> Result<(String, Tuning, f64, AttachedTmd)> {
    let s = Structure::new(structure)?;
    let (m1, k1) = s.first_mode_at_floor();
    let m_d = m_tot * m_tot / b;
    let m_r = m_tot - m_d;
    let mu = m_d / (m1 + m_r);
    let (rule, t) = match ground {
        None => ("Den Hartog (free decay)", tmd::den_hartog(mu)),
        Some(GroundConfig::Harmonic { .. } | GroundConfig::SineSweep { .. }) => (
            "Warburton, harmonic ground motion",
            tmd::harmonic_ground(mu),
        ),
        Some(GroundConfig::WhiteNoise { .. }) => (
            "Warburton, white-noise ground motion",
            tmd::random_ground(mu),
        ),
        Some(GroundConfig::Record { .. } | GroundConfig::Samples { .. }) => (
            "Sadek et al., seismic",
            tmd::sadek(mu, structure_damping(structure)),
        ),
    };
    let omega = (k1 / (m1 + m_r)).sqrt() * t.frequency_ratio;
    Ok((
        rule.to_string(),
        t,
        mu,
        AttachedTmd {
            rigid_mass_kg: m_r,
            mass_kg: m_d,
            stiffness_n_m: m_d * omega * omega,
            damping_n_s_m: 2.0 * t.damping_ratio * m_d * omega,
        },
    ))
}

/// Every `step`-th sample's floor displacement, to at most `HISTORY_POINTS` points.
fn decimate(s: &[Sample]) -> (Vec<f64>, Vec<f64>) {
    let step = s.len().div_ceil(HISTORY_POINTS).max(1);
    s.iter()
        .step_by(step)
        .map(|p| (p.t_s, p.floor_displacement_m))
        .unzip()
}

/// The rolling mass B = m_tot + I_c / R_o^2 (kg) of an absorber of mass `m_tot` (kg).
fn rolling_mass(m_tot: f64, cfg: &crate::config::AbsorberConfig) -> f64 {
    let c = &cfg.container;
    m_tot + c.polar_moment() / (c.outer_radius_m * c.outer_radius_m)
}

/// Runs one case: the granular absorber, the bare structure and the equivalent TMD.
pub fn run_case(c: &Case) -> Result<CaseResult> {
    run_case_seen(c, None)
}

/// The viewer's page in a case's folder.
pub const VIEW_PAGE: &str = "view.html";

/// Checks a study's snapshot interval (s): positive, and snapshots built in (feature `vtk`).
pub fn check_snapshots(every_s: f64) -> Result<()> {
    jobs::positive("study.snapshots_s", every_s)?;
    if cfg!(feature = "vtk") {
        Ok(())
    } else {
        Err(crate::error::ConfigError::new(
            "study.snapshots_s",
            every_s,
            "needs gsa built with the vtk feature (the CLI has it)",
        )
        .into())
    }
}

/// As [`run_case`], and with `seen` = (folder, interval s) the absorber's run also writes its
/// VTK snapshots, dissipation maps and charts, its time series (`decay.csv` or `run.csv`)
/// and the viewer's page into the folder.
pub fn run_case_seen(c: &Case, seen: Option<(&Path, f64)>) -> Result<CaseResult> {
    match &c.job {
        CaseJob::Decay(job) => decay_case(c, job, seen),
        CaseJob::Forced(job) => forced_case(c, job, seen),
    }
}

/// Runs the absorber's job `run` with snapshots into `seen` when given, then writes its
/// series (`name.csv`), the charts and the page there.
#[cfg_attr(not(feature = "vtk"), allow(unused_variables))]
fn pictured<S>(
    seen: Option<(&Path, f64)>,
    name: &str,
    run: impl FnOnce(Option<&mut jobs::Snapshots>) -> jobs::JobResult<S, jobs::CoupledSeries>,
) -> Result<(S, jobs::CoupledSeries)> {
    #[cfg(feature = "vtk")]
    if let Some((dir, every)) = seen {
        let mut w = jobs::snapshots::SnapshotWriter::new(dir, every)?;
        let done = run(Some(&mut w));
        w.finish()?;
        let (s, r) = done.map_err(|f| f.error)?;
        let header = jobs::CoupledSeries::header();
        jobs::output::write_csv(&dir.join(format!("{name}.csv")), &header, r.rows())?;
        jobs::view::write_view(dir)?;
        return Ok((s, r));
    }
    run(None).map_err(|f| f.error)
}

/// The structures of the linear comparisons: with a TMD, the structure carrying the absorber's
/// weight (the TMD stands where the absorber stood, on the same tip); bare, the structure alone.
struct Linear {
    loaded: StructureConfig,
    bare: StructureConfig,
}

impl Linear {
    fn new(structure: &StructureConfig, absorber: &AbsorberConfig) -> Self {
        Linear {
            loaded: jobs::carrying(structure, absorber),
            bare: structure.clone(),
        }
    }
    fn with(&self, tmd: Option<&AttachedTmd>) -> &StructureConfig {
        if tmd.is_some() { &self.loaded } else { &self.bare }
    }
}

fn decay_case(c: &Case, job: &DecayJob, seen: Option<(&Path, f64)>) -> Result<CaseResult> {
    let (summary, series) = pictured(seen, "decay", |w| jobs::decay_seen(job, &|_| {}, w))?;
    let m_tot = summary.absorber_mass_kg;
    let b = rolling_mass(m_tot, &job.absorber);
    let lin = Linear::new(&job.structure, &job.absorber);
    let (rule, tuning, mu, device) = equivalent_tmd(&lin.loaded, m_tot, b, None)?;
    let s = Structure::new(&lin.loaded)?;
    let (_, k1) = s.first_mode_at_floor();
    let d = &job.decay;
    let linear = |tmd: Option<&AttachedTmd>| {
        jobs::structure_run(
            lin.with(tmd),
            tmd,
            &|_| 0.0,
            d.comm_step_s,
            d.duration_s,
            d.initial_displacement_m,
        )
        .map(|r| r.0)
    };
    let (tmd_s, bare_s) = (linear(Some(&device))?, linear(None)?);
    let m = |s: &[Sample]| {
        let (t, x): (Vec<f64>, Vec<f64>) =
            s.iter().map(|p| (p.t_s, p.floor_displacement_m)).unzip();
        Metrics::Decay(decay_metrics(&t, &x, k1))
    };
    Ok(CaseResult {
        values: c.values.clone(),
        amplitude_m: c.amplitude_m,
        mass_ratio: summary.mass_ratio,
        absorber_mass_kg: summary.absorber_mass_kg,
        particles: summary.stats.particles,
        absorber: m(&series.samples),
        bare: m(&bare_s),
        tmd: TmdCase {
            rule,
            tuning,
            mass_ratio: mu,
            device,
            metrics: m(&tmd_s),
        },
        history: history(&series.samples, &tmd_s, &bare_s),
        snapshots: None,
    })
}

fn forced_case(c: &Case, job: &RunJob, seen: Option<(&Path, f64)>) -> Result<CaseResult> {
    let (ground, duration) = jobs::prepare_run(job)?;
    let (summary, series) = pictured(seen, "run", |w| jobs::run_seen(job, &|_| {}, w))?;
    let m_tot = summary.absorber_mass_kg;
    let b = rolling_mass(m_tot, &job.absorber);
    let g = &job.run.ground;
    let lin = Linear::new(&job.structure, &job.absorber);
    let (rule, tuning, mu, device) = equivalent_tmd(&lin.loaded, m_tot, b, Some(g))?;
    let r = &job.run;
    let run = |tmd: Option<&AttachedTmd>| {
        jobs::structure_run(
            lin.with(tmd),
            tmd,
            &*ground,
            r.comm_step_s,
            duration,
            r.initial_displacement_m,
        )
    };
    let ((bare_s, _), (tmd_s, stroke)) = (run(None)?, run(Some(&device))?);
    let bare = jobs::response(&bare_s);
    let mut with = forced_metrics(&series.samples, &bare, g, duration, summary.max_stroke_m);
    with.max_track_angle_rad = Some(summary.max_track_angle_rad);
    with.centrifuging_time_s = Some(summary.centrifuging_time_s);
    Ok(CaseResult {
        values: c.values.clone(),
        amplitude_m: None,
        mass_ratio: summary.mass_ratio,
        absorber_mass_kg: m_tot,
        particles: summary.stats.particles,
        absorber: Metrics::Forced(with),
        bare: Metrics::Forced(forced_metrics(&bare_s, &bare, g, duration, 0.0)),
        tmd: TmdCase {
            rule,
            tuning,
            mass_ratio: mu,
            device,
            metrics: Metrics::Forced(forced_metrics(&tmd_s, &bare, g, duration, stroke)),
        },
        history: history(&series.samples, &tmd_s, &bare_s),
        snapshots: None,
    })
}

fn history(with: &[Sample], tmd: &[Sample], bare: &[Sample]) -> History {
    let (t_s, with_absorber_m) = decimate(with);
    History {
        t_s,
        with_absorber_m,
        with_tmd_m: decimate(tmd).1,
        bare_m: decimate(bare).1,
    }
}
