//! The CLI's scenarios as library calls: each takes a serde configuration, runs, and returns a
//! serialisable summary plus time series. They orchestrate the absorber and structure APIs
//! and compute no physics of their own. SI units; every series column names its unit.

pub mod bench;
pub mod output;

use crate::absorber::{Absorber, Dissipated, Input, Output, SettleReport};
use crate::analysis;
use crate::config::{AbsorberConfig, MotionConfig, StructureConfig, TrackConfig};
use crate::coupling;
use crate::error::{ConfigError, Error, Result};
use crate::structure::Structure;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// A job that stopped on an error, with the time series it had produced up to the fault, so
/// that no computed data is lost.
#[derive(Debug)]
pub struct Failed<R> {
    /// Why it stopped.
    pub error: Error,
    /// The series up to the fault (empty when nothing ran).
    pub partial: R,
}

impl<R: Default> From<Error> for Failed<R> {
    fn from(error: Error) -> Self {
        Failed {
            error,
            partial: R::default(),
        }
    }
}

impl<R: Default> From<ConfigError> for Failed<R> {
    fn from(e: ConfigError) -> Self {
        Failed {
            error: e.into(),
            partial: R::default(),
        }
    }
}

impl<R> std::fmt::Display for Failed<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.error.fmt(f)
    }
}

/// Result of a job: summary and series, or the error with the partial series.
pub type JobResult<S, R> = std::result::Result<(S, R), Failed<R>>;

/// Progress callback: fraction done in [0, 1].
pub type Progress<'a> = &'a dyn Fn(f64);

/// Figures every summary carries.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RunStats {
    /// Grains simulated.
    pub particles: usize,
    /// DEM time step (s).
    pub dem_dt_s: f64,
    /// DEM steps of the run, settling excluded.
    pub steps: u64,
    /// Wall time of the run, settling excluded (s).
    pub wall_time_s: f64,
    /// particles x steps / wall time (1/s).
    pub particle_steps_per_s: f64,
    /// Energy balance error of docs/model.md section 7 (-).
    pub energy_balance_rel_error: f64,
    /// Dissipated energy, split (J).
    pub dissipated_j: Dissipated,
    /// Start-up settling of the charge.
    pub settle: SettleReport,
}

fn stats(a: &Absorber, steps0: u64, t0: Instant) -> RunStats {
    let wall = t0.elapsed().as_secs_f64();
    let steps = a.dem_steps() - steps0;
    let e = a.energy();
    RunStats {
        particles: a.particles(),
        dem_dt_s: a.dem_dt(),
        steps,
        wall_time_s: wall,
        particle_steps_per_s: if wall > 0.0 {
            (a.particles() as u64 * steps) as f64 / wall
        } else {
            0.0
        },
        energy_balance_rel_error: e.balance_rel_error,
        dissipated_j: e.dissipated,
        settle: a.settle_report(),
    }
}

fn positive(field: &str, x: f64) -> Result<()> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(field, x, "must be a finite number > 0").into())
    }
}

/// Column names of an absorber time series.
pub const ABSORBER_COLUMNS: [&str; 12] = [
    "t_s",
    "f_x_n",
    "f_y_n",
    "f_x_inst_n",
    "f_y_inst_n",
    "track_position_m",
    "track_speed_m_s",
    "track_angle_rad",
    "spin_rad_s",
    "charge_kinetic_j",
    "dissipated_j",
    "wall_contact_fraction",
];

/// One absorber output as a CSV row in `ABSORBER_COLUMNS` order.
pub fn absorber_row(o: &Output) -> Vec<f64> {
    vec![
        o.time_s,
        o.f_x_n,
        o.f_y_n,
        o.f_x_inst_n,
        o.f_y_inst_n,
        o.track_position_m,
        o.track_speed_m_s,
        o.track_angle_rad,
        o.spin_rad_s,
        o.charge_kinetic_j,
        o.dissipated_j,
        o.wall_contact_fraction,
    ]
}

