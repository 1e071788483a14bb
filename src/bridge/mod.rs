//! The zenoh bridge: absorber instances served as a lockstep co-simulation service, one
//! request/reply round trip per step (see [`protocol`] for keys and byte layouts). The
//! instances are [`crate::cosim::Slave`]s over the same variable table as the FMU; this layer
//! only validates, converts and delegates. Built with the `bridge` feature (the CLI enables it);
//! the FMU never links it.

pub mod client;
pub mod config;
pub mod protocol;
pub mod server;
pub mod wire;

pub use client::Client;
pub use config::BridgeConfig;
pub use server::Bridge;

/// The bridge's default zenoh configuration, for the CLI, tests and local use: peer mode,
/// multicast scouting off and gossip off (so it joins no network and connects to no peer by
/// itself), listening only on `listen` (loopback on a free port when empty) and connecting
/// only to `connect`. Anything else takes a configuration file (`--zenoh`).
pub fn local_config(listen: &[&str], connect: &[&str]) -> crate::error::Result<zenoh::Config> {
    let mut c = zenoh::Config::default();
    let set = |c: &mut zenoh::Config, k: &str, v: String| {
        c.insert_json5(k, &v)
            .map_err(|e| crate::error::Error::Bridge(format!("zenoh config {k}: {e}")))
    };
    let listen: Vec<&str> = if listen.is_empty() {
        vec![LOOPBACK]
    } else {
        listen.to_vec()
    };
    set(&mut c, "mode", "\"peer\"".into())?;
    set(&mut c, "scouting/multicast/enabled", "false".into())?;
    set(&mut c, "scouting/gossip/enabled", "false".into())?;
    set(
        &mut c,
        "listen/endpoints",
        serde_json::to_string(&listen).unwrap_or_default(),
    )?;
    set(
        &mut c,
        "connect/endpoints",
        serde_json::to_string(connect).unwrap_or_default(),
    )?;
    Ok(c)
}

/// Where the default configuration listens when given nothing: loopback, a free port.
pub const LOOPBACK: &str = "tcp/127.0.0.1:0";
