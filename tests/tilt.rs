//! The turning track frame: a floor that tilts by theta about the mounting point O (docs/model.md
//! section 2). Static equilibrium on a tilted track, the linear pendulum driven by the floor's
//! rotation, the moment against the track contact's lever, and the energy books.
use crate::common::*;
use gsa::G;
use gsa::V3;
use gsa::absorber::{Absorber, Input};
use gsa::config::{AbsorberConfig, MotionConfig, TrackConfig};
use std::f64::consts::PI;

fn empty(radius: f64, height: f64, loss: f64) -> AbsorberConfig {
    let mut c = AbsorberConfig::default();
    c.charge.fill_level = Some(0.0);
    c.track = TrackConfig::Circular {
        radius_m: radius,
        rolling_loss_n_s_m: loss,
    };
    c.mount.track_height_m = height;
    c
}

fn charged(height: f64) -> AbsorberConfig {
    let mut c = small_drum(160, 0.0);
    c.motion = MotionConfig::Rolling;
    c.track = TrackConfig::Circular {
        radius_m: 0.3,
        rolling_loss_n_s_m: 0.0,
    };
    c.mount.track_height_m = height;
    c
}

/// A floor rocking as theta0 sin(w t), held from the step start, with its exact rates.
fn rocking(theta0: f64, w: f64, t: f64) -> Input {
    let (s, c) = (w * t).sin_cos();
    Input {
        theta: theta0 * s,
        theta_dot: theta0 * w * c,
        theta_ddot: -theta0 * w * w * s,
        dtheta_ddot: -theta0 * w * w * w * c,
        ..Input::default()
    }
}

#[test]
fn container_on_a_tilted_track_settles_where_g_t_says_and_loads_its_weight_moment() {
    let (r_t, h, theta) = (0.5, 0.06, 0.04);
    let c = empty(r_t, h, 0.6);
    let mut a = Absorber::new(&c).unwrap();
    let m = a.total_mass();
    let inp = Input {
        theta,
        ..Input::default()
    };
    let mut o = a.step(1e-3, &inp).unwrap();
    for _ in 0..25_000 {
        o = a.step(1e-3, &inp).unwrap();
    }
    let l = r_t - c.container.outer_radius_m;
    // Lowest point of the turned circle: phi = -theta.
    assert!(
        (o.track_position_m / l + theta).abs() < 1e-6,
        "phi {} vs {}",
        o.track_position_m / l,
        -theta
    );
    // At rest: the weight, straight down in the fixed axes, through the container centre
    // below the turned circle's centre: M = m g (h_t + R_t) sin theta.
    assert!(o.f_x_n.abs() < 1e-6 * m * G, "F_x {}", o.f_x_n);
    assert!(rel(o.f_y_n, -m * G) < 1e-6, "F_y {}", o.f_y_n);
    let expected = m * G * (h + r_t) * theta.sin();
    assert!(rel(o.m_z_n_m, expected) < 1e-5, "M_z {} vs {expected}", o.m_z_n_m);
    // The level floor gives none.
    let mut b = Absorber::new(&c).unwrap();
    let o0 = b.step(1e-3, &Input::default()).unwrap();
    assert!(o0.m_z_n_m.abs() < 1e-12, "{}", o0.m_z_n_m);
}

