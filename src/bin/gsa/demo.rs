//! `gsa demo`: the README's main command, the lab prototype's free decay with and without sand.

use super::*;

#[derive(Serialize)]
struct DemoSummary {
    /// The reconstructed rig: the strip as a beam whose tip tilts, empty container.
    empty: jobs::DecaySummary,
    /// The same with the weighed 7 g charge.
    sand: jobs::DecaySummary,
    /// The SDOF strip (a level floor) with the same charge, the simpler case beside it.
    sand_sdof: jobs::DecaySummary,
    /// Tip mass of the reconstructed strip (kg).
    tip_mass_kg: f64,
}

/// The lab prototype reconstructed (docs/model.md section 10): the 780 mm strip as a tilting
/// beam, the 100 g container on the 0.7 m track, released from 65 mm, empty and with the
/// weighed 7 g charge ("1 %"); and the SDOF strip with the same charge beside it. A 20 mm
/// periodic slice stands in for the 200 mm container.
pub fn main(duration: f64, out: &Path, json: bool) -> Result<()> {
    let x0 = 0.065;
    let mut sand = jobs::lab_rig(0.7, jobs::LAB_CHARGE_PER_PERCENT_KG, true, x0)?;
    sand.decay.duration_s = duration;
    let mut empty = jobs::lab_rig(0.7, 0.0, true, x0)?;
    empty.decay.duration_s = duration;
    let mut sdof = jobs::lab_sdof(0.7, jobs::LAB_CHARGE_PER_PERCENT_KG, x0)?;
    sdof.decay.duration_s = duration;
    let tip_mass_kg = match &sand.structure {
        gsa::config::StructureConfig::Cantilever(b) => b.tip_mass_kg,
        _ => 0.0,
    };
    let mut runs = Vec::new();
    for (label, job) in [("empty", &empty), ("7 g sand", &sand), ("7 g sand, SDOF", &sdof)] {
        let pb = bar(label);
        let r = jobs::decay(job, &|f| pb.set_position((f * 1000.0) as u64)).map_err(|f| f.error)?;
        pb.finish_and_clear();
        runs.push(r);
    }
    let [(se, te), (ss, ts), (sd, td)]: [_; 3] = runs.try_into().expect("three runs");
    for (file, series) in [
        ("decay_empty.csv", &te),
        ("decay_sand.csv", &ts),
        ("decay_sand_sdof.csv", &td),
    ] {
        output::write_csv(&out.join(file), &jobs::CoupledSeries::header(), series.rows())?;
    }
    let line = |label: &str, points: Vec<(f64, f64)>, colour, dashed| gsa::charts::Series {
        label: label.into(),
        points,
        colour,
        dashed,
        markers: false,
    };
    let chart = gsa::charts::Chart {
        stem: "decay".into(),
        title: "Lab prototype free decay, 0.7 m track, from 65 mm".into(),
        x_label: "time (s)".into(),
        y_label: "strip tip displacement (m)".into(),
        series: vec![
            line("empty container, tilting strip", te.displacement(), 0, false),
            line("7 g sand, tilting strip", ts.displacement(), 1, false),
            line("7 g sand, SDOF strip (level floor)", td.displacement(), 2, true),
        ],
        caption: String::new(),
    };
    gsa::charts::render(out, &chart)?;
    let plot = out.join("decay.svg");
    let sum = DemoSummary {
        empty: se,
        sand: ss,
        sand_sdof: sd,
        tip_mass_kg,
    };
    write_json(out, "summary.json", &sum)?;
    emit(json, &sum, |s| {
        println!(
            "lab prototype: 780 mm strip as a tilting beam, tip mass {:.3} kg ({:.3} Hz bare), container on the 0.7 m track {:.3} Hz",
            s.tip_mass_kg,
            s.sand.structure_freq_hz,
            s.sand.absorber_freq_hz.unwrap_or(0.0)
        );
        for (name, d) in [
            ("empty container", &s.empty),
            ("7 g sand", &s.sand),
            ("7 g sand, SDOF", &s.sand_sdof),
        ] {
            // The lab's figure first: from the release over 1, 2, 3 cycles, as the README and
            // the studies quote it; then the successive windows from the first peak.
            let from_release = d
                .first_cycles
                .release_side
                .map(|z| z.map_or("-".to_string(), |z| format!("{z:.3}")))
                .join(" / ");
            println!(
                "{name:>16}: mass ratio {:.4}, zeta from the release over 1 / 2 / 3 cycles {from_release}",
                d.mass_ratio,
            );
            println!(
                "{:>16}  successive windows from the first peak: 1 cycle {}, 3 cycles {}",
                "",
                fmt_zeta(&d.zeta_log_decrement.cycles_1),
                fmt_zeta(&d.zeta_log_decrement.cycles_3)
            );
        }
        println!(
            "sand: {} grains (20 mm slice), dt {:.2e} s, {:.2e} particle-steps/s, energy balance error {:.2e}",
            s.sand.stats.particles,
            s.sand.stats.dem_dt_s,
            s.sand.stats.particle_steps_per_s,
            s.sand.stats.energy_balance_rel_error
        );
        println!("plot: {} (and decay.png)", plot.display());
    })
}
