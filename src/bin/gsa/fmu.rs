//! `gsa fmu ...` and `gsa cosim`: build and pack the FMUs, write the modelDescription files,
//! couple FMUs through the library's FMI host.

use anyhow::{Context, Result, bail};
use gsa::host::{self, Fmu, cosim};
use gsa::model_description;
use gsa::variables::models;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The target triple that pins glibc 2.17 under cargo-zigbuild.
const ZIG_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";

fn cargo() -> Command {
    Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
}

fn target_dir(manifest: &Path) -> Result<PathBuf> {
    let out = cargo()
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--manifest-path",
        ])
        .arg(manifest)
        .output()
        .context("running cargo metadata")?;
    if !out.status.success() {
        bail!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)?;
    Ok(PathBuf::from(
        v["target_directory"]
            .as_str()
            .context("no target_directory")?,
    ))
}

/// Builds the FMU binary and packs GranularAbsorber.fmu and ShearBuilding.fmu into `out`.
pub fn build(
    out: &Path,
    native: bool,
    so: Option<PathBuf>,
    manifest: Option<PathBuf>,
) -> Result<()> {
    let manifest =
        manifest.unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"));
    let so = match so {
        Some(p) => p,
        None => {
            let zig = Command::new("cargo-zigbuild")
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success());
            let mut cmd = cargo();
            let sub = if native {
                cmd.args(["build", "--profile", "fmu", "-p", "gsa-fmu"]);
                "fmu".to_string()
            } else if zig {
                cmd.args([
                    "zigbuild",
                    "--profile",
                    "fmu",
                    "-p",
                    "gsa-fmu",
                    "--target",
                    ZIG_TARGET,
                ]);
                "x86_64-unknown-linux-gnu/fmu".to_string()
            } else {
                bail!(
                    "cargo-zigbuild not found: it builds the FMU binary against glibc 2.17 so that it \
                     loads on older Linux. Install it with `pip install ziglang cargo-zigbuild`, or \
                     pass --native to build for this machine's glibc only"
                );
            };
            cmd.arg("--manifest-path").arg(&manifest);
            eprintln!("gsa fmu build: {cmd:?}");
            let st = cmd.status().context("running cargo")?;
            if !st.success() {
                bail!("building the FMU binary failed ({st})");
            }
            target_dir(&manifest)?.join(sub).join("libgsa_fmu.so")
        }
    };
    let mut packed = Vec::new();
    for info in models() {
        let r = host::package(info, &so, out)?;
        println!(
            "{} ({} bytes, GUID {})",
            r.path.display(),
            r.bytes,
            info.guid()
        );
        packed.push(r.path);
    }
    let ssd = include_str!("../../../examples/ssp/SystemStructure.ssd");
    let r = host::package_ssp(ssd, &packed, &out.join("BuildingWithAbsorber.ssp"))?;
    println!("{} ({} bytes)", r.path.display(), r.bytes);
    Ok(())
}

/// Writes (or with `check`, compares) modelDescription/<identifier>.xml for each model.
pub fn xml(dir: &Path, check: bool) -> Result<()> {
    let mut stale = Vec::new();
    for info in models() {
        let p = dir.join(format!("{}.xml", info.identifier));
        let text = model_description::write(info);
        if check {
            if std::fs::read_to_string(&p).ok().as_deref() != Some(text.as_str()) {
                stale.push(p.display().to_string());
            }
        } else {
            std::fs::create_dir_all(dir)?;
            std::fs::write(&p, text).with_context(|| format!("writing {}", p.display()))?;
            println!("{}", p.display());
        }
    }
    if !stale.is_empty() {
        bail!(
            "stale: {}; regenerate with `cargo run --release -- fmu xml`",
            stale.join(", ")
        );
    }
    Ok(())
}

/// Prints an FMU's identity and variables.
pub fn info(path: &Path) -> Result<()> {
    let fmu = Fmu::open(path)?;
    let d = fmu.description();
    println!("{} (FMI {}), GUID {}", d.model_name, d.fmi_version, d.guid);
    for v in &d.variables {
        println!(
            "  {:<24} {:<8} {:<20} {:<8} start {:<10} {}",
            v.name,
            v.kind,
            v.causality,
            v.unit.clone().unwrap_or_default(),
            v.start.clone().unwrap_or_default(),
            v.description
        );
    }
    Ok(())
}

/// Options of `gsa cosim`.
pub struct CosimArgs {
    pub absorber: PathBuf,
    pub structure: Option<PathBuf>,
    pub config: Option<PathBuf>,
    pub ground: Option<PathBuf>,
    pub scale: f64,
    pub step: f64,
    pub stop: f64,
    pub set: Vec<String>,
    pub set_structure: Vec<String>,
    pub out: Option<PathBuf>,
}

