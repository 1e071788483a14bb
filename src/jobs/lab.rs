//! The lab prototype as it was built (docs/model.md section 10): a 780 mm mild-steel strip,
//! 50 x 3 mm, clamped at its foot, with a platform at its tip whose mass puts the first mode at
//! 0.585 Hz with the empty absorber on it; the 100 g container on a circular track; the weighed
//! sand charge (7 g per 1 % fill); released from 65 mm (or 80 mm). The strip's tip tilts as it
//! sways and the absorber's weight loads it with a moment; `tilt = false` gives the same strip
//! with a level floor, and [`lab_sdof`] the SDOF idealisation beside it. SI units.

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
    let mut job = lab_sdof(track_m, charge_kg, x0_m);
    let empty = {
        let mut a = job.absorber.clone();
        a.charge.charge_mass_kg = None;
        a.charge.fill_level = Some(0.0);
        Absorber::new(&a)?.total_mass()
    };
    let strip = CantileverConfig {
        tilt,
        ..CantileverConfig::default()
    };
    let tip = crate::structure::beam::tip_mass_for(&strip, LAB_FREQUENCY_HZ, empty).ok_or_else(|| {
        crate::error::ConfigError::new(
            "structure.tip_mass_kg",
            "none",
            "no tip mass gives the lab's 0.585 Hz: the bare strip is already slower",
        )
    })?;
    job.structure = StructureConfig::Cantilever(CantileverConfig {
        tip_mass_kg: tip,
        ..strip
    });
    Ok(job)
}

/// The simpler case beside it: the strip as one degree of freedom (3 E I / L^3 = 142 N/m,
/// 10.5 kg, zeta 0.001, 0.585 Hz), a floor that stays level.
pub fn lab_sdof(track_m: f64, charge_kg: f64, x0_m: f64) -> DecayJob {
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
