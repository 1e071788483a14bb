//! `gsa bench`: DEM throughput on the rotating drum slice of the issue, at 1x, 10x and 100x
//! the grains, on 1 and 2 threads. Prints figures; asserts nothing.

use crate::V3;
use crate::absorber::{Absorber, Bed, Input, SettleReport};
use crate::config::{AbsorberConfig, MotionConfig};
use crate::dem::{Dem, Grains, StepEnv};
use crate::error::{ConfigError, Error, Result};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Instant;

/// Benchmark settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BenchSettings {
    /// Grain-count multiples of the 20 mm slice (replicated along the axis). Default [1, 10, 100].
    pub scales: Vec<usize>,
    /// Thread counts. Default [1, 2].
    pub threads: Vec<usize>,
    /// Particle-steps to time per case (the step count follows). Default 5e7.
    pub particle_steps: f64,
    /// Settling of the 1x charge before spinning (s of simulated time). Default 0.15.
    pub settle_s: f64,
    /// Spin-up at 20 rad/s before timing (s). Default 0.02.
    pub warmup_s: f64,
    /// Neighbour-list skin over the largest diameter (-). Default: the solver's, 0.2. The
    /// skin changes the cost only: results are identical for any skin.
    pub skin_fraction: Option<f64>,
    /// File holding the settled, spun-up 1x slice: read when it exists (no settling, so
    /// profiles and repeated runs skip it), written otherwise. None: settle every run.
    pub state_file: Option<PathBuf>,
    /// Superquadric sand grains ([`sand_shapes`]) of the spheres' volumes instead of spheres.
    pub superquadric: bool,
    /// Rounds of the 1x slice with spheres and with superquadric sand in turn (issue 14's
    /// measure side by side, [`side_by_side`]); 0: the cases above instead. Default 0.
    pub side_by_side_rounds: usize,
    /// The superquadric slice's file in the side-by-side rounds, as `state_file` is the
    /// spheres'. None: settle it every run.
    pub superquadric_state_file: Option<PathBuf>,
}

impl Default for BenchSettings {
    fn default() -> Self {
        BenchSettings {
            scales: vec![1, 10, 100],
            threads: vec![1, 2],
            particle_steps: 5e7,
            settle_s: 0.15,
            warmup_s: 0.02,
            skin_fraction: None,
            state_file: None,
            superquadric: false,
            side_by_side_rounds: 0,
            superquadric_state_file: None,
        }
    }
}

/// The drum slice of the issue: inner radius 37.5 mm, 20 mm periodic slice, 20 % fill,
/// 1.0-1.4 mm grains of 2645 kg/m^3, k_n 600 N/m, k_t 2/7 k_n, e 0.75, mu 0.7, dt 5e-6 s,
/// 20 rad/s.
pub fn drum_slice() -> AbsorberConfig {
    let mut c = AbsorberConfig::default();
    c.container.outer_radius_m = 0.040;
    c.container.inner_radius_m = 0.0375;
    c.container.length_m = 0.140;
    c.container.mass_kg = 0.3;
    c.charge.fill_level = Some(0.2);
    c.charge.slice_length_m = Some(0.02);
    c.solver.dt_s = 5e-6;
    c.motion = MotionConfig::Spin {
        spin_rad_s: 20.0,
        ramp_s: 0.0,
    };
    c
}

/// The shapes of the superquadric sand example (examples/drum_sand_superquadric.toml):
/// b / a 0.7-0.9, c / a 0.5-0.7, blockiness 2.5-4 in both exponents.
pub fn sand_shapes() -> crate::config::ShapeRanges {
    crate::config::ShapeRanges {
        aspect_b_min: 0.7,
        aspect_b_max: 0.9,
        aspect_c_min: 0.5,
        aspect_c_max: 0.7,
        blockiness_n1_min: 2.5,
        blockiness_n1_max: 4.0,
        blockiness_n2_min: 2.5,
        blockiness_n2_max: 4.0,
    }
}

/// One timed case.
#[derive(Clone, Debug, Serialize)]
pub struct BenchCase {
    /// Grains.
    pub particles: usize,
    /// Worker threads.
    pub threads: usize,
    /// Timed DEM steps.
    pub steps: u64,
    /// Wall time (s).
    pub wall_time_s: f64,
    /// particles x steps / wall time (1/s).
    pub particle_steps_per_s: f64,
    /// particles x steps / wall time of the fastest fifth of the steps (1/s).
    pub best_particle_steps_per_s: f64,
    /// Wall time per DEM step (us).
    pub us_per_step: f64,
    /// Heap memory of the DEM state per grain (bytes).
    pub bytes_per_grain: f64,
    /// Neighbour pairs per grain (-).
    pub pairs_per_grain: f64,
    /// Neighbour-list builds during the timed steps.
    pub rebuilds: u64,
    /// Grain-grain contacts per grain, mean over the timed steps (-).
    pub contacts_per_grain: f64,
    /// Wall time per step of each stage over the timed steps (us).
    pub stage_us: StageMicros,
    /// A superquadric charge's narrow phase over the timed steps (zero for spheres).
    pub midway: crate::dem::MidwayCounts,
}

