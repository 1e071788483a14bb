//! In-process co-simulation of a structure and the absorber: once per communication step they
//! exchange the absolute floor acceleration (and, where the floor tilts, its tilt and rates)
//! and the step-averaged force (and moment), exactly the exchange the FMU offers to an FMI
//! master.
//!
//! Per step [t, t + dt]: the absorber gets the floor's absolute acceleration at t (under the
//! force of the previous step) and returns the impulse-averaged force over the step; the
//! structure then advances under that force held constant and the ground acceleration, linear
//! over the step. The one-step lag is the usual explicit coupling error, O(omega dt).

use crate::absorber::{Absorber, Input, Output};
use crate::error::SimResult;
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
    /// Absorber floor tilt about +z (rad); 0 where the floor stays level.
    pub floor_tilt_rad: f64,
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
    absorber: Option<&mut Absorber>,
    ground: &dyn Fn(f64) -> f64,
    dt: f64,
    duration: f64,
    mut observe: impl FnMut(&Sample, &Structure) -> bool,
) -> SimResult<()> {
    run_seen(structure, absorber, ground, dt, duration, |s, st, _| observe(s, st))
}

/// As [`run`], with the absorber shown to `observe` after each step too (for pictures).
pub fn run_seen(
    structure: &mut Structure,
    mut absorber: Option<&mut Absorber>,
    ground: &dyn Fn(f64) -> f64,
    dt: f64,
    duration: f64,
    mut observe: impl FnMut(&Sample, &Structure, Option<&Absorber>) -> bool,
) -> SimResult<()> {
    let steps = (duration / dt).round() as u64;
    let (mut f, mut m_z) = (0.0, 0.0);
    if let Some(a) = absorber.as_deref()
        && structure.tilts()
    {
        // The absorber's weight loads a tilting floor with its moment from the first instant.
        let mount = structure.mount(0.0, 0.0, ground(structure.state().time_s));
        let acc = crate::V3::new(mount.a_x, mount.a_y, 0.0);
        m_z = a.resting_load(acc, structure.floor_tilt()).1;
    }
    let mut t = structure.state().time_s;
    // The absorber at rest pushes -m_tot a on the floor from the first instant.
    let first = Sample {
        t_s: t,
        floor_displacement_m: structure.floor_displacement(),
        floor_acceleration_m_s2: structure.floor_acceleration(0.0),
        floor_tilt_rad: structure.floor_tilt(),
        ground_acceleration_m_s2: ground(t),
        absorber: Output::default(),
    };
    if !observe(&first, structure, absorber.as_deref()) {
        return Ok(());
    }
    let t0 = t;
    for k in 0..steps {
        let (ag0, ag1) = (ground(t), ground(t0 + (k + 1) as f64 * dt));
        let mount = structure.mount(f, m_z, ag0);
        let out = match absorber.as_deref_mut() {
            Some(a) => a.step(
                dt,
                &Input {
                    a_x: mount.a_x,
                    a_y: mount.a_y,
                    theta: mount.theta,
                    theta_dot: mount.theta_dot,
                    theta_ddot: mount.theta_ddot,
                    ..Input::default()
                },
            )?,
            None => Output::default(),
        };
        (f, m_z) = (out.f_x_n, out.m_z_n_m);
        structure.step_loaded(dt, ag0, ag1, f, m_z);
        // From the step count, not a running sum: the same instants as any FMI master's.
        t = t0 + (k + 1) as f64 * dt;
        let s = Sample {
            t_s: t,
            floor_displacement_m: structure.floor_displacement(),
            floor_acceleration_m_s2: structure.mount(f, m_z, ag1).a_x,
            floor_tilt_rad: structure.floor_tilt(),
            ground_acceleration_m_s2: ag1,
            absorber: out,
        };
        if !observe(&s, structure, absorber.as_deref()) {
            break;
        }
    }
    Ok(())
}
