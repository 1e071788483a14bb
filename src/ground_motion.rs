//! Ground motions as a(t) in m/s^2: a recorded accelerogram (CSV or inline samples), a sine, a
//! stepped sine sweep, band-limited white noise.

use crate::G;
use crate::error::{Error, Result};

/// A ground acceleration history, linear between samples and zero outside them.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// Sample times (s), strictly increasing.
    pub t: Vec<f64>,
    /// Acceleration (m/s^2).
    pub a: Vec<f64>,
}

impl Record {
    /// Reads a two-column CSV whose header states the unit of the second column: `(g)` or
    /// `(m/s^2)`, e.g. `time,acc (g)`. `scale` multiplies the acceleration.
    pub fn from_csv(path: &str, scale: f64) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.into(),
            source: e,
        })?;
        Self::parse(&text, scale).map_err(|m| Error::Parse {
            path: path.into(),
            message: m,
        })
    }

    /// Parses CSV text (see `from_csv`).
    pub fn parse(text: &str, scale: f64) -> std::result::Result<Self, String> {
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header = lines.next().ok_or("empty file")?.to_ascii_lowercase();
        let col = header
            .split(',')
            .nth(1)
            .ok_or("header needs two columns: time, acceleration with its unit")?;
        let unit = if col.contains("(g)") {
            G
        } else if col.contains("m/s^2") || col.contains("m/s2") || col.contains("m s^-2") {
            1.0
        } else {
            return Err(format!(
                "header column `{}` must state the unit: `(g)` or `(m/s^2)`",
                col.trim()
            ));
        };
        if !scale.is_finite() {
            return Err("scale must be finite".into());
        }
        let (mut t, mut a) = (Vec::new(), Vec::new());
        for (k, l) in lines.enumerate() {
            let mut it = l.split(',');
            let mut num = |what: &str| -> std::result::Result<f64, String> {
                let s = it.next().ok_or(format!("line {}: missing {what}", k + 2))?;
                let v: f64 = s
                    .trim()
                    .parse()
                    .map_err(|_| format!("line {}: `{}` is not a number", k + 2, s.trim()))?;
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(format!("line {}: {what} is not finite", k + 2))
                }
            };
            let (ti, ai) = (num("time")?, num("acceleration")?);
            if let Some(&last) = t.last()
                && ti <= last
            {
                return Err(format!("line {}: times must increase", k + 2));
            }
            t.push(ti);
            a.push(ai * unit * scale);
        }
        if t.len() < 2 {
            return Err("need at least two samples".into());
        }
        Ok(Record { t, a })
    }

    /// Acceleration at `time` (m/s^2).
    pub fn at(&self, time: f64) -> f64 {
        if time < self.t[0] || time > *self.t.last().unwrap() {
            return 0.0;
        }
        let i = self
            .t
            .partition_point(|&x| x <= time)
            .clamp(1, self.t.len() - 1);
        let f = (time - self.t[i - 1]) / (self.t[i] - self.t[i - 1]);
        self.a[i - 1] + f * (self.a[i] - self.a[i - 1])
    }

    /// Last sample time (s).
    pub fn duration(&self) -> f64 {
        *self.t.last().unwrap()
    }

    /// Peak absolute acceleration (m/s^2).
    pub fn peak(&self) -> f64 {
        self.a.iter().fold(0.0, |m, x| m.max(x.abs()))
    }
}

/// A ground acceleration a_g(t) (m/s^2), shareable across threads.
pub type Ground = std::sync::Arc<dyn Fn(f64) -> f64 + Send + Sync>;

