//! `gsa decay`: free decay of a structure carrying the absorber; writes `decay.csv` and summary.json under --out.

use super::*;

/// Runs the job and prints its summary.
pub fn main(c: &Common) -> Result<()> {
    let mut j: jobs::DecayJob = load(&c)?;
    set_threads(&c, &mut j.absorber);
    let mut snaps = snapshot_writer(c, "decay")?;
    let done = job(
        &c,
        "decay",
        &jobs::CoupledSeries::header(),
        |p| jobs::decay_seen(&j, p, snaps.as_mut()),
        |r| r.rows().collect(),
        |s| {
            println!(
                "structure {:.4} Hz, container on track {:?} Hz, mass ratio {:.4}",
                s.structure_freq_hz, s.absorber_freq_hz, s.mass_ratio
            );
            let peaks: Vec<String> = s
                .peaks_m
                .iter()
                .take(8)
                .map(|x| format!("{x:.4}"))
                .collect();
            println!("peaks (m): {}", peaks.join(" "));
            println!("zeta 1 cycle: {}", fmt_zeta(&s.zeta_log_decrement.cycles_1));
            println!(
                "zeta 3 cycles: {}",
                fmt_zeta(&s.zeta_log_decrement.cycles_3)
            );
            let w = |v: &[Option<f64>; 3]| {
                v.map(|z| z.map_or("-".to_string(), |z| format!("{z:.4}"))).join(" ")
            };
            println!(
                "zeta over the first 1 2 3 cycles from the release: {} (release side), {} (other side)",
                w(&s.first_cycles.release_side),
                w(&s.first_cycles.other_side)
            );
            stats_line(&s.stats);
        },
    );
    finish_snapshots(done, snaps)
}
