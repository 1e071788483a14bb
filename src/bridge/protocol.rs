//! The bridge's wire protocol: key expressions and payloads in zenoh's own serialisation
//! (zenoh-ext `z_serialize`: little-endian numbers, tuples as their fields in order, sequences
//! and strings as a LEB128 count then the items). Layouts, byte offsets from 0:
//!
//! - step request, `<prefix>/<id>/step`: (u64 seq, f64 t, f64 dt, f64 a_x, f64 a_y), 40 bytes:
//!   seq 0..8, t 8..16, dt 16..24, a_x 24..32, a_y 32..40 (s, s, m/s^2, m/s^2).
//! - step reply: (u64 seq, f64 t_end, list<f64> outputs): seq 0..8, t_end 8..16, LEB128 count,
//!   then the outputs in the order `info` lists them (the variable table's outputs: F_x, F_y
//!   in N first).
//! - an error reply (zenoh reply error) carries a string: LEB128 length, then UTF-8.
//! - state (`<prefix>/<id>/state`): query without payload -> (u64 next_seq, list<u8> state);
//!   query with that payload -> restores it, replies (u64 next_seq).
//! - reset (`<prefix>/<id>/reset`): rebuilds and settles the charge, replies (u64 next_seq).
//! - info (`<prefix>/<id>/info`): a string, JSON (parameters, variables with units, version,
//!   next_seq, time, protocol).
//! - telemetry (`<prefix>/<id>/telemetry`, published): (u64 seq, f64 t_end, list<f64> outputs)
//!   every `telemetry_every` steps.
//! - liveliness token `<prefix>/<id>/alive` while the instance is served.

use zenoh::bytes::ZBytes;
use zenoh_ext::{z_deserialize, z_serialize};

/// One lockstep request.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRequest {
    /// Sequence number: 1 for the first step after start or reset, then +1.
    pub seq: u64,
    /// Time at the step start (s); must be the instance's time.
    pub t: f64,
    /// Step (s).
    pub dt: f64,
    /// Absolute horizontal acceleration of the structure at the track (m/s^2).
    pub a_x: f64,
    /// Absolute vertical acceleration, gravity excluded (m/s^2).
    pub a_y: f64,
}

/// One lockstep reply.
#[derive(Clone, Debug, PartialEq)]
pub struct StepReply {
    /// The request's sequence number.
    pub seq: u64,
    /// Time at the step end (s).
    pub t_end: f64,
    /// The outputs, in the order of the variable table (F_x, F_y in N first).
    pub outputs: Vec<f64>,
}

impl StepRequest {
    /// zenoh-serialised bytes.
    pub fn encode(&self) -> ZBytes {
        z_serialize(&(self.seq, self.t, self.dt, self.a_x, self.a_y))
    }
    /// Parses a request payload.
    pub fn decode(b: &ZBytes) -> Result<Self, String> {
        let (seq, t, dt, a_x, a_y): (u64, f64, f64, f64, f64) = z_deserialize(b).map_err(|_| {
            format!(
                "malformed step request ({} bytes): expected (u64 seq, f64 t, f64 dt, f64 a_x, f64 a_y), 40 bytes",
                b.len()
            )
        })?;
        Ok(StepRequest {
            seq,
            t,
            dt,
            a_x,
            a_y,
        })
    }
}

impl StepReply {
    /// zenoh-serialised bytes.
    pub fn encode(&self) -> ZBytes {
        z_serialize(&(self.seq, self.t_end, self.outputs.clone()))
    }
    /// Parses a reply payload.
    pub fn decode(b: &ZBytes) -> Result<Self, String> {
        let (seq, t_end, outputs): (u64, f64, Vec<f64>) =
            z_deserialize(b).map_err(|_| "malformed step reply".to_string())?;
        Ok(StepReply {
            seq,
            t_end,
            outputs,
        })
    }
}

/// Key of an instance's endpoint: `<prefix>/<id>/<what>`.
pub fn key(prefix: &str, id: &str, what: &str) -> String {
    format!("{prefix}/{id}/{what}")
}
