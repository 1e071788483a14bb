//! `gsa run`: a structure with the absorber under ground motion, beside the bare structure.

use super::*;

pub use crate::ground_motion::GroundConfig;

/// `gsa run`: a structure with the absorber under ground motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunJob {
    /// The absorber.
    #[serde(default)]
    pub absorber: AbsorberConfig,
    /// The structure.
    #[serde(default)]
    pub structure: StructureConfig,
    /// The loading and run settings.
    pub run: RunSettings,
}

/// Forced-run settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSettings {
    /// Ground motion.
    pub ground: GroundConfig,
    /// Duration (s). Default: the record's length, or 20 s for harmonic input.
    #[serde(default)]
    pub duration_s: Option<f64>,
    /// Communication step (s). Default 1e-3.
    #[serde(default = "default_comm")]
    pub comm_step_s: f64,
    /// Initial displacement of the absorber floor, first mode, from rest (m). Default 0.
    #[serde(default)]
    pub initial_displacement_m: f64,
    /// The added-inertia partition of the exchange (docs/model.md section 8): the structure
    /// carries the absorber frozen rigid and the absorber's load comes back without that
    /// inertia's reaction, which keeps a tilting floor lighter than the swung absorber stable.
    /// Default false (the plain explicit exchange, one step apart).
    #[serde(default)]
    pub added_inertia: bool,
}

fn default_comm() -> f64 {
    1e-3
}

/// Response figures of one structure run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Response {
    /// Peak |displacement| of the absorber floor (m).
    pub peak_displacement_m: f64,
    /// RMS displacement (m).
    pub rms_displacement_m: f64,
    /// Peak |absolute acceleration| (m/s^2).
    pub peak_acceleration_m_s2: f64,
    /// RMS absolute acceleration (m/s^2).
    pub rms_acceleration_m_s2: f64,
}

/// Peak and RMS figures of the absorber floor over `s`.
pub fn response(s: &[coupling::Sample]) -> Response {
    let n = s.len().max(1) as f64;
    Response {
        peak_displacement_m: s
            .iter()
            .fold(0.0, |m, x| m.max(x.floor_displacement_m.abs())),
        rms_displacement_m: (s
            .iter()
            .map(|x| x.floor_displacement_m.powi(2))
            .sum::<f64>()
            / n)
            .sqrt(),
        peak_acceleration_m_s2: s
            .iter()
            .fold(0.0, |m, x| m.max(x.floor_acceleration_m_s2.abs())),
        rms_acceleration_m_s2: (s
            .iter()
            .map(|x| x.floor_acceleration_m_s2.powi(2))
            .sum::<f64>()
            / n)
            .sqrt(),
    }
}

/// Result of `gsa run`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RunSummary {
    /// With the absorber.
    pub with_absorber: Response,
    /// The bare structure under the same input.
    pub bare: Response,
    /// 1 - peak displacement with / bare (-).
    pub peak_displacement_reduction: f64,
    /// 1 - RMS displacement with / bare (-).
    pub rms_displacement_reduction: f64,
    /// 1 - peak absolute acceleration with / bare (-).
    pub peak_acceleration_reduction: f64,
    /// 1 - RMS absolute acceleration with / bare (-).
    pub rms_acceleration_reduction: f64,
    /// Absorber mass m_tot (kg).
    pub absorber_mass_kg: f64,
    /// Absorber mass over structure mass (-).
    pub mass_ratio: f64,
    /// Largest |track angle| of the container (rad).
    pub max_track_angle_rad: f64,
    /// Largest |distance along the track| of the container from its lowest point (m).
    pub max_stroke_m: f64,
    /// Time the container spins fast enough to pin the charge to its wall,
    /// spin^2 R_i >= g (s).
    pub centrifuging_time_s: f64,
    /// Run figures.
    #[serde(flatten)]
    pub stats: RunStats,
}

/// Checks a forced run (settings, motion, structure, absorber) and builds its ground motion
/// and duration (s), running nothing.
pub fn prepare_run(job: &RunJob) -> Result<(crate::ground_motion::Ground, f64)> {
    let r = &job.run;
    positive("run.comm_step_s", r.comm_step_s)?;
    let (ground, default_duration) = r.ground.build(r.duration_s, r.comm_step_s)?;
    let duration = r.duration_s.unwrap_or(default_duration);
    positive("run.duration_s", duration)?;
    if !r.initial_displacement_m.is_finite() || r.initial_displacement_m.abs() > 100.0 {
        return Err(ConfigError::new(
            "run.initial_displacement_m",
            r.initial_displacement_m,
            "must be finite, |x0| <= 100 m",
        )
        .into());
    }
    job.structure.validate()?;
    job.absorber.validate()?;
    Ok((ground, duration))
}

