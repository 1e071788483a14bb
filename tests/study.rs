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
    // The log decrement of one cycle of a viscous decay is 2 pi zeta / sqrt(1 - zeta^2), so
    // the thesis's 2 pi zeta = ln(x_i / x_(i+1)) reads zeta / sqrt(1 - zeta^2).
    let read = zeta / (1.0 - zeta * zeta).sqrt();
    for q in &d {
        assert!(
            (q.zeta - read).abs() < 1e-4 * zeta,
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
    let zeta = |i: usize| r[i].absorber.decay().unwrap().zeta_envelope;
    assert!((0..4).all(|i| zeta(i).is_finite()));
    assert!(zeta(2) > zeta(0), "{table}");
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
    // The charts and the index page: every chart as PNG and SVG, each linked from the page.
    let files = gsa::study::charts::write(&resumed, "resume test", &[], &dir).unwrap();
    let index = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let pngs: Vec<_> = files.iter().filter(|f| f.extension().is_some_and(|e| e == "png")).collect();
    assert!(pngs.len() >= 4, "{files:?}");
    for f in &files {
        let b = std::fs::read(f).unwrap();
        match f.extension().and_then(|e| e.to_str()) {
            Some("png") => {
                assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{f:?}");
                let name = f.file_name().unwrap().to_str().unwrap();
                assert!(index.contains(name), "{name} not on the index page");
            }
            Some("svg") => assert!(String::from_utf8_lossy(&b).contains("<svg"), "{f:?}"),
            _ => assert!(index.contains("<table>") && index.contains("TMD")),
        }
    }
}

/// `study.snapshots_s`: each case's folder holds its snapshots, maps, series and viewer, the
/// index links them, the table is the one without snapshots, and a rerun takes the cache.
#[test]
fn a_study_with_snapshots_links_each_case_to_its_viewer_and_maps() {
    use gsa::study::sweep;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("study-seen");
    let _ = std::fs::remove_dir_all(&dir);
    let text = STUDY
        .replace("duration_s = 1.0", "duration_s = 0.2")
        .replace("amplitudes_m = [0.01, 0.02]", "amplitudes_m = [0.02]\nsnapshots_s = 0.05");
    let seen = sweep::run(&study(&text), &dir, &|_, _| {}).unwrap();
    assert_eq!((seen.ran, seen.results.len()), (2, 2));
    let plain_dir = dir.with_file_name("study-seen-plain");
    let _ = std::fs::remove_dir_all(&plain_dir);
    let plain = sweep::run(&study(&text.replace("snapshots_s = 0.05", "")), &plain_dir, &|_, _| {}).unwrap();
    assert_eq!(sweep::csv(&seen), sweep::csv(&plain), "snapshots changed the results");
    gsa::study::charts::write(&seen, "seen", &[], &dir).unwrap();
    let index = std::fs::read_to_string(dir.join("index.html")).unwrap();
    for r in &seen.results {
        let case = dir.join(r.snapshots.as_ref().expect("a case folder"));
        for f in ["view.html", "decay.csv", "snapshots.pvd", "dissipation_map.csv", "dissipation_rate.png"] {
            assert!(case.join(f).exists(), "{} lacks {f}", case.display());
        }
        let pvd = std::fs::read_to_string(case.join("snapshots.pvd")).unwrap();
        assert_eq!(pvd.matches("part=\"0\"").count(), 5, "{pvd}");
        let link = format!("{}/view.html", r.snapshots.as_ref().unwrap());
        assert!(index.contains(&link), "index.html lacks {link}");
    }
    let again = sweep::run(&study(&text), &dir, &|_, _| {}).unwrap();
    assert_eq!((again.ran, again.cached), (0, 2));
    // A cached case whose folder is gone runs again to draw it.
    std::fs::remove_dir_all(dir.join(seen.results[0].snapshots.as_ref().unwrap())).unwrap();
    let redrawn = sweep::run(&study(&text), &dir, &|_, _| {}).unwrap();
    assert_eq!((redrawn.ran, redrawn.cached), (1, 1));
    // A bad interval is refused by name before any case runs.
    let bad = sweep::run(&study(&text.replace("0.05", "-1.0")), &dir, &|_, _| {}).unwrap_err();
    assert!(bad.to_string().contains("study.snapshots_s"), "{bad}");
}

#[test]
fn a_case_too_short_for_a_damping_figure_is_cached_and_read_back() {
    use gsa::study::sweep;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("study-nan");
    let _ = std::fs::remove_dir_all(&dir);
    // 0.1 s at 5 Hz: no second peak, so no damping ratio (NaN, null in JSON).
    let cfg = study(
        &STUDY
            .replace("duration_s = 1.0", "duration_s = 0.1")
            .replace("[0.0, 0.02]", "[0.0]"),
    );
    let first = sweep::run(&cfg, &dir, &|_, _| {}).unwrap();
    assert!(first.results[0].absorber.decay().unwrap().zeta_envelope.is_nan());
    let again = sweep::run(&cfg, &dir, &|_, _| {}).unwrap();
    assert_eq!((again.ran, again.cached), (0, 2));
    assert_eq!(sweep::csv(&again), sweep::csv(&first));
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
        (
            format!("{STUDY}\n[run]\nground = {{ kind = \"harmonic\", amplitude_m_s2 = 0.1, frequency_hz = 5.0 }}\n"),
            "give one loading",
        ),
        (
            STUDY
                .replace("[decay]\nduration_s = 1.0", "[run]\nground = { kind = \"harmonic\", amplitude_m_s2 = 0.1, frequency_hz = 5.0 }")
                .replace("amplitudes_m = [0.01, 0.02]\n", "")
                .replace("charge.fill_level", "run.ground.frequency_hzz"),
            "run.ground.frequency_hzz",
        ),
        (
            STUDY
                .replace("[decay]\nduration_s = 1.0", "[run]\nground = { kind = \"white_noise\", rms_m_s2 = 0.1, band_hz = [1.0, 8.0] }")
                .replace("amplitudes_m = [0.01, 0.02]\n", ""),
            "run.duration_s",
        ),
        (
            STUDY.replace("[decay]\nduration_s = 1.0", "[run]\nground = { kind = \"harmonic\", amplitude_m_s2 = 0.1, frequency_hz = 5.0 }"),
            "study.amplitudes_m",
        ),
        (
            STUDY
                .replace("[decay]\nduration_s = 1.0", "[run]\nground = { kind = \"sine_sweep\", amplitude_m_s2 = 0.1, frequencies_hz = [4.0, -5.0], dwell_s = 2.0 }")
                .replace("amplitudes_m = [0.01, 0.02]\n", ""),
            "run.ground.frequencies_hz",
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

#[test]
fn an_empty_rolling_container_moves_the_structure_as_its_equivalent_tmd() {
    use gsa::config::{AbsorberConfig, StructureConfig, TrackConfig};
    use gsa::jobs::{self, RunJob, RunSettings};
    use gsa::structure::AttachedTmd;
    // The strip, undamped, under a small sine near its frequency; the empty container tuned
    // to it. The study's equivalence (case.rs): a damper of mass m_tot^2 / B, the rest dead.
    let structure = StructureConfig::Sdof {
        mass_kg: 10.5,
        stiffness_n_m: 142.0,
        damping_ratio: 0.0,
    };
    let mut a = AbsorberConfig::default();
    a.charge.fill_level = Some(0.0);
    let radius = gsa::study::tune::tune(&a, 0.585).unwrap().radius_empty_m;
    a.track = TrackConfig::Circular {
        radius_m: radius,
        rolling_loss_n_s_m: 0.0,
    };
    let job = RunJob {
        absorber: a.clone(),
        structure: structure.clone(),
        run: RunSettings {
            ground: gsa::ground_motion::GroundConfig::Harmonic {
                amplitude_m_s2: 0.005,
                frequency_hz: 0.5,
            },
            duration_s: Some(30.0),
            comm_step_s: 1e-3,
            initial_displacement_m: 0.0,
            added_inertia: false,
        },
    };
    let (summary, series) = jobs::run(&job, &|_| {}).unwrap();
    let (ground, duration) = jobs::prepare_run(&job).unwrap();
    let c = &a.container;
    let m_tot = summary.absorber_mass_kg;
    let b = m_tot + c.polar_moment() / (c.outer_radius_m * c.outer_radius_m);
    let omega = 2.0 * std::f64::consts::PI * gsa::absorber::container_frequency(&a).unwrap();
    let tmd = |m_d: f64| AttachedTmd {
        rigid_mass_kg: m_tot - m_d,
        mass_kg: m_d,
        stiffness_n_m: m_d * omega * omega,
        damping_n_s_m: 0.0,
    };
    let gap = |m_d: f64| {
        let (s, _) =
            jobs::structure_run(&structure, Some(&tmd(m_d)), &*ground, 1e-3, duration, 0.0)
                .unwrap();
        let peak = series
            .samples
            .iter()
            .fold(0.0, |m: f64, p| m.max(p.floor_displacement_m.abs()));
        let diff = series
            .samples
            .iter()
            .zip(&s)
            .fold(0.0, |m: f64, (p, q)| {
                m.max((p.floor_displacement_m - q.floor_displacement_m).abs())
            });
        diff / peak
    };
    let (equivalent, naive) = (gap(m_tot * m_tot / b), gap(m_tot));
    eprintln!(
        "stroke {:.4} m, angle {:.4} rad; worst gap to the equivalent TMD {equivalent:.2e}, to a TMD of mass m_tot {naive:.2e}",
        summary.max_stroke_m, summary.max_track_angle_rad
    );
    assert!(summary.max_track_angle_rad < 0.1, "small motion");
    assert!(equivalent < 0.02, "{equivalent}");
    assert!(naive > 5.0 * equivalent, "{naive} vs {equivalent}");
}

#[test]
fn ground_motions_carry_their_stated_content_and_a_sweep_recovers_the_analytic_frf() {
    use gsa::ground_motion::{GroundConfig, white_noise};
    // White noise: its RMS, and nothing outside its band.
    let (rms, lo, hi, d, dt) = (0.3, 1.0, 4.0, 40.0, 1e-3);
    let w = white_noise(rms, lo, hi, 7, d, dt);
    let n = (d / dt).round() as usize;
    let got = (w.a[..n].iter().map(|a| a * a).sum::<f64>() / n as f64).sqrt();
    assert!((got - rms).abs() < 1e-6 * rms, "rms {got}");
    let dft = |f: f64| {
        let (mut re, mut im) = (0.0, 0.0);
        for k in 0..n {
            let ph = 2.0 * std::f64::consts::PI * f * k as f64 * dt;
            re += w.a[k] * ph.cos();
            im += w.a[k] * ph.sin();
        }
        (re * re + im * im).sqrt() / n as f64
    };
    let inside = dft(2.0);
    for f in [0.5, 0.9, 4.2, 6.0] {
        assert!(dft(f) < 1e-6 * inside, "{f} Hz: {} vs {inside}", dft(f));
    }
    assert_eq!(white_noise(rms, lo, hi, 7, d, dt), w, "the seed decides");
    assert_ne!(white_noise(rms, lo, hi, 8, d, dt).a, w.a);
    // A stepped sweep on a damped SDOF (1 Hz, zeta 0.1): the steady amplitudes are
    // a / sqrt((wn^2 - w^2)^2 + (2 zeta wn w)^2).
    let structure = gsa::config::StructureConfig::Sdof {
        mass_kg: 1.0,
        stiffness_n_m: (2.0 * std::f64::consts::PI).powi(2),
        damping_ratio: 0.1,
    };
    let freqs = vec![0.6, 0.9, 1.0, 1.1, 1.5];
    let g = GroundConfig::SineSweep {
        amplitude_m_s2: 0.1,
        frequencies_hz: freqs.clone(),
        dwell_s: 30.0,
    };
    let r = gsa::jobs::RunSettings {
        ground: g.clone(),
        duration_s: None,
        comm_step_s: 2e-3,
        initial_displacement_m: 0.0,
        added_inertia: false,
    };
    let (ground, duration) = g.build(None, r.comm_step_s).unwrap();
    assert_eq!(duration, 150.0);
    let (s, _) =
        gsa::jobs::structure_run(&structure, None, &*ground, r.comm_step_s, duration, 0.0).unwrap();
    let frf = gsa::study::case::frf(&g, duration, &s);
    let wn = 2.0 * std::f64::consts::PI;
    for (f, amp) in frf {
        let w = 2.0 * std::f64::consts::PI * f;
        let exact = 0.1 / ((wn * wn - w * w).powi(2) + (2.0 * 0.1 * wn * w).powi(2)).sqrt();
        eprintln!("{f} Hz: {amp:.6e} m, analytic {exact:.6e} m");
        // The transient of each frequency step has decayed by exp(-zeta wn 15 s) = 1e-4.
        assert!((amp - exact).abs() < 2e-3 * exact, "{f} Hz: {amp} vs {exact}");
    }
}

#[test]
fn a_study_on_two_workers_one_killed_gives_the_local_table() {
    use gsa::study::{distributed, sweep};
    use std::io::BufRead;
    let root = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("study-distributed");
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let cfg = study(
        &STUDY.replace("[0.0, 0.02]", "[0.02, 0.03]"),
    );
    let local = sweep::run(&cfg, &root.join("local"), &|_, _| {}).unwrap();
    assert_eq!(local.ran, 4);
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let ep = format!("tcp/127.0.0.1:{port}");
    let prefix = format!("gsa-test/study-{}", std::process::id());
    let zfile = root.join("worker.json5");
    std::fs::write(
        &zfile,
        format!("{{ mode: \"peer\", scouting: {{ multicast: {{ enabled: false }} }}, connect: {{ endpoints: [\"{ep}\"] }} }}"),
    )
    .unwrap();
    let spawn = |id: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_gsa"))
            .args(["worker", "--id", id, "--prefix", &prefix, "--zenoh"])
            .arg(&zfile)
            .env("RAYON_NUM_THREADS", "1")
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (mut doomed, mut steady) = (spawn("doomed"), spawn("steady"));
    // Kill the first worker the moment it starts a case.
    let err = doomed.stderr.take().unwrap();
    let pid = doomed.id();
    let killer = std::thread::spawn(move || {
        for line in std::io::BufReader::new(err).lines() {
            let line = line.unwrap_or_default();
            if line.contains("running case") {
                let _ = std::process::Command::new("kill")
                    .args(["-KILL", &pid.to_string()])
                    .status();
                return true;
            }
        }
        false
    });
    let z = gsa::bridge::local_config(&[&ep], &[]).unwrap();
    let log = std::sync::Mutex::new(Vec::new());
    let dist = distributed::run(&cfg, &root.join("distributed"), z, &prefix, &|_, _| {}, &|m| {
        log.lock().unwrap().push(m.to_string())
    })
    .unwrap();
    // (Killing an already killed worker is a no-op; one never killed must not outlive the test.)
    for w in [&mut steady, &mut doomed] {
        let _ = w.kill();
        let _ = w.wait();
    }
    let log = log.into_inner().unwrap();
    eprintln!("{}", log.join("\n"));
    assert!(killer.join().unwrap(), "the doomed worker never started a case");
    assert!(dist.requeued >= 1, "the killed worker's case must be handed out again");
    assert_eq!(dist.ran, 4);
    assert_eq!(sweep::csv(&dist), sweep::csv(&local));
    assert_eq!(
        serde_json::to_string(&dist.results).unwrap(),
        serde_json::to_string(&local.results).unwrap()
    );
    // The distributed cache serves a local rerun.
    let again = sweep::run(&cfg, &root.join("distributed"), &|_, _| {}).unwrap();
    assert_eq!((again.cached, again.ran), (4, 0));
}

#[test]
fn gsa_decay_and_gsa_study_report_one_damping_figure_for_the_same_peaks() {
    // A small charged container on the strip: the decay job's summary and the study's metrics
    // of the same series give the same first-cycle zeta, to the bit, and the same peaks.
    let mut job = gsa::jobs::DecayJob::default();
    job.absorber.charge.slice_length_m = Some(0.006);
    job.decay.duration_s = 6.0;
    let (summary, series) = gsa::jobs::decay(&job, &|_| {}).map_err(|f| f.error).unwrap();
    let t: Vec<f64> = series.samples.iter().map(|s| s.t_s).collect();
    let x: Vec<f64> = series.samples.iter().map(|s| s.floor_displacement_m).collect();
    let m = gsa::study::case::decay_metrics(&t, &x, 142.0);
    let z = summary.zeta_log_decrement.cycles_1[0];
    assert_eq!(m.zeta_first_cycle.to_bits(), z.to_bits(), "{} vs {z}", m.zeta_first_cycle);
    let peaks: Vec<f64> = gsa::study::decay::peaks(&t, &x).iter().map(|p| p.1).collect();
    assert_eq!(peaks, summary.peaks_m);
    // And it is the thesis's 2 pi zeta = ln(x_0 / x_1).
    let thesis = (peaks[0] / peaks[1]).ln() / (2.0 * std::f64::consts::PI);
    assert_eq!(z, thesis);
}

#[test]
fn first_cycle_windows_are_the_thesis_log_decrement_from_the_release_on_either_side() {
    // A viscous decay x = x0 e^(-zeta w t) cos(w_d t) released at rest: every window, either
    // side, gives zeta back (the peaks of e^(-a t) cos(w_d t) sit a fixed phase before the
    // cosine's, so successive ratios are exact); a run too short for three cycles has none.
    let (zeta, w) = (0.03, 2.0 * std::f64::consts::PI * 0.585);
    let wd = w * (1.0f64 - zeta * zeta).sqrt();
    let t: Vec<f64> = (0..12000).map(|i| i as f64 * 1e-3).collect();
    let x: Vec<f64> = t
        .iter()
        .map(|&t| 0.065 * (-zeta * w * t).exp() * ((wd * t).cos() + zeta * w / wd * (wd * t).sin()))
        .collect();
    let c = gsa::analysis::first_cycles(&t, &x);
    // ln(x_i / x_i+1) = 2 pi zeta w / w_d for a viscous decay.
    let expect = zeta / (1.0f64 - zeta * zeta).sqrt();
    for z in c.release_side.iter().chain(&c.other_side) {
        let z = z.unwrap();
        assert!((z - expect).abs() < 1e-5, "{z} vs {expect}");
    }
    let flipped: Vec<f64> = x.iter().map(|v| -v).collect();
    assert_eq!(gsa::analysis::first_cycles(&t, &flipped), c);
    let short = gsa::analysis::first_cycles(&t[..4000], &x[..4000]);
    assert!(short.release_side[1].is_some() && short.release_side[2].is_none(), "{short:?}");
    assert!(short.other_side[1].is_none(), "{short:?}");
}

#[test]
fn a_failed_case_is_reported_and_the_others_are_kept() {
    use gsa::study::sweep;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("study-failed");
    let _ = std::fs::remove_dir_all(&dir);
    // The upright strip carries 1 kg but buckles under 12 kg: that case cannot run.
    let cfg = study(
        r#"
[structure]
kind = "cantilever"

[absorber.charge]
fill_level = 0.0
slice_length_m = 0.006

[decay]
duration_s = 0.3

[study]
amplitudes_m = [0.01]
grid = { "structure.tip_mass_kg" = [1.0, 12.0] }
"#,
    );
    let rep = sweep::run(&cfg, &dir, &|_, _| {}).unwrap();
    assert_eq!((rep.ran, rep.results.len(), rep.failed.len()), (1, 1, 1));
    assert_eq!(rep.results[0].values, vec![1.0]);
    let f = &rep.failed[0];
    assert_eq!(f.values, vec![12.0]);
    assert!(f.error.contains("structure.tip_mass_kg") && f.error.contains("buckles"), "{}", f.error);
    let listed = sweep::failed_csv(&rep);
    assert_eq!(listed.lines().count(), 2, "{listed}");
    assert!(listed.lines().nth(1).unwrap().starts_with("12,0.01,\""), "{listed}");
    // Not cached: a rerun tries it again and fails the same way; the good case comes back.
    let again = sweep::run(&cfg, &dir, &|_, _| {}).unwrap();
    assert_eq!((again.ran, again.cached), (0, 1));
    assert_eq!(again.failed, rep.failed);
    assert_eq!(sweep::csv(&again), sweep::csv(&rep));
    gsa::study::charts::write(&again, "failed test", &[], &dir).unwrap();
    let index = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(index.contains("Failed cases") && index.contains("buckles"));
}
