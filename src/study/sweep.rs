//! `gsa study`: a grid or list over any key of the job (absorber keys by default), cases
//! checked before any runs, run in parallel across rayon's pool, each result cached under a
//! hash of its full configuration so an interrupted or extended study runs only what is new.
//! Loading: free decay from one or more amplitudes (`[decay]` and `study.amplitudes_m`) or
//! ground motion (`[run]`: sine, stepped sine sweep, record, white noise). SI units.
//!
//! ```toml
//! [absorber.charge]
//! slice_length_m = 0.02
//! [decay]
//! duration_s = 8.0
//! [study]
//! amplitudes_m = [0.065]
//! grid = { "charge.fill_level" = [0.0, 0.01, 0.02], "track.radius_m" = [0.5, 0.7] }
//! ```
//!
//! A key's first segment may name the job's section: `absorber.`, `structure.`, `decay.` or
//! `run.` (e.g. `run.ground.frequency_hz`); any other key is an absorber key.

pub use super::case::{Case, CaseJob, CaseResult};
use crate::config::{AbsorberConfig, StructureConfig};
use crate::error::{ConfigError, Error, Result};
use crate::jobs::{DecayJob, DecaySettings, RunJob, RunSettings};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// A study file.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyConfig {
    /// The base absorber every case starts from.
    #[serde(default)]
    pub absorber: AbsorberConfig,
    /// The structure (default: the lab prototype's strip).
    #[serde(default)]
    pub structure: StructureConfig,
    /// Free-decay settings (the amplitude comes from `study.amplitudes_m`); the loading when
    /// `[run]` is absent.
    #[serde(default)]
    pub decay: Option<DecaySettings>,
    /// Ground motion and run settings, as in `gsa run`: the loading when given.
    #[serde(default)]
    pub run: Option<RunSettings>,
    /// The sweep.
    pub study: Sweep,
}

/// The sweep: every entry of `list` (or one empty entry) combined with every combination of
/// the `grid` values and, for free decay, every amplitude.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Initial displacements of the absorber floor (m), free decay only; default:
    /// decay.initial_displacement_m.
    #[serde(default)]
    pub amplitudes_m: Vec<f64>,
    /// Keys and the values each takes; every combination is a case.
    #[serde(default)]
    pub grid: BTreeMap<String, Vec<f64>>,
    /// Cases given one by one, each a table of key = value (all with the same keys).
    #[serde(default)]
    pub list: Vec<BTreeMap<String, f64>>,
    /// Cases (0-based, in table order) whose time histories are charted; default: the best
    /// and the worst.
    #[serde(default)]
    pub history_cases: Vec<usize>,
    /// Seconds of simulated time between VTK snapshots of each case (off when absent): each
    /// case's folder `cases/<hash>/` gets its snapshots, dissipation maps, time series and
    /// viewer (`view.html`), linked from index.html. A cached case without them runs again.
    #[serde(default)]
    pub snapshots_s: Option<f64>,
}

fn bad(field: &str, value: impl std::fmt::Display, why: &str) -> Error {
    ConfigError::new(field, value, why.to_string()).into()
}

/// `job` (as JSON) with `key` (dotted, see the module docs) set to `value`; unknown keys are
/// refused by name.
fn set_key(job: &mut serde_json::Value, key: &str, value: f64) -> Result<()> {
    let field = format!("study.\"{key}\"");
    let sections = ["absorber", "structure", "decay", "run"];
    let (path, integer) = match key.split('.').next() {
        Some(first) if sections.contains(&first) => (key.to_string(), false),
        // An absorber setting: the one definition says whether it is a whole number.
        _ => (
            format!("absorber.{key}"),
            crate::config::settings::by_key(key).is_some_and(|s| s.integer),
        ),
    };
    crate::config::assign_as(job, &path, Some(value), integer).map_err(|e| {
        let why = if e.allowed.contains("whole number") {
            e.allowed
        } else {
            "is not a number key of the study's job".into()
        };
        bad(&field, value, &why)
    })
}

/// Where a case error came from.
fn in_case(e: Error, values: &[f64], amp: Option<f64>) -> Error {
    e.renamed(|field| match amp {
        Some(a) => format!("{field} (case {values:?}, amplitude {a} m)"),
        None => format!("{field} (case {values:?})"),
    })
}

impl StudyConfig {
    /// The table's key columns: the list's keys, then the grid's.
    pub fn keys(&self) -> Vec<String> {
        let mut k: Vec<String> = self
            .study
            .list
            .first()
            .map(|e| e.keys().cloned().collect())
            .unwrap_or_default();
        k.extend(self.study.grid.keys().cloned());
        k
    }

