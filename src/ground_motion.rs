//! Ground motions: a recorded accelerogram (CSV) or a harmonic input, as a(t) in m/s^2.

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
