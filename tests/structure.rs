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
