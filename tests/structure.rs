//! Structures alone: eigenvalues, log-decrement damping, El Centro regression.
use crate::common::*;
use gsa::analysis;
use gsa::config::{DampingConfig, StructureConfig};
use gsa::ground_motion::Record;
use gsa::structure::Structure;

fn free_decay(s: &mut Structure, dt: f64, t_end: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut t, mut x) = (vec![0.0], vec![s.floor_displacement()]);
    for k in 0..(t_end / dt) as usize {
        s.step(dt, 0.0, 0.0, 0.0);
        t.push((k + 1) as f64 * dt);
        x.push(s.floor_displacement());
    }
    (t, x)
}

fn measured_zeta(t: &[f64], x: &[f64]) -> f64 {
    let p: Vec<f64> = analysis::positive_peaks(t, x).iter().map(|p| p.1).collect();
    analysis::log_decrement_zeta(&p, 0, 5).unwrap()
}

#[test]
fn sdof_log_decrement_and_frequency_match_the_settings() {
    let zeta = 0.02;
    let cfg = StructureConfig::Sdof {
        mass_kg: 10.5,
        stiffness_n_m: 142.0,
        damping_ratio: zeta,
    };
    let mut s = Structure::new(&cfg).unwrap();
    let f_n = (142.0f64 / 10.5).sqrt() / (2.0 * std::f64::consts::PI);
    assert!(rel(s.frequencies_hz()[0], f_n) < 1e-12);
    s.set_initial_displacement(0.065);
    let (t, x) = free_decay(&mut s, 1e-3, 20.0);
    // 2 pi zeta / sqrt(1 - zeta^2) is the exact decrement; the thesis's 2 pi zeta (docs/model.md section 9) differs by 0.02 %.
    let z = measured_zeta(&t, &x) * (1.0 - zeta * zeta).sqrt();
    assert!(rel(z, zeta) < 1e-4, "zeta {z}");
    let f = analysis::zero_crossing_frequency(&t, &x).unwrap();
    let f_d = f_n * (1.0 - zeta * zeta).sqrt();
    assert!(rel(f, f_d) < 1e-4, "{f} Hz vs {f_d} Hz");
}

#[test]
fn uniform_shear_building_has_the_analytic_eigenvalues_and_modal_damping() {
    let n = 5;
    let (m, k) = (2.0e4, 3.0e7);
    let cfg = StructureConfig::ShearBuilding {
        masses_kg: vec![m; n],
        stiffnesses_n_m: vec![k; n],
        damping: DampingConfig::Modal { ratio: 0.03 },
        absorber_floor: None,
    };
    let mut s = Structure::new(&cfg).unwrap();
    let f = s.frequencies_hz();
    for (j, fj) in f.iter().enumerate() {
        // Fixed-free uniform chain: w_j = 2 sqrt(k/m) sin((2j - 1) pi / (2 (2n + 1))).
        let w = 2.0
            * (k / m).sqrt()
            * (((2 * j + 1) as f64) * std::f64::consts::PI / (2.0 * (2 * n + 1) as f64)).sin();
        assert!(
            rel(*fj, w / (2.0 * std::f64::consts::PI)) < 1e-10,
            "mode {}: {fj}",
            j + 1
        );
    }
    s.set_initial_displacement(0.05);
    let (t, x) = free_decay(&mut s, 1e-3, 12.0);
    let z = measured_zeta(&t, &x) * (1.0 - 0.03f64 * 0.03).sqrt();
    assert!(rel(z, 0.03) < 1e-3, "zeta {z}");
    let fm = analysis::zero_crossing_frequency(&t, &x).unwrap();
    assert!(
        rel(fm, f[0] * (1.0 - 0.03f64 * 0.03).sqrt()) < 1e-3,
        "{fm} vs {}",
        f[0]
    );
}

