//! Sweeps spread over `gsa worker` processes on any number of machines, over zenoh.
//!
//! Keys (under a prefix, default `gsa/study`):
//! - `<prefix>/workers/<id>`: a worker's liveliness token, present while it runs;
//! - `<prefix>/workers/<id>/run`: its queryable. A query carries one case as JSON (the
//!   [`Case`], job and all, a record's samples inline); the reply is
//!   `{"ok": CaseResult}` or `{"err": "message"}`, also JSON.
//!
//! The coordinator hands each case to one idle worker and waits. When a worker's token goes
//! (killed, crashed, cut off) its case goes back to the front of the queue for the next idle
//! worker. Results go into the same cache as a local run, so a distributed study, a local one
//! and any mix resume from each other, and the table is the same: a case's result depends on
//! its configuration only (any thread count, any machine of the same float semantics).

use super::case::{Case, CaseResult, run_case};
use super::sweep::{Cache, FailedCase, StudyConfig, StudyReport, case_hash};
use crate::bridge::transport;
use crate::error::Result;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use zenoh::Wait;
use zenoh::bytes::ZBytes;
use zenoh::handlers::FifoChannelHandler;
use zenoh::query::Reply;
use zenoh::sample::SampleKind;

/// Default key prefix.
pub const PREFIX: &str = "gsa/study";

/// How long the coordinator waits for one case's result (s): longer than any case should take.
pub const CASE_TIMEOUT_S: u64 = 7 * 24 * 3600;

#[derive(Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Wire {
    Ok(Box<CaseResult>),
    Err(String),
}


/// What a worker did.
#[derive(Clone, Debug, Default)]
pub struct WorkerStats {
    /// Cases run.
    pub cases: usize,
}

/// Serves cases as worker `id` until `stop` is set; `log` gets one line per event.
pub fn worker(
    zenoh_config: zenoh::Config,
    prefix: &str,
    id: &str,
    stop: &AtomicBool,
    log: &dyn Fn(&str),
) -> Result<WorkerStats> {
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
        return Err(crate::error::ConfigError::new(
            "worker id",
            id,
            "must be letters, digits, '-' or '_'",
        )
        .into());
    }
    let session = zenoh::open(zenoh_config)
        .wait()
        .map_err(|e| transport("opening the zenoh session", e))?;
    let queryable = session
        .declare_queryable(format!("{prefix}/workers/{id}/run"))
        .wait()
        .map_err(|e| transport("declaring the worker's queryable", e))?;
    let _token = session
        .liveliness()
        .declare_token(format!("{prefix}/workers/{id}"))
        .wait()
        .map_err(|e| transport("declaring the worker's liveliness token", e))?;
    log(&format!("worker {id} ready under {prefix}"));
    let mut stats = WorkerStats::default();
    while !stop.load(Ordering::Relaxed) {
        let q = match queryable.recv_timeout(Duration::from_millis(200)) {
            Ok(Some(q)) => q,
            Ok(None) => continue,
            Err(e) => return Err(transport("the worker's queryable closed", e)),
        };
        let bytes = q.payload().map(|p| p.to_bytes().into_owned()).unwrap_or_default();
        let reply = match serde_json::from_slice::<Case>(&bytes) {
            Err(e) => Wire::Err(format!("not a case: {e}")),
            Ok(case) => {
                let h = case_hash(&case);
                log(&format!("running case {h} {:?}", case.values));
                let t0 = std::time::Instant::now();
                let r = run_case(&case);
                log(&format!(
                    "case {h} done in {:.1} s",
                    t0.elapsed().as_secs_f64()
                ));
                stats.cases += 1;
                match r {
                    Ok(r) => Wire::Ok(Box::new(r)),
                    Err(e) => Wire::Err(e.to_string()),
                }
            }
        };
        let body = serde_json::to_vec(&reply).expect("serialises");
        if let Err(e) = q.reply(q.key_expr().clone(), ZBytes::from(body)).wait() {
            log(&format!("reply lost: {e}"));
        }
    }
    log(&format!("worker {id} stopped after {} cases", stats.cases));
    Ok(stats)
}

