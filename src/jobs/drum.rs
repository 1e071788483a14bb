//! `gsa drum`: the container held at a fixed centre and spun at a list of speeds.

use super::*;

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
    /// The climbing protocol of the thesis instead of the list of speeds: when given,
    /// `speeds_rad_s`, `ramp_s`, `settle_s` and `measure_s` are not used.
    pub climb: Option<DrumClimb>,
}

/// A drum speed raised without pause until the charge centrifuges, as the thesis measured
/// its centrifuging speed: from rest to `start_rad_s` over `ramp_s`, then at `rate_rad_s2`,
/// measured over consecutive windows of `window_s`. The run stops once `hold_windows`
/// windows in a row have centrifuged, or at `max_rad_s`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DrumClimb {
    /// Speed the first ramp reaches (rad/s). Default 20.
    pub start_rad_s: f64,
    /// Duration of the first ramp, from rest (s). Default 2.
    pub ramp_s: f64,
    /// Rate of the climb after the first ramp (rad/s^2). Default 1.
    pub rate_rad_s2: f64,
    /// Highest speed (rad/s): the climb stops there if the charge has not centrifuged.
    /// Default 100.
    pub max_rad_s: f64,
    /// Measuring window (s): one [`DrumPoint`] each. Default 0.5.
    pub window_s: f64,
    /// Centrifuged windows in a row that end the run (-). Default 2.
    pub hold_windows: u32,
}

impl Default for DrumClimb {
    fn default() -> Self {
        DrumClimb {
            start_rad_s: 20.0,
            ramp_s: 2.0,
            rate_rad_s2: 1.0,
            max_rad_s: 100.0,
            window_s: 0.5,
            hold_windows: 2,
        }
    }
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
            climb: None,
        }
    }
}

/// Where a climb stood after a window: enough for a new process to go on from it to the same
/// result, bit for bit ([`drum_climb_resumable`]). Serialised with [`ClimbCheckpoint::to_bytes`].
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ClimbCheckpoint {
    /// The job, as JSON (its thread count as 0): a checkpoint goes on only with the job that
    /// wrote it.
    job: String,
    /// The absorber ([`crate::absorber::Snapshot::to_bytes`]).
    absorber: Vec<u8>,
    /// Sample steps of the protocol taken (-).
    samples: u64,
    /// Centrifuged windows in a row at the end (-).
    in_a_row: u32,
    /// The windows so far.
    points: Vec<DrumPoint>,
    /// The series so far.
    series: Vec<Output>,
    /// DEM steps of the absorber when the run began, and the settle then.
    steps0: u64,
    settle: SettleReport,
    /// Wall time of the run before this process (s).
    wall_s: f64,
}

impl ClimbCheckpoint {
    /// Compact bytes (postcard; floats bit for bit).
    pub fn to_bytes(&self) -> Vec<u8> {
        postcard::to_stdvec(self).expect("a checkpoint serialises")
    }

    /// Reads bytes written by [`Self::to_bytes`].
    pub fn from_bytes(b: &[u8]) -> Result<Self> {
        postcard::from_bytes(b).map_err(|e| Error::from(crate::error::SimError::State(format!(
            "drum checkpoint: {e} (a checkpoint goes on only with the gsa build that wrote it; delete it, or run that build, to go on)"
        ))))
    }

    /// Simulated time of the protocol reached (s).
    pub fn time_s(&self, job: &DrumJob) -> f64 {
        self.samples as f64 * job.drum.sample_s
    }

    /// The climb's windows so far, in order.
    pub fn windows(&self) -> &[DrumPoint] {
        &self.points
    }
}

/// One speed of a drum run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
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
    /// The charge turns with the drum: `charge_spin_ratio` at the threshold or above, at a
    /// Froude number of 1 or more (below it a bed carried round as a block turns with the
    /// drum too, as from a start at rest).
    pub centrifuged: bool,
    /// Dynamic angle of the bed's surface from the horizontal, mean over the window (deg): the
    /// angle of the charge's centre of mass from straight below the axis, which is
    /// perpendicular to the surface of a bed shaped as a circular segment; positive when the
    /// bed is lifted on the side the wall rises.
    pub bed_angle_deg: f64,
    /// Froude number omega^2 R_i / g (-).
    pub froude: f64,
    /// The bed's regime, from the bed angle, the Froude number and whether it centrifuged.
    pub regime: Regime,
}