/// Wall time per DEM step of each stage (us).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct StageMicros {
    /// Half drifts and the displacement check.
    pub drift: f64,
    /// Neighbour-list rebuilds, averaged over all steps.
    pub rebuild: f64,
    /// Pair forces.
    pub pairs: f64,
    /// Gather, walls, kick and books.
    pub gather: f64,
}

/// Result of `gsa bench`.
#[derive(Clone, Debug, Serialize)]
pub struct BenchSummary {
    /// The cases, in order of scale then threads.
    pub cases: Vec<BenchCase>,
    /// Grains of the 1x slice.
    pub base_particles: usize,
    /// Settling of the 1x slice (wall s); None when it was read from `state_file`.
    pub settle_wall_s: Option<f64>,
    /// How the 1x slice settled (steps, simulated time, the speeds when it stopped, whether
    /// the RMS speed criterion was met); None when it was read from `state_file`.
    pub settle: Option<SettleReport>,
    /// Which build of the hot stages ran: "x86-64-v3" or "baseline" (`gsa::dem::kernels`).
    pub kernels: &'static str,
}

/// The settled, spun-up 1x slice as the state file keeps it: the bed, the walls' centre (m)
/// and the DEM step (s).
#[derive(Serialize, Deserialize)]
struct Settled {
    centre: V3,
    dt: f64,
    bed: Bed,
}

/// The 1x slice: read from `file` when it holds one, else settled and spun up (and written
/// there). Returns it with the settling's wall time when it ran.
fn settled(
    file: Option<&PathBuf>,
    s: &BenchSettings,
    cfg: &AbsorberConfig,
) -> Result<(Settled, Option<(f64, SettleReport)>)> {
    let shown = |p: &PathBuf| p.display().to_string();
    if let Some(path) = file.filter(|p| p.exists()) {
        let io = |source| Error::Io { path: shown(path), source };
        let bad = |message: String| Error::Parse { path: shown(path), message };
        let bytes = std::fs::read(path).map_err(io)?;
        let st: Settled = postcard::from_bytes(&bytes).map_err(|e| {
            bad(format!("{e} (a state file is read only by the gsa build that wrote it; delete it to settle anew)"))
        })?;
        st.bed.check_consistent().map_err(bad)?;
        return Ok((st, None));
    }
    let t0 = Instant::now();
    let mut a = Absorber::new(cfg)?;
    let settle_wall_s = t0.elapsed().as_secs_f64();
    a.step(s.warmup_s.max(5e-6), &Input::default())?;
    let st = Settled {
        centre: a.track().at(0.0).c,
        dt: a.dem_dt(),
        bed: a.state().dem.clone(),
    };
    if let Some(path) = file {
        let bytes = postcard::to_stdvec(&st).expect("the bed serialises");
        std::fs::write(path, bytes).map_err(|source| Error::Io { path: shown(path), source })?;
    }
    Ok((st, Some((settle_wall_s, a.settle_report()))))
}

/// Checks that `list` (the setting `field`) is not empty and holds only values in [1, `most`].
fn check_list(field: &str, list: &[usize], most: usize, what: &str) -> Result<()> {
    if list.is_empty() || list.iter().any(|&k| k == 0 || k > most) {
        return Err(ConfigError::new(field, format!("{list:?}"), format!("must list {what} in [1, {most}]")).into());
    }
    Ok(())
}

/// Checks the thread counts and the slice's configuration: spheres, or with `superquadric` the
/// sand's shapes.
fn slice_config(s: &BenchSettings, superquadric: bool) -> Result<AbsorberConfig> {
    check_list("bench.threads", &s.threads, 1024, "thread counts")?;
    if !(s.particle_steps.is_finite() && s.particle_steps >= 1.0) {
        return Err(ConfigError::new("bench.particle_steps", s.particle_steps, "must be finite and >= 1").into());
    }
    let mut cfg = drum_slice();
    cfg.solver.settle_max_s = s.settle_s;
    if let Some(k) = s.skin_fraction {
        cfg.solver.skin_fraction = k;
    }
    // Checked here too: a bed read from the state file is not settled from `cfg`.
    cfg.validate()?;
    if superquadric {
        cfg.charge.superquadric = 1;
        cfg.charge.shape = sand_shapes();
    }
    Ok(cfg)
}