// ---------------------------------------------------------------------------------------------
// Free decay

/// `gsa decay`: free decay of a structure carrying the absorber.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DecayJob {
    /// The absorber.
    pub absorber: AbsorberConfig,
    /// The structure (default: the lab prototype's steel strip).
    pub structure: StructureConfig,
    /// Run settings.
    pub decay: DecaySettings,
}

/// Free-decay settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DecaySettings {
    /// Initial displacement of the absorber floor, first mode, from rest (m). Default 0.065.
    pub initial_displacement_m: f64,
    /// Duration (s). Default 20.
    pub duration_s: f64,
    /// Communication step between structure and absorber (s). Default 1e-3.
    pub comm_step_s: f64,
    /// Carry the absorber (false: the bare structure). Default true.
    pub with_absorber: bool,
}

impl Default for DecaySettings {
    fn default() -> Self {
        DecaySettings {
            initial_displacement_m: 0.065,
            duration_s: 20.0,
            comm_step_s: 1e-3,
            with_absorber: true,
        }
    }
}

/// Damping ratios from the log decrement over windows of 1, 2 and 3 cycles, starting at each
/// positive peak in turn (-).
#[derive(Clone, Debug, Default, Serialize)]
pub struct ZetaWindows {
    /// 2 pi zeta = ln(x_i / x_{i+1}).
    pub cycles_1: Vec<f64>,
    /// 2 pi zeta = ln(x_i / x_{i+2}) / 2.
    pub cycles_2: Vec<f64>,
    /// 2 pi zeta = ln(x_i / x_{i+3}) / 3.
    pub cycles_3: Vec<f64>,
}

/// Result of `gsa decay`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct DecaySummary {
    /// Successive positive peaks of the absorber floor displacement (m).
    pub peaks_m: Vec<f64>,
    /// Their times (s).
    pub peak_times_s: Vec<f64>,
    /// Log-decrement damping ratios.
    pub zeta_log_decrement: ZetaWindows,
    /// Structural energy lost between successive positive peaks (J).
    pub energy_per_cycle_j: Vec<f64>,
    /// First natural frequency of the bare structure (Hz).
    pub structure_freq_hz: f64,
    /// Frequency of the absorber floor's motion, from zero crossings (Hz).
    pub measured_freq_hz: Option<f64>,
    /// Small-amplitude frequency of the container on its track, rolling inertia included,
    /// sqrt(m_c g / (m_eff L)) / 2 pi (Hz).
    pub absorber_freq_hz: Option<f64>,
    /// Absorber mass over structure mass (-).
    pub mass_ratio: f64,
    /// Absorber mass m_tot (kg).
    pub absorber_mass_kg: f64,
    /// Run figures (zero without an absorber).
    #[serde(flatten)]
    pub stats: RunStats,
}

/// Time series of a coupled run.
#[derive(Clone, Debug, Default)]
pub struct CoupledSeries {
    /// Samples.
    pub samples: Vec<coupling::Sample>,
}

impl CoupledSeries {
    /// Columns of `rows`.
    pub fn header() -> Vec<&'static str> {
        let mut h = vec![
            "t_s",
            "floor_displacement_m",
            "floor_acceleration_m_s2",
            "ground_acceleration_m_s2",
        ];
        h.extend_from_slice(&ABSORBER_COLUMNS[1..]);
        h
    }
    /// CSV rows.
    pub fn rows(&self) -> impl Iterator<Item = Vec<f64>> + '_ {
        self.samples.iter().map(|s| {
            let mut r = vec![
                s.t_s,
                s.floor_displacement_m,
                s.floor_acceleration_m_s2,
                s.ground_acceleration_m_s2,
            ];
            r.extend_from_slice(&absorber_row(&s.absorber)[1..]);
            r
        })
    }
    /// (t, floor displacement) points.
    pub fn displacement(&self) -> Vec<(f64, f64)> {
        self.samples
            .iter()
            .map(|s| (s.t_s, s.floor_displacement_m))
            .collect()
    }
}