    /// Every case, each validated: the error names the problem before anything runs.
    pub fn cases(&self) -> Result<Vec<Case>> {
        let st = &self.study;
        if st.grid.is_empty() && st.list.is_empty() {
            return Err(bad(
                "study.grid",
                "{}",
                "must name at least one key (or give study.list)",
            ));
        }
        for (k, vals) in &st.grid {
            if vals.is_empty() {
                return Err(bad(
                    &format!("study.grid.\"{k}\""),
                    "[]",
                    "must list at least one value",
                ));
            }
        }
        if let Some(first) = st.list.first() {
            for (i, e) in st.list.iter().enumerate() {
                if e.keys().ne(first.keys()) {
                    return Err(bad(
                        &format!("study.list[{i}]"),
                        format!("{:?}", e.keys().collect::<Vec<_>>()),
                        &format!("must set the same keys as study.list[0]: {:?}", first.keys().collect::<Vec<_>>()),
                    ));
                }
                if let Some(k) = e.keys().find(|k| st.grid.contains_key(*k)) {
                    return Err(bad(&format!("study.list[{i}].\"{k}\""), k, "is also a grid key"));
                }
            }
        }
        if self.run.is_some() && self.decay.is_some() {
            return Err(bad(
                "decay",
                "[decay] and [run]",
                "give one loading: [decay] (free decay) or [run] (ground motion)",
            ));
        }
        if self.run.is_some() && !st.amplitudes_m.is_empty() {
            return Err(bad(
                "study.amplitudes_m",
                format!("{:?}", st.amplitudes_m),
                "is for free decay; a forced study sets run.initial_displacement_m",
            ));
        }
        // The base job: a record is read once and carried inline (see GroundConfig::Samples).
        let base = match &self.run {
            Some(r) => {
                let mut r = r.clone();
                r.ground = r.ground.embedded()?;
                CaseJob::Forced(RunJob {
                    absorber: self.absorber.clone(),
                    structure: self.structure.clone(),
                    run: r,
                })
            }
            None => CaseJob::Decay(DecayJob {
                absorber: self.absorber.clone(),
                structure: self.structure.clone(),
                decay: self.decay.clone().unwrap_or_default(),
            }),
        };
        let amps: Vec<Option<f64>> = match &base {
            CaseJob::Forced(_) => vec![None],
            CaseJob::Decay(d) if st.amplitudes_m.is_empty() => {
                vec![Some(d.decay.initial_displacement_m)]
            }
            CaseJob::Decay(_) => st.amplitudes_m.iter().map(|a| Some(*a)).collect(),
        };
        let mut combos: Vec<Vec<(String, f64)>> = if st.list.is_empty() {
            vec![vec![]]
        } else {
            st.list
                .iter()
                .map(|e| e.iter().map(|(k, v)| (k.clone(), *v)).collect())
                .collect()
        };
        for (k, vals) in &st.grid {
            combos = combos
                .into_iter()
                .flat_map(|c| {
                    vals.iter().map(move |v| {
                        let mut c = c.clone();
                        c.push((k.clone(), *v));
                        c
                    })
                })
                .collect();
        }
        let base_json = serde_json::to_value(&base).map_err(|e| bad("study", "job", &e.to_string()))?;
        let mut out = Vec::new();
        for combo in combos {
            let values: Vec<f64> = combo.iter().map(|c| c.1).collect();
            for &amp in &amps {
                // The job's sections sit beside its `kind` tag.
                let mut v = base_json.clone();
                for (k, x) in &combo {
                    set_key(&mut v, k, *x).map_err(|e| in_case(e, &values, amp))?;
                }
                if let Some(a) = amp {
                    set_key(&mut v, "decay.initial_displacement_m", a)?;
                }
                let job: CaseJob = serde_json::from_value(v).map_err(|e| {
                    in_case(bad("study", format!("{values:?}"), &e.to_string()), &values, amp)
                })?;
                match &job {
                    CaseJob::Decay(j) => crate::jobs::check_decay(j),
                    CaseJob::Forced(j) => crate::jobs::prepare_run(j).map(|_| ()),
                }
                .map_err(|e| in_case(e, &values, amp))?;
                out.push(Case {
                    values: values.clone(),
                    amplitude_m: amp,
                    job,
                });
            }
        }
        Ok(out)
    }
}

