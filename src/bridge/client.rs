//! A Rust client of the bridge (used by the tests and by anyone coupling from Rust).

use super::protocol::{self, StepReply, StepRequest, key};
use crate::error::Result;
use std::time::Duration;
use zenoh::Wait;
use zenoh::bytes::ZBytes;

/// A session bound to one instance, `<prefix>/<id>`.
pub struct Client {
    session: zenoh::Session,
    prefix: String,
    id: String,
    timeout: Duration,
    max_state_bytes: usize,
}

impl Client {
    /// Opens a zenoh session with `config` for instance `id` under `prefix`; every request
    /// waits at most `timeout` for its reply.
    pub fn connect(
        config: zenoh::Config,
        prefix: &str,
        id: &str,
        timeout: Duration,
    ) -> Result<Client> {
        let session = zenoh::open(config)
            .wait()
            .map_err(|e| crate::bridge::error(format!("opening the zenoh session: {e}")))?;
        Ok(Client {
            session,
            prefix: prefix.into(),
            id: id.into(),
            timeout,
            max_state_bytes: protocol::DEFAULT_MAX_STATE_BYTES,
        })
    }

    /// Refuse saved states larger than `n` bytes (default 64 MiB) in replies.
    pub fn with_max_state_bytes(mut self, n: usize) -> Self {
        self.max_state_bytes = n;
        self
    }

    fn query(&self, what: &str, payload: Option<ZBytes>) -> Result<ZBytes> {
        let k = key(&self.prefix, &self.id, what);
        let mut get = self.session.get(&k).timeout(self.timeout);
        if let Some(p) = payload {
            get = get.payload(p);
        }
        let replies = get.wait().map_err(|e| crate::bridge::error(format!("{k}: {e}")))?;
        match replies.recv() {
            Ok(r) => match r.result() {
                Ok(sample) => Ok(sample.payload().clone()),
                Err(e) => {
                    let msg = protocol::read_text(e.payload(), "error reply")
                        .unwrap_or_else(|m| format!("(unreadable error: {m})"));
                    Err(crate::bridge::error(format!("{k}: refused: {msg}")))
                }
            },
            Err(_) => Err(crate::bridge::error(format!(
                "{k}: no reply within {:.1} s: is the bridge running, reachable and allowing this client?",
                self.timeout.as_secs_f64()
            ))),
        }
    }

    /// One lockstep step.
    pub fn step(&self, req: &StepRequest) -> Result<StepReply> {
        let b = self.query("step", Some(req.encode()))?;
        StepReply::decode(&b).map_err(crate::bridge::error)
    }

    /// The instance's description (JSON).
    pub fn info(&self) -> Result<serde_json::Value> {
        let b = self.query("info", None)?;
        let s = protocol::read_text(&b, "info reply").map_err(crate::bridge::error)?;
        serde_json::from_str(&s).map_err(|e| crate::bridge::error(format!("info is not JSON: {e}")))
    }

    /// Rebuilds the instance from its parameters; returns the next seq (1).
    pub fn reset(&self) -> Result<u64> {
        let b = self.query("reset", None)?;
        protocol::read_seq(&b, "reset reply").map_err(crate::bridge::error)
    }

    /// Saves the instance's state: (next seq, state bytes, the FMU's serialisation).
    pub fn save(&self) -> Result<(u64, Vec<u8>)> {
        let b = self.query("state", None)?;
        protocol::read_state(&b, "state reply", self.max_state_bytes).map_err(crate::bridge::error)
    }

    /// Restores a saved state; returns the next seq.
    pub fn restore(&self, next_seq: u64, state: &[u8]) -> Result<u64> {
        let b = self.query("state", Some(protocol::state(next_seq, state)))?;
        protocol::read_seq(&b, "restore reply").map_err(crate::bridge::error)
    }

    /// Sends raw bytes to `<prefix>/<id>/<what>` and returns the raw reply (for tests of
    /// malformed payloads and of what the bridge refuses).
    pub fn raw(&self, what: &str, payload: Option<Vec<u8>>) -> Result<Vec<u8>> {
        let b = self.query(what, payload.map(ZBytes::from))?;
        Ok(b.to_bytes().into_owned())
    }

    /// Sends raw bytes as a step request (for tests of malformed payloads).
    pub fn step_raw(&self, payload: Vec<u8>) -> Result<StepReply> {
        let b = self.query("step", Some(ZBytes::from(payload)))?;
        StepReply::decode(&b).map_err(crate::bridge::error)
    }

    /// Whether the instance's liveliness token is present.
    pub fn alive(&self) -> Result<bool> {
        let k = key(&self.prefix, &self.id, "alive");
        let r = self
            .session
            .liveliness()
            .get(&k)
            .timeout(self.timeout)
            .wait()
            .map_err(|e| crate::bridge::error(format!("{k}: {e}")))?;
        Ok(r.recv().is_ok())
    }
}