/// Checks a free-decay job (settings, structure, absorber) without running anything.
pub fn check_decay(job: &DecayJob) -> Result<()> {
    let d = &job.decay;
    positive("decay.duration_s", d.duration_s)?;
    positive("decay.comm_step_s", d.comm_step_s)?;
    if !d.initial_displacement_m.is_finite() || d.initial_displacement_m.abs() > 100.0 {
        return Err(ConfigError::new(
            "decay.initial_displacement_m",
            d.initial_displacement_m,
            "must be finite, |x0| <= 100 m",
        )
        .into());
    }
    job.structure.validate()?;
    job.absorber.validate()?;
    Ok(())
}

/// Runs a free decay.
pub fn decay(job: &DecayJob, progress: Progress) -> JobResult<DecaySummary, CoupledSeries> {
    check_decay(job)?;
    let d = &job.decay;
    let mut s = Structure::new(&job.structure)?;
    s.set_initial_displacement(d.initial_displacement_m);
    let mut absorber = if d.with_absorber {
        Some(Absorber::new(&job.absorber)?)
    } else {
        None
    };
    let steps0 = absorber.as_ref().map(|a| a.dem_steps()).unwrap_or(0);
    let t0 = Instant::now();
    let floor = s.absorber_floor();
    let series = coupled(
        &mut s,
        absorber.as_mut(),
        &|_| 0.0,
        d.comm_step_s,
        d.duration_s,
        progress,
    )?;
    let t: Vec<f64> = series.samples.iter().map(|x| x.t_s).collect();
    let x: Vec<f64> = series
        .samples
        .iter()
        .map(|x| x.floor_displacement_m)
        .collect();
    let peaks = analysis::positive_peaks(&t, &x);
    let pk: Vec<f64> = peaks.iter().map(|p| p.1).collect();
    // At a peak the structure is momentarily at rest: its energy is the first mode's strain
    // energy, k_1 x^2 / 2 with the modal stiffness referred to the absorber floor.
    let phi = s.mode_shapes();
    let col = phi.column(0);
    let shape = col / col[floor];
    let k_modal = (shape.transpose() * s.stiffness_matrix() * &shape)[(0, 0)];
    let mut energy = Vec::new();
    for w in pk.windows(2) {
        energy.push(0.5 * k_modal * (w[0] * w[0] - w[1] * w[1]));
    }
    let win = |n: usize| {
        (0..pk.len())
            .filter_map(|i| analysis::log_decrement_zeta(&pk, i, n))
            .collect::<Vec<f64>>()
    };
    let summary = DecaySummary {
        peaks_m: pk.clone(),
        peak_times_s: peaks.iter().map(|p| p.0).collect(),
        zeta_log_decrement: ZetaWindows {
            cycles_1: win(1),
            cycles_2: win(2),
            cycles_3: win(3),
        },
        energy_per_cycle_j: energy,
        structure_freq_hz: s.frequencies_hz()[0],
        measured_freq_hz: analysis::zero_crossing_frequency(&t, &x),
        absorber_freq_hz: crate::absorber::container_frequency(&job.absorber),
        mass_ratio: absorber
            .as_ref()
            .map(|a| a.total_mass() / s.total_mass())
            .unwrap_or(0.0),
        absorber_mass_kg: absorber.as_ref().map(|a| a.total_mass()).unwrap_or(0.0),
        stats: absorber
            .as_ref()
            .map(|a| stats(a, steps0, t0))
            .unwrap_or_default(),
    };
    progress(1.0);
    Ok((summary, series))
}