#[test]
fn rayleigh_damping_hits_the_ratio_in_both_chosen_modes() {
    let cfg = StructureConfig::ShearBuilding {
        masses_kg: vec![1e4, 1e4, 8e3],
        stiffnesses_n_m: vec![2e7, 1.8e7, 1.5e7],
        damping: DampingConfig::Rayleigh {
            ratio: 0.05,
            modes: [1, 3],
        },
        absorber_floor: Some(3),
    };
    let s = Structure::new(&cfg).unwrap();
    let phi = s.mode_shapes();
    let f = s.frequencies_hz();
    for (j, &mode) in [0usize, 2].iter().enumerate() {
        let p = phi.column(mode);
        let c = (p.transpose() * s.damping_matrix() * p)[(0, 0)];
        let w = 2.0 * std::f64::consts::PI * f[mode];
        let zeta = c / (2.0 * w); // mass-normalised modes
        assert!(rel(zeta, 0.05) < 1e-10, "mode {} ({j}): {zeta}", mode + 1);
    }
}

#[test]
fn el_centro_sdof_peaks_match_chopra() {
    let rec = Record::from_csv(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/data/elcentro_1940_ns_chopra.csv"
        ),
        1.0,
    )
    .unwrap();
    assert_eq!(rec.t.len(), 1560);
    assert!(rel(rec.peak(), 0.3188 * gsa::G) < 1e-3);
    for (tn, expected) in [(0.5, 0.0679), (1.0, 0.1515), (2.0, 0.1896)] {
        let w = 2.0 * std::f64::consts::PI / tn;
        let cfg = StructureConfig::Sdof {
            mass_kg: 1.0,
            stiffness_n_m: w * w,
            damping_ratio: 0.02,
        };
        let mut s = Structure::new(&cfg).unwrap();
        let dt = 0.02;
        let mut peak: f64 = 0.0;
        for k in 0..1600 {
            let t = k as f64 * dt;
            s.step(dt, rec.at(t), rec.at(t + dt), 0.0);
            peak = peak.max(s.floor_displacement().abs());
        }
        assert!(
            rel(peak, expected) < 2e-3,
            "Tn {tn}: {peak} m vs {expected} m"
        );
    }
}

/// The strip in bending alone (no weight), as the textbook beam formulas take it.
fn strip(tip: f64, elements: usize) -> gsa::config::CantileverConfig {
    gsa::config::CantileverConfig {
        tip_mass_kg: tip,
        tip_rotary_inertia_kg_m2: 0.0,
        elements,
        damping: DampingConfig::Modal { ratio: 0.0 },
        gravity_m_s2: 0.0,
        ..Default::default()
    }
}

