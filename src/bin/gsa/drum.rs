//! `gsa drum`: the container spun at a list of speeds, or climbing until the charge
//! centrifuges (`[drum.climb]`); writes `drum.csv` and summary.json under --out.

use super::*;

/// Runs the job and prints its summary.
pub fn main(c: &Common) -> Result<()> {
    let mut j: jobs::DrumJob = load(&c)?;
    set_threads(&c, &mut j.absorber);
    let mut snaps = snapshot_writer(c, "drum")?;
    let rows = |v: &Vec<gsa::absorber::Output>| v.iter().map(jobs::absorber_row).collect();
    let done = job(
        &c,
        "drum",
        &jobs::ABSORBER_COLUMNS,
        |p| jobs::drum_seen(&j, p, snaps.as_mut()),
        rows,
        |s| {
            stats_line(&s.stats);
            println!(
                "{:>10} {:>14} {:>8} {:>8} {:>8} {:>6} {:>9} {:>13}",
                "omega", "dissipation_W", "shear", "wall", "neighb", "centr", "angle_deg", "regime"
            );
            for p in &s.speeds {
                println!(
                    "{:>10.2} {:>14.4e} {:>8.3} {:>8.3} {:>8.2} {:>6} {:>9.1} {:>13}",
                    p.omega_rad_s,
                    p.dissipation_w,
                    p.shear_fraction,
                    p.wall_contact_fraction,
                    p.mean_neighbours,
                    p.centrifuged,
                    p.bed_angle_deg,
                    p.regime
                );
            }
            if let Some(c) = &j.drum.climb {
                match s.centrifuge_speed_rad_s {
                    Some(w) => println!(
                        "centrifuged at {w:.2} rad/s (the first of {} windows of {} s in a row)",
                        c.hold_windows, c.window_s
                    ),
                    None => println!("not centrifuged by {} rad/s", c.max_rad_s),
                }
            }
        },
    );
    finish_snapshots(done, snaps)
}