/// A coupled run sampled at every communication step, with progress; on a fault, the samples
/// up to it come back with the error.
fn coupled(
    s: &mut Structure,
    absorber: Option<&mut Absorber>,
    ground: &dyn Fn(f64) -> f64,
    dt: f64,
    duration: f64,
    progress: Progress,
) -> std::result::Result<CoupledSeries, Failed<CoupledSeries>> {
    let mut series = CoupledSeries::default();
    let n = (duration / dt).round().max(1.0);
    let done = coupling::run(s, absorber, ground, dt, duration, |smp, _| {
        series.samples.push(*smp);
        if series.samples.len() % 200 == 0 {
            progress(series.samples.len() as f64 / n);
        }
        true
    });
    match done {
        Ok(()) => Ok(series),
        Err(error) => Err(Failed {
            error,
            partial: series,
        }),
    }
}

// ---------------------------------------------------------------------------------------------
// Drum

/// `gsa drum`: the container held at a fixed centre and spun at a list of speeds.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DrumJob {
    /// The absorber; its motion is replaced by the drum's prescribed spin.
    pub absorber: AbsorberConfig,
    /// Run settings.
    pub drum: DrumSettings,
}

/// Drum settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DrumSettings {
    /// Spin speeds, in order (rad/s). Default [5, 10, 15, 20, 25, 30].
    pub speeds_rad_s: Vec<f64>,
    /// Ramp time from one speed to the next (s). Default 0.1.
    pub ramp_s: f64,
    /// Time at each speed before measuring (s). Default 0.5.
    pub settle_s: f64,
    /// Measuring time at each speed (s). Default 0.5.
    pub measure_s: f64,
    /// Sampling step of the series (s). Default 1e-3.
    pub sample_s: f64,
    /// Charge spin over drum spin above which the charge counts as centrifuged (-). Default 0.95.
    pub centrifuge_ratio: f64,
}

impl Default for DrumSettings {
    fn default() -> Self {
        DrumSettings {
            speeds_rad_s: vec![5.0, 10.0, 15.0, 20.0, 25.0, 30.0],
            ramp_s: 0.1,
            settle_s: 0.5,
            measure_s: 0.5,
            sample_s: 1e-3,
            centrifuge_ratio: 0.95,
        }
    }
}

/// One speed of a drum run.
#[derive(Clone, Debug, Default, Serialize)]
pub struct DrumPoint {
    /// Drum spin (rad/s).
    pub omega_rad_s: f64,
    /// Mean dissipation power over the measuring window (W).
    pub dissipation_w: f64,
    /// Tangential (shear: dashpot and sliding friction) share of it (-).
    pub shear_fraction: f64,
    /// Mean fraction of grains touching the cylindrical wall (-).
    pub wall_contact_fraction: f64,
    /// Mean grain-grain contacts per grain (-).
    pub mean_neighbours: f64,
    /// Mean charge spin over drum spin (-).
    pub charge_spin_ratio: f64,
    /// The charge turns with the drum (`charge_spin_ratio` above the threshold).
    pub centrifuged: bool,
}

/// Result of `gsa drum`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct DrumSummary {
    /// One entry per speed.
    pub speeds: Vec<DrumPoint>,
    /// Charge mass in the whole drum (kg).
    pub charge_mass_kg: f64,
    /// Run figures.
    #[serde(flatten)]
    pub stats: RunStats,
}