/// The 1x slice to time, read from `file` or settled (with the settling's wall time and
/// report), its skin the one asked.
fn base_slice(
    file: Option<&PathBuf>,
    s: &BenchSettings,
    cfg: &AbsorberConfig,
) -> Result<(Settled, Option<(f64, SettleReport)>)> {
    let (mut st, settle) = settled(file, s, cfg)?;
    // A file of the other kind's slice would be timed under this kind's name.
    let shaped = st.bed.grains.shapes.is_some();
    if shaped != (cfg.charge.superquadric != 0) {
        let kind = |k: bool| if k { "superquadric" } else { "sphere" };
        return Err(Error::Parse {
            path: file.map_or_else(String::new, |p| p.display().to_string()),
            message: format!("holds a {} slice where a {} one is asked", kind(shaped), kind(!shaped)),
        });
    }
    // A bed read from the state file keeps the skin it was settled with unless one is asked
    // (a bed settled here has it already).
    if s.skin_fraction.is_some() && settle.is_none() {
        st.bed.set_skin(cfg.solver.skin_fraction * cfg.charge.bounding_diameter_max());
    }
    Ok((st, settle))
}

/// A copy of `dem0` timed on `threads` threads at 20 rad/s: ten steps untimed, then five
/// segments of about `particle_steps` / 5 particle-steps each (at least 20 steps in all).
fn time_case(dem0: &Bed, threads: usize, particle_steps: f64, centre: V3, dt: f64) -> Result<BenchCase> {
    let n = dem0.grains.len();
    let steps = ((particle_steps / n as f64).ceil() as u64).max(20);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ConfigError::new("bench.threads", threads, e.to_string()))?;
    let mut dem = dem0.clone();
    let env = StepEnv::held(centre, 20.0, dt);
    Ok(pool.install(|| {
        for _ in 0..10 {
            dem.step(&env);
        }
        let c0 = dem.counters;
        // Five timed segments: the machine is shared, so report the best one beside the
        // mean of all.
        let seg = steps.div_ceil(5);
        let mut best = f64::INFINITY;
        let mut wall = 0.0;
        for _ in 0..5 {
            let t = Instant::now();
            for _ in 0..seg {
                dem.step(&env);
            }
            let w = t.elapsed().as_secs_f64();
            best = best.min(w);
            wall += w;
        }
        let steps = seg * 5;
        let (c1, per) = (dem.counters, 1e6 / steps as f64);
        let (t0, t1) = (c0.timers, c1.timers);
        BenchCase {
            particles: n,
            threads,
            steps,
            wall_time_s: wall,
            particle_steps_per_s: (n as u64 * steps) as f64 / wall,
            best_particle_steps_per_s: (n as u64 * seg) as f64 / best,
            us_per_step: wall / steps as f64 * 1e6,
            bytes_per_grain: dem.heap_bytes() as f64 / n as f64,
            pairs_per_grain: dem.pairs() as f64 / n as f64,
            rebuilds: c1.rebuilds - c0.rebuilds,
            contacts_per_grain: (c1.contacts - c0.contacts) as f64 / (steps * n as u64) as f64,
            midway: c1.midway.since(&c0.midway),
            stage_us: StageMicros {
                drift: (t1.drift_s - t0.drift_s) * per,
                rebuild: (t1.rebuild_s - t0.rebuild_s) * per,
                pairs: (t1.pair_s - t0.pair_s) * per,
                gather: (t1.gather_s - t0.gather_s) * per,
            },
        }
    }))
}

/// Runs the benchmark. `progress` gets a line per finished case.
pub fn run(s: &BenchSettings, progress: &dyn Fn(&BenchCase)) -> Result<BenchSummary> {
    check_list("bench.scales", &s.scales, 1000, "multiples")?;
    let cfg = slice_config(s, s.superquadric)?;
    let (Settled { centre, dt, bed: base }, settle) = base_slice(s.state_file.as_ref(), s, &cfg)?;
    let slice = base.period_z().unwrap_or(0.02);
    let mut cases = Vec::new();
    for &k in &s.scales {
        let dem0 = replicate(&base, k, slice);
        for &th in &s.threads {
            let case = time_case(&dem0, th, s.particle_steps, centre, dt)?;
            progress(&case);
            cases.push(case);
        }
    }
    Ok(BenchSummary {
        cases,
        base_particles: base.grains.len(),
        settle_wall_s: settle.map(|s| s.0),
        settle: settle.map(|s| s.1),
        kernels: crate::dem::kernels(),
    })
}