/// The regime of a drum's bed: "slipping" (bed angle under 5 degrees: the bed slides on the
/// wall), then by the Froude number after Mellmann (2001): "rolling" (< 0.01), "cascading"
/// (< 0.1), "cataracting"; "centrifuging" when the charge turns with the drum. Written as
/// those lowercase words.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Regime {
    /// The bed slides on the wall.
    #[default]
    Slipping,
    /// Froude under 0.01.
    Rolling,
    /// Froude 0.01 to 0.1.
    Cascading,
    /// Froude above 0.1.
    Cataracting,
    /// The charge turns with the drum.
    Centrifuging,
}

impl Regime {
    /// The regime's name, as written.
    pub fn as_str(self) -> &'static str {
        match self {
            Regime::Slipping => "slipping",
            Regime::Rolling => "rolling",
            Regime::Cascading => "cascading",
            Regime::Cataracting => "cataracting",
            Regime::Centrifuging => "centrifuging",
        }
    }
}

impl std::fmt::Display for Regime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

/// The regime of a drum bed from its measured state (see [`Regime`]).
pub fn drum_regime(bed_angle_deg: f64, froude: f64, centrifuged: bool) -> Regime {
    if centrifuged {
        Regime::Centrifuging
    } else if bed_angle_deg.abs() < 5.0 {
        Regime::Slipping
    } else if froude < 0.01 {
        Regime::Rolling
    } else if froude < 0.1 {
        Regime::Cascading
    } else {
        Regime::Cataracting
    }
}

/// Result of `gsa drum`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct DrumSummary {
    /// One entry per speed (per window of a climb).
    pub speeds: Vec<DrumPoint>,
    /// With a climb: the mean drum speed over the first of the centrifuged windows in a row
    /// that ended it (rad/s); None when the charge had not centrifuged at `max_rad_s`, or
    /// without a climb.
    pub centrifuge_speed_rad_s: Option<f64>,
    /// Charge mass in the whole drum (kg).
    pub charge_mass_kg: f64,
    /// Run figures.
    #[serde(flatten)]
    pub stats: RunStats,
}

/// Runs the drum speeds.
pub fn drum(job: &DrumJob, progress: Progress) -> JobResult<DrumSummary, Vec<Output>> {
    drum_seen(job, progress, None)
}

/// As [`drum`], with VTK snapshots of the charge into `snaps` when given (one clock through
/// every speed).
pub fn drum_seen(
    job: &DrumJob,
    progress: Progress,
    snaps: Option<&mut Snapshots>,
) -> JobResult<DrumSummary, Vec<Output>> {
    drum_climb_resumable(job, progress, snaps, None, None)
}

