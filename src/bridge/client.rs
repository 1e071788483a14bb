//! A Rust client of the bridge (used by the tests and by anyone coupling from Rust).

use super::protocol::{StepReply, StepRequest, key};
use crate::error::{Error, Result};
use std::time::Duration;
use zenoh::Wait;
use zenoh::bytes::ZBytes;
use zenoh_ext::{z_deserialize, z_serialize};

/// A session bound to one instance, `<prefix>/<id>`.
pub struct Client {
    session: zenoh::Session,
    prefix: String,
    id: String,
    timeout: Duration,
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
            .map_err(|e| Error::Bridge(format!("opening the zenoh session: {e}")))?;
        Ok(Client {
            session,
            prefix: prefix.into(),
            id: id.into(),
            timeout,
        })
    }

    fn query(&self, what: &str, payload: Option<ZBytes>) -> Result<ZBytes> {
        let k = key(&self.prefix, &self.id, what);
        let mut get = self.session.get(&k).timeout(self.timeout);
        if let Some(p) = payload {
            get = get.payload(p);
        }
        let replies = get.wait().map_err(|e| Error::Bridge(format!("{k}: {e}")))?;
        match replies.recv() {
            Ok(r) => match r.result() {
                Ok(sample) => Ok(sample.payload().clone()),
                Err(e) => {
                    let msg: String =
                        z_deserialize(e.payload()).unwrap_or_else(|_| "(unreadable error)".into());
                    Err(Error::Bridge(format!("{k}: refused: {msg}")))
                }
            },
            Err(_) => Err(Error::Bridge(format!(
                "{k}: no reply within {:.1} s: is the bridge running, reachable and allowing this client?",
                self.timeout.as_secs_f64()
            ))),
        }
    }

    /// One lockstep step.
    pub fn step(&self, req: &StepRequest) -> Result<StepReply> {
        let b = self.query("step", Some(req.encode()))?;
        StepReply::decode(&b).map_err(Error::Bridge)
    }

    /// The instance's description (JSON).
    pub fn info(&self) -> Result<serde_json::Value> {
        let b = self.query("info", None)?;
        let s: String = z_deserialize(&b).map_err(|_| Error::Bridge("malformed info".into()))?;
        serde_json::from_str(&s).map_err(|e| Error::Bridge(format!("info is not JSON: {e}")))
    }

    /// Rebuilds the instance from its parameters; returns the next seq (1).
    pub fn reset(&self) -> Result<u64> {
        let b = self.query("reset", None)?;
        z_deserialize(&b).map_err(|_| Error::Bridge("malformed reset reply".into()))
    }

    /// Saves the instance's state: (next seq, state bytes, the FMU's serialisation).
    pub fn save(&self) -> Result<(u64, Vec<u8>)> {
        let b = self.query("state", None)?;
        z_deserialize(&b).map_err(|_| Error::Bridge("malformed state reply".into()))
    }

    /// Restores a saved state; returns the next seq.
    pub fn restore(&self, next_seq: u64, state: &[u8]) -> Result<u64> {
        let b = self.query("state", Some(z_serialize(&(next_seq, state.to_vec()))))?;
        z_deserialize(&b).map_err(|_| Error::Bridge("malformed restore reply".into()))
    }

    /// Sends raw bytes as a step request (for tests of malformed payloads).
    pub fn step_raw(&self, payload: Vec<u8>) -> Result<StepReply> {
        let b = self.query("step", Some(ZBytes::from(payload)))?;
        StepReply::decode(&b).map_err(Error::Bridge)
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
            .map_err(|e| Error::Bridge(format!("{k}: {e}")))?;
        Ok(r.recv().is_ok())
    }
}
