//! DEM: binary collisions, conservation in a closed drum.
use crate::common::*;
use gsa::V3;
use gsa::dem::Backend;
use gsa::dem::contact::{ContactHistory, ContactInput, ContactLaw};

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

/// Random contacts whose spring is under the Coulomb cap and whose dashpot takes the force
/// over it, seen by the law directly.
fn capped_by_the_dashpot() -> Vec<(ContactInput, ContactHistory)> {
    let mut rng = gsa::rng::Rng::new(7);
    let mut out = Vec::new();
    while out.len() < 2000 {
        let n = V3::new(0.0, 0.0, 1.0);
        let u = |r: &mut gsa::rng::Rng| V3::new(r.uniform() - 0.5, r.uniform() - 0.5, 0.0);
        let c = ContactInput {
            overlap: 2e-5 * (0.2 + rng.uniform()),
            normal: n,
            v_rel: u(&mut rng) * (2.0 * rng.uniform()),
            w_rel: V3::zeros(),
            m_eff: 1e-6,
            r_eff: 3e-4,
            i_roll: 0.0,
            dt: 1e-6,
        };
        let h = ContactHistory {
            xi: u(&mut rng) * 4e-5,
            theta: V3::zeros(),
        };
        out.push((c, h));
    }
    out
}

#[test]
fn a_tangential_force_capped_by_its_dashpot_dissipates_as_a_dashpot_and_stays_at_the_cap() {
    let law = law(0.75, 0.5, 0.0);
    let c_t = |m: f64| 2.0 * law.beta * (law.k_t * m).sqrt();
    let mut seen = 0;
    for (c, mut h) in capped_by_the_dashpot() {
        let xi0 = h.xi;
        let f = law.force(&c, &mut h);
        let cap = law.mu * f.f_n;
        let v_t = c.v_rel - c.normal * c.v_rel.dot(&c.normal);
        let spring_under_cap = law.k_t * (xi0 + v_t * c.dt).norm() < cap;
        let total = (-(xi0 + v_t * c.dt) * law.k_t - v_t * c_t(c.m_eff)).norm();
        if !(spring_under_cap && total > cap) {
            continue;
        }
        seen += 1;
        assert!(f.f_t.norm() <= cap * (1.0 + 1e-12), "over the Coulomb cap");
        assert!((f.f_t.norm() - cap).abs() <= 1e-9 * cap, "a sliding contact is at the cap");
        // The dissipative part is a dashpot force: antiparallel to the sliding velocity and
        // no larger than the whole dashpot, so it takes energy for any motion.
        let d = f.f_t_damp;
        assert!(d.dot(&v_t) <= 0.0, "the dissipative part does positive work");
        assert!(d.cross(&v_t).norm() <= 1e-9 * d.norm() * v_t.norm(), "not a dashpot force");
        assert!(d.norm() <= c_t(c.m_eff) * v_t.norm() * (1.0 + 1e-12));
        // The spring keeps exactly the displacement it was given.
        assert_eq!(h.xi, xi0 + v_t * c.dt);
        assert_eq!(f.loss.sliding, 0.0);
    }
    assert!(seen > 100, "only {seen} contacts were capped by their dashpot");
}

#[test]
fn a_restitution_the_clamped_law_cannot_meet_is_refused_not_clamped() {
    use gsa::dem::contact::{beta_for_restitution, clamped_restitution, min_restitution};
    let e_min = min_restitution();
    assert!((e_min - 0.2079).abs() < 1e-4, "{e_min}");
    for e in [e_min, 0.3, 0.6, 0.75, 0.99] {
        let b = beta_for_restitution(e).unwrap();
        assert!((clamped_restitution(b) - e).abs() < 1e-12, "{e}");
    }
    for e in [0.2, 0.1, 0.0, -0.5, f64::NAN, 1.01] {
        let err = beta_for_restitution(e).unwrap_err();
        assert!(err.contains("outside [0.2079, 1]"), "{e}: {err}");
        assert!(gsa::dem::contact::LinearSpringDashpot::try_new(600.0, 171.0, e, 0.7, 0.0).is_err());
    }
    let mut cfg = gsa::config::AbsorberConfig::default();
    cfg.material.restitution = 0.15;
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("material.restitution") && e.contains("[0.2079, 1]"), "{e}");
    cfg.material.restitution = 0.75;
    cfg.material.wall_restitution = Some(0.1);
    let e = cfg.validate().unwrap_err().to_string();
    assert!(e.contains("material.wall_restitution"), "{e}");
}

