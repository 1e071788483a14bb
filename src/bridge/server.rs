//! The serving side: one worker thread per instance owns its slave and answers its queries in
//! order, so steps are applied exactly once and in sequence. Each instance's queue is bounded:
//! a request that finds it full is refused at once. Replies carry the instance's own key, and
//! step, reset and state refuse wildcard key expressions.

use super::config::{BridgeConfig, InstanceConfig};
use super::protocol::{self, StepReply, StepRequest, key};
use crate::cosim::{Slave, SlaveState};
use super::transport;
use crate::error::Result;
use crate::variables::{Causality, absorber::MODEL};
use std::path::Path;
use std::sync::mpsc;
use std::thread::JoinHandle;
use zenoh::Wait;
use zenoh::bytes::ZBytes;
use zenoh::query::Query;


/// Log sink for progress and faults (stderr in the CLI).
pub type Log = std::sync::Arc<dyn Fn(&str) + Send + Sync>;

enum Job {
    Step(Query),
    Info(Query),
    Reset(Query),
    State(Query),
}

impl Job {
    fn query(&self) -> &Query {
        match self {
            Job::Step(q) | Job::Info(q) | Job::Reset(q) | Job::State(q) => q,
        }
    }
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
    /// `<prefix>/<id>`: replies go out on `<base>/<what>`.
    base: String,
    max_state_bytes: usize,
    params: Vec<(usize, f64)>,
    slave: Slave,
    next_seq: u64,
    /// The last step's request and reply, answered again for a repeated seq.
    last: Option<(StepRequest, ZBytes)>,
    failed: Option<String>,
    telemetry_every: u64,
    telemetry: Option<zenoh::pubsub::Publisher<'static>>,
    log: Log,
    /// VTK snapshots of the charge when `snapshots_s` > 0: `<id>.snapshots/` under
    /// `bridge.snapshots_dir`.
    snapshots: Option<crate::jobs::snapshots::SnapshotWriter>,
    snapshots_dir: std::path::PathBuf,
}

