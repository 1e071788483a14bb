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
    /// Dynamic angle of the bed's surface from the horizontal, mean over the window (deg): the
    /// angle of the charge's centre of mass from straight below the axis, which is
    /// perpendicular to the surface of a bed shaped as a circular segment; positive when the
    /// bed is lifted on the side the wall rises.
    pub bed_angle_deg: f64,
    /// Froude number omega^2 R_i / g (-).
    pub froude: f64,
    /// Regime: "slipping" (bed angle under 5 degrees: the bed slides on the wall), then by the
    /// Froude number after Mellmann (2001): "rolling" (< 0.01), "cascading" (< 0.1),
    /// "cataracting"; "centrifuging" when the charge turns with the drum.
    pub regime: &'static str,
}

/// The regime of a drum bed from its measured state (see [`DrumPoint::regime`]).
pub fn drum_regime(bed_angle_deg: f64, froude: f64, centrifuged: bool) -> &'static str {
    if centrifuged {
        "centrifuging"
    } else if bed_angle_deg.abs() < 5.0 {
        "slipping"
    } else if froude < 0.01 {
        "rolling"
    } else if froude < 0.1 {
        "cascading"
    } else {
        "cataracting"
    }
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
    drum_seen(job, progress, None)
}

/// As [`drum`], with VTK snapshots of the charge into `snaps` when given (one clock through
/// every speed).
pub fn drum_seen(
    job: &DrumJob,
    progress: Progress,
    mut snaps: Option<&mut Snapshots>,
) -> JobResult<DrumSummary, Vec<Output>> {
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
    // A snapshot after each sample step when asked for; a failed write stops the run.
    let mut picture = |a: &Absorber, series: &mut Vec<Output>| -> std::result::Result<(), Failed<Vec<Output>>> {
        #[cfg(feature = "vtk")]
        if let Some(w) = snaps.as_deref_mut() {
            w.offer(a).map_err(|error| Failed {
                error,
                partial: std::mem::take(series),
            })?;
        }
        #[cfg(not(feature = "vtk"))]
        let _ = (&mut snaps, a, series);
        Ok(())
    };
    let steps0 = a.dem_steps();
    let t0 = Instant::now();
    let mut series = Vec::new();
    let mut points = Vec::new();
    let total = d.speeds_rad_s.len() as f64 * (d.ramp_s + d.settle_s + d.measure_s);
    let mut done = 0.0;
    picture(&a, &mut series)?;
    for &w in &d.speeds_rad_s {
        a.set_spin(w, d.ramp_s)?;
        let n_pre = ((d.ramp_s + d.settle_s) / d.sample_s).round() as u64;
        for _ in 0..n_pre {
            match a.step(d.sample_s, &Input::default()) {
                Ok(o) => {
                    series.push(o);
                    picture(&a, &mut series)?;
                }
                Err(error) => {
                    return Err(Failed {
                        error: error.into(),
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
        let mut centroid = crate::V3::zeros();
        for _ in 0..n_m {
            let o = match a.step(d.sample_s, &Input::default()) {
                Ok(o) => o,
                Err(error) => {
                    return Err(Failed {
                        error: error.into(),
                        partial: series,
                    });
                }
            };
            wall += o.wall_contact_fraction;
            nb += o.mean_neighbours;
            spin += a.charge_spin();
            centroid += a.charge_centroid();
            series.push(o);
            picture(&a, &mut series)?;
            done += d.sample_s;
            progress(done / total);
        }
        let e1 = a.energy().dissipated;
        let span = n_m as f64 * d.sample_s;
        let diss = e1.total_j - e0.total_j;
        let shear = (e1.tangential_grain_grain_j - e0.tangential_grain_grain_j)
            + (e1.tangential_grain_wall_j - e0.tangential_grain_wall_j);
        let ratio = if w != 0.0 { spin / n_m as f64 / w } else { 0.0 };
        let bed_angle_deg = (centroid.x * w.signum()).atan2(-centroid.y).to_degrees();
        let froude = w * w * cfg.container.inner_radius_m / crate::G;
        let centrifuged = w != 0.0 && ratio >= d.centrifuge_ratio;
        points.push(DrumPoint {
            omega_rad_s: w,
            dissipation_w: diss / span,
            shear_fraction: if diss > 0.0 { shear / diss } else { 0.0 },
            wall_contact_fraction: wall / n_m as f64,
            mean_neighbours: nb / n_m as f64,
            charge_spin_ratio: ratio,
            centrifuged,
            bed_angle_deg,
            froude,
            regime: drum_regime(bed_angle_deg, froude, centrifuged),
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