#[test]
fn a_rolling_spring_carried_by_a_turning_contact_keeps_its_length_and_its_torque() {
    // A loaded rolling spring, no rolling motion, while the normal turns 0.5 degree a step for
    // 60 steps: the torque keeps its magnitude (it would shrink by cos(0.5 deg) a step if the
    // spring were only projected).
    let law = law(0.75, 0.7, 0.2);
    let mut h = ContactHistory {
        xi: V3::zeros(),
        theta: V3::new(2e-3, 0.0, 0.0),
    };
    let mut torque = None;
    for k in 0..60 {
        let a = (k as f64 * 0.5).to_radians();
        let n = V3::new(0.0, a.cos(), a.sin());
        let c = ContactInput {
            overlap: 1e-5,
            normal: n,
            v_rel: V3::zeros(),
            w_rel: V3::zeros(),
            m_eff: 1e-6,
            r_eff: 5e-4,
            i_roll: 0.0,
            dt: 1e-6,
        };
        let f = law.force(&c, &mut h);
        assert!(f.m_r.dot(&n).abs() < 1e-12 * f.m_r.norm(), "torque off the tangent plane");
        let m = f.m_r.norm();
        let first = *torque.get_or_insert(m);
        assert!((m - first).abs() < 1e-9 * first, "step {k}: {m} vs {first}");
    }
}

#[test]
fn a_grain_rolling_on_a_wall_stops_where_the_rolling_torque_cap_says() {
    // A sphere rolling without slip on the floor (z = 0 wall of a wide box) under gravity, its
    // rolling resistance at the cap mu_r R F_n: a = -(5/7) mu_r g, so it stops after
    // d = 7 v0^2 / (10 mu_r g).
    let (d, v0, mu_r) = (2e-3, 0.05, 0.05);
    let r = 0.5 * d;
    let mut g = gsa::dem::Grains::new(vec![V3::new(0.0, 0.0, r * 0.999)], vec![r], 2645.0);
    g.vel[0] = V3::new(v0, 0.0, 0.0);
    g.omega[0] = V3::new(0.0, v0 / r, 0.0);
    let l = law(0.75, 0.7, mu_r);
    let walls = gsa::dem::CylinderWalls {
        radius: 10.0,
        length: 1.0,
    };
    let mut dem = gsa::dem::Dem::new(g, l.clone(), l, Some(walls), None, 0.2 * d);
    let dt = dem.auto_dt(20.0).unwrap();
    let mut env = free_env(dt);
    env.gravity = V3::new(0.0, 0.0, -gsa::G);
    let x0 = dem.grains.pos[0].x;
    let mut stopped = None;
    for k in 0..4_000_000 {
        dem.step(&env);
        if dem.grains.vel[0].x <= 0.0 {
            stopped = Some((k, dem.grains.pos[0].x - x0));
            break;
        }
    }
    let (_, dist) = stopped.expect("the grain never stopped");
    let expect = 7.0 * v0 * v0 / (10.0 * mu_r * gsa::G);
    assert!(rel(dist, expect) < 0.03, "stopped after {dist} m, the cap predicts {expect} m");
}