/// Runs a study's uncached cases on the workers that offer themselves under `prefix`;
/// `done(i, n)` after each case, `log` for worker events.
pub fn run(
    cfg: &StudyConfig,
    out: &Path,
    zenoh_config: zenoh::Config,
    prefix: &str,
    done: &(dyn Fn(usize, usize) + Sync),
    log: &dyn Fn(&str),
) -> Result<StudyReport> {
    if let Some(e) = cfg.study.snapshots_s {
        // A worker's files would stay on its machine.
        return Err(crate::error::ConfigError::new(
            "study.snapshots_s",
            e,
            "is not offered with --distributed: run the study here to keep each case's snapshots",
        )
        .into());
    }
    let cases = cfg.cases()?;
    let cache = Cache::open(out)?;
    let mut d = Dispatch::new(cfg, &cases, &cache);
    done(d.finished, d.n);
    if !d.pending.is_empty() {
        let session = zenoh::open(zenoh_config)
            .wait()
            .map_err(|e| transport("opening the zenoh session", e))?;
        let workers = session
            .liveliness()
            .declare_subscriber(format!("{prefix}/workers/*"))
            .history(true)
            .wait()
            .map_err(|e| transport("watching the workers", e))?;
        while d.finished < d.n {
            while let Ok(Some(s)) = workers.try_recv() {
                d.membership(&s, log);
            }
            d.hand_out(&session, prefix, &cases)?;
            for (id, i, wire) in d.replies() {
                d.book(id, i, wire, &cases, &cache, done, log)?;
            }
            d.end_probation();
            d.say_waiting(log);
            std::thread::sleep(Duration::from_millis(20));
        }
    }
    // Every case is done or failed; the failed ones have no result.
    d.rep.results = d.results.into_iter().flatten().collect();
    Ok(d.rep)
}

/// A reply as it came back: None when the query ended with none (its worker went away).
type Returned = Option<std::result::Result<Wire, String>>;

/// The coordinator's books: which cases wait, which workers are idle, busy or on probation.
struct Dispatch {
    n: usize,
    results: Vec<Option<CaseResult>>,
    finished: usize,
    pending: VecDeque<usize>,
    rep: StudyReport,
    idle: BTreeSet<String>,
    alive: BTreeSet<String>,
    /// Workers whose query ended with no reply: back to work after a grace period unless
    /// their token goes in the meantime.
    probation: Vec<(String, std::time::Instant)>,
    busy: BTreeMap<String, (usize, FifoChannelHandler<Reply>)>,
    failures: Vec<u32>,
    waiting_said: bool,
}

impl Dispatch {
    fn new(cfg: &StudyConfig, cases: &[Case], cache: &Cache) -> Self {
        let n = cases.len();
        let results: Vec<Option<CaseResult>> = cases.iter().map(|c| cache.get(c)).collect();
        let cached = results.iter().filter(|r| r.is_some()).count();
        let pending = (0..n).filter(|i| results[*i].is_none()).collect();
        Dispatch {
            n,
            results,
            finished: cached,
            pending,
            rep: StudyReport {
                keys: cfg.keys(),
                results: Vec::new(),
                ran: 0,
                cached,
                requeued: 0,
                failed: Vec::new(),
            },
            idle: BTreeSet::new(),
            alive: BTreeSet::new(),
            probation: Vec::new(),
            busy: BTreeMap::new(),
            failures: vec![0u32; n],
            waiting_said: false,
        }
    }

    /// A worker's token came or went; a case on a worker that went is queued again.
    fn membership(&mut self, s: &zenoh::sample::Sample, log: &dyn Fn(&str)) {
        let Some(id) = s.key_expr().as_str().rsplit('/').next().map(String::from) else {
            return;
        };
        match s.kind() {
            SampleKind::Put => {
                log(&format!("worker {id} joined"));
                self.alive.insert(id.clone());
                if !self.busy.contains_key(&id) {
                    self.idle.insert(id);
                }
            }
            SampleKind::Delete => {
                self.idle.remove(&id);
                self.alive.remove(&id);
                if let Some((i, _)) = self.busy.remove(&id) {
                    log(&format!("worker {id} gone: case {i} queued again"));
                    self.pending.push_front(i);
                    self.rep.requeued += 1;
                } else {
                    log(&format!("worker {id} left"));
                }
            }
        }
    }

