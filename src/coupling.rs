//! In-process co-simulation of a structure and the absorber: once per communication step they
//! exchange the absolute floor acceleration and the step-averaged force, exactly the exchange
//! the FMU offers to an FMI master.
//!
//! Per step [t, t + dt]: the absorber gets the floor's absolute acceleration at t (under the
//! force of the previous step) and returns the impulse-averaged force over the step; the
//! structure then advances under that force held constant and the ground acceleration, linear
//! over the step. The one-step lag is the usual explicit coupling error, O(omega dt).

use crate::absorber::{Absorber, Input, Output};
use crate::error::Result;
use crate::structure::Structure;

/// One communication point.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Sample {
    /// Time (s).
    pub t_s: f64,
    /// Absorber floor displacement relative to the ground (m).
    pub floor_displacement_m: f64,
    /// Absorber floor absolute acceleration (m/s^2).
    pub floor_acceleration_m_s2: f64,
    /// Ground acceleration (m/s^2).
    pub ground_acceleration_m_s2: f64,
    /// Absorber output over the step ending at `t_s` (zeros without an absorber).
    pub absorber: Output,
}

/// Runs `duration` (s) at communication step `dt` (s); `ground(t)` gives a_g (m/s^2).
/// `observe` sees the initial point and every step's end, with the structure as it then is;
/// return false from it to stop.
pub fn run(
    structure: &mut Structure,
    mut absorber: Option<&mut Absorber>,
    ground: &dyn Fn(f64) -> f64,
    dt: f64,
    duration: f64,
    mut observe: impl FnMut(&Sample, &Structure) -> bool,
) -> Result<()> {
    let steps = (duration / dt).round() as u64;
    let mut f = 0.0;
    let mut t = structure.state().time_s;
    // The absorber at rest pushes -m_tot a on the floor from the first instant.
    let first = Sample {
        t_s: t,
        floor_displacement_m: structure.floor_displacement(),
        floor_acceleration_m_s2: structure.floor_acceleration(0.0),
        ground_acceleration_m_s2: ground(t),
        absorber: Output::default(),
    };
    if !observe(&first, structure) {
        return Ok(());
    }
    let t0 = t;
    for k in 0..steps {
        let (ag0, ag1) = (ground(t), ground(t0 + (k + 1) as f64 * dt));
        let a_floor = structure.floor_acceleration(f);
        let out = match absorber.as_deref_mut() {
            Some(a) => a.step(
                dt,
                &Input {
                    a_x: a_floor,
                    ..Input::default()
                },
            )?,
            None => Output::default(),
        };
        f = out.f_x_n;
        structure.step(dt, ag0, ag1, f);
        // From the step count, not a running sum: the same instants as any FMI master's.
        t = t0 + (k + 1) as f64 * dt;
        let s = Sample {
            t_s: t,
            floor_displacement_m: structure.floor_displacement(),
            floor_acceleration_m_s2: structure.floor_acceleration(f),
            ground_acceleration_m_s2: ag1,
            absorber: out,
        };
        if !observe(&s, structure) {
            break;
        }
    }
    Ok(())
}
