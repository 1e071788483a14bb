//! Signal analysis for decays: peaks, logarithmic decrement, frequencies.

/// Positive peaks of `x(t)` (local maxima above zero), refined by a parabola through the three
/// samples around each: (time s, value). The one peak finder of gsa: `gsa decay`, the demo
/// and the studies all use it.
pub fn positive_peaks(t: &[f64], x: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in 1..x.len().saturating_sub(1) {
        if x[i] > 0.0 && x[i] >= x[i - 1] && x[i] > x[i + 1] {
            let (a, b, c) = (x[i - 1], x[i], x[i + 1]);
            let den = a - 2.0 * b + c;
            let d = if den != 0.0 { 0.5 * (a - c) / den } else { 0.0 };
            let h = t[i + 1] - t[i];
            out.push((t[i] + d * h, b - 0.25 * (a - c) * d));
        }
    }
    out
}

/// Damping ratio from the logarithmic decrement over `n` cycles starting at peak `i`:
/// 2 pi zeta = ln(x_i / x_{i+n}) / n (docs/model.md section 9), the thesis's formula and the
/// one formula of gsa (decay summaries and the studies' damping against amplitude).
pub fn log_decrement_zeta(peaks: &[f64], i: usize, n: usize) -> Option<f64> {
    let (a, b) = (*peaks.get(i)?, *peaks.get(i + n)?);
    if a > 0.0 && b > 0.0 {
        Some((a / b).ln() / (2.0 * std::f64::consts::PI * n as f64))
    } else {
        None
    }
}

/// Negative peaks of `x(t)` (local minima below zero), refined as [`positive_peaks`]:
/// (time s, |value|).
pub fn negative_peaks(t: &[f64], x: &[f64]) -> Vec<(f64, f64)> {
    let flipped: Vec<f64> = x.iter().map(|v| -v).collect();
    positive_peaks(t, &flipped)
}

/// Damping ratios over the first 1, 2 and 3 cycles of a free decay released from rest at
/// x(0), as the lab measured them: from the positive and from the negative peaks (-); None
/// where the run has too few peaks.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FirstCycles {
    /// On the release's side, the release itself first: 2 pi zeta = ln(x_0 / x_n) / n for
    /// n = 1, 2, 3, with [`log_decrement_zeta`].
    pub release_side: [Option<f64>; 3],
    /// On the other side, from its first peak (half a cycle after the release), |x|.
    pub other_side: [Option<f64>; 3],
}

/// [`FirstCycles`] of `x(t)`, released from rest at `x[0]` (a release at x(0) > 0 puts the
/// release side on the positive peaks).
pub fn first_cycles(t: &[f64], x: &[f64]) -> FirstCycles {
    let x0 = x.first().copied().unwrap_or(0.0);
    let (same, other) = if x0 >= 0.0 {
        (positive_peaks(t, x), negative_peaks(t, x))
    } else {
        (negative_peaks(t, x), positive_peaks(t, x))
    };
    let release: Vec<f64> = std::iter::once(x0.abs()).chain(same.iter().map(|p| p.1)).collect();
    let other: Vec<f64> = other.iter().map(|p| p.1).collect();
    let windows = |p: &[f64]| [1, 2, 3].map(|n| log_decrement_zeta(p, 0, n));
    FirstCycles {
        release_side: windows(&release),
        other_side: windows(&other),
    }
}

/// Mean frequency from upward zero crossings, linearly interpolated (Hz).
pub fn zero_crossing_frequency(t: &[f64], x: &[f64]) -> Option<f64> {
    let mut cross = Vec::new();
    for i in 1..x.len() {
        if x[i - 1] < 0.0 && x[i] >= 0.0 {
            let f = -x[i - 1] / (x[i] - x[i - 1]);
            cross.push(t[i - 1] + f * (t[i] - t[i - 1]));
        }
    }
    if cross.len() < 2 {
        return None;
    }
    Some((cross.len() - 1) as f64 / (cross[cross.len() - 1] - cross[0]))
}