/// A linear structure alone, optionally carrying a linear TMD, released from `x0` (m, first
/// mode) under `ground` for `duration` at step `dt` (s), every step sampled. Also returns the
/// TMD's largest |displacement relative to the floor| (m; 0 without one).
pub fn structure_run(
    structure: &StructureConfig,
    tmd: Option<&crate::structure::AttachedTmd>,
    ground: &dyn Fn(f64) -> f64,
    dt: f64,
    duration: f64,
    x0: f64,
) -> Result<(Vec<coupling::Sample>, f64)> {
    let mut s = Structure::new(structure)?;
    s.set_initial_displacement(x0);
    if let Some(t) = tmd {
        s = s.with_tmd(t);
    }
    let (mut out, mut stroke) = (Vec::new(), 0.0f64);
    coupling::run(&mut s, None, ground, dt, duration, |x, st| {
        out.push(*x);
        if tmd.is_some() {
            stroke = stroke.max(st.last_relative_displacement().abs());
        }
        true
    })?;
    Ok((out, stroke))
}

/// Runs a structure with and without the absorber under ground motion.
pub fn run(job: &RunJob, progress: Progress) -> JobResult<RunSummary, CoupledSeries> {
    run_seen(job, progress, None)
}

/// As [`run`], with VTK snapshots of the charge into `snaps` when given.
pub fn run_seen(
    job: &RunJob,
    progress: Progress,
    snaps: Option<&mut Snapshots>,
) -> JobResult<RunSummary, CoupledSeries> {
    let r = &job.run;
    let (ground, duration) = prepare_run(job)?;
    let (bare_s, _) = structure_run(
        &job.structure,
        None,
        &*ground,
        r.comm_step_s,
        duration,
        r.initial_displacement_m,
    )?;
    let mut s = Structure::new(&super::decay::carrying(&job.structure, &job.absorber))?;
    s.set_initial_displacement(r.initial_displacement_m);
    let mut a = super::decay::absorber_on(&s, &job.absorber)?;
    let steps0 = a.dem_steps();
    let t0 = Instant::now();
    let series = super::decay::coupled(
        &mut s,
        Some(&mut a),
        &*ground,
        r.comm_step_s,
        duration,
        crate::coupling::Options {
            added_inertia: r.added_inertia,
        },
        progress,
        snaps,
    )?;
    let with = response(&series.samples);
    let b = response(&bare_s);
    let red = |x: f64, y: f64| if y > 0.0 { 1.0 - x / y } else { 0.0 };
    let most = |f: &dyn Fn(&Output) -> f64| {
        series
            .samples
            .iter()
            .fold(0.0, |m: f64, x| m.max(f(&x.absorber).abs()))
    };
    let summary = RunSummary {
        peak_displacement_reduction: red(with.peak_displacement_m, b.peak_displacement_m),
        rms_displacement_reduction: red(with.rms_displacement_m, b.rms_displacement_m),
        peak_acceleration_reduction: red(with.peak_acceleration_m_s2, b.peak_acceleration_m_s2),
        rms_acceleration_reduction: red(with.rms_acceleration_m_s2, b.rms_acceleration_m_s2),
        absorber_mass_kg: a.total_mass(),
        mass_ratio: a.total_mass() / s.total_mass(),
        max_track_angle_rad: most(&|o| o.track_angle_rad),
        max_stroke_m: most(&|o| o.track_position_m),
        centrifuging_time_s: centrifuging_time(&series.samples, &job.absorber, r.comm_step_s),
        with_absorber: with,
        bare: b,
        stats: stats(&a, steps0, t0),
    };
    Ok((summary, series))
}

/// Time (s) over `samples`, one step `dt` (s) each, during which the container's spin pins
/// the charge to its wall: spin^2 R_i >= g, the drum's critical speed.
pub fn centrifuging_time(samples: &[coupling::Sample], a: &AbsorberConfig, dt: f64) -> f64 {
    let r_i = a.container.inner_radius_m;
    samples
        .iter()
        .skip(1)
        .filter(|s| s.absorber.spin_rad_s.powi(2) * r_i >= crate::G)
        .count() as f64
        * dt
}