    /// One waiting case to each idle worker.
    fn hand_out(&mut self, session: &zenoh::Session, prefix: &str, cases: &[Case]) -> Result<()> {
        while !self.pending.is_empty() && !self.idle.is_empty() {
            let id = self.idle.pop_first().expect("not empty");
            let i = self.pending.pop_front().expect("not empty");
            let body = serde_json::to_vec(&cases[i]).expect("serialises");
            let rx = session
                .get(format!("{prefix}/workers/{id}/run"))
                .payload(ZBytes::from(body))
                .timeout(Duration::from_secs(CASE_TIMEOUT_S))
                .wait()
                .map_err(|e| transport("sending a case", e))?;
            self.busy.insert(id, (i, rx));
        }
        Ok(())
    }

    /// The busy workers whose query has ended, with what came back.
    fn replies(&self) -> Vec<(String, usize, Returned)> {
        let mut freed = Vec::new();
        for (id, (i, rx)) in &self.busy {
            let reply = match rx.try_recv() {
                Ok(None) => continue,
                Ok(Some(r)) => r,
                Err(_) => {
                    freed.push((id.clone(), *i, None));
                    continue;
                }
            };
            let wire = match reply.result() {
                Ok(sample) => serde_json::from_slice::<Wire>(&sample.payload().to_bytes())
                    .map_err(|e| format!("unreadable reply: {e}")),
                Err(e) => Err(format!(
                    "refused: {}",
                    String::from_utf8_lossy(&e.payload().to_bytes())
                )),
            };
            freed.push((id.clone(), *i, Some(wire)));
        }
        freed
    }

    /// Books what case `i` on worker `id` returned: a result is cached, a failure reported
    /// (it fails the same anywhere), a lost or unreadable reply queued again (three times at
    /// most).
    #[allow(clippy::too_many_arguments)]
    fn book(
        &mut self,
        id: String,
        i: usize,
        wire: Returned,
        cases: &[Case],
        cache: &Cache,
        done: &(dyn Fn(usize, usize) + Sync),
        log: &dyn Fn(&str),
    ) -> Result<()> {
        self.busy.remove(&id);
        match wire {
            Some(Ok(Wire::Ok(r))) => {
                cache.put(&cases[i], &r)?;
                self.results[i] = Some(*r);
                self.finished += 1;
                self.rep.ran += 1;
                done(self.finished, self.n);
                self.idle.insert(id);
            }
            Some(Ok(Wire::Err(m))) => {
                log(&format!("case {i} on worker {id} failed: {m}"));
                self.rep.failed.push(FailedCase::of(&cases[i], m));
                self.finished += 1;
                done(self.finished, self.n);
                self.idle.insert(id);
            }
            Some(Err(m)) => {
                self.failures[i] += 1;
                if self.failures[i] >= 3 {
                    return Err(crate::bridge::error(format!(
                        "case {i}: {m}, three times; last on worker {id}"
                    )));
                }
                log(&format!("case {i} on worker {id}: {m}; queued again"));
                self.pending.push_front(i);
                self.rep.requeued += 1;
                self.idle.insert(id);
            }
            None => {
                log(&format!("case {i} on worker {id}: no reply; queued again"));
                self.pending.push_front(i);
                self.rep.requeued += 1;
                self.probation.push((id, std::time::Instant::now()));
            }
        }
        Ok(())
    }

    /// Workers on probation for 2 s and still alive go back to work.
    fn end_probation(&mut self) {
        let (alive, busy, idle) = (&self.alive, &self.busy, &mut self.idle);
        self.probation.retain(|(id, since)| {
            if since.elapsed() < Duration::from_secs(2) {
                return true;
            }
            if alive.contains(id) && !busy.contains_key(id) {
                idle.insert(id.clone());
            }
            false
        });
    }

    /// Says once that no worker is there.
    fn say_waiting(&mut self, log: &dyn Fn(&str)) {
        if self.busy.is_empty() && self.idle.is_empty() && !self.waiting_said {
            log("waiting for workers (start `gsa worker` with the same zenoh endpoints)");
            self.waiting_said = true;
        } else if !self.busy.is_empty() {
            self.waiting_said = false;
        }
    }
}
