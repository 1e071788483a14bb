//! `gsa rolldown`: roll-down from an incline onto a flat floor; writes `rolldown.csv` and summary.json under --out.

use super::*;

/// Runs the job and prints its summary.
pub fn main(c: &Common) -> Result<()> {
    snapshot_writer(c, "rolldown")?; // refuses --snapshots: this job writes none
    let mut j: jobs::RolldownJob = load(&c)?;
    set_threads(&c, &mut j.absorber);
    let rows = |v: &Vec<gsa::absorber::Output>| v.iter().map(jobs::absorber_row).collect();
    job(
        &c,
        "rolldown",
        &jobs::ABSORBER_COLUMNS,
        |p| jobs::rolldown(&j, p),
        rows,
        |s| {
            println!(
                "stopping distance {:?} m, stop time {:?} s, speed on the floor {:.3} m/s",
                s.stopping_distance_m, s.stop_time_s, s.floor_speed_m_s
            );
            stats_line(&s.stats);
        },
    )
}