/// FNV-1a hash of the case's full configuration and the gsa version, as 16 hex digits.
/// Thread counts are left out: results do not depend on them.
pub fn case_hash(c: &Case) -> String {
    let mut job = c.job.clone();
    match &mut job {
        CaseJob::Decay(j) => j.absorber.solver.threads = 0,
        CaseJob::Forced(j) => j.absorber.solver.threads = 0,
    }
    let text = format!(
        "{}|{}",
        env!("CARGO_PKG_VERSION"),
        serde_json::to_string(&job).unwrap_or_default()
    );
    let mut h: u64 = 0xcbf29ce484222325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

/// A study's result cache: one JSON file per case under `<out>/cache/`, named by its hash.
pub struct Cache {
    dir: std::path::PathBuf,
}

impl Cache {
    /// Opens (creating) `<out>/cache/`.
    pub fn open(out: &Path) -> Result<Self> {
        let dir = out.join("cache");
        std::fs::create_dir_all(&dir).map_err(|e| Error::Io {
            path: dir.display().to_string(),
            source: e,
        })?;
        Ok(Cache { dir })
    }

    fn path(&self, c: &Case) -> std::path::PathBuf {
        self.dir.join(format!("{}.json", case_hash(c)))
    }

    /// The cached result of `c`, if any (an unreadable entry counts as absent).
    pub fn get(&self, c: &Case) -> Option<CaseResult> {
        std::fs::read(self.path(c))
            .ok()
            .and_then(|b| serde_json::from_slice::<CaseResult>(&b).ok())
    }

    /// Stores the result of `c`: written aside and renamed, so an interrupted write leaves no
    /// half result.
    pub fn put(&self, c: &Case, r: &CaseResult) -> Result<()> {
        crate::jobs::output::write_aside(&self.path(c), &serde_json::to_vec(r).expect("serialises"))
    }
}

/// What a study run did.
#[derive(Clone, Debug, Serialize)]
pub struct StudyReport {
    /// Key columns, in order.
    pub keys: Vec<String>,
    /// Results in case order.
    pub results: Vec<CaseResult>,
    /// Cases run now.
    pub ran: usize,
    /// Cases taken from the cache.
    pub cached: usize,
    /// Cases handed to a second worker after their first one disappeared (distributed runs).
    pub requeued: usize,
    /// Cases whose run failed (a diverged or refused coupling): left out of `results`, not
    /// cached, so a rerun tries them again.
    #[serde(default)]
    pub failed: Vec<FailedCase>,
}

/// A case whose run failed: its place in the table and why.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailedCase {
    /// Values of the study's keys, in column order.
    pub values: Vec<f64>,
    /// Initial displacement of a free decay (m).
    pub amplitude_m: Option<f64>,
    /// The error, as the run reported it.
    pub error: String,
}

impl FailedCase {
    /// The failure of case `c`.
    pub fn of(c: &Case, error: String) -> Self {
        FailedCase {
            values: c.values.clone(),
            amplitude_m: c.amplitude_m,
            error,
        }
    }
}

/// The failed cases as CSV: the keys, the amplitude, the error.
pub fn failed_csv(rep: &StudyReport) -> String {
    let mut s: String = rep.keys.iter().map(|k| format!("{k},")).collect();
    s.push_str("amplitude (m),error\n");
    for f in &rep.failed {
        for v in &f.values {
            s.push_str(&format!("{v},"));
        }
        s.push_str(&format!("{},\"{}\"\n", opt(f.amplitude_m), f.error.replace('"', "'")));
    }
    s
}

/// Runs every case not yet in `<out>/cache/`, in parallel; `done(i, n)` after each case. A case
/// whose run fails is reported in `failed` and the others go on; a cache that cannot be
/// written stops the study.
pub fn run(
    cfg: &StudyConfig,
    out: &Path,
    done: &(dyn Fn(usize, usize) + Sync),
) -> Result<StudyReport> {
    let cases = cfg.cases()?;
    let cache = Cache::open(out)?;
    let snaps = cfg.study.snapshots_s;
    if let Some(e) = snaps {
        super::case::check_snapshots(e)?;
    }
    let n = cases.len();
    let counter = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<Result<std::result::Result<(CaseResult, bool), FailedCase>>> = cases
        .par_iter()
        .map(|c| {
            // With snapshots, each case's pictures live in cases/<hash>/ beside the cache.
            let dir = format!("cases/{}", case_hash(c));
            let seen = snaps.map(|e| (out.join(&dir), e));
            let pictured = seen.as_ref().is_none_or(|(d, _)| d.join(super::case::VIEW_PAGE).exists());
            let r = match cache.get(c).filter(|_| pictured) {
                Some(r) => Ok((r, true)),
                None => match super::case::run_case_seen(c, seen.as_ref().map(|(d, e)| (d.as_path(), *e))) {
                    Ok(r) => {
                        cache.put(c, &r)?;
                        Ok((r, false))
                    }
                    Err(e) => Err(FailedCase::of(c, e.to_string())),
                },
            };
            let r = r.map(|(mut r, cached)| {
                r.snapshots = snaps.map(|_| dir.clone());
                (r, cached)
            });
            done(
                counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                n,
            );
            Ok(r)
        })
        .collect();
    let mut rep = StudyReport {
        keys: cfg.keys(),
        results: Vec::new(),
        ran: 0,
        cached: 0,
        requeued: 0,
        failed: Vec::new(),
    };
    for r in results {
        let (r, c) = match r? {
            Ok(done) => done,
            Err(f) => {
                rep.failed.push(f);
                continue;
            }
        };
        if c {
            rep.cached += 1
        } else {
            rep.ran += 1
        }
        rep.results.push(r);
    }
    Ok(rep)
}

