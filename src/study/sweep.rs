//! `gsa study` (first part): a full-factorial grid over absorber keys and free-decay amplitudes,
//! every case checked before any runs, cases run in parallel across rayon's pool, each result
//! cached under a hash of its full configuration so an interrupted or extended study runs only
//! what is new. Loading: free decay only so far. SI units.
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

use super::decay::{self, Envelope};
use crate::config::{AbsorberConfig, StructureConfig};
use crate::error::{ConfigError, Error, Result};
use crate::jobs::{DecayJob, DecaySettings};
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
    /// Free-decay settings (the amplitude comes from `study.amplitudes_m`).
    #[serde(default)]
    pub decay: DecaySettings,
    /// The sweep.
    pub study: Sweep,
}

/// The sweep: every combination of the grid values and the amplitudes is a case.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Initial displacements of the absorber floor (m); default: decay.initial_displacement_m.
    #[serde(default)]
    pub amplitudes_m: Vec<f64>,
    /// Dotted absorber keys (as in the absorber TOML, e.g. "charge.fill_level") and their values.
    pub grid: BTreeMap<String, Vec<f64>>,
}

/// One case: its grid values and the job it runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Case {
    /// Values of the grid keys, in key order.
    pub values: Vec<f64>,
    /// Initial displacement (m).
    pub amplitude_m: f64,
    /// The full job.
    pub job: DecayJob,
}

/// Metrics of one case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseResult {
    /// Values of the grid keys, in key order.
    pub values: Vec<f64>,
    /// Initial displacement (m).
    pub amplitude_m: f64,
    /// Absorber mass over structure mass (-).
    pub mass_ratio: f64,
    /// Damping ratio of the exponential envelope fit (-).
    pub zeta_envelope: f64,
    /// Damping ratio from the first peak pair (-).
    pub zeta_first_cycle: f64,
    /// Whether the envelope is closer to linear (friction-like) than exponential.
    pub friction_like: bool,
    /// Damping ratio against amplitude from successive peak pairs: (amplitude m, zeta).
    pub zeta_vs_amplitude: Vec<(f64, f64)>,
    /// Grains simulated.
    pub particles: usize,
}

fn bad(field: &str, value: impl std::fmt::Display, why: &str) -> Error {
    ConfigError::new(field, value, why.to_string()).into()
}

/// The absorber with `key` (dotted) set to `value`; unknown keys are refused by name.
fn set_key(base: &AbsorberConfig, key: &str, value: f64) -> Result<AbsorberConfig> {
    let field = format!("study.grid.\"{key}\"");
    let mut v = serde_json::to_value(base).map_err(|e| bad(&field, key, &e.to_string()))?;
    let mut at = &mut v;
    for seg in key.split('.') {
        at = at
            .as_object_mut()
            .and_then(|o| o.get_mut(seg))
            .ok_or_else(|| bad(&field, key, "is not a key of the absorber configuration"))?;
    }
    *at = if at.is_u64() || at.is_i64() {
        if value.fract() != 0.0 || value < 0.0 {
            return Err(bad(&field, value, "must be a whole number >= 0"));
        }
        serde_json::Value::from(value as u64)
    } else if at.is_number() || at.is_null() {
        serde_json::Value::from(value)
    } else {
        return Err(bad(&field, key, "is not a number key (a table or text)"));
    };
    serde_json::from_value(v).map_err(|e| bad(&field, value, &e.to_string()))
}

