//! `gsa`: the command line. Thin: reads TOML, calls the library's jobs, writes CSV/SVG/JSON.

mod bench;
mod bridge;
mod decay;
mod demo;
mod drum;
mod repose;
mod fmu;
mod rolldown;
mod run;
mod study;
mod tune;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use gsa::jobs::{self, output};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "gsa",
    version,
    about = "Granular sloshing absorber simulator (DEM, SI units)"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(clap::Args, Clone)]
struct Common {
    /// TOML configuration; built-in defaults when omitted.
    #[arg(long, short)]
    config: Option<PathBuf>,
    /// Folder for CSV time series (and charts).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Worker threads (overrides solver.threads; 0 = all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Write VTK snapshots of the charge every EVERY seconds of simulated time into
    /// OUT/snapshots/, with OUT/snapshots.pvd for ParaView (decay, run and drum; needs --out).
    #[arg(long, value_name = "EVERY")]
    snapshots: Option<f64>,
}

#[derive(Subcommand)]
enum Cmd {
    /// The lab prototype reconstructed (tilting strip, weighed 7 g charge): free decay, damping, plot.
    Demo {
        /// Simulated time of each decay (s).
        #[arg(long, default_value_t = 8.0)]
        duration: f64,
        /// Folder for the plot, CSVs and summary.
        #[arg(long, default_value = "gsa-demo")]
        out: PathBuf,
        /// Print the summary as JSON on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Steady rotation of the container at a list of speeds.
    Drum(Common),
    /// The charge's dynamic angle of repose, in the drum at a slow rolling speed.
    Repose(Common),
    /// Free decay of a structure carrying the absorber.
    Decay(Common),
    /// Roll-down from an incline onto a flat floor.
    Rolldown(Common),
    /// A structure with the absorber under ground motion (config required).
    Run(Common),
    /// FMUs: build and pack them, write their modelDescription files, inspect one.
    Fmu {
        #[command(subcommand)]
        cmd: FmuCmd,
    },
    /// Couple an absorber FMU with a structure FMU (or the built-in structure) and write CSV.
    Cosim {
        /// The absorber FMU (GranularAbsorber.fmu).
        #[arg(long)]
        absorber: PathBuf,
        /// A structure FMU with inputs a_g, F_absorber and outputs a_roof, x_roof.
        #[arg(long)]
        structure: Option<PathBuf>,
        /// TOML of the built-in structure (a [structure]-style table: kind = "sdof" or
        /// "shear_building"); the lab prototype's strip when neither this nor --structure.
        #[arg(long)]
        structure_config: Option<PathBuf>,
        /// Ground acceleration record (CSV with a unit in its header); none: a_g = 0.
        #[arg(long)]
        ground: Option<PathBuf>,
        /// Factor on the record.
        #[arg(long, default_value_t = 1.0)]
        scale: f64,
        /// Communication step (s).
        #[arg(long, default_value_t = 1e-3)]
        step: f64,
        /// Stop time (s).
        #[arg(long, default_value_t = 10.0)]
        stop: f64,
        /// Absorber parameter, name=value (repeatable), e.g. --set slice_length=0.02.
        #[arg(long)]
        set: Vec<String>,
        /// Structure FMU parameter, name=value (repeatable).
        #[arg(long)]
        set_structure: Vec<String>,
        /// Folder for cosim.csv.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Serve absorber instances over zenoh (lockstep request/reply); stops on SIGINT/SIGTERM.
    Bridge {
        /// TOML bridge configuration (prefix, instances and their parameters); one instance,
        /// `absorber`, at the defaults when omitted.
        #[arg(long, short)]
        config: Option<PathBuf>,
        #[command(flatten)]
        net: bridge::ZenohArgs,
    },
    /// Round-trip time of the bridge on loopback (empty container: only the transport).
    BridgeBench {
        /// Steps timed.
        #[arg(long, default_value_t = 5000)]
        steps: usize,
        /// Also time the Python client (examples/gsa_zenoh.py) with this Python.
        #[arg(long)]
        python: Option<PathBuf>,
    },
    /// A cached, parallel sweep (free decay or ground motion) over absorber, structure or
    /// loading keys, beside the equivalent TMD; writes study.csv, study.json, charts (PNG,
    /// SVG), index.html and cache/ under --out.
    Study {
        /// The study file ([absorber], [structure], [decay] or [run], [study] with a grid or a
        /// list).
        #[arg(long, short)]
        config: PathBuf,
        /// Output folder (the cache lives here: rerun to resume or extend).
        #[arg(long, default_value = "study-out")]
        out: PathBuf,
        /// Hand the cases to `gsa worker` processes over zenoh instead of running them here.
        #[arg(long)]
        distributed: bool,
        /// Key prefix of the workers.
        #[arg(long, default_value = gsa::study::distributed::PREFIX)]
        prefix: String,
        /// zenoh settings for --distributed (e.g. --listen tcp/0.0.0.0:7450 for the workers).
        #[command(flatten)]
        net: bridge::ZenohArgs,
        /// Skip the charts and the HTML index.
        #[arg(long)]
        no_charts: bool,
    },
    /// Offer to run study cases over zenoh for a `gsa study --distributed` coordinator, until
    /// SIGINT or SIGTERM.
    Worker {
        /// This worker's name (letters, digits, '-', '_'); default: host name and process id.
        #[arg(long)]
        id: Option<String>,
        /// Key prefix of the study.
        #[arg(long, default_value = gsa::study::distributed::PREFIX)]
        prefix: String,
        /// zenoh settings (e.g. --connect tcp/<coordinator>:7450).
        #[command(flatten)]
        net: bridge::ZenohArgs,
    },
    /// The track radius that tunes the container (charge included) to a frequency, the mass
    /// ratios and the classical TMD baselines.
    Tune {
        /// Target frequency (Hz); default: the structure's first mode.
        #[arg(long)]
        frequency: Option<f64>,
        /// TOML with an [absorber] table (and optionally [structure]); the lab prototype when
        /// omitted.
        #[arg(long, short)]
        config: Option<PathBuf>,
        /// TOML with a [structure] table (overrides the one in --config).
        #[arg(long)]
        structure_config: Option<PathBuf>,
        /// Also find the radius by simulated free rolls (secant iterations; minutes).
        #[arg(long)]
        measure: bool,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// An animated cross-section of a run's snapshots: writes RUN_DIR/view.html, one
    /// self-contained page (open it in a browser; no network, no server).
    View {
        /// A run folder written with --snapshots (snapshots.pvd, snapshots/, the run's CSV).
        run_dir: PathBuf,
        /// Print the summary as JSON on stdout.
        #[arg(long)]
        json: bool,
    },
    /// DEM throughput on the drum slice at 1x, 10x, 100x grains, 1 and 2 threads.
    Bench {
        /// Grain multiples, e.g. 1,10,100.
        #[arg(long, value_delimiter = ',')]
        scales: Option<Vec<usize>>,
        /// Thread counts, e.g. 1,2.
        #[arg(long, value_delimiter = ',')]
        threads: Option<Vec<usize>>,
        /// Particle-steps timed per case.
        #[arg(long)]
        particle_steps: Option<f64>,
        /// Neighbour-list skin over the largest grain diameter.
        #[arg(long)]
        skin_fraction: Option<f64>,
        /// Settled, spun-up slice: read from this file when it exists, written otherwise.
        #[arg(long)]
        state: Option<PathBuf>,
        /// Superquadric sand grains (examples/drum_sand_superquadric.toml's shapes) instead
        /// of spheres, of the same volumes.
        #[arg(long)]
        superquadric: bool,
        /// ROUNDS of the 1x slice with spheres (--state) and with superquadric sand
        /// (--superquadric-state) in turn, the superquadrics over a fifth of the
        /// particle-steps: issue 14's measure side by side, their ratio per round and its
        /// median.
        #[arg(long, value_name = "ROUNDS", conflicts_with_all = ["superquadric", "scales"])]
        side_by_side: Option<usize>,
        /// The superquadric slice's file for --side-by-side, as --state is the spheres'.
        #[arg(long, requires = "side_by_side")]
        superquadric_state: Option<PathBuf>,
        /// Print the summary as JSON on stdout.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
enum FmuCmd {
    /// Build the FMU binary (cargo zigbuild, glibc 2.17) and pack GranularAbsorber.fmu and
    /// ShearBuilding.fmu.
    Build {
        /// Folder for the .fmu files.
        #[arg(long, default_value = "target/fmu-out")]
        out: PathBuf,
        /// Build with plain cargo for this machine's glibc (no cargo-zigbuild needed).
        #[arg(long)]
        native: bool,
        /// Pack this already built libgsa_fmu.so instead of building.
        #[arg(long)]
        so: Option<PathBuf>,
        /// Cargo.toml of the gsa workspace (default: the one gsa was built from).
        #[arg(long)]
        manifest_path: Option<PathBuf>,
    },
    /// Write modelDescription/<model>.xml from the variable tables.
    Xml {
        /// Folder.
        #[arg(long, default_value = "modelDescription")]
        dir: PathBuf,
        /// Only check that the files are up to date.
        #[arg(long)]
        check: bool,
    },
    /// Time the FMU glue over the library, and a free decay in process and through FMUs.
    Bench {
        /// Folder with the packed FMUs.
        #[arg(long, default_value = "target/fmu-out")]
        fmus: PathBuf,
        /// Steps of the empty-container timing.
        #[arg(long, default_value_t = 20000)]
        steps: usize,
        /// Simulated time of the free decay (s); 0 skips it.
        #[arg(long, default_value_t = 10.0)]
        decay: f64,
    },
    /// Print an FMU's identity and variables.
    Info {
        /// The .fmu file.
        path: PathBuf,
    },
}

fn bar(label: &str) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(Some(1000), indicatif::ProgressDrawTarget::stderr());
    pb.set_style(
        ProgressStyle::with_template("{msg:>10} [{bar:40}] {percent:>3}% eta {eta}")
            .unwrap()
            .progress_chars("=> "),
    );
    pb.set_message(label.to_string());
    pb
}

fn load<T: serde::de::DeserializeOwned + Default>(c: &Common) -> Result<T> {
    match &c.config {
        Some(p) => Ok(jobs::read_toml(&p.display().to_string())?),
        None => Ok(T::default()),
    }
}

fn emit<T: Serialize>(json: bool, summary: &T, text: impl FnOnce(&T)) -> Result<()> {
    if json {
        println!("{}", serde_json::to_string_pretty(summary)?);
    } else {
        text(summary);
    }
    Ok(())
}

fn write_json<T: Serialize>(dir: &Path, name: &str, v: &T) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let p = dir.join(name);
    std::fs::write(&p, serde_json::to_string_pretty(v)?)
        .with_context(|| format!("writing {}", p.display()))
}

fn fmt_zeta(z: &[f64]) -> String {
    if z.is_empty() {
        return "(too few peaks)".into();
    }
    z.iter()
        .take(4)
        .map(|x| format!("{:.4}", x))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The snapshot writer `--snapshots` asks for, into `--out`; None without it. `job` names the
/// command for the message when it writes none.
fn snapshot_writer(c: &Common, job: &str) -> Result<Option<jobs::snapshots::SnapshotWriter>> {
    match (c.snapshots, &c.out) {
        (None, _) => Ok(None),
        (Some(_), _) if !["decay", "run", "drum"].contains(&job) => {
            anyhow::bail!("--snapshots: gsa {job} writes no snapshots (gsa decay, run and drum do)")
        }
        (Some(every), Some(out)) => Ok(Some(jobs::snapshots::SnapshotWriter::new(out, every)?)),
        (Some(_), None) => anyhow::bail!("--snapshots writes into the --out folder: give --out too"),
    }
}

/// Ends a job that may have written snapshots: draws their charts and writes the viewer's
/// page (a run cut short too, from what it wrote), and returns the job's own result first.
fn finish_snapshots(done: Result<()>, snaps: Option<jobs::snapshots::SnapshotWriter>) -> Result<()> {
    let drawn = snaps.map_or(Ok(()), |w| {
        w.finish()?;
        if w.count() > 0 {
            let page = jobs::view::write_view(w.dir())?;
            eprintln!("snapshots: {} frames; open {}", page.frames, page.page);
        }
        Ok::<(), gsa::error::Error>(())
    });
    done?;
    Ok(drawn?)
}

fn set_threads(c: &Common, a: &mut gsa::config::AbsorberConfig) {
    if let Some(t) = c.threads {
        a.solver.threads = t;
    }
}

fn stats_line(s: &jobs::RunStats) {
    println!(
        "{} grains, dt {:.3e} s, {:.3e} particle-steps/s, energy balance error {:.2e}",
        s.particles, s.dem_dt_s, s.particle_steps_per_s, s.energy_balance_rel_error
    );
    let m = &s.midway;
    if m.pairs > 0 {
        println!(
            "superquadric narrow phase: {} pairs iterated ({:.2} Newton iterations each), {} restarted, {} not converged from any start (taken at the best point found or dropped); near pairs kept apart: {} by their clearance, {} by their boxes, {} by their last normal",
            m.pairs,
            m.iterations as f64 / m.pairs as f64,
            m.restarts,
            m.unconverged,
            m.cleared,
            m.boxed,
            m.separated
        );
    }
}

/// Runs one job under a progress bar; writes `<name>.csv` and summary.json under --out; prints.
fn job<S: Serialize, R>(
    c: &Common,
    name: &str,
    header: &[&str],
    run: impl FnOnce(jobs::Progress) -> jobs::JobResult<S, R>,
    rows: impl Fn(&R) -> Vec<Vec<f64>>,
    text: impl FnOnce(&S),
) -> Result<()> {
    let pb = bar(name);
    let res = run(&|f| pb.set_position((f * 1000.0) as u64));
    pb.finish_and_clear();
    let (sum, series) = match res {
        Ok(x) => x,
        Err(jobs::Failed { error, partial }) => {
            // Keep what was computed before the fault.
            let kept = rows(&partial);
            if let (Some(dir), false) = (&c.out, kept.is_empty()) {
                let p = dir.join(format!("{name}.partial.csv"));
                output::write_csv(&p, header, kept)?;
                return Err(anyhow::Error::new(error).context(format!(
                    "stopped; the series up to the fault is in {}",
                    p.display()
                )));
            }
            return Err(error.into());
        }
    };
    if let Some(dir) = &c.out {
        output::write_csv(&dir.join(format!("{name}.csv")), header, rows(&series))?;
        write_json(dir, "summary.json", &sum)?;
    }
    emit(c.json, &sum, text)
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Demo {
            duration,
            out,
            json,
        } => demo::main(duration, &out, json),
        Cmd::Drum(c) => drum::main(&c),
        Cmd::Repose(c) => repose::main(&c),
        Cmd::Decay(c) => decay::main(&c),
        Cmd::Rolldown(c) => rolldown::main(&c),
        Cmd::Run(c) => run::main(&c),
        Cmd::Fmu { cmd } => match cmd {
            FmuCmd::Build {
                out,
                native,
                so,
                manifest_path,
            } => fmu::build(&out, native, so, manifest_path),
            FmuCmd::Xml { dir, check } => fmu::xml(&dir, check),
            FmuCmd::Info { path } => fmu::info(&path),
            FmuCmd::Bench { fmus, steps, decay } => fmu::bench(&fmus, steps, decay),
        },
        Cmd::Cosim {
            absorber,
            structure,
            structure_config,
            ground,
            scale,
            step,
            stop,
            set,
            set_structure,
            out,
        } => fmu::run(fmu::CosimArgs {
            absorber,
            structure,
            config: structure_config,
            ground,
            scale,
            step,
            stop,
            set,
            set_structure,
            out,
        }),
        Cmd::Bridge { config, net } => bridge::serve(config, &net),
        Cmd::BridgeBench { steps, python } => bridge::bench(steps, python),
        Cmd::Study {
            config,
            out,
            distributed,
            prefix,
            net,
            no_charts,
        } => study::study(&config, &out, distributed.then_some((prefix, net)), !no_charts),
        Cmd::Worker { id, prefix, net } => study::worker(id, &prefix, &net),
        Cmd::Tune {
            frequency,
            config,
            structure_config,
            measure,
            json,
        } => tune::tune(frequency, config, structure_config, measure, json),
        Cmd::Bench {
            scales,
            threads,
            particle_steps,
            skin_fraction,
            state,
            superquadric,
            side_by_side,
            superquadric_state,
            json,
        } => {
            let mut s = jobs::bench::BenchSettings::default();
            if let Some(v) = scales {
                s.scales = v;
            }
            if let Some(v) = threads {
                s.threads = v;
            }
            if let Some(v) = particle_steps {
                s.particle_steps = v;
            }
            s.skin_fraction = skin_fraction;
            s.state_file = state;
            s.superquadric = superquadric;
            s.superquadric_state_file = superquadric_state;
            match side_by_side {
                Some(rounds) => {
                    s.side_by_side_rounds = rounds;
                    bench::side_by_side(s, json)
                }
                None => bench::main(s, json),
            }
        }
        Cmd::View { run_dir, json } => {
            let s = jobs::view::write_view(&run_dir)
                .with_context(|| format!("gsa view {}", run_dir.display()))?;
            emit(json, &s, |s| {
                println!(
                    "{}: {} frames of {} grains, {:.1} MB{}",
                    s.page,
                    s.frames,
                    s.grains,
                    s.bytes as f64 / 1e6,
                    s.series.as_ref().map_or(String::new(), |f| format!(", plotted from {f}"))
                )
            })
        }
    }
}