/// As [`drum_seen`]; a climb goes on from `resume` when given (a checkpoint of this job),
/// and hands `checkpoint`, when given, one after every window: a run of hours stopped by a fault or a
/// signal goes on from its last window, to the same result bit for bit. An error from
/// `checkpoint` stops the run (with the series so far).
pub fn drum_climb_resumable(
    job: &DrumJob,
    progress: Progress,
    mut snaps: Option<&mut Snapshots>,
    resume: Option<ClimbCheckpoint>,
    mut checkpoint: Option<&mut dyn FnMut(&ClimbCheckpoint) -> Result<()>>,
) -> JobResult<DrumSummary, Vec<Output>> {
    let d = &job.drum;
    positive("drum.sample_s", d.sample_s)?;
    match &d.climb {
        Some(c) => check_climb(c, d.sample_s)?,
        None => check_speeds(d)?,
    }
    let mut cfg = job.absorber.clone();
    cfg.motion = MotionConfig::Spin {
        spin_rad_s: 0.0,
        ramp_s: 0.0,
    };
    // The job a checkpoint belongs to, its thread count aside (the result does not depend on
    // it); only a run that reads or writes one needs it.
    let job_json = if resume.is_some() || checkpoint.is_some() {
        let mut j = job.clone();
        j.absorber.solver.threads = 0;
        serde_json::to_string(&j).expect("a job serialises")
    } else {
        String::new()
    };
    let t0 = Instant::now();
    let (mut a, steps0, settle, wall_before) = match &resume {
        None => {
            let a = Absorber::new(&cfg)?;
            let (s0, st) = (a.dem_steps(), a.settle_report());
            (a, s0, st, 0.0)
        }
        Some(c) => {
            if d.climb.is_none() || c.job != job_json {
                return Err(ConfigError::new(
                    "drum checkpoint",
                    "another job",
                    "goes on only with the climb that wrote it",
                )
                .into());
            }
            let snap = crate::absorber::Snapshot::from_bytes(&c.absorber)?;
            // On this run's thread count: the result does not depend on it.
            let a = Absorber::from_snapshot(&cfg, &snap)?;
            (a, c.steps0, c.settle, c.wall_s)
        }
    };
    let mut run = Window {
        a: &mut a,
        snaps: snaps.as_deref_mut(),
        series: Vec::new(),
        sample_s: d.sample_s,
        centrifuge_ratio: d.centrifuge_ratio,
        inner_radius_m: cfg.container.inner_radius_m,
    };
    if let Some(c) = &resume {
        run.series = c.series.clone();
    } else {
        run.picture()?;
    }
    let mut points: Vec<DrumPoint> = resume.as_ref().map_or_else(Vec::new, |c| c.points.clone());
    let mut centrifuge_speed_rad_s = None;
    match &d.climb {
        None => {
            let total = d.speeds_rad_s.len() as f64 * (d.ramp_s + d.settle_s + d.measure_s);
            let per = d.sample_s / total;
            let mut k = 0u64;
            for &w in &d.speeds_rad_s {
                run.a.set_spin(w, d.ramp_s)?;
                let n_pre = ((d.ramp_s + d.settle_s) / d.sample_s).round() as u64;
                for _ in 0..n_pre {
                    run.sample()?;
                    k += 1;
                    progress(k as f64 * per);
                }
                let n_m = (d.measure_s / d.sample_s).round().max(1.0) as u64;
                points.push(run.measure(n_m, Some(w), &mut |_, _| {
                    k += 1;
                    progress(k as f64 * per);
                    Ok(())
                })?);
            }
        }
        Some(c) => {
            // The protocol's speed at time t (rad/s), and when it reaches the top (s).
            let speed = |t: f64| {
                if t < c.ramp_s {
                    c.start_rad_s * t / c.ramp_s
                } else {
                    (c.start_rad_s + c.rate_rad_s2 * (t - c.ramp_s)).min(c.max_rad_s)
                }
            };
            let top = c.ramp_s + (c.max_rad_s - c.start_rad_s) / c.rate_rad_s2;
            let n_w = (c.window_s / d.sample_s).round().max(1.0) as u64;
            let total = (top / d.sample_s).ceil() as u64;
            let (mut k, mut in_a_row) = resume.as_ref().map_or((0, 0), |c| (c.samples, c.in_a_row));
            while k < total && in_a_row < c.hold_windows {
                // Each sample step ramps linearly to the protocol's speed at its end: the
                // drive follows the protocol exactly, corner and all.
                let dt = d.sample_s;
                let p = run.measure(n_w, None, &mut |a, _| {
                    k += 1;
                    progress(k as f64 / total as f64);
                    a.set_spin(speed(k as f64 * dt), dt)
                })?;
                in_a_row = if p.centrifuged { in_a_row + 1 } else { 0 };
                points.push(p);
                let Some(save) = checkpoint.as_deref_mut() else { continue };
                let saved = ClimbCheckpoint {
                    job: job_json.clone(),
                    absorber: run.a.snapshot().to_bytes(),
                    samples: k,
                    in_a_row,
                    points: points.clone(),
                    series: run.series.clone(),
                    steps0,
                    settle,
                    wall_s: wall_before + t0.elapsed().as_secs_f64(),
                };
                if let Err(error) = save(&saved) {
                    return Err(Failed {
                        error,
                        partial: std::mem::take(&mut run.series),
                    });
                }
            }
            if in_a_row >= c.hold_windows {
                centrifuge_speed_rad_s = Some(points[points.len() - in_a_row as usize].omega_rad_s);
            }
        }
    }
    let series = std::mem::take(&mut run.series);
    let mut stats = stats(&a, steps0, t0);
    if resume.is_some() {
        // The run's figures over both processes.
        stats.settle = settle;
        stats.wall_time_s += wall_before;
        stats.particle_steps_per_s = (a.particles() as u64 * stats.steps) as f64 / stats.wall_time_s;
    }
    let summary = DrumSummary {
        speeds: points,
        centrifuge_speed_rad_s,
        charge_mass_kg: a.charge_mass(),
        stats,
    };
    Ok((summary, series))
}

