//! The serving side: one worker thread per instance owns its slave and answers its queries in
//! order, so steps are applied exactly once and in sequence.

use super::config::{BridgeConfig, InstanceConfig};
use super::protocol::{StepReply, StepRequest, key};
use crate::cosim::{Slave, SlaveState};
use crate::error::{Error, Result};
use crate::variables::{Causality, absorber::MODEL};
use std::sync::mpsc;
use std::thread::JoinHandle;
use zenoh::Wait;
use zenoh::bytes::ZBytes;
use zenoh::query::Query;
use zenoh_ext::{z_deserialize, z_serialize};

fn transport(what: &str, e: impl std::fmt::Display) -> Error {
    Error::Bridge(format!("{what}: {e}"))
}

/// Log sink for progress and faults (stderr in the CLI).
pub type Log = std::sync::Arc<dyn Fn(&str) + Send + Sync>;

enum Job {
    Step(Query),
    Info(Query),
    Reset(Query),
    State(Query),
}

/// A running bridge; `stop` (or Drop) undeclares everything and closes the session.
pub struct Bridge {
    session: Option<zenoh::Session>,
    queryables: Vec<zenoh::query::Queryable<()>>,
    tokens: Vec<zenoh::liveliness::LivelinessToken>,
    workers: Vec<JoinHandle<()>>,
}

struct Served {
    id: String,
    params: Vec<(usize, f64)>,
    slave: Slave,
    next_seq: u64,
    /// The last step's request and reply, answered again for a repeated seq.
    last: Option<(StepRequest, ZBytes)>,
    failed: Option<String>,
    telemetry_every: u64,
    telemetry: Option<zenoh::pubsub::Publisher<'static>>,
    log: Log,
}

fn build(inst: &InstanceConfig, log: &Log) -> Result<(Slave, Vec<(usize, f64)>)> {
    let mut slave = Slave::new(&MODEL);
    let mut params = Vec::new();
    for (name, v) in &inst.resolved()? {
        let (i, _) = MODEL.by_name(name).expect("table names, validated");
        slave.set(i, *v)?;
        params.push((i, *v));
    }
    let id = inst.id.clone();
    let log2 = log.clone();
    slave.initialise(&mut move |m: &str| log2(&format!("{id}: {m}")))?;
    Ok((slave, params))
}