/// The weight the strip stands up to: the largest `load(x)` that still builds, by bisection.
fn critical(lo: f64, hi: f64, build: &dyn Fn(f64) -> gsa::config::CantileverConfig) -> f64 {
    let (mut lo, mut hi) = (lo, hi);
    assert!(Structure::new(&StructureConfig::Cantilever(build(lo))).is_ok());
    assert!(Structure::new(&StructureConfig::Cantilever(build(hi))).is_err());
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if Structure::new(&StructureConfig::Cantilever(build(mid))).is_ok() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The upright strip under its weight: it buckles at Euler's tip load pi^2 E I / (4 L^2) and,
/// under its own weight alone, at Greenhill's q L^3 = 7.837 E I; below buckling a tip mass
/// swings at sqrt(k(P) / m) with the exact stiffness of a compressed cantilever,
/// k(P) = P mu / (tan(mu L) - mu L), mu = sqrt(P / E I). The old bending-only tip mass of the
/// lab strip, 10.138 kg, is past buckling and refused by name.
#[test]
fn an_upright_strip_softens_under_its_weight_and_buckles_at_the_classical_loads() {
    let light = |tip: f64| gsa::config::CantileverConfig {
        density_kg_m3: 1.0,
        gravity_m_s2: 1.0,
        ..strip(tip, 8)
    };
    let b = light(0.0);
    let ei = gsa::structure::beam::bending_stiffness(&b);
    let l = b.length_m;
    let euler = std::f64::consts::PI.powi(2) * ei / (4.0 * l * l);
    assert!(rel(euler, gsa::structure::beam::buckling_load(&b)) < 1e-12);
    let p_cr = critical(1.0, 200.0, &light);
    assert!(rel(p_cr, euler) < 1e-4, "tip load {p_cr} N vs Euler {euler} N");
    for p in [0.2 * euler, 0.5 * euler, 0.9 * euler] {
        let (g, m) = (gsa::G, p / gsa::G);
        let s = Structure::new(&StructureConfig::Cantilever(gsa::config::CantileverConfig {
            gravity_m_s2: g,
            ..light(m)
        }))
        .unwrap();
        let mu = (p / ei).sqrt();
        let k = p * mu / ((mu * l).tan() - mu * l);
        let f = (k / m).sqrt() / (2.0 * std::f64::consts::PI);
        let got = s.frequencies_hz()[0];
        assert!(rel(got, f) < 1e-3, "P/P_cr {}: {got} Hz vs {f} Hz", p / euler);
        let bending = (3.0 * ei / l.powi(3) / m).sqrt() / (2.0 * std::f64::consts::PI);
        assert!(got < bending * (1.0 - 0.3 * p / euler), "{got} Hz not softened from {bending}");
    }
    // Steel's own weight is far from it (q_cr needs 315 m/s^2): a denser strip.
    let own = |g: f64| gsa::config::CantileverConfig {
        gravity_m_s2: g,
        density_kg_m3: 1e5,
        ..strip(0.0, 16)
    };
    let g_cr = critical(1.0, 99.0, &own);
    let q = own(0.0).density_kg_m3 * b.width_m * b.thickness_m * g_cr;
    assert!(rel(q * l.powi(3), 7.837 * ei) < 2e-3, "q L^3 = {} vs 7.837 E I = {}", q * l.powi(3), 7.837 * ei);
    let old = StructureConfig::Cantilever(gsa::config::CantileverConfig {
        tip_mass_kg: 10.138,
        ..Default::default()
    });
    let e = Structure::new(&old).unwrap_err().to_string();
    assert!(e.contains("structure.tip_mass_kg") && e.contains("buckles"), "{e}");
    // The lab's SDOF beside the beam is the softened strip's first mode: about 4.9 kg, not
    // the 10.5 kg of bending alone.
    let job = gsa::jobs::lab_sdof(0.7, 0.007, 0.065).unwrap();
    let StructureConfig::Sdof { mass_kg, stiffness_n_m, .. } = job.structure else {
        panic!("lab_sdof is an SDOF")
    };
    let f = (stiffness_n_m / (mass_kg + 0.1)).sqrt() / (2.0 * std::f64::consts::PI);
    eprintln!("lab SDOF: {mass_kg} kg, {stiffness_n_m} N/m");
    assert!(rel(f, 0.585) < 1e-6 && (4.0..6.0).contains(&mass_kg), "{mass_kg} kg, {f} Hz");
    let bad = StructureConfig::Cantilever(gsa::config::CantileverConfig {
        gravity_m_s2: f64::NAN,
        ..Default::default()
    });
    let e = Structure::new(&bad).unwrap_err().to_string();
    assert!(e.contains("structure.gravity_m_s2"), "{e}");
}

#[test]
fn cantilever_tip_load_gives_the_beam_formulas_and_the_tip_tilts_by_1_5_x_over_l() {
    let b = strip(1.0, 6);
    let s = Structure::new(&StructureConfig::Cantilever(b.clone())).unwrap();
    let ei = gsa::structure::beam::bending_stiffness(&b);
    assert!(rel(ei, 2.0e11 * 0.05 * 0.003f64.powi(3) / 12.0) < 1e-12);
    // Static tip load: K x = e_tip F (Hermite elements are exact for it).
    let k = s.stiffness_matrix().clone();
    let n = k.nrows();
    let mut f = nalgebra::DVector::zeros(n);
    f[n - 2] = 1.0;
    let x = k.lu().solve(&f).unwrap();
    let l = b.length_m;
    assert!(rel(x[n - 2], l.powi(3) / (3.0 * ei)) < 1e-9, "tip sway {}", x[n - 2]);
    assert!(rel(x[n - 1], l * l / (2.0 * ei)) < 1e-9, "tip slope {}", x[n - 1]);
    // The floor's tilt is -slope: -1.5 x / L, as for the lab strip (0.125 rad at 65 mm).
    assert!(rel(-x[n - 1] / x[n - 2], -1.5 / l) < 1e-9);
    assert!(rel(gsa::structure::beam::tip_stiffness(&b), 142.0) < 0.01);
}

/// The strip keeps its length, so its tip drops by 1/2 integral of w'^2 dy as it bends: under a
/// static tip load (w = P y^2 (3 L - y) / (6 E I), which the cubic elements hold exactly) that is
/// 0.6 x^2 / L, 3.25 mm at 65 mm on the 0.78 m strip. Swinging, the tip's vertical acceleration
/// a_y handed to the absorber is the second time derivative of that drop, ground motion
/// included (central differences of the drop over a free swing under a ramped a_g).
#[test]
fn the_cantilever_tip_drops_by_0_6_x2_over_l_and_hands_its_vertical_acceleration_on() {
    let b = strip(1.0, 6);
    let mut s = Structure::new(&StructureConfig::Cantilever(b.clone())).unwrap();
    let k = s.stiffness_matrix().clone();
    let n = k.nrows();
    let mut f = nalgebra::DVector::zeros(n);
    f[n - 2] = 1.0;
    let x = k.lu().solve(&f).unwrap();
    let scale = 0.065 / x[n - 2];
    let x: Vec<f64> = x.iter().map(|v| v * scale).collect();
    let l = b.length_m;
    s.set_state(gsa::structure::StructureState { time_s: 0.0, x, v: vec![0.0; n] });
    let drop = -s.floor_rise();
    assert!(rel(drop, 0.6 * 0.065f64.powi(2) / l) < 1e-9, "drop {drop} m");
    // Bending off: the tip only sways.
    let flat = Structure::new(&StructureConfig::Cantilever(gsa::config::CantileverConfig {
        rise: false,
        ..b.clone()
    }))
    .unwrap();
    assert_eq!(flat.floor_rise(), 0.0);
    assert_eq!(flat.mount(0.0, 0.0, 0.0).a_y, 0.0);

    // A free swing from 65 mm in the first mode under a ground acceleration ramp.
    let mut s = Structure::new(&StructureConfig::Cantilever(strip(1.0, 6))).unwrap();
    s.set_initial_displacement(0.065);
    let ground = |t: f64| 0.5 * t;
    let h = 1e-4;
    let mut rise = vec![s.floor_rise()];
    let mut a_y = vec![s.mount(0.0, 0.0, ground(0.0)).a_y];
    for i in 0..20_000 {
        let t = i as f64 * h;
        s.step(h, ground(t), ground(t + h), 0.0);
        rise.push(s.floor_rise());
        a_y.push(s.mount(0.0, 0.0, ground(t + h)).a_y);
    }
    let peak = a_y.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    let mut worst = 0.0f64;
    for i in 1..rise.len() - 1 {
        let fd = (rise[i + 1] - 2.0 * rise[i] + rise[i - 1]) / (h * h);
        worst = worst.max((fd - a_y[i]).abs());
    }
    assert!(peak > 0.05, "the tip's vertical acceleration peaks at {peak} m/s^2");
    assert!(worst < 1e-4 * peak, "a_y against d2y/dt2: {worst} of {peak} m/s^2");
    // Twice the sway's frequency: the tip is lowest at both ends of the swing.
    let lowest = rise.iter().cloned().fold(0.0f64, f64::min);
    assert!(lowest < -0.9 * 0.6 * 0.065f64.powi(2) / l, "lowest {lowest} m");
}

/// beta L of the first mode of a clamped beam with a tip mass ratio `r` = M_tip / (rho A L):
/// the root of 1 + cos cosh + r bL (cos sinh - sin cosh) = 0 below 1.8751.
fn first_root(r: f64) -> f64 {
    let f = |b: f64| 1.0 + b.cos() * b.cosh() + r * b * (b.cos() * b.sinh() - b.sin() * b.cosh());
    let (mut lo, mut hi) = (1e-6, 1.8751041);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn cantilever_frequencies_match_the_analytic_beam_with_and_without_tip_mass() {
    for tip in [0.0, 0.5, 10.2] {
        let b = strip(tip, 10);
        let s = Structure::new(&StructureConfig::Cantilever(b.clone())).unwrap();
        let rho_a = b.density_kg_m3 * b.width_m * b.thickness_m;
        let bl = first_root(tip / (rho_a * b.length_m));
        let ei = gsa::structure::beam::bending_stiffness(&b);
        let f = bl * bl / b.length_m.powi(2) * (ei / rho_a).sqrt() / (2.0 * std::f64::consts::PI);
        let got = s.frequencies_hz()[0];
        assert!(rel(got, f) < 1e-4, "tip {tip} kg: {got} Hz vs {f} Hz");
    }
    // The lab strip's default tip mass puts it at 0.585 Hz with the empty 0.1 kg absorber, its
    // weight softening the strip.
    let b = gsa::config::CantileverConfig::default();
    let tip = gsa::structure::beam::tip_mass_for(&b, 0.585, 0.1).unwrap();
    eprintln!("lab tip mass {tip} kg");
    assert!((tip - b.tip_mass_kg).abs() < 0.05, "tip mass {tip} kg");
    let tuned = gsa::config::CantileverConfig {
        tip_mass_kg: tip,
        carried_mass_kg: Some(0.1),
        ..b
    };
    let s = Structure::carrying(&StructureConfig::Cantilever(tuned), 0.1).unwrap();
    assert!(rel(s.frequencies_hz()[0], 0.585) < 1e-9);
}

#[test]
fn general_matrices_reproduce_the_shear_building_and_refuse_bad_input() {
    let shear = StructureConfig::ShearBuilding {
        masses_kg: vec![2.0, 1.5],
        stiffnesses_n_m: vec![3000.0, 2000.0],
        damping: DampingConfig::Modal { ratio: 0.02 },
        absorber_floor: None,
    };
    let mats = StructureConfig::Matrices(gsa::config::MatricesConfig {
        mass: vec![vec![2.0, 0.0], vec![0.0, 1.5]],
        stiffness: vec![vec![5000.0, -2000.0], vec![-2000.0, 2000.0]],
        damping: None,
        damping_rule: DampingConfig::Modal { ratio: 0.02 },
        ground_influence: None,
        sway_dof: 2,
        tilt_dof: None,
    });
    let (mut a, mut b) = (Structure::new(&shear).unwrap(), Structure::new(&mats).unwrap());
    a.set_initial_displacement(0.01);
    b.set_initial_displacement(0.01);
    for k in 0..500 {
        let ag = (k as f64 * 0.01).sin();
        a.step(1e-2, ag, ag, 0.3);
        b.step(1e-2, ag, ag, 0.3);
    }
    assert_eq!(a.state(), b.state());
    let bad = |edit: &dyn Fn(&mut gsa::config::MatricesConfig), field: &str| {
        let StructureConfig::Matrices(mut m) = mats.clone() else { unreachable!() };
        edit(&mut m);
        let e = Structure::new(&StructureConfig::Matrices(m)).unwrap_err().to_string();
        assert!(e.contains(field), "{field}: {e}");
    };
    bad(&|m| m.mass[0][1] = 1.0, "structure.mass[0][1]");
    bad(&|m| m.stiffness[1][1] = f64::NAN, "structure.stiffness[1][1]");
    bad(&|m| m.mass[1][1] = -1.0, "structure.mass");
    bad(&|m| m.stiffness = vec![vec![0.0; 2]; 2], "structure.stiffness");
    bad(&|m| m.sway_dof = 3, "structure.sway_dof");
    bad(&|m| m.tilt_dof = Some(2), "structure.tilt_dof");
    bad(&|m| m.mass.pop().map(|_| ()).unwrap_or(()), "structure.mass");
    let zero = StructureConfig::Cantilever(gsa::config::CantileverConfig {
        length_m: 0.0,
        ..Default::default()
    });
    let e = Structure::new(&zero).unwrap_err().to_string();
    assert!(e.contains("structure.length_m"), "{e}");
    let none = StructureConfig::Cantilever(gsa::config::CantileverConfig {
        elements: 0,
        ..Default::default()
    });
    let e = Structure::new(&none).unwrap_err().to_string();
    assert!(e.contains("structure.elements"), "{e}");
}

/// The empty container on the tilting strip, against the linear two-mode model: the strip's
/// first mode (modal mass M1, stiffness K1 at the tip, tip tilt theta = psi q) and the
/// container's arc length s, with H0 = h_t + R_o the height of its centre above the tip:
///   x_c = (1 - H0 psi) q + s,  spin = psi q' - s'/R_o,
///   V = K1 q^2 / 2 + m_c g (psi q s + s^2 / 2L - H0 psi^2 q^2 / 2).
/// Started in either mode, the coupled run swings at that mode's frequency; without the tilt
/// it would swing elsewhere.
#[test]
fn coupled_cantilever_swings_at_the_two_mode_frequencies_of_the_tilting_model() {
    use gsa::absorber::Absorber;
    let g = gsa::G;
    let (r_t, h) = (0.6, 0.05);
    let mut ac = gsa::config::AbsorberConfig::default();
    ac.charge.fill_level = Some(0.0);
    ac.track = gsa::config::TrackConfig::Circular {
        radius_m: r_t,
        rolling_loss_n_s_m: 0.0,
    };
    ac.mount.track_height_m = h;
    let cc = ac.container.clone();
    let (m_c, r_o, i_c) = (cc.mass_kg, cc.outer_radius_m, cc.polar_moment());
    let (m_eff, l, h0) = (cc.effective_mass(), r_t - r_o, h + r_o);
    let cfg = StructureConfig::Cantilever(gsa::config::CantileverConfig {
        tip_rotary_inertia_kg_m2: 0.02,
        ..strip(10.2, 8)
    });
    let bare = Structure::new(&cfg).unwrap();
    let (m1, k1) = bare.first_mode_at_floor();
    let phi = bare.mode_shapes();
    let n = phi.nrows();
    let psi = -phi[(n - 1, 0)] / phi[(n - 2, 0)];
    let mm = [
        [m1 + m_c * (1.0 - h0 * psi).powi(2) + i_c * psi * psi, m_c * (1.0 - h0 * psi) - i_c * psi / r_o],
        [m_c * (1.0 - h0 * psi) - i_c * psi / r_o, m_eff],
    ];
    let kk = [
        [k1 - m_c * g * psi * psi * h0, m_c * g * psi],
        [m_c * g * psi, m_c * g / l],
    ];
    let eig = |mm: [[f64; 2]; 2], kk: [[f64; 2]; 2]| {
        let a = mm[0][0] * mm[1][1] - mm[0][1] * mm[1][0];
        let b = -(kk[0][0] * mm[1][1] + kk[1][1] * mm[0][0] - 2.0 * kk[0][1] * mm[0][1]);
        let c = kk[0][0] * kk[1][1] - kk[0][1] * kk[1][0];
        let d = (b * b - 4.0 * a * c).sqrt();
        [(-b - d) / (2.0 * a), (-b + d) / (2.0 * a)]
    };
    let level = eig([[m1 + m_c, m_c], [m_c, m_eff]], [[k1, 0.0], [0.0, m_c * g / l]]);
    for (i, lambda) in eig(mm, kk).into_iter().enumerate() {
        // s / q in this mode, from the first row of (K - lambda M) (q, s) = 0.
        let ratio = -(kk[0][0] - lambda * mm[0][0]) / (kk[0][1] - lambda * mm[0][1]);
        let x0 = 2e-3;
        let mut c = ac.clone();
        c.initial.angle_rad = ratio * x0 / l;
        let mut a = Absorber::new(&c).unwrap();
        let mut s = Structure::new(&cfg).unwrap();
        s.set_initial_displacement(x0);
        let (mut t, mut x) = (Vec::new(), Vec::new());
        gsa::coupling::run(&mut s, Some(&mut a), &|_| 0.0, 1e-3, 30.0, |smp, _| {
            t.push(smp.t_s);
            x.push(smp.floor_displacement_m);
            true
        })
        .unwrap();
        let f = gsa::analysis::zero_crossing_frequency(&t, &x).unwrap();
        let two_pi = 2.0 * std::f64::consts::PI;
        let (expected, flat) = (lambda.sqrt() / two_pi, level[i].sqrt() / two_pi);
        eprintln!("mode {i}: coupled run {f:.5} Hz, two-mode model {expected:.5} Hz, level floor {flat:.5} Hz");
        assert!(rel(f, expected) < 0.005, "mode {i}: {f} Hz vs {expected} Hz (level floor {flat} Hz)");
        assert!(rel(flat, expected) > 0.02, "mode {i}: the tilt must matter: {flat} vs {expected}");
    }
}

/// A tilting floor lighter than the absorber swung up its track: the bending-only lab strip
/// (10.138 kg tip, 0.02 kg m^2) from 80 mm swings the empty container 65 degrees up the 0.5 m
/// track, where its rotary inertia about the tip (about 0.027 kg m^2) exceeds the tip's. The
/// plain explicit exchange grows an alternating instability and is refused; the added-inertia
/// partition stays stable and converges with the step (1e-3 s against 2.5e-4 s), and where the
/// plain exchange is stable (a ten times heavier tip inertia) the two give the same swing.
#[test]
fn the_added_inertia_partition_keeps_a_light_tilting_floor_stable_and_converges() {
    let job = |tip_inertia: f64, partition: bool, step: f64| -> gsa::jobs::DecayJob {
        toml::from_str(&format!(
            r#"
            [absorber.track]
            kind = "circular"
            radius_m = 0.5
            [absorber.charge]
            fill_level = 0.0
            [structure]
            kind = "cantilever"
            tip_mass_kg = 10.138
            tip_rotary_inertia_kg_m2 = {tip_inertia}
            gravity_m_s2 = 0.0
            [decay]
            initial_displacement_m = 0.080
            duration_s = 6.0
            comm_step_s = {step}
            added_inertia = {partition}
            "#
        ))
        .unwrap()
    };
    let sway = |j: &gsa::jobs::DecayJob| -> (Vec<f64>, Vec<f64>, f64) {
        let (_, series) = gsa::jobs::decay(j, &|_| {}).map_err(|f| f.error).unwrap();
        let s = &series.samples;
        let swing = s.iter().fold(0.0f64, |m, p| m.max(p.absorber.track_angle_rad.abs()));
        (s.iter().map(|p| p.t_s).collect(), s.iter().map(|p| p.floor_displacement_m).collect(), swing)
    };
    let plain = gsa::jobs::decay(&job(0.02, false, 1e-3), &|_| {});
    let err = plain.err().expect("the plain exchange must be refused here").error.to_string();
    assert!(err.contains("theta_ddot"), "{err}");
    let (t, x, swing) = sway(&job(0.02, true, 1e-3));
    assert!(swing > 1.0, "the container swings {swing} rad");
    assert!((t[t.len() - 1] - 6.0).abs() < 1e-9);
    let (tf, xf, _) = sway(&job(0.02, true, 2.5e-4));
    let worst = t.iter().zip(&x).map(|(t, x)| (x - xf[(t / 2.5e-4).round() as usize]).abs()).fold(0.0, f64::max);
    assert!((tf[4] - t[1]).abs() < 1e-12);
    eprintln!("partitioned at 1e-3 s against 2.5e-4 s: {worst:.2e} m of 0.08 m");
    assert!(worst < 1e-3, "{worst} m");
    let (_, a, _) = sway(&job(0.2, false, 1e-3));
    let (_, b, _) = sway(&job(0.2, true, 1e-3));
    let gap = a.iter().zip(&b).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    eprintln!("heavy tip, plain against partitioned: {gap:.2e} m");
    assert!(gap < 3e-4, "{gap} m");
}

/// An independent finite-element code on the same upright strip: OpenSees's frame of
/// examples/opensees_frame.py (PDelta beam-columns, weight lumped at the nodes, a static
/// gravity analysis first) against gsa's consistent geometric stiffness. They agree to rounding
/// in bending alone; under the weight OpenSees's chord P-delta (no curvature within an element)
/// softens a little less, 0.2 % at the lab's load and 0.6 % at three quarters of buckling,
/// where gsa meets Euler's load to 1e-4 (the test above).
#[test]
fn opensees_finds_the_frequencies_of_the_strip_softened_by_its_weight() {
    let out = crate::fmi::python("opensees_strip.py", &[]);
    let mut n = 0;
    for l in out.lines().filter_map(|l| l.strip_prefix("strip ")) {
        let v: Vec<f64> = l.split(' ').map(|x| x.parse().unwrap()).collect();
        let (tip, carried, g, f_os) = (v[0], v[1], v[2], v[3]);
        let s = Structure::new(&StructureConfig::Cantilever(gsa::config::CantileverConfig {
            tip_mass_kg: tip,
            carried_mass_kg: Some(carried),
            gravity_m_s2: g,
            ..Default::default()
        }))
        .unwrap();
        let f = s.frequencies_hz()[0];
        let tol = if g == 0.0 { 1e-6 } else { 1e-2 };
        eprintln!("tip {tip} kg, carried {carried} kg, g {g}: gsa {f:.5} Hz, OpenSees {f_os:.5} Hz");
        assert!(rel(f, f_os) < tol, "tip {tip} kg, g {g}: gsa {f} Hz vs OpenSees {f_os} Hz");
        assert!(g == 0.0 || f < f_os, "the consistent matrix softens more than the chord's");
        n += 1;
    }
    assert_eq!(n, 4, "{out}");
}