fn opt(x: Option<f64>) -> String {
    x.map_or(String::new(), |v| v.to_string())
}

/// The study table as CSV (columns carry their units; TMD columns are the equivalent linear
/// tuned mass damper under the same loading).
pub fn csv(rep: &StudyReport) -> String {
    let mut s: String = rep.keys.iter().map(|k| format!("{k},")).collect();
    let forced = rep
        .results
        .first()
        .is_some_and(|r| r.absorber.forced().is_some());
    if forced {
        s.push_str("mass ratio (-),TMD mass ratio (-),peak displacement reduction (-),RMS displacement reduction (-),peak acceleration reduction (-),RMS acceleration reduction (-),stroke (m),track angle (rad),centrifuging (s),FRF peak (m),bare FRF peak (m),TMD peak displacement reduction (-),TMD RMS displacement reduction (-),TMD peak acceleration reduction (-),TMD RMS acceleration reduction (-),TMD stroke (m),TMD FRF peak (m),particles\n");
    } else {
        s.push_str("amplitude (m),mass ratio (-),TMD mass ratio (-),zeta envelope (-),zeta first cycle (-),zeta 1 cycle + (-),zeta 2 cycles + (-),zeta 3 cycles + (-),zeta 1 cycle - (-),zeta 2 cycles - (-),zeta 3 cycles - (-),friction-like (0/1),beats (0/1),settling time (s),energy first cycle (J),TMD zeta envelope (-),TMD zeta 1 cycle + (-),TMD zeta 2 cycles + (-),TMD zeta 3 cycles + (-),TMD beats (0/1),TMD settling time (s),particles\n");
    }
    let frf_peak = |f: &super::case::ForcedMetrics| {
        if f.frf.is_empty() {
            String::new()
        } else {
            f.frf.iter().fold(0.0, |m: f64, p| m.max(p.1)).to_string()
        }
    };
    for r in &rep.results {
        for v in &r.values {
            s.push_str(&format!("{v},"));
        }
        match (&r.absorber, &r.tmd.metrics, &r.bare) {
            (
                super::case::Metrics::Forced(a),
                super::case::Metrics::Forced(t),
                super::case::Metrics::Forced(b),
            ) => s.push_str(&format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                r.mass_ratio,
                r.tmd.mass_ratio,
                a.peak_displacement_reduction,
                a.rms_displacement_reduction,
                a.peak_acceleration_reduction,
                a.rms_acceleration_reduction,
                a.max_stroke_m,
                opt(a.max_track_angle_rad),
                opt(a.centrifuging_time_s),
                frf_peak(a),
                frf_peak(b),
                t.peak_displacement_reduction,
                t.rms_displacement_reduction,
                t.peak_acceleration_reduction,
                t.rms_acceleration_reduction,
                t.max_stroke_m,
                frf_peak(t),
                r.particles
            )),
            (super::case::Metrics::Decay(a), super::case::Metrics::Decay(t), _) => {
                let cycles = |w: &[Option<f64>; 3]| w.map(opt).join(",");
                s.push_str(&format!(
                    "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                    opt(r.amplitude_m),
                    r.mass_ratio,
                    r.tmd.mass_ratio,
                    a.zeta_envelope,
                    a.zeta_first_cycle,
                    cycles(&a.first_cycles.release_side),
                    cycles(&a.first_cycles.other_side),
                    a.friction_like as u8,
                    a.beats as u8,
                    opt(a.settling_time_s),
                    a.energy_per_cycle_j.first().map_or(String::new(), |e| e.1.to_string()),
                    t.zeta_envelope,
                    cycles(&t.first_cycles.release_side),
                    t.beats as u8,
                    opt(t.settling_time_s),
                    r.particles
                ))
            }
            _ => s.push('\n'),
        }
    }
    s
}