impl Served {
    fn outputs(&self) -> Vec<f64> {
        MODEL
            .variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality == Causality::Output)
            .map(|(i, _)| self.slave.get(i))
            .collect()
    }

    fn reply(q: &Query, b: ZBytes) {
        let _ = q.reply(q.key_expr().clone(), b).wait();
    }

    fn refuse(&self, q: &Query, msg: String) {
        (self.log)(&format!("{}: refused: {msg}", self.id));
        let _ = q.reply_err(z_serialize(&msg)).wait();
    }

    fn step(&mut self, q: &Query) {
        let Some(payload) = q.payload() else {
            return self.refuse(
                q,
                "a step request needs a payload (u64 seq, f64 t, f64 dt, f64 a_x, f64 a_y)".into(),
            );
        };
        let req = match StepRequest::decode(payload) {
            Ok(r) => r,
            Err(e) => return self.refuse(q, e),
        };
        if let Some((last, bytes)) = &self.last
            && last.seq == req.seq
        {
            let same = [last.t, last.dt, last.a_x, last.a_y]
                .iter()
                .zip([req.t, req.dt, req.a_x, req.a_y])
                .all(|(a, b)| a.to_bits() == b.to_bits());
            if same {
                // A retry after a lost reply: answer again, do not step again.
                return Self::reply(q, bytes.clone());
            }
            return self.refuse(
                q,
                format!("seq {} was already stepped with other inputs", req.seq),
            );
        }
        if req.seq != self.next_seq {
            return self.refuse(
                q,
                format!(
                    "seq {} out of order: expected seq {}",
                    req.seq, self.next_seq
                ),
            );
        }
        if let Some(f) = &self.failed {
            return self.refuse(
                q,
                format!("the instance failed ({f}): reset it or restore a state"),
            );
        }
        // Check both inputs before setting either: a refused step changes nothing.
        let (ix, iy) = (MODEL.index("a_x"), MODEL.index("a_y"));
        for (i, v) in [(ix, req.a_x), (iy, req.a_y)] {
            if let Err(e) = MODEL.variables[i].check(v) {
                return self.refuse(q, e.to_string());
            }
        }
        let _ = self.slave.set(ix, req.a_x);
        let _ = self.slave.set(iy, req.a_y);
        match self.slave.step(req.t, req.dt) {
            Ok(()) => {}
            Err(e @ (Error::Input { .. } | Error::State(_))) => {
                return self.refuse(q, e.to_string());
            }
            Err(e) => {
                self.failed = Some(e.to_string());
                return self.refuse(q, format!("step failed: {e}"));
            }
        }
        let reply = StepReply {
            seq: req.seq,
            t_end: self.slave.time(),
            outputs: self.outputs(),
        };
        let bytes = reply.encode();
        Self::reply(q, bytes.clone());
        self.last = Some((req, bytes.clone()));
        self.next_seq += 1;
        if let Some(p) = &self.telemetry
            && self.telemetry_every > 0
            && req.seq.is_multiple_of(self.telemetry_every)
        {
            let _ = p.put(bytes).wait();
        }
    }

    fn info(&self, q: &Query) {
        let var = |v: &crate::variables::Variable, i: usize| {
            serde_json::json!({
                "name": v.name, "unit": v.unit, "description": v.description, "value": self.slave.get(i),
            })
        };
        let pick = |c: Causality| -> Vec<serde_json::Value> {
            MODEL
                .variables
                .iter()
                .enumerate()
                .filter(|(_, v)| v.causality == c)
                .map(|(i, v)| var(v, i))
                .collect()
        };
        let info = serde_json::json!({
            "id": self.id,
            "model": MODEL.identifier,
            "guid": MODEL.guid(),
            "gsa_version": env!("CARGO_PKG_VERSION"),
            "next_seq": self.next_seq,
            "time_s": self.slave.time(),
            "failed": self.failed,
            "parameters": pick(Causality::Parameter),
            "calculated": pick(Causality::CalculatedParameter),
            "inputs": pick(Causality::Input),
            "outputs": pick(Causality::Output),
            "protocol": {
                "step_request": "(u64 seq, f64 t, f64 dt, f64 a_x, f64 a_y)",
                "step_reply": "(u64 seq, f64 t_end, list<f64> outputs in the order of `outputs`)",
                "errors": "reply error with a string",
            },
        });
        Self::reply(q, z_serialize(&info.to_string()));
    }

    fn reset(&mut self, q: &Query) {
        let inst = InstanceConfig {
            id: self.id.clone(),
            absorber_file: None,
            parameters: self
                .params
                .iter()
                .map(|(i, v)| (MODEL.variables[*i].name.to_string(), *v))
                .collect(),
        };
        match build(&inst, &self.log) {
            Ok((slave, _)) => {
                self.slave = slave;
                self.next_seq = 1;
                self.last = None;
                self.failed = None;
                Self::reply(q, z_serialize(&self.next_seq));
            }
            Err(e) => self.refuse(q, format!("reset failed: {e}")),
        }
    }

    fn state(&mut self, q: &Query) {
        let Some(payload) = q.payload() else {
            let bytes = self.slave.state().to_bytes();
            return Self::reply(q, z_serialize(&(self.next_seq, bytes)));
        };
        let (seq, bytes): (u64, Vec<u8>) = match z_deserialize(payload) {
            Ok(x) => x,
            Err(_) => {
                return self.refuse(
                    q,
                    "malformed state: expected (u64 next_seq, list<u8> state)".into(),
                );
            }
        };
        let restored = SlaveState::from_bytes(&bytes).and_then(|s| self.slave.set_state(&s));
        match restored {
            Ok(()) => {
                self.next_seq = seq;
                self.last = None;
                self.failed = None;
                Self::reply(q, z_serialize(&self.next_seq));
            }
            Err(e) => self.refuse(q, format!("state not restored: {e}")),
        }
    }
}

