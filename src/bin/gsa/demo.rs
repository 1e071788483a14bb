//! `gsa demo`: the README's main command, the lab prototype's free decay with and without sand.

use super::*;

#[derive(Serialize)]
struct DemoSummary {
    empty: jobs::DecaySummary,
    sand: jobs::DecaySummary,
}

/// The lab prototype (docs/model.md section 10) on the 0.7 m track, released from 65 mm: the
/// empty container and 1 % fill. A 20 mm periodic slice stands in for the 200 mm container.
pub fn main(duration: f64, out: &Path, json: bool) -> Result<()> {
    let mut sand = jobs::DecayJob::default();
    sand.decay.duration_s = duration;
    sand.absorber.charge.fill_level = Some(0.01);
    sand.absorber.charge.slice_length_m = Some(0.02);
    let mut empty = sand.clone();
    empty.absorber.charge.fill_level = Some(0.0);
    let pb = bar("empty");
    let (se, te) =
        jobs::decay(&empty, &|f| pb.set_position((f * 1000.0) as u64)).map_err(|f| f.error)?;
    pb.finish_and_clear();
    let pb = bar("1 % sand");
    let (ss, ts) =
        jobs::decay(&sand, &|f| pb.set_position((f * 1000.0) as u64)).map_err(|f| f.error)?;
    pb.finish_and_clear();
    output::write_csv(
        &out.join("decay_empty.csv"),
        &jobs::CoupledSeries::header(),
        te.rows(),
    )?;
    output::write_csv(
        &out.join("decay_sand.csv"),
        &jobs::CoupledSeries::header(),
        ts.rows(),
    )?;
    let line = |label: &str, points: Vec<(f64, f64)>, colour| gsa::charts::Series {
        label: label.into(),
        points,
        colour,
        dashed: false,
        markers: false,
    };
    let chart = gsa::charts::Chart {
        stem: "decay".into(),
        title: "Lab prototype free decay, 0.7 m track, from 65 mm".into(),
        x_label: "time (s)".into(),
        y_label: "structure displacement (m)".into(),
        series: vec![
            line("empty container", te.displacement(), 0),
            line("1 % sand fill", ts.displacement(), 1),
        ],
        caption: String::new(),
    };
    gsa::charts::render(out, &chart)?;
    let plot = out.join("decay.svg");
    let sum = DemoSummary {
        empty: se,
        sand: ss,
    };
    write_json(out, "summary.json", &sum)?;
    emit(json, &sum, |s| {
        println!(
            "lab prototype: structure {:.3} Hz, container on the 0.7 m track {:.3} Hz",
            s.sand.structure_freq_hz,
            s.sand.absorber_freq_hz.unwrap_or(0.0)
        );
        for (name, d) in [("empty container", &s.empty), ("1 % sand fill", &s.sand)] {
            println!(
                "{name:>16}: mass ratio {:.4}, zeta (1 cycle) {}, zeta (3 cycles) {}",
                d.mass_ratio,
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
