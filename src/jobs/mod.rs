//! The CLI's scenarios as library calls: each takes a serde configuration, runs, and returns a
//! serialisable summary plus time series. They orchestrate the absorber and structure APIs
//! and compute no physics of their own. SI units; every series column names its unit.

pub mod bench;
mod decay;
mod drum;
mod lab;
pub mod output;
mod rolldown;
mod run;
#[cfg(feature = "vtk")]
pub mod snapshots;
#[cfg(feature = "vtk")]
pub mod view;

/// Where a run's VTK snapshots go ([`snapshots::SnapshotWriter`]).
#[cfg(feature = "vtk")]
pub type Snapshots = snapshots::SnapshotWriter;
/// Without the `vtk` feature no run writes snapshots: this type has no values.
#[cfg(not(feature = "vtk"))]
pub enum Snapshots {}

pub use decay::*;
pub use drum::*;
pub use lab::*;
pub use rolldown::*;
pub use run::*;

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

impl<R: Default> From<crate::error::SimError> for Failed<R> {
    fn from(e: crate::error::SimError) -> Self {
        Failed {
            error: e.into(),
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
    /// A superquadric charge's narrow phase since the start, settling included: pairs sought,
    /// Newton iterations, restarts, pairs taken at the best point found when no start
    /// converged (`unconverged`), and near pairs kept apart by their last normal. Zero for
    /// spheres.
    pub midway: crate::dem::MidwayCounts,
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
        midway: a.midway_counts(),
    }
}

/// Refuses `x` unless it is a finite number > 0, naming `field`.
pub(crate) fn positive(field: &str, x: f64) -> Result<()> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(field, x, "must be a finite number > 0").into())
    }
}

/// Column names of an absorber time series.
pub const ABSORBER_COLUMNS: [&str; 13] = [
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
    "m_z_n_m",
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
        o.m_z_n_m,
    ]
}

// ---------------------------------------------------------------------------------------------
// Free decay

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
