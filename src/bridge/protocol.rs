//! The bridge's wire protocol: key expressions and payloads in zenoh's own serialisation
//! (zenoh-ext `z_serialize`: little-endian numbers, tuples as their fields in order, sequences
//! and strings as a LEB128 count then the items), parsed by hand in [`super::wire`] with every
//! length checked against the bytes present and a cap. Layouts, byte offsets from 0:
//!
//! - step request, `<prefix>/<id>/step`, one of two layouts told apart by their length:
//!   - 40 bytes, (u64 seq, f64 t, f64 dt, f64 a_x, f64 a_y): seq 0..8, t 8..16, dt 16..24,
//!     a_x 24..32, a_y 32..40 (s, s, m/s^2, m/s^2); a floor that stays level (theta = 0);
//!   - 64 bytes, the same then (f64 theta, f64 theta_dot, f64 theta_ddot): theta 40..48,
//!     theta_dot 48..56, theta_ddot 56..64 (rad, rad/s, rad/s^2), the floor's tilt at the
//!     step start; theta_ddot is held over the step.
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
//!
//! Replies carry the instance's own key. step, reset and state must name one instance: a
//! query whose key expression is a wildcard is refused (info answers wildcards, one reply per
//! instance on its own key).

use super::wire::{Reader, Writer};
use zenoh::bytes::ZBytes;

/// The most outputs a step reply may list.
pub const MAX_OUTPUTS: usize = 4096;
/// The most bytes of a text payload (info, error messages).
pub const MAX_TEXT_BYTES: usize = 1 << 20;
/// The default cap on a saved state's bytes (64 MiB: the lab prototype's whole charge takes
/// about 5 MiB); `[bridge] max_state_bytes` and [`super::Client::with_max_state_bytes`]
/// change it.
pub const DEFAULT_MAX_STATE_BYTES: usize = 64 << 20;

/// One lockstep request.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepRequest {
    /// Sequence number: 1 for the first step after start or reset, then +1.
    pub seq: u64,
    /// Time at the step start (s); must be the instance's time.
    pub t: f64,
    /// Step (s).
    pub dt: f64,
    /// Absolute horizontal acceleration of the structure at the mounting point (m/s^2).
    pub a_x: f64,
    /// Absolute vertical acceleration, gravity excluded (m/s^2).
    pub a_y: f64,
    /// Tilt of the floor about the cylinder axis (rad); 0 for a level floor.
    pub theta: f64,
    /// Its rate (rad/s).
    pub theta_dot: f64,
    /// Its angular acceleration, held over the step (rad/s^2).
    pub theta_ddot: f64,
}

/// Bytes of a step request without the rotation (theta = 0).
pub const STEP_REQUEST_LEVEL_BYTES: usize = 40;
/// Bytes of a step request with the rotation.
pub const STEP_REQUEST_TILT_BYTES: usize = 64;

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

fn bytes_of(b: &ZBytes) -> std::borrow::Cow<'_, [u8]> {
    b.to_bytes()
}

