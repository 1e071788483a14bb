//! The lab prototype as it was built (docs/model.md section 10): a 780 mm mild-steel strip,
//! 50 x 3 mm, clamped at its foot, with a platform at its tip whose mass puts the first mode at
//! 0.585 Hz with the empty absorber on it; the 100 g container on a circular track; the weighed
//! sand charge (7 g per 1 % fill); released from 65 mm (or 80 mm). The strip's tip tilts as it
//! sways and the absorber's weight loads it with a moment; `tilt = false` gives the same strip
//! with a level floor, and [`lab_sdof`] the same strip's first mode as one degree of freedom
//! beside it. The strip stands upright: its weight and the platform's soften it (P-delta), so
//! the platform that gives 0.585 Hz is 4.57 kg, not the 10.1 kg of bending alone (past the
//! strip's buckling load). SI units.

use super::*;
use crate::config::CantileverConfig;

/// The weighed lab charge per 1 % of fill (kg).
pub const LAB_CHARGE_PER_PERCENT_KG: f64 = 0.007;
/// The lab strip's first mode with the empty absorber on it (Hz).
pub const LAB_FREQUENCY_HZ: f64 = 0.585;

/// The reconstructed rig: the strip as a beam, the absorber on a track of radius `track_m` (m)
/// with `charge_kg` (kg) of sand (0: empty), the tip's tilt exchanged when `tilt`, released
/// from `x0_m` (m). A 20 mm periodic slice stands in for the 200 mm container.
pub fn lab_rig(track_m: f64, charge_kg: f64, tilt: bool, x0_m: f64) -> Result<DecayJob> {
    let mut job = absorber_job(track_m, charge_kg, x0_m);
    job.structure = StructureConfig::Cantilever(CantileverConfig {
        tilt,
        ..lab_strip()?
    });
    Ok(job)
}

/// The simpler case beside it: the same strip as one degree of freedom, the first mode of
/// [`lab_rig`]'s at its tip (modal mass and stiffness with the empty absorber on it, 0.585 Hz,
/// zeta 0.001), a floor that stays level. Its mass, about 4.86 kg, is the strip's moving mass:
/// the 10.5 kg of 142 N / m / (2 pi 0.585 Hz)^2 leaves out that the strip's weight halves its
/// stiffness, and would halve the absorber's mass ratio.
pub fn lab_sdof(track_m: f64, charge_kg: f64, x0_m: f64) -> Result<DecayJob> {
    let mut job = absorber_job(track_m, charge_kg, x0_m);
    let empty = empty_mass(&job);
    let strip = StructureConfig::Cantilever(CantileverConfig {
        carried_mass_kg: Some(empty),
        ..lab_strip()?
    });
    let (m1, k1) = crate::structure::Structure::carrying(&strip, empty)?.first_mode_at_floor();
    job.structure = StructureConfig::Sdof {
        mass_kg: m1 - empty,
        stiffness_n_m: k1,
        damping_ratio: 0.001,
    };
    Ok(job)
}

/// The lab strip with its tip mass tuned to [`LAB_FREQUENCY_HZ`] with the empty absorber on it.
fn lab_strip() -> Result<CantileverConfig> {
    let strip = CantileverConfig::default();
    let empty = empty_mass(&absorber_job(0.7, 0.0, 0.065));
    let tip = crate::structure::beam::tip_mass_for(&strip, LAB_FREQUENCY_HZ, empty).ok_or_else(|| {
        crate::error::ConfigError::new(
            "structure.tip_mass_kg",
            "none",
            "no tip mass gives the lab's 0.585 Hz: the bare strip is already slower",
        )
    })?;
    Ok(CantileverConfig {
        tip_mass_kg: tip,
        ..strip
    })
}

/// Mass of the job's absorber with its container empty: the container's (kg).
fn empty_mass(job: &DecayJob) -> f64 {
    job.absorber.container.mass_kg
}

/// The absorber of the lab: the 100 g container on a circular track, the weighed charge on a
/// 20 mm slice, released from `x0_m`; the structure is left to the caller.
fn absorber_job(track_m: f64, charge_kg: f64, x0_m: f64) -> DecayJob {
    let mut job = DecayJob::default();
    job.absorber.track = crate::config::TrackConfig::Circular {
        radius_m: track_m,
        rolling_loss_n_s_m: 0.0,
    };
    if charge_kg > 0.0 {
        job.absorber.charge.fill_level = None;
        job.absorber.charge.charge_mass_kg = Some(charge_kg);
    } else {
        job.absorber.charge.fill_level = Some(0.0);
    }
    job.absorber.charge.slice_length_m = Some(0.02);
    job.decay.initial_displacement_m = x0_m;
    job
}