/// Checks a speed list's settings.
fn check_speeds(d: &DrumSettings) -> Result<()> {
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
    positive("drum.measure_s", d.measure_s)?;
    for (f, v) in [("drum.ramp_s", d.ramp_s), ("drum.settle_s", d.settle_s)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(ConfigError::new(f, v, "must be a finite number >= 0").into());
        }
    }
    Ok(())
}

/// Checks a climb's settings, each against its range.
fn check_climb(c: &DrumClimb, sample_s: f64) -> Result<()> {
    positive("drum.climb.start_rad_s", c.start_rad_s)?;
    positive("drum.climb.ramp_s", c.ramp_s)?;
    positive("drum.climb.rate_rad_s2", c.rate_rad_s2)?;
    if !(c.max_rad_s.is_finite() && c.max_rad_s > c.start_rad_s && c.max_rad_s <= 1e4) {
        return Err(ConfigError::new(
            "drum.climb.max_rad_s",
            c.max_rad_s,
            format!("must be above start_rad_s ({}) and at most 1e4 rad/s", c.start_rad_s),
        )
        .into());
    }
    if !(c.window_s.is_finite() && c.window_s >= sample_s) {
        return Err(ConfigError::new(
            "drum.climb.window_s",
            c.window_s,
            format!("must be at least drum.sample_s ({sample_s} s)"),
        )
        .into());
    }
    if c.hold_windows == 0 {
        return Err(ConfigError::new("drum.climb.hold_windows", 0, "must be at least 1").into());
    }
    Ok(())
}

/// A drum run as it goes: the absorber, the snapshots, the series so far and how a window
/// is measured.
struct Window<'a, 's> {
    a: &'a mut Absorber,
    snaps: Option<&'s mut Snapshots>,
    series: Vec<Output>,
    sample_s: f64,
    centrifuge_ratio: f64,
    inner_radius_m: f64,
}

impl Window<'_, '_> {
    /// A snapshot after each sample step when asked for; a failed write stops the run.
    fn picture(&mut self) -> std::result::Result<(), Failed<Vec<Output>>> {
        #[cfg(feature = "vtk")]
        if let Some(w) = self.snaps.as_deref_mut() {
            w.offer(self.a).map_err(|error| Failed {
                error,
                partial: std::mem::take(&mut self.series),
            })?;
        }
        #[cfg(not(feature = "vtk"))]
        let _ = &mut self.snaps;
        Ok(())
    }

    /// One sample step, kept in the series; a failure returns the series so far.
    fn sample(&mut self) -> std::result::Result<Output, Failed<Vec<Output>>> {
        match self.a.step(self.sample_s, &Input::default()) {
            Ok(o) => {
                self.series.push(o.clone());
                self.picture()?;
                Ok(o)
            }
            Err(error) => Err(Failed {
                error: error.into(),
                partial: std::mem::take(&mut self.series),
            }),
        }
    }