/// The linearised container on a floor turning by theta(t) (derived independently of the
/// code): with H0 = h_t + R_o the height of the centre above O,
///   m_eff s'' + (m_c g / L) s = -m_c g theta + (m_c H0 + I_c / R_o) theta''
/// and the moment on the structure about O
///   M = -m_c g (s - theta H0) - d/dt [ -m_c H0 s' + m_c H0^2 theta' + I_c (theta' - s'/R_o) ].
#[test]
fn a_rocking_floor_drives_the_container_and_loads_the_moment_of_the_linear_pendulum() {
    let (r_t, h) = (0.7, 0.05);
    let c = empty(r_t, h, 0.0);
    let cc = &c.container;
    let (m_c, r_o) = (cc.mass_kg, cc.outer_radius_m);
    let (m_eff, i_c) = (cc.effective_mass(), cc.polar_moment());
    let l = r_t - r_o;
    let h0 = h + r_o;
    let (theta0, w) = (2e-3, 2.0 * PI * 0.8);
    let dt = 1e-3;
    let mut a = Absorber::new(&c).unwrap();
    // Reference: RK4 of the linear equation, 20 sub-steps per communication step.
    let th = |t: f64| theta0 * (w * t).sin();
    let thdd = |t: f64| -theta0 * w * w * (w * t).sin();
    let acc = |t: f64, s: f64| {
        (-m_c * G / l * s - m_c * G * th(t) + (m_c * h0 + i_c / r_o) * thdd(t)) / m_eff
    };
    let (mut s, mut v, mut t) = (0.0f64, 0.0f64, 0.0f64);
    let h_of = |t: f64, v: f64| {
        let thd = theta0 * w * (w * t).cos();
        -m_c * h0 * v + m_c * h0 * h0 * thd + i_c * (thd - v / r_o)
    };
    let (mut worst_s, mut worst_m, mut peak_s, mut peak_m) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for _ in 0..6000 {
        let o = a.step(dt, &rocking(theta0, w, t)).unwrap();
        let (s0, h_0) = (s, h_of(t, v));
        let mut weight = 0.0;
        let k = dt / 20.0;
        for _ in 0..20 {
            // Moment of the weight integrated with the same sub-steps (midpoint).
            weight += -m_c * G * (s - th(t + 0.5 * k) * h0 + 0.5 * k * v) * k;
            let (k1s, k1v) = (v, acc(t, s));
            let (k2s, k2v) = (v + 0.5 * k * k1v, acc(t + 0.5 * k, s + 0.5 * k * k1s));
            let (k3s, k3v) = (v + 0.5 * k * k2v, acc(t + 0.5 * k, s + 0.5 * k * k2s));
            let (k4s, k4v) = (v + k * k3v, acc(t + k, s + k * k3s));
            s += k / 6.0 * (k1s + 2.0 * k2s + 2.0 * k3s + k4s);
            v += k / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
            t += k;
        }
        let _ = s0;
        let m_ref = weight / dt - (h_of(t, v) - h_0) / dt;
        worst_s = worst_s.max((o.track_position_m - s).abs());
        worst_m = worst_m.max((o.m_z_n_m - m_ref).abs());
        peak_s = peak_s.max(s.abs());
        peak_m = peak_m.max(m_ref.abs());
    }
    // The drive is real: the container moves by millimetres and the moment swings.
    assert!(peak_s > 1e-3, "peak stroke {peak_s}");
    assert!(
        worst_s < 0.01 * peak_s,
        "stroke error {worst_s} of {peak_s}"
    );
    assert!(
        worst_m < 0.01 * peak_m,
        "moment error {worst_m} of {peak_m}"
    );
}

/// The structure feels the absorber only through the track contact, so the moment about O is
/// the contact point's lever times the force: M = r_P x F, with grains sloshing inside and the
/// floor rocking and swaying.
#[test]
fn moment_is_the_track_contact_lever_times_the_force() {
    for (cfg, name, loss) in [
        (empty(0.4, 0.03, 0.1), "empty", 0.1),
        (charged(0.03), "charged", 0.0),
    ] {
        let mut a = Absorber::new(&cfg).unwrap();
        let r_o = cfg.container.outer_radius_m;
        let h = cfg.mount.track_height_m;
        let (dt, w) = (5e-4, 2.0 * PI * 1.3);
        let contact = |a: &Absorber, theta: f64| {
            let p = a.track().at(a.state().s);
            let n = V3::new(-p.t.y, p.t.x, 0.0);
            let r = p.c - n * r_o + V3::new(0.0, h, 0.0);
            let (sn, cs) = theta.sin_cos();
            V3::new(cs * r.x - sn * r.y, sn * r.x + cs * r.y, 0.0)
        };
        let (mut worst, mut peak) = (0.0f64, 0.0f64);
        for k in 0..2000 {
            let t = k as f64 * dt;
            let mut inp = rocking(0.05, w, t);
            inp.a_x = 2.0 * (w * t).cos();
            inp.da_x = -2.0 * w * (w * t).sin();
            let (r0, v0) = (contact(&a, inp.theta), a.state().s_dot);
            let o = a.step(dt, &inp).unwrap();
            let r1 = contact(&a, inp.theta + inp.theta_dot * dt);
            let r = (r0 + r1) * 0.5;
            // The rolling loss is a rolling-resistance couple c_roll R_o s_dot at the contact
            // (a force there would do no work on a rolling body); the structure gets its
            // reaction.
            let couple = loss * r_o * 0.5 * (v0 + o.track_speed_m_s);
            let m = r.x * o.f_y_n - r.y * o.f_x_n - couple;
            worst = worst.max((o.m_z_n_m - m).abs());
            peak = peak.max(o.m_z_n_m.abs());
        }
        let scale = a.total_mass() * G * 0.4;
        assert!(peak > 0.01 * scale, "{name}: moment too small to test: {peak}");
        assert!(
            worst < 2e-3 * peak,
            "{name}: M_z differs from r_P x F by {worst} (peak {peak})"
        );
    }
}

#[test]
fn energy_books_close_in_a_rocking_swaying_frame() {
    let mut a = Absorber::new(&charged(0.05)).unwrap();
    let (dt, w) = (1e-3, 2.0 * PI * 1.1);
    for k in 0..1000 {
        let t = k as f64 * dt;
        let mut inp = rocking(0.08, w, t);
        inp.a_x = 3.0 * (w * t).sin();
        inp.da_x = 3.0 * w * (w * t).cos();
        a.step(dt, &inp).unwrap();
    }
    let e = a.energy();
    assert!(e.work_frame_j.abs() > 0.0 && e.dissipated.total_j > 0.0);
    assert!(
        e.balance_rel_error < 0.01,
        "energy balance in a turning frame {:e} (residual {:e} J)",
        e.balance_rel_error,
        e.balance_residual_j
    );
}