/// A ground motion as configured: a record, inline samples, a sine, a stepped sine sweep or
/// band-limited white noise. SI units.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum GroundConfig {
    /// A recorded accelerogram: CSV with header `time,acc (g)` or `time,acc (m/s^2)`.
    Record {
        /// Path of the CSV file.
        file: String,
        /// Factor on the acceleration (-). Default 1.
        #[serde(default = "one")]
        scale: f64,
    },
    /// A record given inline: studies embed their record so that its hash covers the data and
    /// a worker on another machine needs no file.
    Samples {
        /// Sample times (s), strictly increasing.
        t_s: Vec<f64>,
        /// Accelerations (m/s^2).
        a_m_s2: Vec<f64>,
    },
    /// a_g = amplitude sin(2 pi f t).
    Harmonic {
        /// Amplitude (m/s^2).
        amplitude_m_s2: f64,
        /// Frequency (Hz).
        frequency_hz: f64,
    },
    /// Stepped sine sweep: `dwell_s` at each frequency in turn, phase continuous, then rest.
    SineSweep {
        /// Amplitude (m/s^2).
        amplitude_m_s2: f64,
        /// The frequencies, in the order played (Hz).
        frequencies_hz: Vec<f64>,
        /// Time at each frequency (s).
        dwell_s: f64,
    },
    /// Band-limited white noise: equal-amplitude sines at the multiples of 1/duration in the
    /// band, phases drawn from `seed`; periodic over the run's duration.
    WhiteNoise {
        /// RMS acceleration (m/s^2).
        rms_m_s2: f64,
        /// Lowest and highest frequency (Hz).
        band_hz: [f64; 2],
        /// Seed of the phases. Default 1.
        #[serde(default = "seed_one")]
        seed: u64,
    },
}

fn one() -> f64 {
    1.0
}
fn seed_one() -> u64 {
    1
}

fn cfg_err(field: &str, value: impl std::fmt::Display, why: &str) -> Error {
    crate::error::ConfigError::new(format!("run.ground.{field}"), value, why.to_string()).into()
}

fn amplitude(field: &str, a: f64) -> Result<()> {
    if a.is_finite() && a.abs() <= 1e3 {
        Ok(())
    } else {
        Err(cfg_err(field, a, "must be finite, |a| <= 1000 m/s^2"))
    }
}

fn frequency(field: &str, f: f64) -> Result<()> {
    if f.is_finite() && f > 0.0 && f <= 1e3 {
        Ok(())
    } else {
        Err(cfg_err(field, f, "must be in (0, 1000] Hz"))
    }
}

impl GroundConfig {
    /// Checks the motion and builds a_g(t). `duration` is the run's (s), when given; white
    /// noise needs it and is sampled every `dt` (s). Returns the motion and its natural
    /// duration (s): the record's length, the sweep's, or 20 s for a sine.
    pub fn build(&self, duration: Option<f64>, dt: f64) -> Result<(Ground, f64)> {
        match self {
            GroundConfig::Record { file, scale } => {
                let rec = Record::from_csv(file, *scale)?;
                let d = rec.duration();
                Ok((std::sync::Arc::new(move |t| rec.at(t)), d))
            }
            GroundConfig::Samples { t_s, a_m_s2 } => {
                if t_s.len() != a_m_s2.len() || t_s.len() < 2 {
                    return Err(cfg_err(
                        "t_s",
                        t_s.len(),
                        "needs at least two samples, as many as a_m_s2",
                    ));
                }
                if t_s.windows(2).any(|w| !(w[1] > w[0])) || t_s.iter().any(|x| !x.is_finite()) {
                    return Err(cfg_err("t_s", "[..]", "times must be finite and increase"));
                }
                if let Some(a) = a_m_s2.iter().find(|a| !a.is_finite() || a.abs() > 1e3) {
                    return Err(cfg_err("a_m_s2", a, "must be finite, |a| <= 1000 m/s^2"));
                }
                let rec = Record {
                    t: t_s.clone(),
                    a: a_m_s2.clone(),
                };
                let d = rec.duration();
                Ok((std::sync::Arc::new(move |t| rec.at(t)), d))
            }
            GroundConfig::Harmonic {
                amplitude_m_s2,
                frequency_hz,
            } => {
                amplitude("amplitude_m_s2", *amplitude_m_s2)?;
                frequency("frequency_hz", *frequency_hz)?;
                let (a, f) = (*amplitude_m_s2, *frequency_hz);
                Ok((
                    std::sync::Arc::new(move |t| a * (2.0 * std::f64::consts::PI * f * t).sin()),
                    20.0,
                ))
            }
            GroundConfig::SineSweep {
                amplitude_m_s2,
                frequencies_hz,
                dwell_s,
            } => {
                amplitude("amplitude_m_s2", *amplitude_m_s2)?;
                if frequencies_hz.is_empty() {
                    return Err(cfg_err("frequencies_hz", "[]", "must list at least one"));
                }
                for f in frequencies_hz {
                    frequency("frequencies_hz", *f)?;
                }
                if !(dwell_s.is_finite() && *dwell_s > 0.0) {
                    return Err(cfg_err("dwell_s", dwell_s, "must be a finite number > 0"));
                }
                let a = *amplitude_m_s2;
                let steps = self.sweep_steps();
                // Phase at each step's start, so the signal is continuous.
                let mut phase = Vec::with_capacity(steps.len());
                let mut p = 0.0;
                for &(f, t0, t1) in &steps {
                    phase.push(p);
                    p += 2.0 * std::f64::consts::PI * f * (t1 - t0);
                }
                let d = steps.last().map_or(0.0, |s| s.2);
                let dwell = *dwell_s;
                Ok((
                    std::sync::Arc::new(move |t| {
                        if !(0.0..d).contains(&t) {
                            return 0.0;
                        }
                        let k = ((t / dwell) as usize).min(steps.len() - 1);
                        let (f, t0, _) = steps[k];
                        a * (phase[k] + 2.0 * std::f64::consts::PI * f * (t - t0)).sin()
                    }),
                    d,
                ))
            }
            GroundConfig::WhiteNoise {
                rms_m_s2,
                band_hz,
                seed,
            } => {
                amplitude("rms_m_s2", *rms_m_s2)?;
                let [lo, hi] = *band_hz;
                frequency("band_hz", lo)?;
                frequency("band_hz", hi)?;
                if hi <= lo {
                    return Err(cfg_err(
                        "band_hz",
                        format!("[{lo}, {hi}]"),
                        "must be [low, high] with high > low",
                    ));
                }
                let Some(d) = duration.filter(|d| d.is_finite() && *d > 0.0) else {
                    return Err(crate::error::ConfigError::new(
                        "run.duration_s",
                        "none",
                        "must be given (s) for white noise",
                    )
                    .into());
                };
                if ((lo * d).ceil()..=(hi * d).floor()).is_empty() {
                    return Err(cfg_err(
                        "band_hz",
                        format!("[{lo}, {hi}]"),
                        "must be at least 1/duration wide",
                    ));
                }
                let rec = white_noise(*rms_m_s2, lo, hi, *seed, d, dt);
                Ok((std::sync::Arc::new(move |t| rec.at(t)), d))
            }
        }
    }