    /// A measuring window of `n` sample steps, `before` called ahead of each (it may set the
    /// drive). The charge's spin ratio is taken against `nominal` when given (a held speed),
    /// else against the drum's mean spin over the window (a climb), which is also the point's
    /// speed then.
    fn measure(
        &mut self,
        n: u64,
        nominal: Option<f64>,
        before: &mut dyn FnMut(&mut Absorber, u64) -> crate::error::SimResult<()>,
    ) -> std::result::Result<DrumPoint, Failed<Vec<Output>>> {
        let e0 = self.a.energy().dissipated;
        let (mut wall, mut nb, mut spin, mut drum) = (0.0, 0.0, 0.0, 0.0);
        let mut centroid = crate::V3::zeros();
        for q in 0..n {
            if let Err(error) = before(self.a, q) {
                return Err(Failed {
                    error: error.into(),
                    partial: std::mem::take(&mut self.series),
                });
            }
            let o = self.sample()?;
            wall += o.wall_contact_fraction;
            nb += o.mean_neighbours;
            drum += o.spin_rad_s;
            spin += self.a.charge_spin();
            centroid += self.a.charge_centroid();
        }
        let e1 = self.a.energy().dissipated;
        let nf = n as f64;
        let span = nf * self.sample_s;
        let diss = e1.total_j - e0.total_j;
        let shear = (e1.tangential_grain_grain_j - e0.tangential_grain_grain_j)
            + (e1.tangential_grain_wall_j - e0.tangential_grain_wall_j);
        let w = nominal.unwrap_or(drum / nf);
        let ratio = if w != 0.0 { spin / nf / w } else { 0.0 };
        let bed_angle_deg = (centroid.x * w.signum()).atan2(-centroid.y).to_degrees();
        let froude = w * w * self.inner_radius_m / crate::G;
        // Below Froude 1 the wall cannot hold a grain over the top: a charge turning with the
        // drum there is a bed carried round as a block (a start from rest does so), not a ring.
        let centrifuged = w != 0.0 && ratio >= self.centrifuge_ratio && froude >= 1.0;
        Ok(DrumPoint {
            omega_rad_s: w,
            dissipation_w: diss / span,
            shear_fraction: if diss > 0.0 { shear / diss } else { 0.0 },
            wall_contact_fraction: wall / nf,
            mean_neighbours: nb / nf,
            charge_spin_ratio: ratio,
            centrifuged,
            bed_angle_deg,
            froude,
            regime: drum_regime(bed_angle_deg, froude, centrifuged),
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Roll-down

/// `gsa repose`: the dynamic angle of repose of a charge, measured in the rotating drum at a
/// slow, rolling speed (docs/model.md section 10); users calibrate mu and mu_r to a measured
/// angle with it (dry sand: about 30-35 degrees).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReposeJob {
    /// The charge and its container; the container is held and spun.
    pub absorber: AbsorberConfig,
    /// Run settings.
    pub repose: ReposeSettings,
}

/// `gsa repose` settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReposeSettings {
    /// Froude number omega^2 R_i / g of the slow rotation (-). Default 0.003 (rolling regime).
    pub froude: f64,
    /// Ramp to the speed (s). Default 0.5.
    pub ramp_s: f64,
    /// Time at the speed before measuring, enough for the bed to reach its steady angle (s).
    /// Default 2.
    pub settle_s: f64,
    /// Measuring time (s). Default 2.
    pub measure_s: f64,
}

impl Default for ReposeSettings {
    fn default() -> Self {
        ReposeSettings {
            froude: 0.003,
            ramp_s: 0.5,
            settle_s: 2.0,
            measure_s: 2.0,
        }
    }
}

/// Result of `gsa repose`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ReposeSummary {
    /// Dynamic angle of repose (deg).
    pub angle_of_repose_deg: f64,
    /// The drum's measurement at the slow speed.
    pub drum: DrumPoint,
    /// Charge mass in the whole drum (kg).
    pub charge_mass_kg: f64,
    /// Run figures.
    #[serde(flatten)]
    pub stats: RunStats,
}

/// Measures the dynamic angle of repose: the drum at one slow speed.
pub fn repose(job: &ReposeJob, progress: Progress) -> JobResult<ReposeSummary, Vec<Output>> {
    let r = &job.repose;
    if !(r.froude.is_finite() && r.froude > 0.0 && r.froude < 0.1) {
        return Err(ConfigError::new(
            "repose.froude",
            r.froude,
            "must be in (0, 0.1): a slow rotation, the bed rolling",
        )
        .into());
    }
    let omega = (r.froude * crate::G / job.absorber.container.inner_radius_m).sqrt();
    let slow = DrumJob {
        absorber: job.absorber.clone(),
        drum: DrumSettings {
            speeds_rad_s: vec![omega],
            ramp_s: r.ramp_s,
            settle_s: r.settle_s,
            measure_s: r.measure_s,
            ..DrumSettings::default()
        },
    };
    let (s, series) = drum(&slow, progress)?;
    let point = s.speeds[0].clone();
    Ok((
        ReposeSummary {
            angle_of_repose_deg: point.bed_angle_deg,
            drum: point,
            charge_mass_kg: s.charge_mass_kg,
            stats: s.stats,
        },
        series,
    ))
}
