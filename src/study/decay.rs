//! Damping from a free decay, as the studies report it: the damping ratio against amplitude from
//! successive peak pairs, and envelope fits that tell viscous (exponential envelope) from
//! Coulomb-like (linear envelope) decay. SI units: time in s, amplitude in the signal's unit.

use serde::Serialize;

/// Positive peaks of a sampled signal: the one peak finder of gsa, [`crate::analysis`]'s.
pub use crate::analysis::positive_peaks as peaks;

/// One point of damping against amplitude.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DampingPoint {
    /// Geometric mean of the two peaks (signal unit).
    pub amplitude: f64,
    /// Damping ratio from their logarithmic decrement, 2 pi zeta = ln(x_i / x_(i+1)), the one
    /// formula of gsa ([`crate::analysis::log_decrement_zeta`]) (-).
    pub zeta: f64,
    /// Loss of amplitude over the cycle (signal unit): 4 F / k for Coulomb friction.
    pub amplitude_loss: f64,
}

/// Damping ratio against amplitude from each pair of successive positive peaks.
pub fn damping_vs_amplitude(peaks: &[(f64, f64)]) -> Vec<DampingPoint> {
    peaks
        .windows(2)
        .filter(|w| w[0].1 > 0.0 && w[1].1 > 0.0)
        .filter_map(|w| {
            Some(DampingPoint {
                amplitude: (w[0].1 * w[1].1).sqrt(),
                zeta: crate::analysis::log_decrement_zeta(&[w[0].1, w[1].1], 0, 1)?,
                amplitude_loss: w[0].1 - w[1].1,
            })
        })
        .collect()
}

/// How the envelope decays.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Envelope {
    /// Exponential: viscous-like, a constant damping ratio.
    Exponential,
    /// Linear: friction-like, a constant loss per cycle.
    Linear,
}

/// Least-squares fits of the peak envelope.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EnvelopeFit {
    /// Damping ratio of the exponential fit ln a = ln a0 - zeta omega t, with omega from the
    /// mean peak spacing (-).
    pub zeta: f64,
    /// R^2 of the exponential fit (of ln a) (-).
    pub r2_exponential: f64,
    /// Loss per cycle of the linear fit a = a0 - s t, s times the mean period (signal unit).
    pub loss_per_cycle: f64,
    /// R^2 of the linear fit (-).
    pub r2_linear: f64,
    /// The better fit.
    pub kind: Envelope,
}

fn line(x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let syy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    let slope = sxy / sxx;
    let r2 = if syy > 0.0 {
        sxy * sxy / (sxx * syy)
    } else {
        1.0
    };
    (my - slope * mx, slope, r2)
}

/// Fits both envelopes to the positive peaks; None with fewer than three.
pub fn envelope(peaks: &[(f64, f64)]) -> Option<EnvelopeFit> {
    let p: Vec<(f64, f64)> = peaks.iter().copied().filter(|p| p.1 > 0.0).collect();
    if p.len() < 3 {
        return None;
    }
    let t: Vec<f64> = p.iter().map(|p| p.0).collect();
    let a: Vec<f64> = p.iter().map(|p| p.1).collect();
    let la: Vec<f64> = a.iter().map(|x| x.ln()).collect();
    let period = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let omega = 2.0 * std::f64::consts::PI / period;
    let (_, se, r2e) = line(&t, &la);
    let (_, sl, r2l) = line(&t, &a);
    // Decay rate zeta omega_n with omega_d = omega_n sqrt(1 - zeta^2).
    let rate = -se / omega;
    Some(EnvelopeFit {
        zeta: rate / (1.0 + rate * rate).sqrt(),
        r2_exponential: r2e,
        loss_per_cycle: -sl * period,
        r2_linear: r2l,
        kind: if r2l > r2e {
            Envelope::Linear
        } else {
            Envelope::Exponential
        },
    })
}