/// One round of [`side_by_side`]: the sphere slice, then the superquadric one, on the same
/// threads.
#[derive(Clone, Debug, Serialize)]
pub struct SideBySideRound {
    /// Round number, from 1.
    pub round: usize,
    /// Worker threads.
    pub threads: usize,
    /// The sphere slice's case.
    pub spheres: BenchCase,
    /// The superquadric slice's case.
    pub superquadrics: BenchCase,
    /// The spheres' particle-steps/s over the superquadrics', best fifths (-): issue 14
    /// asks for 5 or less.
    pub ratio: f64,
}

/// The side-by-side rounds on one thread count, summed up.
#[derive(Clone, Debug, Serialize)]
pub struct SideBySideStats {
    /// Worker threads.
    pub threads: usize,
    /// Rounds.
    pub rounds: usize,
    /// Median of the rounds' ratios (-).
    pub median_ratio: f64,
    /// Least of the rounds' ratios (-).
    pub min_ratio: f64,
    /// Greatest of the rounds' ratios (-).
    pub max_ratio: f64,
    /// Rounds whose ratio is 5 or less.
    pub rounds_within_five: usize,
    /// Median of the sphere rounds' best-fifth particle-steps/s (1/s).
    pub median_spheres: f64,
    /// Median of the superquadric rounds' best-fifth particle-steps/s (1/s).
    pub median_superquadrics: f64,
    /// The ratio of the fastest sphere round to the fastest superquadric round (-): the
    /// machine's least-disturbed moments of each, which need not be the same round.
    pub best_ratio: f64,
}

/// Result of the side-by-side rounds.
#[derive(Clone, Debug, Serialize)]
pub struct SideBySideSummary {
    /// Every round, in the order run.
    pub rounds: Vec<SideBySideRound>,
    /// Per thread count.
    pub stats: Vec<SideBySideStats>,
    /// Grains of the sphere 1x slice.
    pub sphere_particles: usize,
    /// Grains of the superquadric 1x slice.
    pub superquadric_particles: usize,
    /// Which build of the hot stages ran.
    pub kernels: &'static str,
}

/// The median of `v` (the mean of the middle two for an even count); NaN for none.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// Issue 14's measure: the 1x slice with spheres (`state_file`) and with superquadric sand
/// (`superquadric_state_file`) timed in turn, `side_by_side_rounds` rounds, each round every
/// thread count of `threads`; the spheres over `particle_steps`, the superquadrics over a
/// fifth of that, so that at the target the two take the same time. Each case starts from
/// its slice as read or settled, as a run of its own would: alternated in one process, the
/// two meet the same state of a shared machine. `progress` gets each round as it ends.
pub fn side_by_side(s: &BenchSettings, progress: &dyn Fn(&SideBySideRound)) -> Result<SideBySideSummary> {
    if s.side_by_side_rounds == 0 || s.side_by_side_rounds > 1000 {
        return Err(ConfigError::new("bench.side_by_side_rounds", s.side_by_side_rounds, "must be in [1, 1000]").into());
    }
    let (cs, cq) = (slice_config(s, false)?, slice_config(s, true)?);
    let (sph, _) = base_slice(s.state_file.as_ref(), s, &cs)?;
    let (sq, _) = base_slice(s.superquadric_state_file.as_ref(), s, &cq)?;
    let mut rounds = Vec::new();
    for round in 1..=s.side_by_side_rounds {
        for &th in &s.threads {
            let spheres = time_case(&sph.bed, th, s.particle_steps, sph.centre, sph.dt)?;
            let superquadrics = time_case(&sq.bed, th, s.particle_steps / 5.0, sq.centre, sq.dt)?;
            let r = SideBySideRound {
                round,
                threads: th,
                ratio: spheres.best_particle_steps_per_s / superquadrics.best_particle_steps_per_s,
                spheres,
                superquadrics,
            };
            progress(&r);
            rounds.push(r);
        }
    }
    let stats = s
        .threads
        .iter()
        .map(|&th| {
            let of = |f: &dyn Fn(&SideBySideRound) -> f64| {
                rounds.iter().filter(|r| r.threads == th).map(f).collect::<Vec<f64>>()
            };
            let ratios = of(&|r| r.ratio);
            let (sph, sq) = (of(&|r| r.spheres.best_particle_steps_per_s), of(&|r| r.superquadrics.best_particle_steps_per_s));
            let most = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            SideBySideStats {
                threads: th,
                rounds: ratios.len(),
                rounds_within_five: ratios.iter().filter(|&&r| r <= 5.0).count(),
                min_ratio: ratios.iter().copied().fold(f64::INFINITY, f64::min),
                max_ratio: most(&ratios),
                best_ratio: most(&sph) / most(&sq),
                median_ratio: median(ratios),
                median_spheres: median(sph),
                median_superquadrics: median(sq),
            }
        })
        .collect();
    Ok(SideBySideSummary {
        rounds,
        stats,
        sphere_particles: sph.bed.grains.len(),
        superquadric_particles: sq.bed.grains.len(),
        kernels: crate::dem::kernels(),
    })
}