#[test]
fn an_elastic_charge_in_a_steadily_turning_frame_keeps_its_books() {
    // Elastic and frictionless: nothing dissipates, so the frame's work is all there is.
    let mut c = charged(0.0);
    c.material.restitution = 1.0;
    c.material.friction = 0.0;
    c.material.wall_friction = 0.0;
    c.material.rolling_friction = 0.0;
    c.material.rolling_damping = 0.0;
    c.solver.dt_fraction = 50.0;
    let mut a = Absorber::new(&c).unwrap();
    let inp = |t: f64| Input {
        theta: 0.3 * t,
        theta_dot: 0.3,
        ..Input::default()
    };
    for k in 0..1000 {
        a.step(1e-3, &inp(k as f64 * 1e-3)).unwrap();
    }
    let e = a.energy();
    assert_eq!(e.dissipated.total_j, 0.0);
    assert!(e.balance_rel_error < 2e-3, "{:e}", e.balance_rel_error);
}

#[test]
fn tilt_inputs_out_of_range_are_refused_with_their_name() {
    let mut a = Absorber::new(&empty(0.7, 0.0, 0.0)).unwrap();
    for (inp, name) in [
        (Input { theta: 0.6, ..Input::default() }, "theta"),
        (Input { theta: f64::NAN, ..Input::default() }, "theta"),
        (Input { theta_dot: f64::INFINITY, ..Input::default() }, "theta_dot"),
        (Input { theta_ddot: f64::NAN, ..Input::default() }, "theta_ddot"),
        // Within range at the start, beyond it by the end of the step.
        (Input { theta: 0.49, theta_dot: 50.0, ..Input::default() }, "theta"),
    ] {
        let e = a.step(1e-3, &inp).unwrap_err().to_string();
        assert!(e.contains("invalid input") && e.contains(name), "{e}");
    }
    // Nothing changed: the next good step starts from rest.
    let o = a.step(1e-3, &Input::default()).unwrap();
    assert_eq!(o.track_position_m, 0.0);
}

/// Released from a floor held tilted, the absorber starts where it rested: the container at the
/// tilted track's lowest point (phi = -theta_0), the charge settled under the tilted gravity.
/// Held there it stays, pushing its weight with the moment m g (h_t + R_t) sin theta_0; built on
/// a level floor and then tilted, it swings about that point instead.
#[test]
fn an_absorber_built_on_a_tilted_floor_starts_at_rest_where_it_rested() {
    let (h, theta) = (0.06, 0.08);
    let mut c = charged(h);
    c.initial.tilt_rad = theta;
    let mut a = Absorber::new(&c).unwrap();
    let l = a.track().pendulum_length().unwrap();
    let m = a.total_mass();
    let r_t = l + c.container.outer_radius_m;
    let expected = m * G * (h + r_t) * theta.sin();
    let (f0, m0) = a.resting_load(V3::zeros(), theta);
    assert!(rel(m0, expected) < 2e-3, "resting moment {m0} vs {expected}");
    assert!(rel(f0.y, -m * G) < 1e-12);
    let inp = Input {
        theta,
        ..Input::default()
    };
    let mut worst: f64 = 0.0;
    for _ in 0..300 {
        let o = a.step(1e-3, &inp).unwrap();
        worst = worst.max((o.track_position_m / l + theta).abs());
        assert!(rel(o.m_z_n_m, expected) < 0.02, "M_z {} vs {expected}", o.m_z_n_m);
    }
    // What it moves is the settled heap's own lopsidedness, as on a level floor.
    let level = charged(h);
    let mut z = Absorber::new(&level).unwrap();
    let l0: f64 = (0..300)
        .map(|_| z.step(1e-3, &Input::default()).unwrap().track_position_m.abs() / l)
        .fold(0.0, f64::max);
    eprintln!("moved {worst:.2e} rad from rest on the tilted floor, {l0:.2e} rad on a level one");
    assert!(worst < 0.01 * theta, "the container moved {worst} rad from where it rested");
    assert!(a.energy().balance_rel_error < 0.01);
    // Built on a level floor, the same absorber swings once the floor tilts.
    c.initial.tilt_rad = 0.0;
    let mut b = Absorber::new(&c).unwrap();
    let mut far: f64 = 0.0;
    for _ in 0..1500 {
        let o = b.step(1e-3, &inp).unwrap();
        far = far.max((o.track_position_m / l + theta).abs());
    }
    assert!(far > 0.5 * theta, "it swings {far} rad about the tilted track's lowest point");
    // A tilt beyond the track frame's range is refused by name.
    c.initial.tilt_rad = 0.6;
    let e = Absorber::new(&c).err().expect("refused").to_string();
    assert!(e.contains("initial.tilt_rad"), "{e}");
}