impl Bridge {
    /// Builds and settles every instance, then serves them on a zenoh session opened with
    /// `zenoh_config`.
    pub fn start(cfg: &BridgeConfig, zenoh_config: zenoh::Config, log: Log) -> Result<Bridge> {
        cfg.validate()?;
        let mut built = Vec::new();
        for inst in &cfg.instance {
            let (slave, params) = build(inst, &log)?;
            built.push((inst.id.clone(), slave, params));
        }
        let session = zenoh::open(zenoh_config)
            .wait()
            .map_err(|e| transport("opening the zenoh session", e))?;
        let mut b = Bridge {
            session: None,
            queryables: Vec::new(),
            tokens: Vec::new(),
            workers: Vec::new(),
        };
        let prefix = &cfg.bridge.prefix;
        for (id, slave, params) in built {
            let (tx, rx) = mpsc::channel::<Job>();
            for (what, make) in [
                ("step", Job::Step as fn(Query) -> Job),
                ("info", Job::Info),
                ("reset", Job::Reset),
                ("state", Job::State),
            ] {
                let tx = tx.clone();
                let q = session
                    .declare_queryable(key(prefix, &id, what))
                    .callback(move |q| {
                        let _ = tx.send(make(q));
                    })
                    .wait()
                    .map_err(|e| transport("declaring a queryable", e))?;
                b.queryables.push(q);
            }
            let telemetry = session
                .declare_publisher(key(prefix, &id, "telemetry"))
                .wait()
                .map_err(|e| transport("declaring the telemetry publisher", e))?;
            b.tokens.push(
                session
                    .liveliness()
                    .declare_token(key(prefix, &id, "alive"))
                    .wait()
                    .map_err(|e| transport("declaring the liveliness token", e))?,
            );
            let mut served = Served {
                id: id.clone(),
                params,
                slave,
                next_seq: 1,
                last: None,
                failed: None,
                telemetry_every: cfg.bridge.telemetry_every,
                telemetry: Some(telemetry),
                log: log.clone(),
            };
            log(&format!(
                "serving {prefix}/{id}/{{step,info,reset,state,telemetry}}"
            ));
            b.workers.push(std::thread::spawn(move || {
                while let Ok(job) = rx.recv() {
                    // A panic in one request must not take the instance down unanswered.
                    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match &job {
                        Job::Step(q) => served.step(q),
                        Job::Info(q) => served.info(q),
                        Job::Reset(q) => served.reset(q),
                        Job::State(q) => served.state(q),
                    }));
                    if r.is_err() {
                        let q = match &job {
                            Job::Step(q) | Job::Info(q) | Job::Reset(q) | Job::State(q) => q,
                        };
                        served.failed = Some("internal error".into());
                        served.refuse(q, "internal error (panic); reset the instance".into());
                    }
                }
                served.telemetry.take();
            }));
        }
        b.session = Some(session);
        Ok(b)
    }

    /// Undeclares the keys and the tokens, lets the workers finish, closes the session.
    pub fn stop(mut self) -> Result<()> {
        self.shutdown()
    }

    fn shutdown(&mut self) -> Result<()> {
        self.tokens.clear();
        // Dropping the queryables drops their callbacks and with them the job senders.
        self.queryables.clear();
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
        if let Some(s) = self.session.take() {
            s.close()
                .wait()
                .map_err(|e| transport("closing the session", e))?;
        }
        Ok(())
    }
}

impl Drop for Bridge {
    fn drop(&mut self) {
        let _ = self.shutdown();
    }
}
