//! Shared helpers for the tests.
#![allow(dead_code)]
use gsa::V3;
use gsa::dem::contact::LinearSpringDashpot;
use gsa::dem::{CylinderWalls, Dem, Grains, StepEnv};

/// Relative difference |a - b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A free-space environment (no gravity, no walls moving).
pub fn free_env(dt: f64) -> StepEnv {
    StepEnv::free(dt)
}

/// Nominal sand law with the given restitution and friction.
pub fn law(e: f64, mu: f64, mu_r: f64) -> LinearSpringDashpot {
    LinearSpringDashpot::new(600.0, 600.0 * 2.0 / 7.0, e, mu, mu_r)
}

/// Two grains of diameter `d` (m) approaching each other along x at relative speed `v` (m/s),
/// with an offset `b` (m) along y.
pub fn two_grains(d: f64, v: f64, b: f64, e: f64, mu: f64) -> Dem<LinearSpringDashpot> {
    let mut g = Grains::new(
        vec![V3::new(-0.6 * d, 0.0, 0.0), V3::new(0.6 * d, b, 0.0)],
        vec![0.5 * d; 2],
        2645.0,
    );
    g.vel[0] = V3::new(0.5 * v, 0.0, 0.0);
    g.vel[1] = V3::new(-0.5 * v, 0.0, 0.0);
    let l = law(e, mu, 0.0);
    Dem::new(g, l.clone(), l, None::<CylinderWalls>, None, 0.2 * d)
}

/// A small drum for tests: inner radius 10 mm, 12 mm long, grains of 1.6-2.0 mm, held fixed
/// (prescribed spin `spin`), about `n` grains.
pub fn small_drum(n: usize, spin: f64) -> gsa::config::AbsorberConfig {
    let mut c = gsa::config::AbsorberConfig::default();
    c.container.outer_radius_m = 0.011;
    c.container.inner_radius_m = 0.010;
    c.container.length_m = 0.012;
    c.container.mass_kg = 0.02;
    c.charge.grain_count = Some(n);
    c.charge.diameter_min_m = 1.6e-3;
    c.charge.diameter_max_m = 2.0e-3;
    c.motion = gsa::config::MotionConfig::Spin {
        spin_rad_s: spin,
        ramp_s: 0.0,
    };
    c
}

/// `gsa repose` on `absorber` at Froude 0.01 (ramp 0.2 s), settling and measuring for
/// `settle_s` and `measure_s` (s).
pub fn slow_drum_repose(absorber: gsa::config::AbsorberConfig, settle_s: f64, measure_s: f64) -> gsa::jobs::ReposeSummary {
    let job = gsa::jobs::ReposeJob {
        absorber,
        repose: gsa::jobs::ReposeSettings {
            froude: 0.01,
            ramp_s: 0.2,
            settle_s,
            measure_s,
        },
    };
    gsa::jobs::repose(&job, &|_| {}).unwrap().0
}