/// A grain resting on a frictionless, elastic floor, spun below the rolling cap: its rolling
/// spring and its own inertia I = 2/5 m R^2 make an oscillator (nothing else acts on the spin),
/// and the rolling dashpot 2 eta_r sqrt(I_r k_r), I_r = 7/5 m R^2 the inertia about the contact
/// point (Ai et al. 2011, model C), damps it with the ratio eta_r sqrt(I_r / I) =
/// eta_r sqrt(7/2); what it takes is booked as grain-wall rolling dissipation.
#[test]
fn a_rocking_grain_decays_with_the_rolling_damping_ratio_and_books_it_as_rolling() {
    let run = |eta: f64| {
        let (d, mu_r) = (2e-3, 0.3);
        let r = 0.5 * d;
        let l = law(1.0, 0.0, mu_r).with_rolling_damping(eta);
        let mut g = gsa::dem::Grains::new(vec![V3::zeros()], vec![r], 2645.0);
        let m = g.mass[0];
        // At rest on the floor under its weight, then rocked about the contact point.
        g.pos[0] = V3::new(0.0, 0.0, r - m * gsa::G / l.k_n);
        let w0 = 0.2;
        g.omega[0] = V3::new(0.0, w0, 0.0);
        let walls = gsa::dem::CylinderWalls { radius: 10.0, length: 1.0 };
        let mut dem = gsa::dem::Dem::new(g, l.clone(), l, Some(walls), None, 0.2 * d);
        let dt = dem.auto_dt(40.0).unwrap();
        let mut env = free_env(dt);
        env.gravity = V3::new(0.0, 0.0, -gsa::G);
        let ke0 = 0.5 * 0.4 * m * r * r * w0 * w0;
        let (mut w, mut booked) = (Vec::new(), 0.0);
        for _ in 0..40_000 {
            let t = dem.step(&env);
            booked -= t.grain_wall.damp_rolling;
            w.push(dem.grains.omega[0].y);
        }
        let peaks: Vec<f64> = (1..w.len() - 1)
            .filter(|&i| w[i] > 0.0 && w[i] >= w[i - 1] && w[i] > w[i + 1])
            .map(|i| w[i])
            .collect();
        let zeta = (peaks[0] / peaks[4]).ln() / (4.0 * 2.0 * std::f64::consts::PI);
        (zeta, booked / ke0, peaks.len())
    };
    let (z0, b0, n0) = run(0.0);
    assert!(n0 > 10, "it rocks: {n0} peaks");
    assert!(z0.abs() < 0.005, "without the rolling dashpot the rocking keeps on: zeta {z0}");
    assert_eq!(b0, 0.0);
    let (z, b, _) = run(0.02);
    let expect = 0.02 * 3.5f64.sqrt();
    assert!(rel(z, expect) < 0.05, "the spin decays with zeta {z}, the dashpot asks {expect}");
    assert!((0.9..1.01).contains(&b), "the rolling book holds {b} of the rocking energy");
}

/// A grain on a floor tilted by alpha under friction mu < (2/7) tan alpha cannot roll without
/// slipping: it slides, Coulomb friction mu F_n at the contact, so its centre accelerates at
/// g (sin alpha - mu cos alpha) down the slope and its spin at (5/2) mu g cos alpha / R.
#[test]
fn a_grain_on_a_tilted_floor_slides_with_coulomb_friction() {
    let (d, mu, alpha) = (2e-3, 0.1, 30f64.to_radians());
    let r = 0.5 * d;
    let l = law(0.75, mu, 0.0);
    let mut g = gsa::dem::Grains::new(vec![V3::zeros()], vec![r], 2645.0);
    let m = g.mass[0];
    let g_n = gsa::G * alpha.cos();
    g.pos[0] = V3::new(0.0, 0.0, r - m * g_n / l.k_n);
    let walls = gsa::dem::CylinderWalls { radius: 10.0, length: 1.0 };
    let mut dem = gsa::dem::Dem::new(g, l.clone(), l, Some(walls), None, 0.2 * d);
    let dt = dem.auto_dt(20.0).unwrap();
    let mut env = free_env(dt);
    env.gravity = V3::new(gsa::G * alpha.sin(), 0.0, -g_n);
    // Let the first contact transient die out, then measure over 50 ms.
    let n0 = (0.02 / dt) as usize;
    let n1 = (0.05 / dt) as usize;
    for _ in 0..n0 {
        dem.step(&env);
    }
    let (v0, w0) = (dem.grains.vel[0].x, dem.grains.omega[0].y);
    for _ in 0..n1 {
        dem.step(&env);
    }
    let span = n1 as f64 * dt;
    let a = (dem.grains.vel[0].x - v0) / span;
    let spin = (dem.grains.omega[0].y - w0) / span;
    let a_expect = gsa::G * (alpha.sin() - mu * alpha.cos());
    let spin_expect = 2.5 * mu * g_n / r;
    assert!(rel(a, a_expect) < 0.01, "slides at {a} m/s^2, Coulomb says {a_expect}");
    assert!(rel(spin, spin_expect) < 0.01, "spins up at {spin} rad/s^2, Coulomb says {spin_expect}");
    // It slides: the contact point moves down the slope.
    assert!(dem.grains.vel[0].x - dem.grains.omega[0].y * r > 0.01);
}

