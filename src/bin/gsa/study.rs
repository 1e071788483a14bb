//! `gsa study` and `gsa worker`: thin over `gsa::study::{sweep, charts, distributed}`.

use anyhow::{Context, Result};
use gsa::study::{charts, distributed, sweep};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// Where the workers are: key prefix and zenoh settings.
pub type Workers = (String, super::bridge::ZenohArgs);

/// `gsa study`: run (here or on workers), write the table, the charts and the index.
pub fn study(config: &Path, out: &Path, workers: Option<Workers>, draw: bool) -> Result<()> {
    let cfg: sweep::StudyConfig = gsa::jobs::read_toml(&config.display().to_string())?;
    let n = cfg.cases()?.len();
    let pb = super::bar("study");
    pb.set_length(n as u64);
    let t0 = std::time::Instant::now();
    let rep = match workers {
        None => sweep::run(&cfg, out, &|i, _| pb.set_position(i as u64))?,
        Some((prefix, net)) => {
            let z = net.config()?;
            let pb2 = pb.clone();
            distributed::run(
                &cfg,
                out,
                z,
                &prefix,
                &|i, _| pb.set_position(i as u64),
                // suspend, not println: the line must show even when the bar is hidden.
                &move |m| pb2.suspend(|| eprintln!("gsa study: {m}")),
            )?
        }
    };
    pb.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();
    let table = sweep::csv(&rep);
    std::fs::write(out.join("study.csv"), &table)
        .with_context(|| format!("writing {}", out.join("study.csv").display()))?;
    super::write_json(out, "study.json", &rep)?;
    let failed_path = out.join("failed.csv");
    if rep.failed.is_empty() {
        // A rerun that succeeds leaves no stale list behind.
        let _ = std::fs::remove_file(&failed_path);
    } else {
        std::fs::write(&failed_path, sweep::failed_csv(&rep))
            .with_context(|| format!("writing {}", failed_path.display()))?;
    }
    print!("{table}");
    if draw {
        let files = charts::write(
            &rep,
            &format!("gsa study: {}", config.display()),
            &cfg.study.history_cases,
            out,
        )?;
        println!("charts: {} files; open {}", files.len(), out.join("index.html").display());
    }
    println!(
        "{n} cases ({} run, {} from the cache{}) in {wall:.1} s wall: {:.2} cases per minute; {}",
        rep.ran,
        rep.cached,
        if rep.requeued > 0 {
            format!(", {} handed out again after a worker went", rep.requeued)
        } else {
            String::new()
        },
        if rep.ran > 0 {
            rep.ran as f64 / wall * 60.0
        } else {
            0.0
        },
        out.join("study.csv").display()
    );
    if !rep.failed.is_empty() {
        for f in &rep.failed {
            eprintln!("gsa study: case {:?} failed: {}", f.values, f.error);
        }
        anyhow::bail!(
            "{} of {n} cases failed (listed in {}); the others are in the table",
            rep.failed.len(),
            failed_path.display()
        );
    }
    Ok(())
}

/// `gsa worker`: serve cases until SIGINT or SIGTERM.
pub fn worker(id: Option<String>, prefix: &str, net: &super::bridge::ZenohArgs) -> Result<()> {
    let id = id.unwrap_or_else(|| {
        let host = std::fs::read_to_string("/etc/hostname").unwrap_or_else(|_| "worker".into());
        let host: String = host
            .trim()
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
            .collect();
        format!("{host}-{}", std::process::id())
    });
    let z = net.config()?;
    static STOP: AtomicBool = AtomicBool::new(false);
    ctrlc::set_handler(|| STOP.store(true, Ordering::Relaxed))
        .context("installing the SIGINT/SIGTERM handler")?;
    distributed::worker(z, prefix, &id, &STOP, &|m| eprintln!("gsa worker: {m}"))?;
    Ok(())
}