    /// The steps of a sine sweep: (frequency Hz, start s, end s); empty for other motions.
    pub fn sweep_steps(&self) -> Vec<(f64, f64, f64)> {
        match self {
            GroundConfig::SineSweep {
                frequencies_hz,
                dwell_s,
                ..
            } => frequencies_hz
                .iter()
                .enumerate()
                .map(|(k, f)| (*f, k as f64 * dwell_s, (k + 1) as f64 * dwell_s))
                .collect(),
            _ => Vec::new(),
        }
    }

    /// The same motion with a record file read into inline samples.
    pub fn embedded(&self) -> Result<GroundConfig> {
        match self {
            GroundConfig::Record { file, scale } => {
                let rec = Record::from_csv(file, *scale)?;
                Ok(GroundConfig::Samples {
                    t_s: rec.t,
                    a_m_s2: rec.a,
                })
            }
            other => Ok(other.clone()),
        }
    }
}

/// Band-limited white noise of RMS `rms` (m/s^2) between `lo` and `hi` (Hz), sampled every
/// `dt` (s) over `duration` (s): sines at j / duration Hz in the band, equal amplitudes,
/// phases uniform from `seed`. Whole periods over the duration make them orthogonal, so the
/// RMS over the duration is `rms` to within the sampling.
pub fn white_noise(rms: f64, lo: f64, hi: f64, seed: u64, duration: f64, dt: f64) -> Record {
    let df = 1.0 / duration;
    let mut rng = crate::rng::Rng::new(seed);
    let comps: Vec<(f64, f64)> = (0..)
        .map(|j| j as f64 * df)
        .take_while(|f| *f <= hi)
        .filter(|f| *f >= lo)
        .map(|f| (2.0 * std::f64::consts::PI * f, rng.range(0.0, 2.0 * std::f64::consts::PI)))
        .collect();
    let amp = rms * (2.0 / comps.len().max(1) as f64).sqrt();
    let n = (duration / dt).ceil() as usize + 1;
    let t: Vec<f64> = (0..=n).map(|k| k as f64 * dt).collect();
    let a = t
        .iter()
        .map(|&t| amp * comps.iter().map(|(w, p)| (w * t + p).sin()).sum::<f64>())
        .collect();
    Record { t, a }
}