/// The snapshots `snapshots_s` asks of instance `id` (none at 0), into `<id>.snapshots/`
/// under `root`.
fn snapshots(
    root: &Path,
    id: &str,
    slave: &Slave,
) -> Result<Option<crate::jobs::snapshots::SnapshotWriter>> {
    crate::jobs::snapshots::SnapshotWriter::for_slave(slave, &root.join(format!("{id}.snapshots")))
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

    fn reply(&self, q: &Query, what: &str, b: ZBytes) {
        let _ = q.reply(format!("{}/{what}", self.base), b).wait();
    }

    fn refuse(&self, q: &Query, msg: String) {
        (self.log)(&format!("{}: refused: {msg}", self.id));
        let _ = q.reply_err(protocol::text(&msg)).wait();
    }

    /// Whether `q` names this instance's `what` key exactly (no wildcard); refuses it if not.
    fn exact(&self, q: &Query, what: &str) -> bool {
        let own = format!("{}/{what}", self.base);
        if q.key_expr().as_str() == own {
            return true;
        }
        self.refuse(
            q,
            format!(
                "{what} must name one instance exactly ({own}), not {}",
                q.key_expr().as_str()
            ),
        );
        false
    }

    fn step(&mut self, q: &Query) {
        if !self.exact(q, "step") {
            return;
        }
        let Some(payload) = q.payload() else {
            return self.refuse(
                q,
                "a step request needs a payload (u64 seq, f64 t, f64 dt, f64 a_x, f64 a_y[, f64 theta, f64 theta_dot, f64 theta_ddot])".into(),
            );
        };
        let req = match StepRequest::decode(payload) {
            Ok(r) => r,
            Err(e) => return self.refuse(q, e),
        };
        if let Some((last, bytes)) = &self.last
            && last.seq == req.seq
        {
            let same = last.seq == req.seq
                && [last.t, last.dt]
                    .iter()
                    .zip([req.t, req.dt])
                    .chain(last.inputs().iter().map(|x| &x.1).zip(req.inputs().map(|x| x.1)))
                    .all(|(a, b)| a.to_bits() == b.to_bits());
            if same {
                // A retry after a lost reply: answer again, do not step again.
                return self.reply(q, "step", bytes.clone());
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
        // Check every input before setting any: a refused step changes nothing.
        let inputs = req.inputs().map(|(name, v)| (MODEL.index(name), v));
        for &(i, v) in &inputs {
            if let Err(e) = MODEL.variables[i].check(v) {
                return self.refuse(q, e.to_string());
            }
        }
        // A refused step changes nothing: the inputs go back to what they were.
        let before = inputs.map(|(i, _)| (i, self.slave.get(i)));
        for &(i, v) in &inputs {
            let _ = self.slave.set(i, v);
        }
        match self.slave.step(req.t, req.dt) {
            Ok(()) => {
                if let (Some(w), Some(a)) = (self.snapshots.as_mut(), self.slave.absorber()) {
                    if let Err(e) = w.offer(a) {
                        // As a failed write stops a gsa run: the step is kept, the instance stops.
                        self.failed = Some(format!("snapshots: {e}"));
                        return self.refuse(q, format!("step done, snapshots failed: {e}"));
                    }
                }
            }
            Err(e) if e.is_refusal() => {
                for &(i, v) in &before {
                    let _ = self.slave.set(i, v);
                }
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
        self.reply(q, "step", bytes.clone());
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
                "step_request": "(u64 seq, f64 t, f64 dt, f64 a_x, f64 a_y) in 40 bytes (level floor), or the same then (f64 theta, f64 theta_dot, f64 theta_ddot) in 64",
                "step_reply": "(u64 seq, f64 t_end, list<f64> outputs in the order of `outputs`)",
                "errors": "reply error with a string",
            },
        });
        self.reply(q, "info", protocol::text(&info.to_string()));
    }

    fn reset(&mut self, q: &Query) {
        if !self.exact(q, "reset") {
            return;
        }
        let inst = InstanceConfig {
            id: self.id.clone(),
            absorber_file: None,
            parameters: self
                .params
                .iter()
                .map(|(i, v)| (MODEL.variables[*i].name.to_string(), *v))
                .collect(),
        };
        let root = self.snapshots_dir.clone();
        match build(&inst, &self.log).and_then(|(slave, p)| Ok((snapshots(&root, &self.id, &slave)?, slave, p))) {
            Ok((snaps, slave, _)) => {
                self.snapshots = snaps;
                self.slave = slave;
                self.next_seq = 1;
                self.last = None;
                self.failed = None;
                self.reply(q, "reset", protocol::seq(self.next_seq));
            }
            Err(e) => self.refuse(q, format!("reset failed: {e}")),
        }
    }

    fn state(&mut self, q: &Query) {
        if !self.exact(q, "state") {
            return;
        }
        let Some(payload) = q.payload() else {
            let bytes = self.slave.state().to_bytes();
            return self.reply(q, "state", protocol::state(self.next_seq, &bytes));
        };
        let (seq, bytes) = match protocol::read_state(
            payload,
            "state, expected (u64 next_seq, list<u8> state)",
            self.max_state_bytes,
        ) {
            Ok(x) => x,
            Err(e) => return self.refuse(q, e),
        };
        if seq == 0 {
            return self.refuse(q, "next_seq must be >= 1".into());
        }
        let restored = SlaveState::from_bytes(&bytes).and_then(|s| self.slave.set_state(&s));
        match restored {
            Ok(()) => {
                self.next_seq = seq;
                self.last = None;
                self.failed = None;
                self.reply(q, "state", protocol::seq(self.next_seq));
            }
            Err(e) => self.refuse(q, format!("state not restored: {e}")),
        }
    }
}

/// Whether another session already serves `<prefix>/<id>` (its liveliness token answers).
fn already_served(session: &zenoh::Session, prefix: &str, id: &str) -> Result<bool> {
    let replies = session
        .liveliness()
        .get(key(prefix, id, "alive"))
        .timeout(std::time::Duration::from_millis(ALIVE_CHECK_MS))
        .wait()
        .map_err(|e| transport("asking who serves the instance", e))?;
    Ok(replies.recv().is_ok_and(|r| r.result().is_ok()))
}

/// How long the start waits for an existing instance's liveliness token (ms).
const ALIVE_CHECK_MS: u64 = 1000;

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
            if already_served(&session, prefix, &id)? {
                return Err(crate::bridge::error(format!(
                    "instance {prefix}/{id} is already served by another bridge on this \
                     network: refusing to serve it twice (give this one another id or prefix)"
                )));
            }
            let (tx, rx) = mpsc::sync_channel::<Job>(cfg.bridge.queue_capacity);
            for (what, make) in [
                ("step", Job::Step as fn(Query) -> Job),
                ("info", Job::Info),
                ("reset", Job::Reset),
                ("state", Job::State),
            ] {
                let tx = tx.clone();
                let capacity = cfg.bridge.queue_capacity;
                let q = session
                    .declare_queryable(key(prefix, &id, what))
                    .callback(move |q| {
                        if let Err(mpsc::TrySendError::Full(job)) = tx.try_send(make(q)) {
                            let q = job.query();
                            let msg = format!(
                                "queue full ({capacity} requests waiting): retry later"
                            );
                            let _ = q.reply_err(protocol::text(&msg)).wait();
                        }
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
            let root = cfg.bridge.snapshots_dir.clone();
            let snaps = snapshots(&root, &id, &slave)?;
            if snaps.is_some() {
                log(&format!("{id}: VTK snapshots into {}", root.join(format!("{id}.snapshots")).display()));
            }
            let mut served = Served {
                snapshots: snaps,
                snapshots_dir: root,
                id: id.clone(),
                base: format!("{prefix}/{id}"),
                max_state_bytes: cfg.bridge.max_state_bytes,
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
                        served.failed = Some("internal error".into());
                        served.refuse(job.query(), "internal error (panic); reset the instance".into());
                    }
                }
                served.telemetry.take();
            }));
        }
        b.session = Some(session);
        Ok(b)
    }

    /// The bridge's zenoh session (to declare more on it, or look at the network from it).
    pub fn session(&self) -> &zenoh::Session {
        self.session.as_ref().expect("the session lives until stop")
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
