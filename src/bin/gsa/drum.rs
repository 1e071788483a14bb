//! `gsa drum`: the container spun at a list of speeds, or climbing until the charge
//! centrifuges (`[drum.climb]`); writes `drum.csv` and summary.json under --out.

use super::*;

/// Runs the job and prints its summary.
pub fn main(c: &Common) -> Result<()> {
    let mut j: jobs::DrumJob = load(&c)?;
    set_threads(&c, &mut j.absorber);
    let mut snaps = snapshot_writer(c, "drum")?;
    // A climb with --out keeps a checkpoint there after every window, and a rerun of the same
    // job goes on from it: a run of hours stopped by a fault or a signal loses one window.
    let point = c.out.as_ref().filter(|_| j.drum.climb.is_some()).map(|d| d.join("drum.checkpoint"));
    let resume = match point.as_ref().filter(|p| p.exists()) {
        None => None,
        Some(p) => {
            if snaps.is_some() {
                anyhow::bail!(
                    "{} holds a climb to go on from, which --snapshots cannot join: remove it to start afresh, or go on without --snapshots",
                    p.display()
                );
            }
            let bytes = std::fs::read(p).with_context(|| format!("reading {}", p.display()))?;
            let cp = jobs::ClimbCheckpoint::from_bytes(&bytes).with_context(|| format!("reading {}", p.display()))?;
            eprintln!("going on from {} at {:.2} s of the climb; its windows so far:", p.display(), cp.time_s(&j));
            cp.windows().iter().for_each(window_line);
            Some(cp)
        }
    };
    // Written aside and moved over the last one: a kill mid-write leaves the last whole.
    // Each window is said as it ends, so a run of hours in a log shows how far it has come.
    let mut save = |cp: &jobs::ClimbCheckpoint| {
        cp.windows().last().into_iter().for_each(window_line);
        match &point {
            Some(p) => output::write_aside(p, &cp.to_bytes()),
            None => Ok(()),
        }
    };
    let rows = |v: &Vec<gsa::absorber::Output>| v.iter().map(jobs::absorber_row).collect();
    let done = job(
        &c,
        "drum",
        &jobs::ABSORBER_COLUMNS,
        |p| {
            let save: Option<&mut dyn FnMut(&jobs::ClimbCheckpoint) -> gsa::error::Result<()>> =
                if point.is_some() { Some(&mut save) } else { None };
            jobs::drum_climb_resumable(&j, p, snaps.as_mut(), resume, save)
        },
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
    // Done: the results are written, and the checkpoint has nothing more to give.
    if let (Ok(()), Some(p)) = (&done, &point) {
        let _ = std::fs::remove_file(p);
    }
    finish_snapshots(done, snaps)
}

/// One window of a climb on stderr: its speed (rad/s), spin ratio, share of the grains on
/// the wall and whether the charge turned with the drum.
fn window_line(p: &jobs::DrumPoint) {
    eprintln!(
        "  window at {:.2} rad/s: spin ratio {:.3}, {:.1} % of the grains on the wall, {}",
        p.omega_rad_s,
        p.charge_spin_ratio,
        100.0 * p.wall_contact_fraction,
        if p.centrifuged { "centrifuged" } else { "not centrifuged" }
    );
}