/// The slice repeated `k` times along its periodic axis: a drum k times as long.
fn replicate<L: crate::dem::contact::ContactLaw>(d: &Dem<L>, k: usize, slice: f64) -> Dem<L> {
    let g = &d.grains;
    let n = g.len();
    let mut pos = Vec::with_capacity(n * k);
    let mut vel = Vec::with_capacity(n * k);
    let mut omega = Vec::with_capacity(n * k);
    let mut radius = Vec::with_capacity(n * k);
    for r in 0..k {
        for i in 0..n {
            pos.push(g.pos[i] + V3::new(0.0, 0.0, r as f64 * slice));
            vel.push(g.vel[i]);
            omega.push(g.omega[i]);
            radius.push(g.radius[i]);
        }
    }
    let mut grains = match &g.shapes {
        None => {
            let density = g.mass[0] / (4.0 / 3.0 * std::f64::consts::PI * g.radius[0].powi(3));
            Grains::new(pos, radius, density)
        }
        Some(sh) => {
            let density = g.mass[0] / sh.shape[0].volume();
            let shape = (0..k).flat_map(|_| sh.shape.iter().copied()).collect();
            let q = (0..k).flat_map(|_| sh.rot.iter().map(|r| r.q)).collect();
            let mut grains = Grains::shaped(pos, shape, q, density);
            if let Some(s2) = grains.shapes.as_mut() {
                s2.rot = (0..k).flat_map(|_| sh.rot.iter().copied()).collect();
            }
            grains
        }
    };
    grains.vel = vel;
    grains.omega = omega;
    let mut walls = d.walls();
    if let Some(w) = walls.as_mut() {
        w.length = slice * k as f64;
    }
    Dem::new(
        grains,
        d.law().clone(),
        d.wall_law().clone(),
        walls,
        Some(slice * k as f64),
        d.skin(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small bed of the drum slice's kind, spheres or superquadric sand, settled briefly.
    fn small_bed(superquadric: bool) -> Settled {
        let s = BenchSettings { settle_s: 0.004, ..Default::default() };
        let mut cfg = slice_config(&s, superquadric).unwrap();
        cfg.charge.fill_level = Some(0.02);
        cfg.charge.slice_length_m = Some(0.006);
        let a = Absorber::new(&cfg).unwrap();
        Settled { centre: a.track().at(0.0).c, dt: a.dem_dt(), bed: a.state().dem.clone() }
    }

    #[test]
    fn a_state_file_of_the_other_kinds_slice_is_refused_by_name() {
        let s = BenchSettings::default();
        for kept in [false, true] {
            let path = std::env::temp_dir().join(format!("gsa-bench-kind-{}-{kept}.state", std::process::id()));
            let st = small_bed(kept);
            assert_eq!(st.bed.grains.shapes.is_some(), kept);
            std::fs::write(&path, postcard::to_stdvec(&st).unwrap()).unwrap();
            // Read as its own kind it is the bed written; as the other it is refused.
            let (same, settle) = base_slice(Some(&path), &s, &slice_config(&s, kept).unwrap()).unwrap();
            assert!(settle.is_none(), "read, not settled");
            assert_eq!(same.bed.grains.len(), st.bed.grains.len());
            let err = base_slice(Some(&path), &s, &slice_config(&s, !kept).unwrap()).err().unwrap().to_string();
            let (was, asked) = if kept { ("superquadric", "sphere") } else { ("sphere", "superquadric") };
            let _ = std::fs::remove_file(&path);
            assert!(err.contains(&path.display().to_string()), "{err}");
            assert!(err.contains(&format!("holds a {was} slice where a {asked} one is asked")), "{err}");
        }
    }

    #[test]
    fn median_of_odd_and_even_counts_and_of_none() {
        assert_eq!(median(vec![4.4, 3.1, 5.2]), 4.4);
        assert_eq!(median(vec![5.0, 3.0, 4.0, 6.0]), 4.5);
        assert!(median(Vec::new()).is_nan());
    }
}
