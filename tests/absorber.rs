//! Absorber: energy books, reaction force, container dynamics.
use crate::common::*;
use gsa::G;
use gsa::absorber::{Absorber, Input};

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
    assert!(
        e.balance_rel_error < 1e-3,
        "relative energy drift {:e}",
        e.balance_rel_error
    );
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
    assert!(
        e.balance_rel_error < 0.01,
        "balance error {}",
        e.balance_rel_error
    );
}

#[test]
fn spinning_drum_with_rolling_resistance_and_its_dashpot_books_every_joule() {
    let mut c = small_drum(200, 15.0);
    c.material.rolling_friction = 0.3;
    c.material.rolling_damping = 0.3;
    let mut a = Absorber::new(&c).unwrap();
    for _ in 0..200 {
        a.step(1e-3, &Input::default()).unwrap();
    }
    let e = a.energy();
    let d = &e.dissipated;
    assert!(d.rolling_grain_grain_j > 0.0 && d.rolling_grain_wall_j > 0.0, "{d:?}");
    assert!(
        e.balance_rel_error < 0.01,
        "balance error {} with rolling resistance and its dashpot",
        e.balance_rel_error
    );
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

fn empty_on_track(radius: f64, angle: f64) -> gsa::config::AbsorberConfig {
    let mut c = gsa::config::AbsorberConfig::default();
    c.charge.fill_level = Some(0.0);
    c.track = gsa::config::TrackConfig::Circular {
        radius_m: radius,
        rolling_loss_n_s_m: 0.0,
    };
    c.initial.angle_rad = angle;
    c
}

#[test]
fn empty_container_on_circular_track_swings_at_the_rolling_frequency() {
    let c = empty_on_track(0.7, 0.01);
    let mut a = Absorber::new(&c).unwrap();
    assert_eq!(a.particles(), 0);
    let (mut t, mut s) = (vec![0.0], vec![a.state().s]);
    for _ in 0..20_000 {
        let o = a.step(1e-3, &Input::default()).unwrap();
        t.push(o.time_s);
        s.push(o.track_position_m);
    }
    let f = gsa::analysis::zero_crossing_frequency(&t, &s).unwrap();
    let cc = &c.container;
    let expected = (cc.mass_kg * G / (cc.effective_mass() * (0.7 - cc.outer_radius_m))).sqrt()
        / (2.0 * std::f64::consts::PI);
    assert!(rel(f, expected) < 0.005, "{f} Hz vs {expected} Hz");
    assert!(rel(a.container_frequency_hz().unwrap(), expected) < 1e-12);
    // Rolling inertia lowers it well below the point pendulum's sqrt(g / L) / 2 pi.
    let point = (G / (0.7 - cc.outer_radius_m)).sqrt() / (2.0 * std::f64::consts::PI);
    assert!(f < 0.8 * point);
    // Spin follows the no-slip condition.
    let st = a.state();
    assert!(rel(st.spin, -st.s_dot / cc.outer_radius_m) < 1e-12);
}

#[test]
fn empty_container_on_incline_accelerates_at_g_sin_theta_m_c_over_m_eff() {
    let mut c = gsa::config::AbsorberConfig::default();
    c.charge.fill_level = Some(0.0);
    c.track = gsa::config::TrackConfig::Incline {
        angle_deg: 35.0,
        height_m: 0.2,
        blend_radius_m: 0.1,
        rolling_loss_n_s_m: 0.0,
    };
    let mut a = Absorber::new(&c).unwrap();
    let mut o = a.step(0.1, &Input::default()).unwrap();
    let acc = 2.0 * o.track_position_m / (0.1f64 * 0.1);
    let expected =
        G * 35f64.to_radians().sin() * c.container.mass_kg / c.container.effective_mass();
    assert!(rel(acc, expected) < 0.005, "{acc} vs {expected}");
    // Roll on: energy is conserved along incline, blend and floor (no rolling loss).
    for _ in 0..30 {
        o = a.step(0.05, &Input::default()).unwrap();
    }
    assert!(
        o.track_position_m > a.track().floor_start().unwrap(),
        "on the floor by now"
    );
    let e = a.energy();
    assert!(e.balance_rel_error < 1e-6, "{}", e.balance_rel_error);
    // The centre drops by the start height less R_o (1 - cos theta): it starts offset along
    // the incline's normal and ends R_o above the floor.
    let drop = 0.2 - c.container.outer_radius_m * (1.0 - 35f64.to_radians().cos());
    let v_expected = (2.0 * c.container.mass_kg * G * drop / c.container.effective_mass()).sqrt();
    assert!(
        rel(o.track_speed_m_s, v_expected) < 1e-3,
        "{} vs {v_expected}",
        o.track_speed_m_s
    );
}

#[test]
fn structure_with_empty_container_beats_at_the_two_dof_eigenfrequencies() {
    use gsa::config::StructureConfig;
    use gsa::structure::Structure;
    let (m, k) = (10.5, 142.0);
    // Track radius tuned near the structure, so the two modes are close and the decay beats.
    let r_t = 0.40;
    let c0 = empty_on_track(r_t, 0.0);
    let cc = &c0.container;
    let (mc, me, l) = (cc.mass_kg, cc.effective_mass(), r_t - cc.outer_radius_m);
    let ks = mc * G / l;
    // det(K - lambda M) = 0 with M = [[m + mc, mc], [mc, me]], K = diag(k, ks).
    let (qa, qb, qc) = ((m + mc) * me - mc * mc, -(k * me + ks * (m + mc)), k * ks);
    let disc = (qb * qb - 4.0 * qa * qc).sqrt();
    for lambda in [(-qb - disc) / (2.0 * qa), (-qb + disc) / (2.0 * qa)] {
        let ratio = (k - lambda * (m + mc)) / (lambda * mc); // s / x in this mode
        let x0 = 2e-3;
        let mut c = c0.clone();
        c.initial.angle_rad = ratio * x0 / l;
        let mut a = Absorber::new(&c).unwrap();
        let mut s = Structure::new(&StructureConfig::Sdof {
            mass_kg: m,
            stiffness_n_m: k,
            damping_ratio: 0.0,
        })
        .unwrap();
        s.set_initial_displacement(x0);
        let (mut t, mut x) = (Vec::new(), Vec::new());
        gsa::coupling::run(&mut s, Some(&mut a), &|_| 0.0, 1e-3, 30.0, |smp, _| {
            t.push(smp.t_s);
            x.push(smp.floor_displacement_m);
            true
        })
        .unwrap();
        let f = gsa::analysis::zero_crossing_frequency(&t, &x).unwrap();
        let expected = lambda.sqrt() / (2.0 * std::f64::consts::PI);
        assert!(rel(f, expected) < 0.01, "{f} Hz vs {expected} Hz");
    }
}

fn charged_on_track() -> gsa::config::AbsorberConfig {
    let mut c = small_drum(160, 0.0);
    c.motion = gsa::config::MotionConfig::Rolling;
    c.track = gsa::config::TrackConfig::Circular {
        radius_m: 0.3,
        rolling_loss_n_s_m: 0.0,
    };
    c
}

#[test]
fn step_averaged_force_is_the_impulse_and_matches_the_container_balance() {
    let mut a = Absorber::new(&charged_on_track()).unwrap();
    let m_tot = a.total_mass();
    let dt = 2e-3;
    let (mut sum_f, mut sum_inst) = (gsa::V3::zeros(), gsa::V3::zeros());
    let mut p0 = a.momentum();
    let n = 500;
    for k in 0..n {
        let t = k as f64 * dt;
        let w = 2.0 * std::f64::consts::PI * 1.2;
        let inp = Input {
            a_x: 3.0 * (w * t).sin(),
            a_y: 0.5 * (w * t).cos(),
            da_x: 3.0 * w * (w * t).cos(),
            da_y: -0.5 * w * (w * t).sin(),
            ..Input::default()
        };
        let o = a.step(dt, &inp).unwrap();
        let p1 = gsa::V3::new(o.momentum_x, o.momentum_y, 0.0);
        // Mean of the linearly interpolated input over the step.
        let (ax, ay) = (inp.a_x + 0.5 * inp.da_x * dt, inp.a_y + 0.5 * inp.da_y * dt);
        let fx = -m_tot * ax - (p1.x - p0.x) / dt;
        let fy = -m_tot * (G + ay) - (p1.y - p0.y) / dt;
        assert!(
            (o.f_x_n - fx).abs() < 1e-9 * m_tot * G,
            "{} vs {fx}",
            o.f_x_n
        );
        assert!(
            (o.f_y_n - fy).abs() < 1e-9 * m_tot * G,
            "{} vs {fy}",
            o.f_y_n
        );
        sum_f += gsa::V3::new(o.f_x_n, o.f_y_n, 0.0);
        sum_inst += gsa::V3::new(o.f_x_inst_n, o.f_y_inst_n, 0.0);
        p0 = p1;
    }
    // Both transfer the same impulse over the run, to the discretisation of m_c a_c.
    let d = (sum_f - sum_inst) / n as f64;
    assert!(d.norm() < 1e-3 * m_tot * 3.0, "mean difference {d}");
    let e = a.energy();
    assert!(e.work_frame_j.abs() > 0.0);
    assert!(
        e.balance_rel_error < 0.01,
        "energy balance under base motion {}",
        e.balance_rel_error
    );
}

#[test]
fn one_and_two_threads_give_identical_results() {
    let mut c = small_drum(900, 12.0);
    c.container.inner_radius_m = 0.02;
    c.container.outer_radius_m = 0.021;
    c.solver.settle_max_s = 0.02;
    let run = |threads: usize| {
        let mut c = c.clone();
        c.solver.threads = threads;
        let mut a = Absorber::new(&c).unwrap();
        let outs: Vec<_> = (0..20)
            .map(|_| {
                a.step(
                    1e-3,
                    &Input {
                        a_x: 0.3,
                        ..Input::default()
                    },
                )
                .unwrap()
            })
            .collect();
        (outs, a.snapshot().state_bytes())
    };
    let (o1, s1) = run(1);
    let (o2, s2) = run(2);
    assert!(o1 == o2, "outputs differ between 1 and 2 threads");
    assert!(s1 == s2, "snapshots differ between 1 and 2 threads");
}

#[test]
fn snapshot_restore_reproduces_the_trajectory_bitwise() {
    let mut a = Absorber::new(&charged_on_track()).unwrap();
    let inp = Input {
        a_x: 1.0,
        ..Input::default()
    };
    for _ in 0..10 {
        a.step(1e-3, &inp).unwrap();
    }
    let snap = a.snapshot();
    let bytes = snap.to_bytes();
    let first: Vec<_> = (0..10).map(|_| a.step(1e-3, &inp).unwrap()).collect();
    let back = gsa::absorber::Snapshot::from_bytes(&bytes).unwrap();
    assert!(
        back.to_bytes() == bytes,
        "serialisation round trip is not bitwise"
    );
    a.restore(&back).unwrap();
    let again: Vec<_> = (0..10).map(|_| a.step(1e-3, &inp).unwrap()).collect();
    assert!(first == again, "restored trajectory differs");
}

#[test]
fn bad_inputs_at_the_step_boundary_are_refused() {
    let mut a = Absorber::new(&empty_on_track(0.7, 0.0)).unwrap();
    for (dt, inp) in [
        (f64::NAN, Input::default()),
        (-1e-3, Input::default()),
        (0.0, Input::default()),
        (
            1e-3,
            Input {
                a_x: f64::NAN,
                ..Input::default()
            },
        ),
        (
            1e-3,
            Input {
                a_y: f64::INFINITY,
                ..Input::default()
            },
        ),
        (
            1e-3,
            Input {
                a_x: 1e9,
                ..Input::default()
            },
        ),
    ] {
        let e = a.step(dt, &inp).unwrap_err().to_string();
        assert!(e.contains("invalid input"), "{e}");
    }
    // The instance is still usable.
    a.step(1e-3, &Input::default()).unwrap();
}

/// A periodic slice stands in for the whole length: in a drum turning at a cascading speed, a
/// 12 mm periodic slice, scaled to the length, dissipates what the whole 48 mm drum with its two
/// end walls does, within 5 % (the end walls' friction and the scatter of a one-second window;
/// measured: 1.512e-3 W both ways, 738 grains against 184).
#[test]
fn a_periodic_slice_dissipates_per_unit_length_what_the_whole_drum_does() {
    let power = |slice: Option<f64>| {
        let mut c = small_drum(0, 8.0);
        c.container.length_m = 0.048;
        c.charge.grain_count = None;
        c.charge.fill_level = Some(0.25);
        c.charge.slice_length_m = slice;
        if let gsa::config::MotionConfig::Spin { ramp_s, .. } = &mut c.motion {
            *ramp_s = 0.1;
        }
        let mut a = Absorber::new(&c).unwrap();
        let dt = 1e-3;
        for _ in 0..400 {
            a.step(dt, &Input::default()).unwrap();
        }
        let d0 = a.energy().dissipated.total_j;
        let n = 1000;
        for _ in 0..n {
            a.step(dt, &Input::default()).unwrap();
        }
        let e = a.energy();
        assert!(e.balance_rel_error < 0.01, "balance {}", e.balance_rel_error);
        let p = (e.dissipated.total_j - d0) / (n as f64 * dt);
        eprintln!("slice {slice:?}: {} grains, {p:.4e} W", a.particles());
        p
    };
    let (whole, slice) = (power(None), power(Some(0.012)));
    assert!(whole > 0.0);
    assert!(rel(slice, whole) < 0.05, "the slice dissipates {slice} W for the length, the whole drum {whole} W");
}
