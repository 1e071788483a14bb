//! Every CLI command that writes files, run as a user would (the built binary, small cases):
//! the files it promises exist and hold what their format says. The README's main command,
//! `gsa demo`, is among them (a short duration), so a demo that cannot draw its plot fails here.
use std::path::{Path, PathBuf};
use std::process::Command;

/// A small container with 60 grains, for jobs that must run in seconds.
const SMALL: &str = "[absorber.container]\nouter_radius_m = 0.011\ninner_radius_m = 0.010\n\
                     length_m = 0.012\nmass_kg = 0.02\n[absorber.charge]\ngrain_count = 60\n\
                     diameter_min_m = 1.6e-3\ndiameter_max_m = 2.0e-3\n";

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gsa-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub(crate) fn gsa(args: &[&str], dir: &Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_gsa"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "gsa {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A CSV file with the given header start and at least `rows` data rows, every field a number.
fn check_csv(p: &Path, header_start: &str, rows: usize) {
    let s = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let mut lines = s.lines();
    let h = lines.next().unwrap_or_default();
    assert!(h.starts_with(header_start), "{}: header {h}", p.display());
    let n = h.split(',').count();
    let mut count = 0;
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f.len(), n, "{}: row {l}", p.display());
        assert!(
            f.iter().all(|x| x.parse::<f64>().is_ok()),
            "{}: row {l}",
            p.display()
        );
        count += 1;
    }
    assert!(count >= rows, "{}: {count} rows", p.display());
}

fn check_json(p: &Path, keys: &[&str]) -> serde_json::Value {
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    for k in keys {
        assert!(v.pointer(k).is_some(), "{} lacks {k}", p.display());
    }
    v
}

/// A PNG (signature, IHDR of the size drawn) and an SVG whose text was laid out with the
/// bundled font (the axis label is there as text).
fn check_chart(dir: &Path, stem: &str, label: &str) {
    let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&png[12..16], b"IHDR");
    let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
    assert!(
        svg.contains("<svg") && svg.contains("<polyline"),
        "{stem}.svg has no line"
    );
    assert!(svg.contains(label), "{stem}.svg lacks its label {label:?}");
}

#[test]
fn the_main_command_demo_writes_its_plot_series_and_summary() {
    let d = out_dir("demo");
    gsa(&["demo", "--duration", "0.3", "--out", "demo"], &d);
    let d = d.join("demo");
    check_chart(&d, "decay", "strip tip displacement (m)");
    for f in ["decay_empty.csv", "decay_sand.csv", "decay_sand_sdof.csv"] {
        check_csv(&d.join(f), "t_s,floor_displacement_m", 250);
    }
    let v = check_json(
        &d.join("summary.json"),
        &["/empty/peaks_m", "/sand/particles", "/sand_sdof/particles", "/tip_mass_kg"],
    );
    // The weighed 7 g charge (a 20 mm slice of it) on the tilting strip and on the SDOF one.
    assert!(v["sand"]["particles"].as_u64().unwrap() > 100);
    assert_eq!(v["sand"]["particles"], v["sand_sdof"]["particles"]);
    assert!((v["sand"]["absorber_mass_kg"].as_f64().unwrap() - 0.107).abs() < 1e-3);
    assert_eq!(v["empty"]["particles"].as_u64().unwrap(), 0);
    // The tip mass puts the upright strip, softened by its weight, at 0.585 Hz with the empty
    // absorber: about 4.6 kg (10.1 kg in bending alone, past buckling).
    let tip = v["tip_mass_kg"].as_f64().unwrap();
    assert!((4.0..5.0).contains(&tip), "tip mass {tip}");
}

