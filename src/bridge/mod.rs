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

/// What the bridge and its clients fail with: transport, timeouts, malformed or refused
/// messages, zenoh configuration.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
#[error("bridge: {0}")]
pub struct BridgeError(pub String);

/// A bridge error in the crate's error type.
pub(crate) fn error(message: impl Into<String>) -> crate::error::Error {
    BridgeError(message.into()).into()
}

/// A zenoh call that failed while doing `what`.
pub(crate) fn transport(what: &str, e: impl std::fmt::Display) -> crate::error::Error {
    error(format!("{what}: {e}"))
}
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
            .map_err(|e| error(format!("zenoh config {k}: {e}")))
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