/// A grain dropped on the floor rebounds with the wall restitution the law was asked for.
#[test]
fn a_grain_dropped_on_a_wall_rebounds_with_the_wall_restitution() {
    for e in [0.5, 0.75, 0.9] {
        let d = 2e-3;
        let r = 0.5 * d;
        let wall = law(e, 0.7, 0.0);
        let mut g = gsa::dem::Grains::new(vec![V3::new(0.0, 0.0, r * 1.01)], vec![r], 2645.0);
        g.vel[0] = V3::new(0.0, 0.0, -0.2);
        let walls = gsa::dem::CylinderWalls { radius: 10.0, length: 1.0 };
        let mut dem = gsa::dem::Dem::new(g, law(0.3, 0.7, 0.0), wall, Some(walls), None, 0.2 * d);
        let dt = dem.auto_dt(50.0).unwrap();
        let env = free_env(dt);
        let mut left = false;
        for _ in 0..100_000 {
            dem.step(&env);
            if dem.grains.pos[0].z > r && dem.grains.vel[0].z > 0.0 {
                left = true;
                break;
            }
        }
        assert!(left, "the grain never left the wall");
        let got = dem.grains.vel[0].z / 0.2;
        assert!(rel(got, e) < 0.01, "rebound {got}, wall restitution {e}");
    }
}

/// A block of grains (a close-packed raft of seven, side by side) on a floor tilted by alpha,
/// wall friction mu below (2/7) tan alpha so that no grain can roll without slipping: the only
/// outside forces are gravity, the floor's normal force and Coulomb friction mu N at every floor
/// contact, so the block's centre of mass accelerates at g (sin alpha - mu cos alpha), and what
/// the block loses, potential less kinetic energy, is what the contacts book as dissipated.
/// (A pyramid is no block on a floor this slippery: its top grain wedges the others apart.)
#[test]
fn a_block_of_grains_slides_down_a_tilted_wall_with_coulomb_friction() {
    let (d, mu, alpha) = (2e-3, 0.1, 30f64.to_radians());
    let r = 0.5 * d;
    let g_n = gsa::G * alpha.cos();
    let mut pos = vec![V3::new(0.0, 0.0, r)];
    for k in 0..6 {
        let phi = k as f64 * std::f64::consts::PI / 3.0;
        pos.push(V3::new(2.0 * r * phi.cos(), 2.0 * r * phi.sin(), r));
    }
    let n = pos.len();
    let mut g = gsa::dem::Grains::new(pos, vec![r; n], 2645.0);
    for p in &mut g.pos {
        p.x += 0.1; // well inside the floor's disc
    }
    let walls = gsa::dem::CylinderWalls { radius: 10.0, length: 1.0 };
    let mut dem = gsa::dem::Dem::new(g, law(0.5, 0.5, 0.0), law(0.5, mu, 0.0), Some(walls), None, 0.2 * d);
    let dt = dem.auto_dt(20.0).unwrap();
    let mut env = free_env(dt);
    // Seat the block under normal gravity first, then tilt it.
    env.gravity = V3::new(0.0, 0.0, -gsa::G);
    for _ in 0..(0.05 / dt) as usize {
        dem.step(&env);
    }
    dem.stop_all();
    env.gravity = V3::new(gsa::G * alpha.sin(), 0.0, -g_n);
    let com = |dem: &gsa::dem::Dem<_>| dem.mass_moment() / dem.mass();
    let m = dem.mass();
    // Transient of the tilt, then measure over 50 ms.
    let (n0, n1) = ((0.02 / dt) as usize, (0.05 / dt) as usize);
    let springs = |t: &gsa::dem::StepTotals| -> f64 {
        [t.grain_grain, t.grain_wall].iter().map(|b| b.spring.normal + b.spring.tangential + b.spring.rolling).sum()
    };
    let mut spring0 = 0.0;
    for _ in 0..n0 {
        spring0 = springs(&dem.step(&env));
    }
    let (x0, p0, e0) = (com(&dem), dem.momentum(), dem.kinetic_energy() + dem.potential_energy(env.gravity));
    let mut lost = 0.0;
    let mut spring1 = 0.0;
    for _ in 0..n1 {
        let t = dem.step(&env);
        let books = [t.grain_grain, t.grain_wall];
        lost += books
            .iter()
            .map(|b| b.loss.sliding + b.loss.rolling - b.damp_normal - b.damp_tangential - b.damp_rolling)
            .sum::<f64>();
        spring1 = springs(&t);
        // Every floor contact keeps sliding: no grain on the floor rolls without slip.
        for i in 0..n {
            let slip = dem.grains.vel[i].x - dem.grains.omega[i].y * r;
            assert!(slip > 0.0, "grain {i} stopped slipping");
        }
    }
    let span = n1 as f64 * dt;
    let a = (dem.momentum().x - p0.x) / m / span;
    let a_expect = gsa::G * (alpha.sin() - mu * alpha.cos());
    assert!(rel(a, a_expect) < 0.01, "the block slides at {a} m/s^2, Coulomb says {a_expect}");
    assert!(com(&dem).x > x0.x, "it moved down the slope");
    // Its height above the floor holds: the block slides, it does not tumble.
    assert!((com(&dem).z - x0.z).abs() < 0.02 * r, "the block's centre moved {} m off the floor", com(&dem).z - x0.z);
    let e1 = dem.kinetic_energy() + dem.potential_energy(env.gravity);
    let lost_mech = e0 - e1 - (spring1 - spring0);
    assert!(
        rel(lost, lost_mech) < 0.01,
        "the contacts book {lost} J, the block lost {lost_mech} J"
    );
}