fn pairs(v: &[String]) -> Result<Vec<(String, f64)>> {
    v.iter()
        .map(|s| {
            let (k, x) = s
                .split_once('=')
                .with_context(|| format!("--set {s}: expected name=value"))?;
            let x: f64 = x
                .trim()
                .parse()
                .with_context(|| format!("--set {s}: value is not a number"))?;
            Ok((k.trim().to_string(), x))
        })
        .collect()
}

fn start(fmu: &Fmu, name: &str, set: &[(String, f64)]) -> Result<host::Instance> {
    let mut i = fmu.instantiate(name, true)?;
    i.set_debug_logging(true, &["logStatusError", "logProgress"])?;
    i.setup_experiment(0.0)?;
    i.enter_initialization_mode()?;
    for (k, v) in set {
        i.set_by_name(k, *v)
            .with_context(|| format!("setting {k} = {v} on {name}"))?;
    }
    i.exit_initialization_mode()?;
    for r in i.take_log() {
        eprintln!("{name}: {}", r.text);
    }
    Ok(i)
}

/// `gsa cosim`: couple and write cosim.csv.
pub fn run(a: CosimArgs) -> Result<()> {
    if !(a.step.is_finite() && a.step > 0.0 && a.stop.is_finite() && a.stop > 0.0) {
        bail!("--step and --stop must be finite and > 0 (s)");
    }
    let ground = match &a.ground {
        Some(p) => Some(gsa::ground_motion::Record::from_csv(
            &p.display().to_string(),
            a.scale,
        )?),
        None => None,
    };
    let g = |t: f64| ground.as_ref().map_or(0.0, |r| r.at(t));
    let absorber_fmu = Fmu::open(&a.absorber)?;
    // The absorber starts at rest on the floor as the structure holds it: a tilted floor loads
    // it with the weight's moment from the first instant.
    let absorber_on = |side: &mut cosim::StructureSide| -> Result<host::Instance> {
        let mut set = cosim::absorber_start(side)?;
        set.extend(pairs(&a.set)?);
        start(&absorber_fmu, "absorber", &set)
    };
    let points = match (&a.structure, &a.config) {
        (Some(p), None) => {
            let fmu = Fmu::open(p)?;
            let mut s = start(&fmu, "structure", &pairs(&a.set_structure)?)?;
            let mut absorber = absorber_on(&mut cosim::StructureSide::Fmu(&mut s))?;
            cosim::run(
                &mut absorber,
                cosim::StructureSide::Fmu(&mut s),
                &g,
                a.step,
                a.stop,
            )?
        }
        (None, cfg) => {
            let cfg: gsa::config::StructureConfig = match cfg {
                Some(p) => gsa::jobs::read_toml(&p.display().to_string())?,
                None => Default::default(),
            };
            let mut s = gsa::structure::Structure::new(&cfg)?;
            let mut absorber = absorber_on(&mut cosim::StructureSide::Builtin(&mut s))?;
            cosim::run(
                &mut absorber,
                cosim::StructureSide::Builtin(&mut s),
                &g,
                a.step,
                a.stop,
            )?
        }
        (Some(_), Some(_)) => {
            bail!("give --structure (an FMU) or --structure-config (built-in), not both")
        }
    };
    let peak = points.iter().map(|p| p.x_floor_m.abs()).fold(0.0, f64::max);
    let last = points.last().copied().unwrap_or_default();
    println!(
        "{} steps of {} s: peak floor displacement {:.4e} m, absorber dissipated {:.4e} J",
        points.len() - 1,
        a.step,
        peak,
        last.dissipated_j
    );
    if let Some(dir) = &a.out {
        let p = dir.join("cosim.csv");
        gsa::jobs::output::write_csv(&p, &cosim::Point::HEADER, points.iter().map(|p| p.row()))?;
        println!("{}", p.display());
    }
    Ok(())
}

/// Size and time of the FMU state calls on the demo's charge (618 grains, 20 mm slice, after
/// 200 steps): fmi2GetFMUstate, serialise (size query and copy), deserialise and set.
fn state_timing(fmu: &Fmu) -> Result<()> {
    use std::time::Instant;
    let h = 1e-3;
    let mut i = start(fmu, "states", &[("slice_length".into(), 0.02)])?;
    let va = [i.vr("a_x")?];
    for k in 0..200 {
        i.set_real(&va, &[0.5 * (k as f64 * h * 3.0).sin()])?;
        i.do_step(k as f64 * h, h)?;
    }
    let n = 20;
    let time = |f: &mut dyn FnMut() -> Result<()>| -> Result<f64> {
        let t0 = Instant::now();
        for _ in 0..n {
            f()?;
        }
        Ok(t0.elapsed().as_secs_f64() / n as f64 * 1e3)
    };
    let mut states = Vec::new();
    let get_ms = time(&mut || {
        states.push(i.get_state()?);
        Ok(())
    })?;
    let s = states.pop().expect("a state");
    let mut bytes = Vec::new();
    let ser_ms = time(&mut || {
        bytes = i.serialize(&s)?;
        Ok(())
    })?;
    let set_ms = time(&mut || {
        let d = i.deserialize(&bytes)?;
        i.set_state(&d)?;
        i.free_state(d).map_err(Into::into)
    })?;
    for st in states.into_iter().chain([s]) {
        i.free_state(st)?;
    }
    println!(
        "FMU state, {} grains: fmi2GetFMUstate {get_ms:.3} ms, serialise {ser_ms:.3} ms to {} bytes \
         ({:.0} B/grain), deserialise + set {set_ms:.3} ms",
        i.get_by_name("grain_count")?,
        bytes.len(),
        bytes.len() as f64 / i.get_by_name("grain_count")?.max(1.0)
    );
    Ok(())
}

