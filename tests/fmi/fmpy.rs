//! fmpy, the reference Python importer: validation, simulation from an input file, a Python
//! master loop against `gsa cosim`, and the shipped SSP file.

use super::{fmu, fmus, python, venv};
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("fmpy")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn fmpy(args: &[&str]) -> String {
    let out = Command::new(venv().join("bin/fmpy"))
        .args(args)
        .output()
        .expect("running fmpy");
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "fmpy {args:?} failed:\n{text}");
    text
}

fn read_csv(p: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(p).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(|s| s.trim_matches('"').to_string())
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|x| x.trim().parse::<f64>().unwrap())
                .collect()
        })
        .collect();
    (header, rows)
}

/// `fmpy simulate` of one FMU from an input file; returns the output CSV.
fn simulate(name: &str, input: &Path, out: &Path, extra: &[&str]) -> (Vec<String>, Vec<Vec<f64>>) {
    let fmu = fmu(name);
    let mut args = vec![
        "simulate",
        fmu.to_str().unwrap(),
        "--input-file",
        input.to_str().unwrap(),
        "--output-file",
        out.to_str().unwrap(),
        "--stop-time",
        "0.2",
        "--step-size",
        "0.001",
    ];
    args.extend(extra);
    fmpy(&args);
    read_csv(out)
}

#[test]
fn fmpy_validates_both_fmus_and_simulates_them_from_input_files() {
    for name in ["GranularAbsorber", "ShearBuilding"] {
        let text = fmpy(&["validate", fmu(name).to_str().unwrap()]);
        assert!(text.contains("No problems found"), "{name}: {text}");
    }
    let dir = tmp("simulate");
    // The absorber under a_x = 0.5 sin(2 pi 2 t), from an input file.
    let input = dir.join("a_x.csv");
    let mut s = String::from("\"time\",\"a_x\"\n");
    for k in 0..=40 {
        let t = k as f64 * 0.005;
        s.push_str(&format!(
            "{t},{}\n",
            0.5 * (2.0 * std::f64::consts::PI * 2.0 * t).sin()
        ));
    }
    std::fs::write(&input, s).unwrap();
    let extra = [
        "--start-values",
        "slice_length",
        "0.006",
        "--output-variables",
        "F_x",
        "F_y",
        "phi",
        "total_mass",
    ];
    let (h, rows) = simulate(
        "GranularAbsorber",
        &input,
        &dir.join("absorber.csv"),
        &extra,
    );
    let col = |n: &str| {
        h.iter()
            .position(|c| c == n)
            .unwrap_or_else(|| panic!("no column {n} in {h:?}"))
    };
    assert!(rows.len() >= 200, "{} rows", rows.len());
    let m_tot = rows[0][col("total_mass")];
    let fy_mean = rows.iter().map(|r| r[col("F_y")]).sum::<f64>() / rows.len() as f64;
    assert!(
        (fy_mean + m_tot * gsa::G).abs() < 0.02 * m_tot * gsa::G,
        "mean F_y {fy_mean} vs -m g"
    );
    let fx_peak = rows.iter().map(|r| r[col("F_x")].abs()).fold(0.0, f64::max);
    assert!(
        fx_peak > 0.2 * m_tot * 0.5 && fx_peak < 2.0 * m_tot * 0.5,
        "peak F_x {fx_peak}"
    );

    // The building under a_g from an input file sways.
    let input = dir.join("a_g.csv");
    std::fs::write(
        &input,
        std::fs::read_to_string(dir.join("a_x.csv"))
            .unwrap()
            .replace("\"a_x\"", "\"a_g\""),
    )
    .unwrap();
    let (h, rows) = simulate(
        "ShearBuilding",
        &input,
        &dir.join("building.csv"),
        &["--output-variables", "x_roof", "a_roof"],
    );
    let c = h.iter().position(|c| c == "x_roof").unwrap();
    let peak = rows.iter().map(|r| r[c].abs()).fold(0.0, f64::max);
    assert!(peak > 1e-5, "roof displacement {peak}");
}

#[test]
fn a_python_master_loop_reproduces_gsa_cosim() {
    let dir = tmp("master");
    let ground = dir.join("ground.csv");
    let mut s = String::from("time,acc (m/s^2)\n");
    for k in 0..=600 {
        let t = k as f64 * 5e-4;
        s.push_str(&format!(
            "{t},{}\n",
            1.5 * (2.0 * std::f64::consts::PI * 1.2 * t).sin()
        ));
    }
    std::fs::write(&ground, s).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_gsa"))
        .args(["cosim", "--absorber"])
        .arg(fmu("GranularAbsorber"))
        .arg("--structure")
        .arg(fmu("ShearBuilding"))
        .arg("--ground")
        .arg(&ground)
        .args([
            "--step",
            "1e-3",
            "--stop",
            "0.3",
            "--set",
            "slice_length=0.006",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "gsa cosim: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let py_csv = dir.join("python.csv");
    python(
        "master_loop.py",
        &[
            fmus().to_str().unwrap(),
            ground.to_str().unwrap(),
            "1e-3",
            "0.3",
            py_csv.to_str().unwrap(),
            "slice_length=0.006",
        ],
    );
    let (hg, g) = read_csv(&dir.join("cosim.csv"));
    let (hp, p) = read_csv(&py_csv);
    assert_eq!(g.len(), p.len() + 1, "gsa has the t = 0 point too");
    let mut worst = [0.0f64; 3];
    for (j, name) in ["x_floor (m)", "a_floor (m/s^2)", "F_x (N)"]
        .iter()
        .enumerate()
    {
        let (cg, cp) = (
            hg.iter().position(|c| c == name).unwrap(),
            hp.iter().position(|c| c == name).unwrap(),
        );
        let scale = g.iter().map(|r| r[cg].abs()).fold(0.0, f64::max);
        assert!(scale > 0.0, "{name} never moves");
        for (rg, rp) in g[1..].iter().zip(&p) {
            assert_eq!(rg[0].to_bits(), rp[0].to_bits(), "time columns differ");
            worst[j] = worst[j].max((rg[cg] - rp[cp]).abs() / scale);
        }
    }
    eprintln!("python master vs gsa cosim, worst difference over the peak: {worst:?}");
    // numpy.interp and gsa's record interpolation may round differently in the last place.
    assert!(worst.iter().all(|w| *w < 1e-9), "{worst:?}");
}

#[test]
fn fmpy_simulates_the_shipped_ssp() {
    let ssp = fmus().join("BuildingWithAbsorber.ssp");
    let text = python("ssp_check.py", &[ssp.to_str().unwrap(), "0.1", "0.001"]);
    let v: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
    assert_eq!(v["rows"], 100);
    let x = v["max_abs building.x_roof"].as_f64().unwrap();
    let f = v["max_abs absorber.F_x"].as_f64().unwrap();
    assert!(x > 1e-5 && x < 1e-2, "roof displacement {x}");
    assert!(f > 0.0 && f.is_finite(), "absorber force {f}");
}
