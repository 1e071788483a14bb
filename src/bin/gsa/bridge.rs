//! `gsa bridge` and `gsa bridge-bench`: serve absorber instances over zenoh; time the round trip.

use anyhow::{Context, Result};
use gsa::bridge::protocol::StepRequest;
use gsa::bridge::{Bridge, BridgeConfig, Client, local_config};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The zenoh options of `gsa bridge`, `gsa study --distributed` and `gsa worker`.
#[derive(clap::Args, Debug)]
pub struct ZenohArgs {
    /// zenoh configuration (JSON5): mode, endpoints, scouting, TLS, authentication, access
    /// control. Without it: peer mode, no multicast or gossip scouting, no connection made by
    /// itself, listening only on --listen (loopback if none is given).
    #[arg(long)]
    pub zenoh: Option<PathBuf>,
    /// Listen on this endpoint, e.g. tcp/127.0.0.1:7447 (repeatable). Default: loopback on a
    /// free port.
    #[arg(long)]
    pub listen: Vec<String>,
    /// Connect to this endpoint, e.g. a router's tcp/10.0.0.1:7447 (repeatable).
    #[arg(long)]
    pub connect: Vec<String>,
}

impl ZenohArgs {
    /// The configuration file plus the endpoints given, or gsa's closed default.
    pub fn config(&self) -> Result<::zenoh::Config> {
        let Some(p) = &self.zenoh else {
            let l: Vec<&str> = self.listen.iter().map(String::as_str).collect();
            let c: Vec<&str> = self.connect.iter().map(String::as_str).collect();
            return Ok(local_config(&l, &c)?);
        };
        let mut z = ::zenoh::Config::from_file(p)
            .map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?;
        for (key, list) in [
            ("listen/endpoints", &self.listen),
            ("connect/endpoints", &self.connect),
        ] {
            if !list.is_empty() {
                z.insert_json5(key, &serde_json::to_string(list)?)
                    .map_err(|e| anyhow::anyhow!("{key}: {e}"))?;
            }
        }
        Ok(z)
    }
}

/// `gsa bridge`: start, serve until SIGINT/SIGTERM, stop cleanly.
pub fn serve(config: Option<PathBuf>, net: &ZenohArgs) -> Result<()> {
    let cfg: BridgeConfig = match &config {
        Some(p) => gsa::jobs::read_toml(&p.display().to_string())?,
        None => Default::default(),
    };
    let z = net.config()?;
    let (tx, rx) = std::sync::mpsc::channel();
    ctrlc::set_handler(move || {
        let _ = tx.send(());
    })
    .context("installing the SIGINT/SIGTERM handler")?;
    let log: gsa::bridge::server::Log = std::sync::Arc::new(|m: &str| eprintln!("gsa bridge: {m}"));
    let b = Bridge::start(&cfg, z, log)?;
    eprintln!("gsa bridge: ready (SIGINT or SIGTERM stops it)");
    let _ = rx.recv();
    eprintln!("gsa bridge: stopping");
    b.stop()?;
    eprintln!("gsa bridge: stopped");
    Ok(())
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// Raw TCP echo of 40-byte messages on loopback: the floor under any transport.
fn tcp_echo(steps: usize) -> Result<Vec<f64>> {
    use std::io::{Read, Write};
    let l = std::net::TcpListener::bind("127.0.0.1:0")?;
    let addr = l.local_addr()?;
    let echo = std::thread::spawn(move || -> std::io::Result<()> {
        let (mut s, _) = l.accept()?;
        s.set_nodelay(true)?;
        let mut b = [0u8; 40];
        while s.read_exact(&mut b).is_ok() {
            s.write_all(&b)?;
        }
        Ok(())
    });
    let mut c = std::net::TcpStream::connect(addr)?;
    c.set_nodelay(true)?;
    let mut b = [7u8; 40];
    let mut rtt = Vec::with_capacity(steps);
    for _ in 0..steps {
        let t0 = Instant::now();
        c.write_all(&b)?;
        c.read_exact(&mut b)?;
        rtt.push(t0.elapsed().as_secs_f64());
    }
    drop(c);
    let _ = echo.join();
    Ok(rtt)
}

fn report(label: &str, mut rtt: Vec<f64>, wall: f64) {
    rtt.sort_by(f64::total_cmp);
    println!(
        "{label:>28}: median {:8.1} us, p99 {:8.1} us, {:9.0} steps/s over {} steps",
        percentile(&rtt, 0.5) * 1e6,
        percentile(&rtt, 0.99) * 1e6,
        rtt.len() as f64 / wall,
        rtt.len()
    );
}

/// `gsa bridge-bench`: an empty-container instance served on loopback, stepped by the Rust
/// client (and the Python one when asked); raw TCP for scale. Prints figures only.
pub fn bench(steps: usize, python: Option<PathBuf>) -> Result<()> {
    let port = std::net::TcpListener::bind("127.0.0.1:0")?
        .local_addr()?
        .port();
    let ep = format!("tcp/127.0.0.1:{port}");
    let mut cfg = BridgeConfig::default();
    cfg.instance[0].parameters.insert("fill_level".into(), 0.0);
    let b = Bridge::start(
        &cfg,
        local_config(&[&ep], &[])?,
        std::sync::Arc::new(|_: &str| {}),
    )?;
    let c = Client::connect(
        local_config(&[], &[&ep])?,
        "gsa",
        "absorber",
        Duration::from_secs(10),
    )?;
    let (h, mut t) = (1e-3, 0.0);
    c.step(&StepRequest {
        seq: 1,
        t,
        dt: h,
        a_x: 0.0,
        a_y: 0.0,
        ..StepRequest::default()
    })?;
    t += h;
    let mut rtt = Vec::with_capacity(steps);
    let w0 = Instant::now();
    for k in 0..steps {
        let t0 = Instant::now();
        let r = c.step(&StepRequest {
            seq: k as u64 + 2,
            t,
            dt: h,
            a_x: 0.1,
            a_y: 0.0,
            ..StepRequest::default()
        })?;
        rtt.push(t0.elapsed().as_secs_f64());
        t = r.t_end;
    }
    let wall = w0.elapsed().as_secs_f64();
    println!(
        "gsa bridge-bench: empty container (10 DEM sub-steps of 1e-4 s per step), loopback, peer mode"
    );
    report("Rust client, zenoh", rtt, wall);
    let echo = tcp_echo(steps)?;
    let wall: f64 = echo.iter().sum();
    report("raw TCP echo, 40 bytes", echo, wall);
    if let Some(py) = python {
        let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/bench/bridge_rtt.py");
        let out = std::process::Command::new(py)
            .arg(script)
            .args(["--connect", &ep, "--steps", &steps.to_string()])
            .output()
            .context("running the Python client")?;
        print!("{}", String::from_utf8_lossy(&out.stdout));
        eprint!("{}", String::from_utf8_lossy(&out.stderr));
    }
    b.stop()?;
    Ok(())
}