/// A grain at rest at the bottom of a drum whose wall starts turning at a surface speed U is
/// dragged as a ball on a suddenly moving belt: it slides under mu m g until its contact point
/// moves with the wall, at t* = 2 U / (7 mu g), leaving at 2 U / 7 and rolling. Over the slip
/// the wall does 2 m U^2 / 7 of work, the grain gains m U^2 / 7 and friction takes the other
/// m U^2 / 7 (the drum's curvature and the pendulum swing are a few parts in a thousand here).
#[test]
fn a_grain_dragged_by_a_turning_wall_leaves_at_two_sevenths_of_its_speed() {
    let (d, mu, rd, spin) = (2e-3, 0.5, 0.05, 2.0);
    let r = 0.5 * d;
    let l = law(0.5, mu, 0.0);
    let mut g = gsa::dem::Grains::new(vec![V3::zeros()], vec![r], 2645.0);
    let m = g.mass[0];
    g.pos[0] = V3::new(0.0, -(rd - r) - m * gsa::G / l.k_n, 0.5);
    let walls = gsa::dem::CylinderWalls { radius: rd, length: 1.0 };
    let mut dem = gsa::dem::Dem::new(g, l.clone(), l, Some(walls), None, 0.2 * d);
    let dt = dem.auto_dt(20.0).unwrap();
    let mut env = free_env(dt);
    env.gravity = V3::new(0.0, -gsa::G, 0.0);
    for _ in 0..(0.02 / dt) as usize {
        dem.step(&env);
    }
    dem.stop_all();
    env.wall.spin = spin;
    let u = spin * rd;
    let t_star = 2.0 * u / (7.0 * mu * gsa::G);
    let (mut t, mut wall_work, mut lost) = (0.0, 0.0, 0.0);
    let e0 = dem.kinetic_energy();
    loop {
        let s = dem.step(&env);
        t += dt;
        // Power of the wall on the grain: the wall's torque from the grain is -(its torque on the grain).
        wall_work -= s.wall_torque_z * spin * dt;
        let b = s.grain_wall;
        lost += b.loss.sliding - b.damp_normal - b.damp_tangential
            - (s.wall_damp_torque_z.normal + s.wall_damp_torque_z.tangential) * spin * dt;
        let slip = dem.grains.vel[0].x + dem.grains.omega[0].z * r - u;
        if slip >= 0.0 || t > 3.0 * t_star {
            break;
        }
    }
    let v = dem.grains.vel[0].x;
    let gained = dem.kinetic_energy() - e0;
    let e_u = m * u * u;
    eprintln!("slip ends at {t:.5} s (t* {t_star:.5}), v {v:.5} (2U/7 {:.5}), wall work {:.3e} (2mU^2/7 {:.3e}), gained {gained:.3e}, booked {lost:.3e}", 2.0 * u / 7.0, wall_work, 2.0 * e_u / 7.0);
    assert!(rel(t, t_star) < 0.03, "the slip ends at {t} s, the belt says {t_star} s");
    assert!(rel(v, 2.0 * u / 7.0) < 0.02, "the grain leaves at {v} m/s, the belt says {}", 2.0 * u / 7.0);
    assert!(rel(wall_work, 2.0 * e_u / 7.0) < 0.03, "the wall did {wall_work} J");
    assert!(rel(gained, e_u / 7.0) < 0.03, "the grain gained {gained} J");
    assert!(rel(lost, e_u / 7.0) < 0.03, "the contact booked {lost} J, the belt loses {} J", e_u / 7.0);
}