#[test]
fn drum_rolldown_and_run_write_their_series_and_summaries() {
    let d = out_dir("jobs");
    let small = SMALL;
    let cases: [(&str, String, &str); 3] = [
        (
            "drum",
            format!(
                "{small}[drum]\nspeeds_rad_s = [5.0, 10.0]\nramp_s = 0.02\nsettle_s = 0.05\nmeasure_s = 0.05\n"
            ),
            "/speeds/1/dissipation_w",
        ),
        (
            "rolldown",
            format!(
                "{small}[absorber.track]\nkind = \"incline\"\nangle_deg = 35.0\nheight_m = 0.02\nblend_radius_m = 0.02\n\
                 [rolldown]\nmax_time_s = 0.4\n"
            ),
            "/floor_speed_m_s",
        ),
        (
            "run",
            format!(
                "{small}[absorber.track]\nkind = \"circular\"\nradius_m = 0.45\n\
                 [structure]\nkind = \"sdof\"\nmass_kg = 5.0\nstiffness_n_m = 70.0\ndamping_ratio = 0.01\n\
                 [run]\nground = {{ kind = \"harmonic\", amplitude_m_s2 = 0.2, frequency_hz = 0.6 }}\nduration_s = 0.3\n"
            ),
            "/peak_displacement_reduction",
        ),
    ];
    for (cmd, toml, key) in cases {
        let cfg = d.join(format!("{cmd}.toml"));
        std::fs::write(&cfg, toml).unwrap();
        let out = d.join(format!("{cmd}-out"));
        gsa(
            &[
                cmd,
                "--config",
                cfg.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            &d,
        );
        check_csv(&out.join(format!("{cmd}.csv")), "t_s,", 20);
        check_json(&out.join("summary.json"), &["/particles", key]);
    }
}

/// `gsa decay --snapshots EVERY --out DIR` on the small charge: DIR/snapshots.pvd lists a
/// grains file and a walls file at every EVERY seconds, and each grains file holds every grain.
/// Returns the run folder and the grain count.
pub(crate) fn decay_with_snapshots(name: &str, every: f64) -> (PathBuf, usize) {
    let d = out_dir(name);
    let cfg = d.join("decay.toml");
    std::fs::write(
        &cfg,
        format!(
            "{SMALL}[absorber.track]\nkind = \"circular\"\nradius_m = 0.45\n\
             [structure]\nkind = \"sdof\"\nmass_kg = 5.0\nstiffness_n_m = 70.0\ndamping_ratio = 0.01\n\
             [decay]\nduration_s = 0.3\ninitial_displacement_m = 0.05\n"
        ),
    )
    .unwrap();
    let out = d.join("out");
    let every_s = every.to_string();
    gsa(&["decay", "--config", cfg.to_str().unwrap(), "--out", out.to_str().unwrap(), "--snapshots", &every_s], &d);
    let pvd = std::fs::read_to_string(out.join("snapshots.pvd")).unwrap();
    let sets: Vec<&str> = pvd.lines().filter(|l| l.contains("<DataSet")).collect();
    let frames = (0.3 / every).round() as usize + 1;
    assert_eq!(sets.len(), 2 * frames, "{pvd}");
    for (k, l) in sets.iter().enumerate() {
        let file = l.split("file=\"").nth(1).unwrap().split('"').next().unwrap();
        let body = std::fs::read_to_string(out.join(file)).unwrap();
        if k % 2 == 0 {
            assert!(body.contains("NumberOfPoints=\"60\" NumberOfCells=\"60\""), "{file}");
            assert!(body.contains("Name=\"dissipation_w\""), "{file}");
        }
    }
    check_csv(&out.join("dissipation_map.csv"), "x_m,y_m,", 24 * 24);
    check_csv(&out.join("dissipation_map_container.csv"), "x_m,y_m,", 24 * 24);
    // The run ends with the viewer's page.
    let page = std::fs::read_to_string(out.join("view.html")).unwrap();
    assert!(page.contains("const FRAMES = [") && page.matches("\",\n").count() + 1 == frames, "view.html frames");
    check_csv(&out.join("dissipation_rate.csv"), "t_start_s,t_end_s,grain_grain_normal_w,", frames - 1);
    for stem in ["dissipation_map_track", "dissipation_map_container", "dissipation_rate"] {
        for ext in ["png", "svg"] {
            let p = out.join(format!("{stem}.{ext}"));
            assert!(std::fs::metadata(&p).is_ok_and(|m| m.len() > 1000), "{} missing", p.display());
        }
    }
    (out, 60)
}

/// The hot stages' two builds (docs/model.md section 6, Time step: baseline x86-64, and x86-64-v3 where
/// the CPU has it) write the same drum (of spheres and of superquadric grains) and decay series byte for byte, on one thread and two:
/// the v3 build is the same arithmetic in fewer instructions. On a CPU without AVX2 both runs
/// take the baseline and the comparison holds trivially (said on stderr).
#[test]
fn the_baseline_and_the_x86_64_v3_kernels_write_the_same_series_byte_for_byte() {
    let d = out_dir("kernels");
    // Enough grains for the stages to split over two threads (3 blocks of 256).
    let charge = SMALL
        .replace("grain_count = 60", "grain_count = 900")
        .replace("diameter_min_m = 1.6e-3", "diameter_min_m = 0.8e-3")
        .replace("diameter_max_m = 2.0e-3", "diameter_max_m = 1.0e-3");
    let drum = "[drum]\nspeeds_rad_s = [30.0]\nramp_s = 0.02\nsettle_s = 0.02\nmeasure_s = 0.02\n";
    // Blocky grains: the shaped stages have their own v3 builds.
    let blocky = charge.replace("[absorber.charge]\n", "[absorber.charge]\nsuperquadric = 1\n");
    let cases = [
        ("drum", "drum", format!("{charge}{drum}")),
        ("drum-superquadric", "drum", format!("{blocky}{}", drum.replace("0.02", "0.005"))),
        (
            "decay",
            "decay",
            format!(
                "{charge}[absorber.track]\nkind = \"circular\"\nradius_m = 0.45\n\
                 [structure]\nkind = \"sdof\"\nmass_kg = 5.0\nstiffness_n_m = 70.0\ndamping_ratio = 0.01\n\
                 [decay]\nduration_s = 0.03\ninitial_displacement_m = 0.05\n"
            ),
        ),
    ];
    #[cfg(target_arch = "x86_64")]
    if !std::is_x86_feature_detected!("avx2") {
        eprintln!("this CPU has no AVX2: both runs take the baseline kernels");
    }
    for (case, cmd, toml) in cases {
        std::fs::write(d.join(format!("{case}.toml")), toml).unwrap();
        let mut series = Vec::new();
        for (cpu, threads) in [("baseline", "1"), ("any", "1"), ("baseline", "2"), ("any", "2")] {
            let out = format!("{case}-{cpu}-{threads}");
            let run = Command::new(env!("CARGO_BIN_EXE_gsa"))
                .args([cmd, "--config", &format!("{case}.toml"), "--threads", threads, "--out", &out])
                .env("GSA_CPU", cpu)
                .current_dir(&d)
                .output()
                .unwrap();
            assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
            series.push(std::fs::read(d.join(&out).join(format!("{cmd}.csv"))).unwrap());
        }
        assert!(series[0].len() > 1000, "{case}: a short series");
        for (k, s) in series.iter().enumerate().skip(1) {
            assert!(*s == series[0], "{case}: run {k} differs from the baseline on one thread");
        }
    }
}

/// `gsa drum` on a climb, killed (SIGKILL) once its first checkpoint is on disk, then run
/// again: the rerun says it goes on from the checkpoint, writes the series an uninterrupted
/// run writes byte for byte, and removes the checkpoint when done.
#[test]
fn a_killed_drum_climb_rerun_goes_on_from_its_checkpoint_to_the_same_series() {
    let d = out_dir("climb");
    let toml = format!(
        "{}[absorber.material]\nfriction = 0.2\nwall_friction = 0.2\nrolling_friction = 0.0\n\
         [drum.climb]\nstart_rad_s = 10.0\nramp_s = 0.1\nrate_rad_s2 = 100.0\nmax_rad_s = 60.0\nwindow_s = 0.05\n",
        SMALL.replace("grain_count = 60", "grain_count = 150")
    );
    std::fs::write(d.join("climb.toml"), toml).unwrap();
    gsa(&["drum", "--config", "climb.toml", "--out", "whole"], &d);
    let mut child = Command::new(env!("CARGO_BIN_EXE_gsa"))
        .args(["drum", "--config", "climb.toml", "--out", "cut"])
        .current_dir(&d)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let point = d.join("cut/drum.checkpoint");
    let t0 = std::time::Instant::now();
    while !point.exists() {
        assert!(t0.elapsed().as_secs() < 120, "no checkpoint after 2 minutes");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!d.join("cut/drum.csv").exists(), "the first run finished before it was killed");
    let again = Command::new(env!("CARGO_BIN_EXE_gsa"))
        .args(["drum", "--config", "climb.toml", "--out", "cut"])
        .current_dir(&d)
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success(), "{said}");
    assert!(said.contains("going on from"), "{said}");
    // It lists the windows the killed run had finished, then says each new one as it ends.
    assert!(said.matches("  window at ").count() >= 2, "{said}");
    let (a, b) = (std::fs::read(d.join("whole/drum.csv")).unwrap(), std::fs::read(d.join("cut/drum.csv")).unwrap());
    assert!(a == b, "the resumed series differs from the whole run's");
    assert!(!point.exists());
}

