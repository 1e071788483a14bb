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
            "in [1e-4, 100] m",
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
    // The thesis's centrifuging protocol, with spheres and with superquadric sand.
    for name in ["drum_centrifuge_climb.toml", "drum_sand_superquadric.toml"] {
        let d: gsa::jobs::DrumJob = parse_toml(&read(name)).unwrap();
        d.absorber.validate().unwrap();
        let c = d.drum.climb.expect("a climb");
        assert_eq!((c.start_rad_s, c.ramp_s, c.rate_rad_s2), (20.0, 2.0, 1.0), "{name}");
    }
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
    // The weighed 7 g charge: less than half of that.
    // The reconstructed rig: the strip as a tilting beam at 0.585 Hz with the empty absorber.
    let rig = parse_toml::<DecayJob>(&read("lab_cantilever_7g.toml")).unwrap();
    rig.absorber.validate().unwrap();
    let gsa::config::StructureConfig::Cantilever(b) = &rig.structure else {
        panic!("lab_cantilever_7g.toml is a cantilever")
    };
    assert!(b.tilt);
    // The empty 0.1 kg absorber on the tip: its inertia and its weight.
    let loaded = gsa::config::StructureConfig::Cantilever(gsa::config::CantileverConfig {
        carried_mass_kg: Some(0.1),
        ..b.clone()
    });
    let s = gsa::structure::Structure::carrying(&loaded, 0.1).unwrap();
    assert!((s.frequencies_hz()[0] - 0.585).abs() < 5e-4, "{}", s.frequencies_hz()[0]);
    for (name, cases) in [
        ("study_lab_tilt.toml", 18),
        ("study_lab_level.toml", 9),
        ("study_lab_tilt_80mm.toml", 18),
        ("study_lab_tilt_spheres.toml", 3),
        ("study_lab_tilt_superquadric.toml", 3),
    ] {
        let st: gsa::study::sweep::StudyConfig = parse_toml(&read(name)).unwrap();
        assert_eq!(st.cases().unwrap().len(), cases, "{name}");
    }
    let rep: gsa::jobs::ReposeJob = parse_toml(&read("repose_sand.toml")).unwrap();
    rep.absorber.validate().unwrap();
    assert_eq!(rep.absorber.material.rolling_friction, 0.1, "the calibration's own value");
    let weighed = parse_toml::<DecayJob>(&read("lab_prototype_weighed_1pct.toml")).unwrap();
    weighed.absorber.validate().unwrap();
    let grains = gsa::absorber::charge::grain_count(&weighed.absorber);
    assert!((2000..4000).contains(&grains), "{grains} grains in 7 g");
}

#[test]
fn each_setting_is_defined_once_and_the_config_the_fmu_and_the_errors_follow_it() {
    use gsa::config::settings::{self, ALL};
    use gsa::variables::absorber::MODEL;
    let d = gsa::config::AbsorberConfig::default();
    for s in ALL {
        // Defaults: the configuration's are the settings'.
        let expect = if s.key == "charge.fill_level" {
            None
        } else {
            s.default
        };
        assert_eq!(d.get(s.key), expect, "{}", s.key);
        // Ranges: just outside is refused with the key and the range, the bounds pass.
        for (x, ok) in [(s.min, true), (s.max, true), (s.max * 2.0 + 1.0, false)] {
            let mut c = d.clone();
            c.set(s.key, Some(x)).unwrap();
            let e = gsa::config::settings::by_key(s.key).unwrap().check(x);
            assert_eq!(e.is_ok(), ok, "{} = {x}", s.key);
            if !ok {
                let msg = c.validate().unwrap_err().to_string();
                assert!(
                    msg.contains(s.key) && msg.contains(&s.range_text()),
                    "{msg}"
                );
            }
        }
    }
    // NaN, which JSON cannot hold, is still refused as not finite, present or optional.
    let mut c = d.clone();
    c.material.k_n_n_m = f64::NAN;
    let m = c.validate().unwrap_err().to_string();
    assert!(
        m.contains("`material.k_n_n_m` = NaN: must be a finite"),
        "{m}"
    );
    let mut c = d.clone();
    c.charge.fill_level = Some(f64::NAN);
    assert!(
        c.validate()
            .unwrap_err()
            .to_string()
            .contains("`charge.fill_level` = NaN: must be a finite")
    );
    // The FMU parameters take start, range and unit from the setting they expose, and a value
    // set through the table arrives at the configuration key.
    let mut exposed = 0;
    for (i, v) in MODEL.variables.iter().enumerate() {
        let Some(s) = v.setting else { continue };
        exposed += 1;
        assert_eq!(v.max, Some(s.max), "{}", v.name);
        assert_eq!(v.unit.is_none(), s.integer, "{}", v.name);
        if s.default.is_some() {
            assert_eq!((v.start, v.min), (s.default, Some(s.min)), "{}", v.name);
        }
        let mut values = MODEL.start_values();
        let x = if s.integer {
            (s.min + 1.0).min(s.max)
        } else {
            0.5 * (s.min + s.max)
        };
        values[i] = x;
        assert_eq!(
            gsa::cosim::absorber_config(&values).get(s.key),
            Some(x),
            "{}",
            v.name
        );
    }
    assert_eq!(exposed, 38);
    // A setting the FMU does not carry, changed, is refused by key on the way to the FMU.
    let mut c = d.clone();
    c.set(settings::K_T_RATIO.key, Some(0.5)).unwrap();
    let e = gsa::cosim::absorber_parameters(&c).unwrap_err().to_string();
    assert!(
        e.contains("material.k_t_ratio") && e.contains("not a parameter"),
        "{e}"
    );
    // And an error of the configuration names the FMU parameter that caused it.
    let mut values = MODEL.start_values();
    values[MODEL.index("inner_radius")] = 0.05;
    let mut slave = gsa::cosim::Slave::new(&MODEL);
    for (k, x) in values.iter().enumerate() {
        let _ = slave.set(k, *x);
    }
    let e = slave.initialise(&mut |_| {}).err().unwrap().to_string();
    assert!(
        e.contains("parameter inner_radius (container.inner_radius_m)"),
        "{e}"
    );
}