/// The per-grain report that VTK snapshots show: during an oblique collision (normal dashpot,
/// tangential dashpot, then sliding at the Coulomb cap) each grain counts one contact and
/// carries half of the pair's dissipation rate; the rates, integrated over the collision, give
/// the energy the books say the dashpots and the cap took, by kind, and with it the kinetic
/// energy lost.
#[test]
fn the_grain_report_counts_contacts_and_its_rates_integrate_to_the_booked_dissipation() {
    let d = 1.2e-3;
    let mut dem = two_grains(d, 0.2, 0.7 * d, 0.6, 0.3);
    let dt = dem.auto_dt(50.0).unwrap();
    let env = free_env(dt);
    let ke0 = dem.kinetic_energy();
    let (mut booked, mut integrated) = ([0.0; 3], [0.0; 3]);
    let mut last = dem.grain_report(&env.wall, dt);
    let (mut touching_steps, mut slid) = (0, 0.0);
    for _ in 0..2000 {
        let t = dem.step(&env);
        let gg = &t.grain_grain;
        booked[0] -= gg.damp_normal;
        booked[1] -= gg.damp_tangential;
        booked[1] += gg.loss.sliding;
        slid += gg.loss.sliding;
        let now = dem.grain_report(&env.wall, dt);
        for k in 0..3 {
            let sum = |r: &[gsa::dem::GrainReport]| r.iter().map(|g| g.dissipation_w[k]).sum::<f64>();
            integrated[k] += 0.5 * (sum(&last) + sum(&now)) * dt;
        }
        if now[0].contacts == 1 {
            touching_steps += 1;
            assert_eq!(now[1].contacts, 1, "both grains see the contact");
            assert_eq!(now[0].dissipation_w, now[1].dissipation_w, "the pair's rate is shared evenly");
        } else {
            assert_eq!(now[0].dissipation_w, [0.0; 3], "no contact, no dissipation");
        }
        last = now;
    }
    assert!(touching_steps > 20, "the collision was resolved over {touching_steps} steps");
    let lost = ke0 - dem.kinetic_energy();
    assert!(booked[0] > 0.1 * lost && booked[1] > 0.1 * lost, "both kinds dissipate: {booked:?} of {lost}");
    assert!(slid > 0.2 * booked[1], "the contact slid: {slid} J of {} J", booked[1]);
    assert!(rel(booked[0] + booked[1], lost) < 2e-3, "books {booked:?} against the kinetic energy lost {lost}");
    for k in 0..2 {
        assert!(
            rel(integrated[k], booked[k]) < 0.03,
            "kind {k}: the report's rates integrate to {} J, the books say {} J",
            integrated[k],
            booked[k]
        );
    }
    assert_eq!(integrated[2], 0.0, "no rolling resistance, no rolling dissipation");
}