/// Rows of a CSV file as numbers, and its header.
fn read_csv(p: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let s = std::fs::read_to_string(p).unwrap();
    let mut l = s.lines();
    let h = l.next().unwrap().split(',').map(String::from).collect();
    (h, l.map(|r| r.split(',').map(|x| x.parse().unwrap()).collect()).collect())
}

/// The rate between snapshots integrates to the books' dissipated energy in decay.csv, and
/// the two maps (track and container frame) hold the same total: one set of grains, binned
/// after a turn.
#[test]
fn dissipation_rate_integrates_to_the_books_and_both_maps_agree() {
    let (out, _) = decay_with_snapshots("snapshots-rate", 0.05);
    let (h, rate) = read_csv(&out.join("dissipation_rate.csv"));
    assert_eq!(h.last().map(String::as_str), Some("total_w"));
    let mut energy = 0.0;
    for r in &rate {
        let parts: f64 = r[2..9].iter().sum();
        assert!((parts - r[9]).abs() <= 1e-12 * parts.abs().max(1e-30), "{r:?}");
        assert!(r[2..9].iter().all(|x| *x >= -1e-12), "a negative dissipation rate: {r:?}");
        energy += r[9] * (r[1] - r[0]);
    }
    let (h, series) = read_csv(&out.join("decay.csv"));
    let k = h.iter().position(|c| c == "dissipated_j").unwrap();
    let books = series.last().unwrap()[k];
    assert!(books > 0.0 && (energy - books).abs() <= 1e-9 * books, "rates give {energy} J, the books {books} J");
    let total = |f: &str| read_csv(&out.join(f)).1.iter().map(|r| r[5]).sum::<f64>();
    let (a, b) = (total("dissipation_map.csv"), total("dissipation_map_container.csv"));
    assert!(a > 0.0 && (a - b).abs() <= 1e-9 * a, "track map {a} W, container map {b} W");
}

