//! `gsa rolldown`: release on an incline, roll onto the floor, stop.

use super::*;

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
                    error: error.into(),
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