impl StudyConfig {
    /// Every case, each validated: the error names the problem before anything runs.
    pub fn cases(&self) -> Result<Vec<Case>> {
        if self.study.grid.is_empty() {
            return Err(bad(
                "study.grid",
                "{}",
                "must name at least one absorber key",
            ));
        }
        for (k, vals) in &self.study.grid {
            if vals.is_empty() {
                return Err(bad(
                    &format!("study.grid.\"{k}\""),
                    "[]",
                    "must list at least one value",
                ));
            }
        }
        let amps = if self.study.amplitudes_m.is_empty() {
            vec![self.decay.initial_displacement_m]
        } else {
            self.study.amplitudes_m.clone()
        };
        let keys: Vec<&String> = self.study.grid.keys().collect();
        let mut combos: Vec<Vec<f64>> = vec![vec![]];
        for k in &keys {
            combos = combos
                .into_iter()
                .flat_map(|c| {
                    self.study.grid[*k].iter().map(move |v| {
                        let mut c = c.clone();
                        c.push(*v);
                        c
                    })
                })
                .collect();
        }
        let mut out = Vec::new();
        for values in combos {
            let mut a = self.absorber.clone();
            for (k, v) in keys.iter().zip(&values) {
                a = set_key(&a, k, *v)?;
            }
            for &amp in &amps {
                let job = DecayJob {
                    absorber: a.clone(),
                    structure: self.structure.clone(),
                    decay: DecaySettings {
                        initial_displacement_m: amp,
                        ..self.decay.clone()
                    },
                };
                crate::jobs::check_decay(&job).map_err(|e| match e {
                    Error::Config(c) => Error::Config(ConfigError {
                        field: format!("{} (case {values:?}, amplitude {amp} m)", c.field),
                        ..c
                    }),
                    other => other,
                })?;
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
pub fn case_hash(c: &Case) -> String {
    let text = format!(
        "{}|{}",
        env!("CARGO_PKG_VERSION"),
        serde_json::to_string(&c.job).unwrap_or_default()
    );
    let mut h: u64 = 0xcbf29ce484222325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

fn run_case(c: &Case) -> Result<CaseResult> {
    let (s, _) = crate::jobs::decay(&c.job, &|_| {}).map_err(|f| f.error)?;
    let peaks: Vec<(f64, f64)> = s
        .peak_times_s
        .iter()
        .copied()
        .zip(s.peaks_m.iter().copied())
        .collect();
    let env = decay::envelope(&peaks);
    let dva = decay::damping_vs_amplitude(&peaks);
    Ok(CaseResult {
        values: c.values.clone(),
        amplitude_m: c.amplitude_m,
        mass_ratio: s.mass_ratio,
        zeta_envelope: env.map_or(f64::NAN, |e| e.zeta),
        zeta_first_cycle: dva.first().map_or(f64::NAN, |d| d.zeta),
        friction_like: env.is_some_and(|e| e.kind == Envelope::Linear),
        zeta_vs_amplitude: dva.iter().map(|d| (d.amplitude, d.zeta)).collect(),
        particles: s.stats.particles,
    })
}

/// What a study run did.
#[derive(Clone, Debug, Serialize)]
pub struct StudyReport {
    /// Grid keys, in column order.
    pub keys: Vec<String>,
    /// Results in case order.
    pub results: Vec<CaseResult>,
    /// Cases run now.
    pub ran: usize,
    /// Cases taken from the cache.
    pub cached: usize,
}

/// Runs every case not yet in `<out>/cache/`, in parallel; `done(i, n)` after each case.
pub fn run(
    cfg: &StudyConfig,
    out: &Path,
    done: &(dyn Fn(usize, usize) + Sync),
) -> Result<StudyReport> {
    let cases = cfg.cases()?;
    let cache = out.join("cache");
    std::fs::create_dir_all(&cache).map_err(|e| Error::Io {
        path: cache.display().to_string(),
        source: e,
    })?;
    let n = cases.len();
    let counter = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<Result<(CaseResult, bool)>> = cases
        .par_iter()
        .map(|c| {
            let p = cache.join(format!("{}.json", case_hash(c)));
            let cached = std::fs::read(&p)
                .ok()
                .and_then(|b| serde_json::from_slice::<CaseResult>(&b).ok());
            let r = match cached {
                Some(r) => (r, true),
                None => {
                    let r = run_case(c)?;
                    // Written aside and renamed: an interrupted write leaves no half result.
                    let tmp = p.with_extension("part");
                    let io = |e| Error::Io {
                        path: p.display().to_string(),
                        source: e,
                    };
                    std::fs::write(&tmp, serde_json::to_vec(&r).expect("serialises"))
                        .map_err(io)?;
                    std::fs::rename(&tmp, &p).map_err(io)?;
                    (r, false)
                }
            };
            done(
                counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                n,
            );
            Ok(r)
        })
        .collect();
    let mut rep = StudyReport {
        keys: cfg.study.grid.keys().cloned().collect(),
        results: Vec::new(),
        ran: 0,
        cached: 0,
    };
    for r in results {
        let (r, c) = r?;
        if c {
            rep.cached += 1
        } else {
            rep.ran += 1
        }
        rep.results.push(r);
    }
    Ok(rep)
}

/// The study table as CSV (columns carry their units).
pub fn csv(rep: &StudyReport) -> String {
    let mut s: String = rep.keys.iter().map(|k| format!("{k},")).collect();
    s.push_str("amplitude (m),mass ratio (-),zeta envelope (-),zeta first cycle (-),friction-like (0/1),particles\n");
    for r in &rep.results {
        for v in &r.values {
            s.push_str(&format!("{v},"));
        }
        s.push_str(&format!(
            "{},{},{},{},{},{}\n",
            r.amplitude_m,
            r.mass_ratio,
            r.zeta_envelope,
            r.zeta_first_cycle,
            r.friction_like as u8,
            r.particles
        ));
    }
    s
}
