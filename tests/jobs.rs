//! The CLI's jobs end to end on small cases: summaries carry the figures they promise.
use crate::common::*;
use gsa::jobs;

#[test]
fn decay_summary_through_the_cli_has_every_figure() {
    let dir = std::env::temp_dir().join(format!("gsa-decay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("decay.toml");
    std::fs::write(
        &cfg,
        "[absorber.container]\nouter_radius_m = 0.011\ninner_radius_m = 0.010\nlength_m = 0.012\nmass_kg = 0.05\n\
         [absorber.charge]\ngrain_count = 120\ndiameter_min_m = 1.6e-3\ndiameter_max_m = 2.0e-3\n\
         [absorber.track]\nkind = \"circular\"\nradius_m = 0.45\n\
         [structure]\nkind = \"sdof\"\nmass_kg = 5.0\nstiffness_n_m = 70.0\ndamping_ratio = 0.001\n\
         [decay]\nduration_s = 6.0\ninitial_displacement_m = 0.03\n",
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gsa"))
        .args(["decay", "--json", "--out"])
        .arg(&dir)
        .arg("--config")
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "peaks_m",
        "zeta_log_decrement",
        "energy_per_cycle_j",
        "structure_freq_hz",
        "absorber_freq_hz",
        "particles",
        "dem_dt_s",
        "steps",
        "wall_time_s",
        "particle_steps_per_s",
        "energy_balance_rel_error",
        "dissipated_j",
    ] {
        assert!(v.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(v["particles"], 120);
    let f = v["structure_freq_hz"].as_f64().unwrap();
    assert!(rel(f, (70.0f64 / 5.0).sqrt() / (2.0 * std::f64::consts::PI)) < 1e-12);
    assert!(v["energy_balance_rel_error"].as_f64().unwrap() < 0.01);
    let peaks = v["peaks_m"].as_array().unwrap();
    assert!(peaks.len() >= 3);
    // The sand damps: successive peaks fall and the energy lost per cycle is positive.
    assert!(peaks[2].as_f64().unwrap() < peaks[0].as_f64().unwrap());
    assert!(v["dissipated_j"]["total_j"].as_f64().unwrap() > 0.0);
    let csv = std::fs::read_to_string(dir.join("decay.csv")).unwrap();
    assert!(csv.starts_with("t_s,floor_displacement_m"));
    assert!(csv.lines().count() > 5000);
}

#[test]
fn drum_centrifuges_at_high_speed_and_shears_at_low_speed() {
    // Smooth spheres, whose dissipation is shear and impact alone (with the sand default's
    // rolling resistance a third of it is rolling: see the calibration in docs/model.md).
    let mut a = small_drum(250, 0.0);
    a.material.rolling_friction = 0.0;
    a.material.rolling_damping = 0.0;
    let mut job = jobs::DrumJob {
        absorber: a,
        ..Default::default()
    };
    job.drum.speeds_rad_s = vec![6.0, 90.0];
    job.drum.ramp_s = 0.05;
    job.drum.settle_s = 0.15;
    job.drum.measure_s = 0.1;
    let (s, series) = jobs::drum(&job, &|_| {}).unwrap();
    assert_eq!(series.len(), 2 * 300);
    let (slow, fast) = (&s.speeds[0], &s.speeds[1]);
    eprintln!("{s:#?}");
    assert!(!slow.centrifuged && fast.centrifuged, "{slow:?} {fast:?}");
    assert!(fast.wall_contact_fraction > slow.wall_contact_fraction);
    assert!(slow.dissipation_w > 0.0);
    assert!(
        slow.shear_fraction > 0.5,
        "shear share {}",
        slow.shear_fraction
    );
    assert!(s.stats.energy_balance_rel_error < 0.01);
}

/// The small drum's spheres without rolling resistance at friction `mu` (grains and wall),
/// climbing fast: from rest to 10 rad/s over 0.1 s, then 100 rad/s^2 to 150 rad/s, in windows
/// of 50 ms (1 ms samples), stopping after two centrifuged in a row.
fn climb_job(mu: f64) -> jobs::DrumJob {
    let mut a = small_drum(250, 0.0);
    a.material.friction = mu;
    a.material.wall_friction = mu;
    a.material.rolling_friction = 0.0;
    a.material.rolling_damping = 0.0;
    let mut job = jobs::DrumJob {
        absorber: a,
        ..Default::default()
    };
    job.drum.climb = Some(jobs::DrumClimb {
        start_rad_s: 10.0,
        ramp_s: 0.1,
        rate_rad_s2: 100.0,
        max_rad_s: 150.0,
        window_s: 0.05,
        hold_windows: 2,
    });
    job
}

/// The thesis's climbing protocol (`[drum.climb]`) on the small drum: the drive follows the
/// protocol (each window's speed is the protocol's mean over its sample ends), a rough charge
/// (mu 0.9) is carried into a ring on the wall at a speed where a smooth one (mu 0.2) still
/// cascades, and the run stops there with its books closed.
#[test]
fn a_climbing_drum_centrifuges_a_rough_charge_where_a_smooth_one_still_cascades() {
    let (rough, series) = jobs::drum(&climb_job(0.9), &|_| {}).unwrap();
    // The protocol's speed at the end of sample k (1 ms each) and a window's mean of them.
    let speed = |t: f64| if t < 0.1 { 100.0 * t } else { (10.0 + 100.0 * (t - 0.1)).min(150.0) };
    for (w, p) in rough.speeds.iter().enumerate() {
        let mean = (1..=50).map(|k| speed((w * 50 + k) as f64 * 1e-3)).sum::<f64>() / 50.0;
        assert!((p.omega_rad_s - mean).abs() < 1e-6 * mean, "window {w}: {} against {mean}", p.omega_rad_s);
    }
    assert_eq!(series.len(), 50 * rough.speeds.len());
    let w_c = rough.centrifuge_speed_rad_s.expect("the rough charge centrifuges by 150 rad/s");
    eprintln!("mu 0.9 centrifuged at {w_c} rad/s: {:#?}", rough.speeds.last());
    // It stopped after the two windows in a row that centrifuged, the charge on the wall.
    let n = rough.speeds.len();
    assert!(rough.speeds[n - 2..].iter().all(|p| p.centrifuged && p.wall_contact_fraction > 0.4));
    assert!(rough.speeds[..n - 2].iter().all(|p| !p.centrifuged || p.froude >= 1.0));
    assert!(rough.stats.energy_balance_rel_error < 1e-2);
    let (smooth, _) = jobs::drum(&climb_job(0.2), &|_| {}).unwrap();
    let at = smooth.speeds.iter().find(|p| p.omega_rad_s >= w_c).expect("the smooth charge climbs past it");
    assert!(!at.centrifuged && at.charge_spin_ratio < 0.8, "mu 0.2 at {w_c} rad/s: {at:?}");
    assert!(smooth.centrifuge_speed_rad_s.is_none_or(|w| w > w_c + 10.0), "{:?}", smooth.centrifuge_speed_rad_s);
}

/// A climb stopped after its third window (the checkpoint's taker fails, as a killed process
/// would stop) goes on from that window's checkpoint, read back from its bytes on two
/// threads, to the uninterrupted run's windows, series and centrifuging speed bit for bit;
/// another job's checkpoint and a cut-short one are refused.
#[test]
fn a_climb_stopped_after_a_window_goes_on_from_its_checkpoint_to_the_same_result() {
    let job = climb_job(0.9);
    let (whole, series) = jobs::drum(&job, &|_| {}).unwrap();
    let mut kept = Vec::new();
    let mut save = |c: &jobs::ClimbCheckpoint| -> gsa::error::Result<()> {
        kept = c.to_bytes();
        if c.time_s(&job) >= 0.15 - 1e-9 {
            return Err(gsa::error::Error::Io {
                path: "stopped".into(),
                source: std::io::Error::other("stopped after the third window"),
            });
        }
        Ok(())
    };
    let stopped = jobs::drum_climb_resumable(&job, &|_| {}, None, None, Some(&mut save)).unwrap_err();
    assert_eq!(stopped.partial.len(), 150);
    assert_eq!(stopped.partial[..], series[..150]);
    let mut on_two = job.clone();
    on_two.absorber.solver.threads = 2;
    let cp = jobs::ClimbCheckpoint::from_bytes(&kept).unwrap();
    // Cut short, as a checkpoint of another build's records reads: refused, saying why.
    let e = jobs::ClimbCheckpoint::from_bytes(&kept[..kept.len() / 2]).unwrap_err().to_string();
    assert!(e.contains("drum checkpoint") && e.contains("build that wrote it"), "{e}");
    let (after, rest) = jobs::drum_climb_resumable(&on_two, &|_| {}, None, Some(cp.clone()), None).unwrap();
    assert_eq!(rest, series);
    assert_eq!(after.centrifuge_speed_rad_s, whole.centrifuge_speed_rad_s);
    assert_eq!(after.speeds.len(), whole.speeds.len());
    assert_eq!(after.speeds, whole.speeds);
    assert_eq!(after.stats.steps, whole.stats.steps);
    // The settle's figures are the first process's (its wall time is another run's here).
    let (a, w) = (after.stats.settle, whole.stats.settle);
    assert_eq!((a.steps, a.time_s, a.rms_speed_m_s), (w.steps, w.time_s, w.rms_speed_m_s));
    let other = climb_job(0.5);
    let e = jobs::drum_climb_resumable(&other, &|_| {}, None, Some(cp), None).unwrap_err().error.to_string();
    assert!(e.contains("drum checkpoint"), "{e}");
}

/// A climb's settings are checked against their ranges, each error naming its field.
#[test]
fn a_drum_climb_with_settings_out_of_range_is_refused_naming_the_field() {
    for (field, climb) in [
        ("drum.climb.max_rad_s", jobs::DrumClimb { max_rad_s: 10.0, ..Default::default() }),
        ("drum.climb.rate_rad_s2", jobs::DrumClimb { rate_rad_s2: f64::NAN, ..Default::default() }),
        ("drum.climb.window_s", jobs::DrumClimb { window_s: 1e-4, ..Default::default() }),
        ("drum.climb.hold_windows", jobs::DrumClimb { hold_windows: 0, ..Default::default() }),
    ] {
        let mut job = jobs::DrumJob {
            absorber: small_drum(20, 0.0),
            ..Default::default()
        };
        job.drum.climb = Some(climb);
        let e = jobs::drum(&job, &|_| {}).unwrap_err().error.to_string();
        assert!(e.contains(field), "{field}: {e}");
    }
}

#[test]
fn rolldown_stops_on_the_floor() {
    let mut job = jobs::RolldownJob::default();
    let mut a = small_drum(200, 0.0);
    a.motion = gsa::config::MotionConfig::Rolling;
    a.container.mass_kg = 0.01;
    a.track = gsa::config::TrackConfig::Incline {
        angle_deg: 35.0,
        height_m: 0.03,
        blend_radius_m: 0.05,
        rolling_loss_n_s_m: 0.0,
    };
    job.absorber = a;
    job.rolldown.max_time_s = 8.0;
    job.rolldown.stop_speed_m_s = 5e-3;
    let (s, _) = jobs::rolldown(&job, &|_| {}).unwrap();
    eprintln!("{s:?}");
    let d = s
        .stopping_distance_m
        .expect("the charge stops the container");
    assert!(d > 0.0 && s.stop_time_s.unwrap() > 0.0);
    assert!(s.floor_speed_m_s > 0.1);
    assert!(
        s.stats.energy_balance_rel_error < 0.01,
        "{}",
        s.stats.energy_balance_rel_error
    );
}

#[test]
fn a_run_stopped_by_a_fault_keeps_its_series() {
    let dir = std::env::temp_dir().join(format!("gsa-fault-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("run.toml");
    // Resonant shaking grows the floor acceleration past what the absorber accepts (1000 m/s^2).
    std::fs::write(
        &cfg,
        "[absorber.charge]\nfill_level = 0.0\n\
         [structure]\nkind = \"sdof\"\nmass_kg = 10.0\nstiffness_n_m = 394.78\ndamping_ratio = 0.0\n\
         [run]\nground = { kind = \"harmonic\", amplitude_m_s2 = 900.0, frequency_hz = 1.0 }\nduration_s = 20.0\n",
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_gsa"))
        .args(["run", "--out"])
        .arg(&dir)
        .arg("--config")
        .arg(&cfg)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("a_x") && err.contains("1000"), "{err}");
    let partial =
        std::fs::read_to_string(dir.join("run.partial.csv")).expect("partial series written");
    let rows = partial.lines().count();
    assert!(rows > 10 && rows < 20_000, "{rows} rows");
}

/// The drum's dynamic angle of repose: rolling resistance, standing in for grain shape, makes
/// the bed stand steeper; the regime at a slow speed is a rolling (or cascading) bed.
#[test]
fn repose_angle_rises_with_rolling_resistance_and_the_slow_drum_rolls() {
    let angle = |mu_r: f64| {
        let mut a = small_drum(250, 0.0);
        a.material.rolling_friction = mu_r;
        a.material.rolling_damping = 0.3;
        a.solver.settle_max_s = 0.3;
        let s = crate::common::slow_drum_repose(a, 1.0, 1.0);
        eprintln!(
            "mu_r {mu_r}: angle {:.1} deg, {} (Froude {:.3}, spin ratio {:.3}), balance {:.1e}",
            s.angle_of_repose_deg,
            s.drum.regime,
            s.drum.froude,
            s.drum.charge_spin_ratio,
            s.stats.energy_balance_rel_error
        );
        assert!(
            matches!(s.drum.regime, jobs::Regime::Rolling | jobs::Regime::Cascading),
            "{}",
            s.drum.regime
        );
        assert!(s.stats.energy_balance_rel_error < 0.02);
        s.angle_of_repose_deg
    };
    let (smooth, shaped) = (angle(0.0), angle(0.4));
    assert!((5.0..60.0).contains(&smooth), "spheres: {smooth} deg");
    assert!(shaped > smooth + 3.0, "mu_r 0.4: {shaped} deg against {smooth} deg for spheres");
    // Out of its range, the slow speed is refused by name.
    let bad = gsa::jobs::ReposeJob {
        repose: gsa::jobs::ReposeSettings {
            froude: 0.5,
            ..Default::default()
        },
        ..Default::default()
    };
    let e = gsa::jobs::repose(&bad, &|_| {}).unwrap_err().error.to_string();
    assert!(e.contains("repose.froude"), "{e}");
}
