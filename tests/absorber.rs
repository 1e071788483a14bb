//! Absorber: energy books, reaction force, container dynamics.
use crate::common::*;
use gsa::absorber::{Absorber, Input};
use gsa::G;

#[test]
fn closed_drum_elastic_frictionless_conserves_energy() {
    let mut c = small_drum(150, 0.0);
    c.material.restitution = 1.0;
    c.material.friction = 0.0;
    c.material.wall_friction = 0.0;
    c.material.rolling_friction = 0.0;
    c.solver.settle_max_s = 0.0; // nothing would settle: drop the lattice and let it bounce
    c.solver.dt_fraction = 50.0; // the energy error of leapfrog contacts falls as dt^2
    let mut a = Absorber::new(&c).unwrap();
    let dt = a.dem_dt();
    let steps_per = 1000;
    let mut worst: f64 = 0.0;
    for _ in 0..100 {
        a.step(dt * steps_per as f64, &Input::default()).unwrap();
        let e = a.energy();
        worst = worst.max(e.balance_rel_error);
    }
    let e = a.energy();
    assert!(a.dem_steps() >= 100_000);
    // Nothing may be booked as dissipated in an elastic, frictionless charge.
    assert_eq!(e.dissipated.total_j, 0.0);
    // Drift of the total (kinetic + potential + spring) energy, relative to the largest
    // kinetic energy: over the run, and the worst momentary excursion during contacts.
    assert!(e.balance_rel_error < 1e-3, "relative energy drift {:e}", e.balance_rel_error);
    assert!(worst < 2e-3, "momentary energy error {worst:e}");
}

#[test]
fn spinning_drum_energy_balance_closes() {
    let c = small_drum(200, 15.0);
    let mut a = Absorber::new(&c).unwrap();
    for _ in 0..200 {
        a.step(1e-3, &Input::default()).unwrap();
    }
    let e = a.energy();
    eprintln!("{e:#?}");
    assert!(e.dissipated.total_j > 0.0);
    assert!(e.balance_rel_error < 0.01, "balance error {}", e.balance_rel_error);
}

#[test]
fn charge_at_rest_pushes_its_weight() {
    let mut c = small_drum(120, 0.0);
    c.solver.settle_speed_m_s = 1e-6;
    c.solver.settle_max_s = 5.0;
    let mut a = Absorber::new(&c).unwrap();
    eprintln!("{:?}", a.settle_report());
    let m = a.total_mass();
    let mut fx = 0.0;
    for _ in 0..10 {
        let o = a.step(0.1, &Input::default()).unwrap();
        eprintln!("{} {}", o.f_x_n, o.f_y_n / (m * G) + 1.0);
        assert!(rel(o.f_y_n, -m * G) < 1e-6, "F_y {} vs {}", o.f_y_n, -m * G);
        fx += o.f_x_n;
    }
    assert!((fx / 10.0).abs() < 1e-6 * m * G);
}
