//! `gsa bench`: DEM throughput on the drum slice; prints figures, asserts nothing.

use super::*;

/// The slice, as each run's first line says it.
const SLICE: &str = "drum slice R 37.5 mm, 20 mm periodic, 20 % fill, d 1.0-1.4 mm, dt 5e-6 s, 20 rad/s";

/// Runs the benchmark cases and prints each as it finishes.
pub fn main(s: jobs::bench::BenchSettings, json: bool) -> Result<()> {
    eprintln!(
        "gsa bench: {SLICE}, {}; {} kernels",
        if s.superquadric { "superquadric sand grains" } else { "spheres" },
        gsa::dem::kernels()
    );
    let sum = jobs::bench::run(&s, &|c| {
        eprintln!(
            "{:>9} grains {:>2} threads: {:>10.3e} particle-steps/s (best fifth {:.3e}) {:>9.1} us/step {:>6.0} B/grain \
             | us/step: pairs {:.0}, gather {:.0}, drift {:.0}, rebuild {:.0} | {:.2} pairs, {:.2} contacts per grain",
            c.particles,
            c.threads,
            c.particle_steps_per_s,
            c.best_particle_steps_per_s,
            c.us_per_step,
            c.bytes_per_grain,
            c.stage_us.pairs,
            c.stage_us.gather,
            c.stage_us.drift,
            c.stage_us.rebuild,
            c.pairs_per_grain,
            c.contacts_per_grain,
        );
        let m = &c.midway;
        if m.pairs + m.separated + m.cleared + m.boxed > 0 {
            let per = 1.0 / (c.steps as f64 * c.particles as f64);
            eprintln!(
                "{:>9} superquadric narrow phase per grain-step: {:.2} pairs iterated ({:.2} Newton iterations each, {:.1e} restarts, {} not converged); near pairs kept apart: {:.2} by their clearance, {:.2} by their boxes, {:.2} by their last normal; listed pairs passed on their travel marks: {:.2}",
                "",
                m.pairs as f64 * per,
                m.iterations as f64 / m.pairs.max(1) as f64,
                m.restarts as f64 * per,
                m.unconverged,
                m.cleared as f64 * per,
                m.boxed as f64 * per,
                m.separated as f64 * per,
                m.passed as f64 * per,
            );
        }
    })?;
    emit(json, &sum, |s| {
        match (s.settle_wall_s, s.settle) {
            (Some(w), Some(r)) => println!(
                "base slice {} grains, settled in {w:.1} s wall: {} steps ({:.4} s simulated), RMS speed {:.2e} m/s, largest {:.2e} m/s, {}",
                s.base_particles,
                r.steps,
                r.time_s,
                r.rms_speed_m_s,
                r.max_speed_m_s,
                if r.settled { "criterion met" } else { "stopped at the longest settling" }
            ),
            _ => println!("base slice {} grains, read settled from the state file", s.base_particles),
        }
    })
}

/// `gsa bench --side-by-side ROUNDS`: spheres and superquadric sand in turn, each round's
/// figures and ratio as it ends, then the medians per thread count.
pub fn side_by_side(s: jobs::bench::BenchSettings, json: bool) -> Result<()> {
    eprintln!(
        "gsa bench --side-by-side {}: {SLICE}; spheres over {:.2e} particle-steps, superquadric sand over {:.2e}, \
         alternated; best fifths; {} kernels",
        s.side_by_side_rounds,
        s.particle_steps,
        s.particle_steps / 5.0,
        gsa::dem::kernels()
    );
    let sum = jobs::bench::side_by_side(&s, &|r| {
        eprintln!(
            "round {:>3}, {:>2} threads: spheres {:.3e} particle-steps/s ({:.0} us/step), superquadrics {:.3e} ({:.0} us/step): \
             spheres / superquadrics {:.2}",
            r.round,
            r.threads,
            r.spheres.best_particle_steps_per_s,
            r.spheres.us_per_step,
            r.superquadrics.best_particle_steps_per_s,
            r.superquadrics.us_per_step,
            r.ratio,
        );
    })?;
    emit(json, &sum, |s| {
        println!(
            "side by side: {} sphere grains, {} superquadric grains; particle-steps/s are best fifths",
            s.sphere_particles, s.superquadric_particles
        );
        for t in &s.stats {
            println!(
                "{:>2} threads, {} rounds: spheres / superquadrics median {:.2} (least {:.2}, most {:.2}), {} of {} rounds at 5 or less; \
                 medians {:.3e} and {:.3e} particle-steps/s; fastest over fastest {:.2}",
                t.threads,
                t.rounds,
                t.median_ratio,
                t.min_ratio,
                t.max_ratio,
                t.rounds_within_five,
                t.rounds,
                t.median_spheres,
                t.median_superquadrics,
                t.best_ratio,
            );
        }
    })
}