/// Runs the drum speeds.
pub fn drum(job: &DrumJob, progress: Progress) -> JobResult<DrumSummary, Vec<Output>> {
    let d = &job.drum;
    if d.speeds_rad_s.is_empty() {
        return Err(
            ConfigError::new("drum.speeds_rad_s", "[]", "must list at least one speed").into(),
        );
    }
    for (i, w) in d.speeds_rad_s.iter().enumerate() {
        if !w.is_finite() || w.abs() > 1e4 {
            return Err(ConfigError::new(
                format!("drum.speeds_rad_s[{i}]"),
                w,
                "must be finite, |omega| <= 1e4 rad/s",
            )
            .into());
        }
    }
    positive("drum.sample_s", d.sample_s)?;
    positive("drum.measure_s", d.measure_s)?;
    for (f, v) in [("drum.ramp_s", d.ramp_s), ("drum.settle_s", d.settle_s)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(ConfigError::new(f, v, "must be a finite number >= 0").into());
        }
    }
    let mut cfg = job.absorber.clone();
    cfg.motion = MotionConfig::Spin {
        spin_rad_s: 0.0,
        ramp_s: 0.0,
    };
    let mut a = Absorber::new(&cfg)?;
    let steps0 = a.dem_steps();
    let t0 = Instant::now();
    let mut series = Vec::new();
    let mut points = Vec::new();
    let total = d.speeds_rad_s.len() as f64 * (d.ramp_s + d.settle_s + d.measure_s);
    let mut done = 0.0;
    for &w in &d.speeds_rad_s {
        a.set_spin(w, d.ramp_s)?;
        let n_pre = ((d.ramp_s + d.settle_s) / d.sample_s).round() as u64;
        for _ in 0..n_pre {
            match a.step(d.sample_s, &Input::default()) {
                Ok(o) => series.push(o),
                Err(error) => {
                    return Err(Failed {
                        error,
                        partial: series,
                    });
                }
            }
            done += d.sample_s;
            progress(done / total);
        }
        let e0 = a.energy().dissipated;
        let n_m = (d.measure_s / d.sample_s).round().max(1.0) as u64;
        let (mut wall, mut nb, mut spin) = (0.0, 0.0, 0.0);
        for _ in 0..n_m {
            let o = match a.step(d.sample_s, &Input::default()) {
                Ok(o) => o,
                Err(error) => {
                    return Err(Failed {
                        error,
                        partial: series,
                    });
                }
            };
            wall += o.wall_contact_fraction;
            nb += o.mean_neighbours;
            spin += a.charge_spin();
            series.push(o);
            done += d.sample_s;
            progress(done / total);
        }
        let e1 = a.energy().dissipated;
        let span = n_m as f64 * d.sample_s;
        let diss = e1.total_j - e0.total_j;
        let shear = (e1.tangential_grain_grain_j - e0.tangential_grain_grain_j)
            + (e1.tangential_grain_wall_j - e0.tangential_grain_wall_j);
        let ratio = if w != 0.0 { spin / n_m as f64 / w } else { 0.0 };
        points.push(DrumPoint {
            omega_rad_s: w,
            dissipation_w: diss / span,
            shear_fraction: if diss > 0.0 { shear / diss } else { 0.0 },
            wall_contact_fraction: wall / n_m as f64,
            mean_neighbours: nb / n_m as f64,
            charge_spin_ratio: ratio,
            centrifuged: w != 0.0 && ratio >= d.centrifuge_ratio,
        });
    }
    let summary = DrumSummary {
        speeds: points,
        charge_mass_kg: a.charge_mass(),
        stats: stats(&a, steps0, t0),
    };
    Ok((summary, series))
}

// ---------------------------------------------------------------------------------------------
// Roll-down

/// `gsa rolldown`: release on an incline, roll onto the floor, stop.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RolldownJob {
    /// The absorber; its track must be an incline.
    pub absorber: AbsorberConfig,
    /// Run settings.
    pub rolldown: RolldownSettings,
}

impl Default for RolldownJob {
    fn default() -> Self {
        let absorber = AbsorberConfig {
            track: TrackConfig::Incline {
                angle_deg: 35.0,
                height_m: 0.2,
                blend_radius_m: 0.1,
                rolling_loss_n_s_m: 0.0,
            },
            ..AbsorberConfig::default()
        };
        RolldownJob {
            absorber,
            rolldown: RolldownSettings::default(),
        }
    }
}

/// Roll-down settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RolldownSettings {
    /// Give up after this long (s). Default 10.
    pub max_time_s: f64,
    /// Sampling step (s). Default 1e-3.
    pub sample_s: f64,
    /// Stopped once on the floor below this speed (m/s). Default 1e-3.
    pub stop_speed_m_s: f64,
}