#[test]
fn decay_writes_vtk_snapshots_and_their_collection() {
    let (out, _) = decay_with_snapshots("snapshots", 0.1);
    // Pictures change nothing: the same run without them gives the same series, bit for bit.
    let plain = out.with_file_name("plain");
    let cfg = out.with_file_name("decay.toml");
    gsa(&["decay", "--config", cfg.to_str().unwrap(), "--out", plain.to_str().unwrap()], out.parent().unwrap());
    assert_eq!(
        std::fs::read(out.join("decay.csv")).unwrap(),
        std::fs::read(plain.join("decay.csv")).unwrap(),
        "a run with snapshots differs from one without"
    );
    // --snapshots needs a folder to write into.
    let d = out_dir("snapshots-no-out");
    let out = Command::new(env!("CARGO_BIN_EXE_gsa")).args(["decay", "--snapshots", "0.1"]).current_dir(&d).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--out"), "{}", String::from_utf8_lossy(&out.stderr));
}

/// The snapshots read back by meshio, a reader independent of gsa: counts, fields, times, and
/// a charge that moves (tests/python/snapshots_check.py).
#[test]
fn decay_snapshots_read_back_with_meshio_python() {
    let (out, n) = decay_with_snapshots("snapshots-meshio", 0.05);
    let said = crate::fmi::python(
        "snapshots_check.py",
        &[out.to_str().unwrap(), "0.05", &n.to_string(), "1.6e-3", "2.0e-3"],
    );
    assert!(said.contains("the charge moved between snapshots"), "{said}");
}