/// `gsa fmu bench`: per-step cost of the FMU glue over the library (empty container), and the
/// lab prototype's free decay (20 mm slice, 1 % fill, from 65 mm) in process and through the
/// host with both FMUs. Prints figures; asserts nothing.
pub fn bench(fmus: &Path, steps: usize, decay_s: f64) -> Result<()> {
    use gsa::absorber::{Absorber, Input};
    use std::time::Instant;
    let h = 1e-3;
    let input = |k: usize| 0.5 * (k as f64 * h * 3.0).sin();

    let mut cfg = gsa::config::AbsorberConfig::default();
    cfg.charge.fill_level = Some(0.0);
    let mut a = Absorber::new(&cfg)?;
    let t0 = Instant::now();
    let mut lib = Vec::with_capacity(2 * steps);
    for k in 0..steps {
        let o = a.step(
            h,
            &Input {
                a_x: input(k),
                ..Input::default()
            },
        )?;
        lib.extend([o.f_x_n, o.f_y_n]);
    }
    let lib_us = t0.elapsed().as_secs_f64() / steps as f64 * 1e6;

    let fmu = Fmu::open(fmus.join("GranularAbsorber.fmu"))?;
    let mut i = start(&fmu, "bench", &[("fill_level".into(), 0.0)])?;
    let (va, vf) = ([i.vr("a_x")?], [i.vr("F_x")?, i.vr("F_y")?]);
    let mut via = Vec::with_capacity(2 * steps);
    let t0 = Instant::now();
    for k in 0..steps {
        i.set_real(&va, &[input(k)])?;
        i.do_step(k as f64 * h, h)?;
        via.extend(i.get_real(&vf)?);
    }
    let fmu_us = t0.elapsed().as_secs_f64() / steps as f64 * 1e6;
    println!(
        "empty container, {steps} steps of {h} s ({} DEM sub-steps each): library {lib_us:.3} us/step, \
         FMU through the host {fmu_us:.3} us/step, glue {:.3} us/step (same results: {})",
        (h / a.dem_dt()).round(),
        fmu_us - lib_us,
        lib.iter()
            .zip(&via)
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );

    state_timing(&fmu)?;

    if decay_s > 0.0 {
        let strip = gsa::config::StructureConfig::default();
        let mut acfg = gsa::config::AbsorberConfig::default();
        acfg.charge.fill_level = Some(0.01);
        acfg.charge.slice_length_m = Some(0.02);
        let t0 = Instant::now();
        let mut a = Absorber::new(&acfg)?;
        let mut s = gsa::structure::Structure::new(&strip)?;
        s.set_initial_displacement(0.065);
        gsa::coupling::run(&mut s, Some(&mut a), &|_| 0.0, h, decay_s, |_, _| true)?;
        let lib_s = t0.elapsed().as_secs_f64();
        let lib_x = s.floor_displacement();

        let t0 = Instant::now();
        let mut ab = start(&fmu, "decay", &[("slice_length".into(), 0.02)])?;
        let bf = Fmu::open(fmus.join("ShearBuilding.fmu"))?;
        let strip_params = [
            ("storeys", 1.0),
            ("m_1", 10.5),
            ("k_1", 142.0),
            ("damping_ratio", 0.001),
            ("initial_roof_displacement", 0.065),
        ];
        let strip_params: Vec<(String, f64)> = strip_params
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect();
        let mut b = start(&bf, "strip", &strip_params)?;
        let pts = cosim::run(
            &mut ab,
            cosim::StructureSide::Fmu(&mut b),
            &|_| 0.0,
            h,
            decay_s,
        )?;
        let fmu_s = t0.elapsed().as_secs_f64();
        let fmu_x = pts.last().map_or(0.0, |p| p.x_floor_m);
        println!(
            "lab prototype free decay, {decay_s} s, {} grains (20 mm slice): in process {lib_s:.1} s wall, \
             two FMUs through the host {fmu_s:.1} s wall (x at the end {lib_x:.6e} and {fmu_x:.6e} m)",
            a.particles()
        );
    }
    Ok(())
}
