//! `gsa repose`: the charge's dynamic angle of repose in the drum at a slow rolling speed;
//! writes `repose.csv` and summary.json under --out.

use super::*;

/// Runs the job and prints its summary.
pub fn main(c: &Common) -> Result<()> {
    snapshot_writer(c, "repose")?; // refuses --snapshots: this job writes none
    let mut j: jobs::ReposeJob = load(&c)?;
    set_threads(&c, &mut j.absorber);
    let rows = |v: &Vec<gsa::absorber::Output>| v.iter().map(jobs::absorber_row).collect();
    job(
        &c,
        "repose",
        &jobs::ABSORBER_COLUMNS,
        |p| jobs::repose(&j, p),
        rows,
        |s| {
            stats_line(&s.stats);
            println!(
                "dynamic angle of repose {:.1} deg (drum at {:.2} rad/s, Froude {:.4}, {}; mu {}, mu_r {})",
                s.angle_of_repose_deg,
                s.drum.omega_rad_s,
                s.drum.froude,
                s.drum.regime,
                j.absorber.material.friction,
                j.absorber.material.rolling_friction
            );
        },
    )
}