/// `gsa run` and `gsa drum` take `--snapshots` too (one clock through every drum speed);
/// a command that writes none says so instead of ignoring it.
#[test]
fn run_and_drum_write_snapshots_and_rolldown_refuses_them() {
    let d = out_dir("snapshots-jobs");
    let small = SMALL;
    let cases = [
        (
            "drum",
            format!("{small}[drum]\nspeeds_rad_s = [5.0, 10.0]\nramp_s = 0.02\nsettle_s = 0.05\nmeasure_s = 0.05\n"),
            // 2 speeds x 0.12 s every 0.04 s, and the start.
            7,
        ),
        (
            "run",
            format!(
                "{small}[absorber.track]\nkind = \"circular\"\nradius_m = 0.45\n\
                 [structure]\nkind = \"sdof\"\nmass_kg = 5.0\nstiffness_n_m = 70.0\ndamping_ratio = 0.01\n\
                 [run]\nground = {{ kind = \"harmonic\", amplitude_m_s2 = 0.2, frequency_hz = 0.6 }}\nduration_s = 0.2\n"
            ),
            6,
        ),
    ];
    for (cmd, toml, frames) in cases {
        let cfg = d.join(format!("{cmd}.toml"));
        std::fs::write(&cfg, toml).unwrap();
        let out = d.join(format!("{cmd}-out"));
        gsa(&[cmd, "--config", cfg.to_str().unwrap(), "--out", out.to_str().unwrap(), "--snapshots", "0.04"], &d);
        let pvd = std::fs::read_to_string(out.join("snapshots.pvd")).unwrap();
        let n = pvd.lines().filter(|l| l.contains("part=\"0\"")).count();
        assert_eq!(n, frames, "gsa {cmd}: {pvd}");
        assert!(out.join("snapshots/grains_00000.vtu").exists() && out.join("snapshots/walls_00000.vtu").exists());
        if cmd == "drum" {
            // One map per drum speed, each with every bin; the first snapshot, the drum at
            // rest before the first speed is asked for, makes one of its own at 0 rad/s.
            let (h, rows) = read_csv(&out.join("dissipation_map_speeds.csv"));
            assert_eq!(h[..3], ["spin_rad_s", "x_m", "y_m"]);
            let speeds: Vec<f64> = rows.iter().map(|r| r[0]).collect();
            assert_eq!(speeds.len(), 3 * 24 * 24);
            for (k, w) in [0.0, 5.0, 10.0].into_iter().enumerate() {
                assert!(speeds[576 * k..576 * (k + 1)].iter().all(|x| *x == w), "map {k}");
            }
            for k in 0..3 {
                assert!(out.join(format!("dissipation_map_speed_{k:02}.png")).exists());
            }
        }
    }
    let out = Command::new(env!("CARGO_BIN_EXE_gsa"))
        .args(["rolldown", "--snapshots", "0.1", "--out"])
        .arg(d.join("rolldown-out"))
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("writes no snapshots"), "{}", String::from_utf8_lossy(&out.stderr));
}

/// `gsa bench --side-by-side` refuses what it cannot run before settling anything: no rounds,
/// a superquadric-only run beside it, a superquadric state file without it.
#[test]
fn bench_side_by_side_refuses_bad_requests_by_name() {
    let d = out_dir("bench-side-by-side");
    let refused = |args: &[&str], says: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_gsa")).args(args).current_dir(&d).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "gsa {args:?} ran");
        assert!(err.contains(says), "gsa {args:?}: {err}");
    };
    refused(&["bench", "--side-by-side", "0"], "bench.side_by_side_rounds");
    refused(&["bench", "--side-by-side", "3", "--threads", "0"], "bench.threads");
    refused(&["bench", "--side-by-side", "3", "--particle-steps", "nan"], "bench.particle_steps");
    refused(&["bench", "--side-by-side", "3", "--superquadric"], "cannot be used with");
    refused(&["bench", "--superquadric-state", "x.state"], "--side-by-side");
    // Nothing was written: the refusals came before any slice was settled.
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
}
