//! DEM: binary collisions, conservation in a closed drum.
use crate::common::*;
use gsa::V3;
use gsa::dem::contact::ContactLaw;

#[test]
fn head_on_collision_restitution_matches_e_within_1_percent() {
    for &e in &[0.6, 0.75, 0.9] {
        let mut dem = two_grains(1.2e-3, 0.2, 0.0, e, 0.7);
        let dt = dem.auto_dt(50.0).unwrap();
        let v_in = dem.grains.vel[0].x - dem.grains.vel[1].x;
        for _ in 0..20_000 {
            dem.step(&free_env(dt));
        }
        let v_out = dem.grains.vel[1].x - dem.grains.vel[0].x;
        let e_meas = v_out / v_in;
        assert!(rel(e_meas, e) < 0.01, "e = {e}: measured {e_meas}");
        // Head-on: no tangential motion, so no spin even with friction.
        for w in &dem.grains.omega {
            assert_eq!(*w, V3::zeros());
        }
        // Momentum is conserved exactly up to rounding.
        let p = dem.momentum();
        assert!(p.norm() < 1e-18, "momentum {p}");
    }
}

#[test]
fn oblique_collision_without_friction_gives_no_spin() {
    let mut dem = two_grains(1.2e-3, 0.2, 0.5e-3, 0.75, 0.0);
    let dt = dem.auto_dt(50.0).unwrap();
    let ke0 = dem.kinetic_energy();
    for _ in 0..20_000 {
        dem.step(&free_env(dt));
    }
    for w in &dem.grains.omega {
        assert_eq!(*w, V3::zeros(), "spin appeared with mu = 0");
    }
    assert!(
        dem.kinetic_energy() < ke0,
        "an inelastic collision loses energy"
    );
    // With friction the same collision spins both grains equally and oppositely.
    let mut dem = two_grains(1.2e-3, 0.2, 0.5e-3, 0.75, 0.7);
    for _ in 0..20_000 {
        dem.step(&free_env(dt));
    }
    let (w0, w1) = (dem.grains.omega[0], dem.grains.omega[1]);
    assert!(w0.z.abs() > 1.0, "friction spins the grains: {w0}");
    assert!(rel(w0.z, w1.z) < 1e-12, "{w0} vs {w1}");
}

#[test]
fn contact_time_matches_law() {
    // Duration of the measured contact equals t_c of the law.
    let mut dem = two_grains(1.2e-3, 0.2, 0.0, 0.75, 0.7);
    let m = dem.grains.mass[0];
    let tc = dem
        .law()
        .contact_time(&gsa::dem::contact::Collision::lightest(0.5 * m, 0.3e-3));
    let dt = tc / 400.0;
    let mut t_in = None;
    let mut t_out = None;
    for k in 0..100_000 {
        dem.step(&free_env(dt));
        let gap = (dem.grains.pos[1] - dem.grains.pos[0]).norm() - 1.2e-3;
        if gap < 0.0 && t_in.is_none() {
            t_in = Some(k as f64 * dt);
        }
        if gap >= 0.0 && t_in.is_some() && t_out.is_none() {
            t_out = Some(k as f64 * dt);
            break;
        }
    }
    let measured = t_out.unwrap() - t_in.unwrap();
    // The clamp of the normal force ends the contact slightly before the overlap vanishes.
    assert!(
        rel(measured, tc) < 0.03,
        "contact {measured} s vs t_c {tc} s"
    );
}
