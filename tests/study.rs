//! Studies: the classical TMD baseline against a numerical optimisation of the exact 2-DOF
//! response.

use gsa::study::tmd::{self, Excitation};

#[test]
fn tmd_formulas_equal_a_numerical_optimisation_of_the_exact_two_dof_response() {
    for mu in [0.01, 0.05, 0.1] {
        for e in [
            Excitation::HarmonicForce,
            Excitation::RandomForce,
            Excitation::RandomGround,
        ] {
            let formula = tmd::optimal(mu, e);
            let num = tmd::optimise(mu, e);
            eprintln!("mu {mu} {e:?}: formula {formula:?}, numerical {num:?}");
            let rel = |a: f64, b: f64| (a - b).abs() / b;
            assert!(
                rel(formula.frequency_ratio, num.frequency_ratio) < 1e-4,
                "{mu} {e:?} f"
            );
            assert!(
                rel(formula.damping_ratio, num.damping_ratio) < 1e-4,
                "{mu} {e:?} zeta"
            );
        }
        // Den Hartog's classical fixed points: exact in f for equal fixed points, close in zeta.
        let (dh, exact) = (tmd::den_hartog(mu), tmd::harmonic_force(mu));
        assert!((dh.damping_ratio - exact.damping_ratio).abs() < 0.05 * exact.damping_ratio);
        // Warburton's fixed points for harmonic ground motion: their peak within 0.5 % of the
        // numerically optimal peak of the exact ground-excited response.
        let e = Excitation::HarmonicGround;
        let (fp, num) = (tmd::optimal(mu, e), tmd::optimise(mu, e));
        let (p_fp, p_num) = (tmd::peak(mu, fp, e), tmd::peak(mu, num, e));
        eprintln!("mu {mu} harmonic ground: fixed points {fp:?} peak {p_fp}, optimum {num:?} peak {p_num}");
        assert!(p_fp >= p_num * (1.0 - 1e-9) && p_fp < 1.005 * p_num, "{p_fp} vs {p_num}");
        assert!((fp.frequency_ratio - num.frequency_ratio).abs() < 0.01 * num.frequency_ratio);
    }
}

#[test]
fn the_tuned_track_radius_brackets_the_measured_frequency_of_the_charged_container() {
    use gsa::study::tune;
    // Empty: the radius gives the target exactly through the library's own frequency formula.
    let mut empty = gsa::config::AbsorberConfig::default();
    empty.charge.fill_level = Some(0.0);
    let t = tune::tune(&empty, 0.585).unwrap();
    empty.track = gsa::config::TrackConfig::Circular {
        radius_m: t.radius_empty_m,
        rolling_loss_n_s_m: 0.0,
    };
    let f = gsa::absorber::container_frequency(&empty).unwrap();
    assert!((f - 0.585).abs() < 1e-9, "empty container at {f} Hz");
    let measured = tune::measure(&empty, 0.02, 2).unwrap();
    assert!(
        (measured - 0.585).abs() < 2e-3 * 0.585,
        "empty container measured at {measured} Hz"
    );

    // Charged (a 6 mm slice at 3 %): on any track the measured frequency lies between the
    // sliding and the rigid limit (at this small amplitude, close to the rigid one).
    let mut c = gsa::config::AbsorberConfig::default();
    c.charge.fill_level = Some(0.03);
    c.charge.slice_length_m = Some(0.006);
    let t = tune::tune(&c, 0.585).unwrap();
    eprintln!("{t:?}");
    assert!(t.charge.depth_m > 0.0 && t.charge.depth_m < c.container.inner_radius_m);
    for r in [t.radius_sliding_m, 0.7] {
        let (f_s, f_r) = tune::limits(&c, &t.charge, r);
        let mut cr = c.clone();
        cr.track = gsa::config::TrackConfig::Circular {
            radius_m: r,
            rolling_loss_n_s_m: 0.0,
        };
        let f = tune::measure(&cr, 0.02, 1).unwrap();
        eprintln!("track {r:.4} m: sliding {f_s:.4} Hz, measured {f:.4} Hz, rigid {f_r:.4} Hz");
        assert!(f_s < f && f < f_r, "{f_s} < {f} < {f_r}");
    }
}

