//! The zenoh bridge: absorber instances served as a lockstep co-simulation service, one
//! request/reply round trip per step (see [`protocol`] for keys and byte layouts). The
//! instances are [`crate::cosim::Slave`]s over the same variable table as the FMU; this layer
//! only validates, converts and delegates. Built with the `bridge` feature (the CLI enables it);
//! the FMU never links it.

pub mod client;
pub mod config;
pub mod protocol;
pub mod server;

pub use client::Client;
pub use config::BridgeConfig;
pub use server::Bridge;

/// A zenoh configuration for tests and local use: peer mode, no multicast scouting, listening
/// on `listen` (e.g. "tcp/127.0.0.1:7447") and/or connecting to `connect`.
pub fn local_config(listen: &[&str], connect: &[&str]) -> crate::error::Result<zenoh::Config> {
    let mut c = zenoh::Config::default();
    let set = |c: &mut zenoh::Config, k: &str, v: String| {
        c.insert_json5(k, &v)
            .map_err(|e| crate::error::Error::Bridge(format!("zenoh config {k}: {e}")))
    };
    set(&mut c, "mode", "\"peer\"".into())?;
    set(&mut c, "scouting/multicast/enabled", "false".into())?;
    set(
        &mut c,
        "listen/endpoints",
        serde_json::to_string(listen).unwrap_or_default(),
    )?;
    set(
        &mut c,
        "connect/endpoints",
        serde_json::to_string(connect).unwrap_or_default(),
    )?;
    Ok(c)
}