impl StepRequest {
    /// The inputs, in the variable table's names.
    pub fn inputs(&self) -> [(&'static str, f64); 5] {
        [
            ("a_x", self.a_x),
            ("a_y", self.a_y),
            ("theta", self.theta),
            ("theta_dot", self.theta_dot),
            ("theta_ddot", self.theta_ddot),
        ]
    }
    /// True when the floor is level and still: the 40-byte layout carries it.
    pub fn is_level(&self) -> bool {
        [self.theta, self.theta_dot, self.theta_ddot].iter().all(|x| x.to_bits() == 0)
    }
    /// Payload bytes: 40 for a level floor (understood by every bridge), else 64.
    pub fn encode(&self) -> ZBytes {
        let mut w = Writer::default().u64(self.seq).f64(self.t).f64(self.dt).f64(self.a_x).f64(self.a_y);
        if !self.is_level() {
            w = w.f64(self.theta).f64(self.theta_dot).f64(self.theta_ddot);
        }
        ZBytes::from(w.0)
    }
    /// Parses a request payload: exactly 40 bytes (theta = 0) or 64.
    pub fn decode(b: &ZBytes) -> Result<Self, String> {
        let b = bytes_of(b);
        let what = "step request, expected (u64 seq, f64 t, f64 dt, f64 a_x, f64 a_y) in 40 bytes \
                    or the same then (f64 theta, f64 theta_dot, f64 theta_ddot) in 64";
        if b.len() != STEP_REQUEST_LEVEL_BYTES && b.len() != STEP_REQUEST_TILT_BYTES {
            return Err(format!("malformed {what} ({} bytes)", b.len()));
        }
        let mut r = Reader::new(&b, what);
        let mut req = StepRequest {
            seq: r.u64("seq")?,
            t: r.f64("t")?,
            dt: r.f64("dt")?,
            a_x: r.f64("a_x")?,
            a_y: r.f64("a_y")?,
            ..StepRequest::default()
        };
        if b.len() == STEP_REQUEST_TILT_BYTES {
            req.theta = r.f64("theta")?;
            req.theta_dot = r.f64("theta_dot")?;
            req.theta_ddot = r.f64("theta_ddot")?;
        }
        r.end()?;
        Ok(req)
    }
}

impl StepReply {
    /// Payload bytes.
    pub fn encode(&self) -> ZBytes {
        ZBytes::from(Writer::default().u64(self.seq).f64(self.t_end).f64s(&self.outputs).0)
    }
    /// Parses a reply payload (at most [`MAX_OUTPUTS`] outputs).
    pub fn decode(b: &ZBytes) -> Result<Self, String> {
        let b = bytes_of(b);
        let mut r = Reader::new(&b, "step reply");
        let reply = StepReply {
            seq: r.u64("seq")?,
            t_end: r.f64("t_end")?,
            outputs: r.f64s("outputs", MAX_OUTPUTS)?,
        };
        r.end()?;
        Ok(reply)
    }
}

/// A text payload (info JSON, error messages).
pub fn text(s: &str) -> ZBytes {
    ZBytes::from(Writer::default().string(s).0)
}

/// Parses a text payload of at most [`MAX_TEXT_BYTES`].
pub fn read_text(b: &ZBytes, what: &'static str) -> Result<String, String> {
    let b = bytes_of(b);
    let mut r = Reader::new(&b, what);
    let s = r.string("text", MAX_TEXT_BYTES)?;
    r.end()?;
    Ok(s)
}

/// A `u64 next_seq` payload (reset and restore replies).
pub fn seq(next_seq: u64) -> ZBytes {
    ZBytes::from(Writer::default().u64(next_seq).0)
}

/// Parses a `u64 next_seq` payload.
pub fn read_seq(b: &ZBytes, what: &'static str) -> Result<u64, String> {
    let b = bytes_of(b);
    let mut r = Reader::new(&b, what);
    let n = r.u64("next_seq")?;
    r.end()?;
    Ok(n)
}

/// A `(u64 next_seq, list<u8> state)` payload.
pub fn state(next_seq: u64, bytes: &[u8]) -> ZBytes {
    ZBytes::from(Writer::default().u64(next_seq).bytes(bytes).0)
}

/// Parses a `(u64 next_seq, list<u8> state)` payload whose state has at most `max_bytes`.
pub fn read_state(b: &ZBytes, what: &'static str, max_bytes: usize) -> Result<(u64, Vec<u8>), String> {
    let b = bytes_of(b);
    let mut r = Reader::new(&b, what);
    let n = r.u64("next_seq")?;
    let s = r.bytes("state", max_bytes)?.to_vec();
    r.end()?;
    Ok((n, s))
}

/// Key of an instance's endpoint: `<prefix>/<id>/<what>`.
pub fn key(prefix: &str, id: &str, what: &str) -> String {
    format!("{prefix}/{id}/{what}")
}
