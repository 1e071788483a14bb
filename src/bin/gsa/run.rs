//! `gsa run`: a structure with the absorber under ground motion; writes `run.csv` and summary.json under --out.

use super::*;

/// Runs the job and prints its summary.
pub fn main(c: &Common) -> Result<()> {
    let path = c
        .config
        .as_ref()
        .context("gsa run needs --config FILE with a [run] section (ground motion)")?;
    let mut j: jobs::RunJob = jobs::read_toml(&path.display().to_string())?;
    set_threads(&c, &mut j.absorber);
    let mut snaps = snapshot_writer(c, "run")?;
    let done = job(
        &c,
        "run",
        &jobs::CoupledSeries::header(),
        |p| jobs::run_seen(&j, p, snaps.as_mut()),
        |r| r.rows().collect(),
        |s| {
            println!(
                "peak displacement {:.4} m (bare {:.4} m): reduction {:.1} %",
                s.with_absorber.peak_displacement_m,
                s.bare.peak_displacement_m,
                100.0 * s.peak_displacement_reduction
            );
            println!(
                "RMS displacement {:.4} m (bare {:.4} m): reduction {:.1} %",
                s.with_absorber.rms_displacement_m,
                s.bare.rms_displacement_m,
                100.0 * s.rms_displacement_reduction
            );
            stats_line(&s.stats);
        },
    );
    finish_snapshots(done, snaps)
}