#[test]
fn damping_and_amplitude_extraction_recover_synthetic_viscous_and_coulomb_decays() {
    use gsa::study::decay::{self, Envelope};
    let (w, dt) = (2.0 * std::f64::consts::PI * 0.585, 2e-3);
    let t: Vec<f64> = (0..30_000).map(|k| k as f64 * dt).collect();
    // Linear viscous, zeta = 0.02, from 65 mm.
    let zeta: f64 = 0.02;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let x: Vec<f64> = t
        .iter()
        .map(|&t| 0.065 * (-zeta * w * t).exp() * (wd * t).cos())
        .collect();
    let p = decay::peaks(&t, &x);
    let d = decay::damping_vs_amplitude(&p);
    assert!(d.len() > 10);
    for q in &d {
        assert!(
            (q.zeta - zeta).abs() < 1e-4 * zeta,
            "zeta {} at {}",
            q.zeta,
            q.amplitude
        );
    }
    let e = decay::envelope(&p).unwrap();
    assert_eq!(e.kind, Envelope::Exponential);
    assert!(
        (e.zeta - zeta).abs() < 1e-4 * zeta,
        "envelope zeta {}",
        e.zeta
    );
    assert!(d.windows(2).all(|w| w[1].amplitude < w[0].amplitude));

    // Coulomb friction: each half cycle oscillates about +-delta = F/k, so every cycle loses
    // 4 delta; the envelope is linear and the apparent zeta grows as the amplitude falls.
    let delta = 1.5e-3;
    let half = std::f64::consts::PI / w;
    let x: Vec<f64> = t
        .iter()
        .map(|&t| {
            let n = (t / half).floor();
            let x_n = 0.065 - 2.0 * delta * n; // |extreme| at the start of half cycle n
            if x_n <= delta {
                return 0.0; // stuck
            }
            let s = if n as i64 % 2 == 0 { 1.0 } else { -1.0 };
            s * (delta + (x_n - delta) * (w * (t - n * half)).cos())
        })
        .collect();
    let p = decay::peaks(&t, &x);
    let d = decay::damping_vs_amplitude(&p);
    assert!(d.len() > 5);
    for q in &d {
        assert!(
            (q.amplitude_loss - 4.0 * delta).abs() < 1e-6,
            "loss {} vs {}",
            q.amplitude_loss,
            4.0 * delta
        );
    }
    assert!(
        d.windows(2).all(|w| w[1].zeta > w[0].zeta),
        "friction damps small motions more"
    );
    let e = decay::envelope(&p).unwrap();
    assert_eq!(e.kind, Envelope::Linear);
    assert!(
        (e.loss_per_cycle - 4.0 * delta).abs() < 1e-3 * 4.0 * delta,
        "loss per cycle {}",
        e.loss_per_cycle
    );
    assert!(e.r2_linear > 0.999_999);
}

const STUDY: &str = r#"
[structure]
kind = "sdof"
mass_kg = 2.0
stiffness_n_m = 2000.0
damping_ratio = 0.002

[absorber.charge]
slice_length_m = 0.006

[decay]
duration_s = 1.0

[study]
amplitudes_m = [0.01, 0.02]
grid = { "charge.fill_level" = [0.0, 0.02] }
"#;

fn study(text: &str) -> gsa::study::sweep::StudyConfig {
    gsa::jobs::parse_toml(text).unwrap()
}

#[test]
fn an_interrupted_and_resumed_study_gives_the_same_table() {
    use gsa::study::sweep;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("study-resume");
    let _ = std::fs::remove_dir_all(&dir);
    let cfg = study(STUDY);
    let full = sweep::run(&cfg, &dir, &|_, _| {}).unwrap();
    assert_eq!((full.ran, full.cached, full.results.len()), (4, 0, 4));
    let table = sweep::csv(&full);
    // The empty container adds little damping to the strip; the charge adds more.
    let r = &full.results;
    assert!(r.iter().all(|c| c.zeta_envelope.is_finite()));
    assert!(r[2].zeta_envelope > r[0].zeta_envelope, "{table}");
    // Interrupt: lose two cached cases (as a killed run would), resume: only they run again.
    let mut files: Vec<_> = std::fs::read_dir(dir.join("cache"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    for f in &files[..2] {
        std::fs::remove_file(f).unwrap();
    }
    let resumed = sweep::run(&cfg, &dir, &|_, _| {}).unwrap();
    assert_eq!((resumed.ran, resumed.cached), (2, 2));
    assert_eq!(sweep::csv(&resumed), table);
}

#[test]
fn bad_study_files_fail_before_any_case_runs_naming_the_problem() {
    use gsa::study::sweep;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("study-bad");
    let _ = std::fs::remove_dir_all(&dir);
    let cases = [
        (
            STUDY.replace("charge.fill_level", "charge.fill_levle"),
            "charge.fill_levle",
        ),
        (
            STUDY.replace("[0.0, 0.02]", "[]"),
            "must list at least one value",
        ),
        (
            STUDY.replace(
                "grid = { \"charge.fill_level\" = [0.0, 0.02] }",
                "grid = {}",
            ),
            "study.grid",
        ),
        (
            STUDY
                .replace("charge.fill_level", "container.inner_radius_m")
                .replace("[0.0, 0.02]", "[0.05]"),
            "inner_radius",
        ),
        (
            STUDY
                .replace("charge.fill_level", "charge.seed")
                .replace("[0.0, 0.02]", "[1.5]"),
            "whole number",
        ),
    ];
    for (text, needle) in cases {
        let e = sweep::run(&study(&text), &dir, &|_, _| panic!("a case ran"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "expected {needle:?} in: {e}");
    }
    assert!(
        !dir.join("cache").exists(),
        "nothing may be written before the cases are checked"
    );
}
