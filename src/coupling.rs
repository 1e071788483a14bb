//! In-process co-simulation of a structure and the absorber: once per communication step they
//! exchange the absolute floor acceleration (and, where the floor tilts, its tilt and rates)
//! and the step-averaged force (and moment), exactly the exchange the FMU offers to an FMI
//! master.
//!
//! Per step [t, t + dt]: the absorber gets the floor's absolute acceleration at t (under the
//! force of the previous step) and returns the impulse-averaged force over the step; the
//! structure then advances under that force held constant and the ground acceleration, linear
//! over the step. The one-step lag is the usual explicit coupling error, O(omega dt).
//!
//! Explicit exchange of a tilt is unstable when the absorber's rotary inertia about the
//! mounting point exceeds the floor's (added mass in any staggered scheme). The added-inertia
//! partition ([`Options::added_inertia`]) cures it: each step the structure carries the
//! absorber frozen rigid, A = [`Absorber::rigid_inertia`], in its mass matrix, and the absorber's
//! force and moment go back with A times the floor accelerations it was given added, which
//! removes the inertia the absorber returned one step late. The rigid body is the most the
//! rolling container and its loose charge can resist with, so what stays explicit is a
//! fraction (A - A_true) / (J_floor + A) < 1 of the inertia.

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

/// How the exchange is made.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Options {
    /// The added-inertia partition (module docs): the structure carries the absorber frozen
    /// rigid, and the absorber's load comes back with that rigid inertia's reaction removed.
    pub added_inertia: bool,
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
    absorber: Option<&mut Absorber>,
    ground: &dyn Fn(f64) -> f64,
    dt: f64,
    duration: f64,
    observe: impl FnMut(&Sample, &Structure, Option<&Absorber>) -> bool,
) -> SimResult<()> {
    run_with(structure, absorber, ground, dt, duration, Options::default(), observe)
}

/// As [`run_seen`], exchanging as `opts` says. The structure is handed back as it came, without
/// the inertia the partition lent it.
pub fn run_with(
    structure: &mut Structure,
    absorber: Option<&mut Absorber>,
    ground: &dyn Fn(f64) -> f64,
    dt: f64,
    duration: f64,
    opts: Options,
    observe: impl FnMut(&Sample, &Structure, Option<&Absorber>) -> bool,
) -> SimResult<()> {
    let partition = opts.added_inertia && absorber.is_some();
    let done = exchange(structure, absorber, ground, dt, duration, partition, observe);
    if partition {
        structure.set_added_inertia([[0.0; 2]; 2])?;
    }
    done
}

fn exchange(
    structure: &mut Structure,
    mut absorber: Option<&mut Absorber>,
    ground: &dyn Fn(f64) -> f64,
    dt: f64,
    duration: f64,
    partition: bool,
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
        let mut inertia = [[0.0; 2]; 2];
        if let (true, Some(a)) = (partition, absorber.as_deref()) {
            inertia = a.rigid_inertia(structure.floor_tilt());
            structure.set_added_inertia(inertia)?;
        }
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
        if partition {
            // The inertia the structure now carries itself, taken out of the absorber's load.
            let acc = [mount.a_x, mount.theta_ddot];
            f += inertia[0][0] * acc[0] + inertia[0][1] * acc[1];
            m_z += inertia[1][0] * acc[0] + inertia[1][1] * acc[1];
        }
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