/// The report against a wall: a spinning grain dropped obliquely on the floor (normal dashpot,
/// then sliding and the rolling cap) counts one wall contact and no grain contact, and its rates
/// integrate to what the books say the grain-wall contacts took, by kind.
#[test]
fn the_grain_report_of_a_wall_contact_integrates_to_the_booked_wall_dissipation() {
    let (d, mu_r) = (2e-3, 0.1);
    let r = 0.5 * d;
    let mut g = gsa::dem::Grains::new(vec![V3::new(0.0, 0.0, r * 1.01)], vec![r], 2645.0);
    g.vel[0] = V3::new(0.1, 0.0, -0.2);
    g.omega[0] = V3::new(0.0, -50.0, 0.0);
    let walls = gsa::dem::CylinderWalls { radius: 10.0, length: 1.0 };
    let mut dem = gsa::dem::Dem::new(g, law(0.6, 0.7, 0.0), law(0.6, 0.3, mu_r), Some(walls), None, 0.2 * d);
    let dt = dem.auto_dt(50.0).unwrap();
    let env = free_env(dt);
    let (mut booked, mut integrated) = ([0.0; 3], [0.0; 3]);
    let mut last = dem.grain_report(&env.wall, dt);
    for _ in 0..3000 {
        let t = dem.step(&env);
        let gw = &t.grain_wall;
        booked[0] -= gw.damp_normal;
        booked[1] += gw.loss.sliding - gw.damp_tangential;
        booked[2] += gw.loss.rolling - gw.damp_rolling;
        let now = dem.grain_report(&env.wall, dt);
        assert_eq!(now[0].contacts, 0);
        for k in 0..3 {
            integrated[k] += 0.5 * (last[0].dissipation_w[k] + now[0].dissipation_w[k]) * dt;
        }
        if now[0].wall_contacts == 0 {
            assert_eq!(now[0].dissipation_w, [0.0; 3]);
        }
        last = now;
    }
    assert!(booked.iter().all(|&b| b > 0.0), "every kind dissipates: {booked:?}");
    for k in 0..3 {
        assert!(
            rel(integrated[k], booked[k]) < 0.03,
            "kind {k}: the report's rates integrate to {} J, the books say {} J",
            integrated[k],
            booked[k]
        );
    }
}

#[test]
fn a_periodic_slice_two_cut_offs_long_lists_each_pair_within_reach_once_as_a_brute_force_search_does() {
    // Slices from two cut-offs (the shortest a configuration may ask for, where the cell grid
    // has two cells along the period and meets each twice) to three and a half: the list
    // holds exactly the pairs whose nearest periodic image lies within their radii plus the
    // skin, each once.
    use gsa::dem::neighbours::NeighbourList;
    let (r_min, r_max, skin) = (0.5e-3, 0.7e-3, 0.1e-3);
    let cut = 2.0 * r_max + skin;
    let mut next = {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    };
    for periods in [2.0, 2.5, 3.5] {
        let l = periods * cut;
        let n = 400;
        let pos: Vec<V3> = (0..n).map(|_| V3::new(next() * 8e-3, next() * 8e-3, next() * l)).collect();
        let radius: Vec<f64> = (0..n).map(|_| r_min + (r_max - r_min) * next()).collect();
        let list = NeighbourList::build(&pos, &radius, skin, Some(l), V3::zeros());
        let mut listed = 0;
        for i in 0..n {
            let want: Vec<u32> = (i + 1..n)
                .filter(|&j| {
                    let mut d = pos[i] - pos[j];
                    d.z -= l * (d.z / l).round();
                    d.norm() < radius[i] + radius[j] + skin
                })
                .map(|j| j as u32)
                .collect();
            assert_eq!(list.nbr[list.pairs_of(i)], want[..], "{periods} cut-offs: grain {i}");
            listed += want.len();
        }
        assert!(listed > n, "{periods} cut-offs: only {listed} pairs, too few to test");
    }
}
