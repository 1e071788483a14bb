//! Bad configuration: an error naming the field and the allowed range, never a panic.
use gsa::jobs::{DecayJob, parse_toml};

fn error_of(toml_text: &str) -> String {
    match parse_toml::<DecayJob>(toml_text) {
        Err(e) => e,
        Ok(job) => {
            let r = job
                .absorber
                .validate()
                .and_then(|_| job.structure.validate());
            r.expect_err("configuration should be refused").to_string()
        }
    }
}

#[test]
fn bad_values_name_the_field_and_the_range() {
    for (text, field, range) in [
        (
            "[absorber.container]\nouter_radius_m = -0.04\n",
            "container.outer_radius_m",
            "> 0",
        ),
        (
            "[absorber.charge]\nfill_level = 1.5\n",
            "charge.fill_level",
            "[0, 1]",
        ),
        (
            "[absorber.charge]\ndiameter_max_m = 0.05\n",
            "charge.diameter_max_m",
            "larger than the gap",
        ),
        (
            "[absorber.material]\nk_n_n_m = nan\n",
            "material.k_n_n_m",
            "finite",
        ),
        (
            "[absorber.container]\ninner_radius_m = 0.05\n",
            "container.inner_radius_m",
            "outer_radius_m",
        ),
        (
            "[absorber.track]\nkind = \"circular\"\nradius_m = 0.03\n",
            "track.radius_m",
            "outer_radius_m",
        ),
        (
            "[structure]\nkind = \"sdof\"\nmass_kg = 10.0\nstiffness_n_m = 100.0\ndamping_ratio = 2.0\n",
            "structure.damping_ratio",
            "[0, 0.99]",
        ),
        (
            "[absorber.charge]\nslice_length_m = 0.001\n",
            "charge.slice_length_m",
            "cut-off",
        ),
    ] {
        let e = error_of(text);
        assert!(e.contains(field) && e.contains(range), "`{text}` gave: {e}");
    }
}

#[test]
fn unknown_keys_are_refused_by_name() {
    for (text, key) in [
        ("[absorber.container]\ncolour = 1\n", "colour"),
        ("[decay]\nduration = 3.0\n", "duration"),
        ("[absorbr]\n", "absorbr"),
    ] {
        let e = error_of(text);
        assert!(
            e.contains(key) && e.contains("unknown"),
            "`{text}` gave: {e}"
        );
    }
}

#[test]
fn the_cli_exits_non_zero_with_the_reason() {
    let dir = std::env::temp_dir().join(format!("gsa-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[absorber.charge]\nfill_level = 1.5\n").unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gsa"))
        .args(["decay", "--config"])
        .arg(&bad)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("charge.fill_level") && err.contains("[0, 1]"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let missing = std::process::Command::new(env!("CARGO_BIN_EXE_gsa"))
        .args(["drum", "--config", "/nonexistent.toml"])
        .output()
        .unwrap();
    assert!(!missing.status.success());
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/nonexistent.toml"));
}

#[test]
fn shipped_example_configurations_parse_and_validate() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples");
    let read = |name: &str| std::fs::read_to_string(format!("{dir}/{name}")).unwrap();
    let d: gsa::jobs::DrumJob = parse_toml(&read("drum_slice_20pct.toml")).unwrap();
    d.absorber.validate().unwrap();
    for name in ["lab_prototype_1pct.toml", "lab_prototype_empty.toml"] {
        let j: DecayJob = parse_toml(&read(name)).unwrap();
        j.absorber.validate().unwrap();
        j.structure.validate().unwrap();
    }
    let r: gsa::jobs::RolldownJob = parse_toml(&read("rolldown_35deg.toml")).unwrap();
    r.absorber.validate().unwrap();
    let run: gsa::jobs::RunJob = parse_toml(&read("el_centro_5storey.toml")).unwrap();
    run.absorber.validate().unwrap();
    run.structure.validate().unwrap();
    // The lab prototype: about 7 g of sand... by the bulk-density definition, 15 g per 1 %.
    let charge = gsa::absorber::charge::grain_count(
        &parse_toml::<DecayJob>(&read("lab_prototype_1pct.toml"))
            .unwrap()
            .absorber,
    );
    assert!((5000..8000).contains(&charge), "{charge} grains");
}