impl Default for RolldownSettings {
    fn default() -> Self {
        RolldownSettings {
            max_time_s: 10.0,
            sample_s: 1e-3,
            stop_speed_m_s: 1e-3,
        }
    }
}

/// Result of `gsa rolldown`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RolldownSummary {
    /// Distance rolled on the floor, from the end of the blend to the stop (m); None if it did
    /// not stop.
    pub stopping_distance_m: Option<f64>,
    /// Time from release to the stop (s).
    pub stop_time_s: Option<f64>,
    /// Speed on reaching the floor (m/s).
    pub floor_speed_m_s: f64,
    /// Charge mass (kg).
    pub charge_mass_kg: f64,
    /// Run figures.
    #[serde(flatten)]
    pub stats: RolldownStats,
}

/// Run figures of a roll-down (the same as every summary's).
pub type RolldownStats = RunStats;

/// Runs a roll-down.
pub fn rolldown(job: &RolldownJob, progress: Progress) -> JobResult<RolldownSummary, Vec<Output>> {
    let r = &job.rolldown;
    positive("rolldown.max_time_s", r.max_time_s)?;
    positive("rolldown.sample_s", r.sample_s)?;
    positive("rolldown.stop_speed_m_s", r.stop_speed_m_s)?;
    if !matches!(job.absorber.track, TrackConfig::Incline { .. })
        || job.absorber.motion != MotionConfig::Rolling
    {
        return Err(ConfigError::new(
            "absorber.track.kind",
            "circular",
            "gsa rolldown needs track.kind = \"incline\" and rolling motion",
        )
        .into());
    }
    let mut a = Absorber::new(&job.absorber)?;
    let floor = a.track().floor_start().unwrap_or(0.0);
    let steps0 = a.dem_steps();
    let t0 = Instant::now();
    let mut series = Vec::new();
    let mut sum = RolldownSummary {
        charge_mass_kg: a.charge_mass(),
        ..Default::default()
    };
    let n = (r.max_time_s / r.sample_s).round() as u64;
    let mut on_floor = false;
    for k in 0..n {
        let o = match a.step(r.sample_s, &Input::default()) {
            Ok(o) => o,
            Err(error) => {
                return Err(Failed {
                    error,
                    partial: series,
                });
            }
        };
        if !on_floor && o.track_position_m >= floor {
            on_floor = true;
            sum.floor_speed_m_s = o.track_speed_m_s;
        }
        let stopped = on_floor && o.track_speed_m_s.abs() < r.stop_speed_m_s;
        series.push(o);
        if k % 100 == 0 {
            progress(k as f64 / n as f64);
        }
        if stopped {
            sum.stopping_distance_m = Some(o.track_position_m - floor);
            sum.stop_time_s = Some(o.time_s);
            break;
        }
    }
    sum.stats = stats(&a, steps0, t0);
    Ok((sum, series))
}

// ---------------------------------------------------------------------------------------------
// Forced run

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
    let mut s = Structure::new(&job.structure)?;
    s.set_initial_displacement(r.initial_displacement_m);
    let mut a = Absorber::new(&job.absorber)?;
    let steps0 = a.dem_steps();
    let t0 = Instant::now();
    let series = coupled(
        &mut s,
        Some(&mut a),
        &*ground,
        r.comm_step_s,
        duration,
        progress,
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

/// Reads a TOML job file into `T`, naming the file and the offending key on error.
pub fn read_toml<T: serde::de::DeserializeOwned>(path: &str) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.into(),
        source: e,
    })?;
    parse_toml(&text).map_err(|m| Error::Parse {
        path: path.into(),
        message: m,
    })
}

/// Parses TOML text into `T`.
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str) -> std::result::Result<T, String> {
    toml::from_str(text).map_err(|e| e.to_string())
}
