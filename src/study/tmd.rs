//! The classical baseline: a linear tuned mass damper (TMD) of mass ratio mu = m / M on an
//! undamped primary structure, its optimal frequency ratio f = omega_a / omega_p and damping
//! ratio zeta = c / (2 m omega_a), and the exact 2-DOF frequency responses to check them.
//!
//! Non-dimensional, r = omega / omega_p, q = f^2 + 2 i zeta f r:
//! - force on the primary:        X K / F       = (q - r^2) / D
//! - ground acceleration a:       X omega_p^2 / a = -((1 + mu) q - r^2) / D
//! - D = (1 - r^2)(q - r^2) - mu q r^2.
//!
//! Formulas: the exact H-infinity optimum for harmonic force (Nishihara and Asami 2002; Den
//! Hartog's classical fixed-point values are given too), the H2 optima for white-noise force
//! and white-noise ground acceleration (Warburton 1982), and Sadek et al. (1997) for seismic
//! input on a damped primary (an empirical fit, no exact optimum to compare with).

use std::f64::consts::PI;

/// Optimal TMD tuning.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tuning {
    /// Frequency ratio f = omega_a / omega_p (-).
    pub frequency_ratio: f64,
    /// Damping ratio zeta = c / (2 m omega_a) (-).
    pub damping_ratio: f64,
}

/// What the TMD is tuned against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Excitation {
    /// Harmonic force on the primary; minimise the peak displacement (H-infinity).
    HarmonicForce,
    /// White-noise force; minimise the displacement variance (H2).
    RandomForce,
    /// White-noise ground acceleration; minimise the relative displacement variance (H2).
    RandomGround,
    /// Harmonic ground acceleration; minimise the peak relative displacement (H-infinity).
    HarmonicGround,
}

/// Den Hartog's classical fixed-point tuning for harmonic force (approximate in zeta).
pub fn den_hartog(mu: f64) -> Tuning {
    Tuning {
        frequency_ratio: 1.0 / (1.0 + mu),
        damping_ratio: (3.0 * mu / (8.0 * (1.0 + mu))).sqrt(),
    }
}

/// The exact H-infinity optimum for harmonic force (Nishihara and Asami 2002).
pub fn harmonic_force(mu: f64) -> Tuning {
    let s = (4.0 + 3.0 * mu).sqrt();
    let f = 2.0 / (1.0 + mu)
        * (2.0 * (16.0 + 23.0 * mu + 9.0 * mu * mu + 2.0 * (2.0 + mu) * s)
            / (3.0 * (64.0 + 80.0 * mu + 27.0 * mu * mu)))
            .sqrt();
    let z = 0.25 * ((8.0 + 9.0 * mu - 4.0 * s) / (1.0 + mu)).sqrt();
    Tuning {
        frequency_ratio: f,
        damping_ratio: z,
    }
}

/// Warburton's fixed-point tuning for harmonic ground acceleration, the relative displacement
/// of the primary minimised (approximate in zeta, as Den Hartog's).
pub fn harmonic_ground(mu: f64) -> Tuning {
    Tuning {
        frequency_ratio: (1.0 - 0.5 * mu).sqrt() / (1.0 + mu),
        damping_ratio: (3.0 * mu / (8.0 * (1.0 + mu) * (1.0 - 0.5 * mu))).sqrt(),
    }
}

/// Warburton's H2 optimum for white-noise force on the primary.
pub fn random_force(mu: f64) -> Tuning {
    Tuning {
        frequency_ratio: (1.0 + 0.5 * mu).sqrt() / (1.0 + mu),
        damping_ratio: (mu * (1.0 + 0.75 * mu) / (4.0 * (1.0 + mu) * (1.0 + 0.5 * mu))).sqrt(),
    }
}

/// Warburton's H2 optimum for white-noise ground acceleration.
pub fn random_ground(mu: f64) -> Tuning {
    Tuning {
        frequency_ratio: (1.0 - 0.5 * mu).sqrt() / (1.0 + mu),
        damping_ratio: (mu * (1.0 - 0.25 * mu) / (4.0 * (1.0 + mu) * (1.0 - 0.5 * mu))).sqrt(),
    }
}

/// Sadek et al. (1997) for seismic ground motion on a primary of damping ratio `zeta_s`.
pub fn sadek(mu: f64, zeta_s: f64) -> Tuning {
    Tuning {
        frequency_ratio: (1.0 - zeta_s * (mu / (1.0 + mu)).sqrt()) / (1.0 + mu),
        damping_ratio: zeta_s / (1.0 + mu) + (mu / (1.0 + mu)).sqrt(),
    }
}

/// The tuning formula for an excitation.
pub fn optimal(mu: f64, e: Excitation) -> Tuning {
    match e {
        Excitation::HarmonicForce => harmonic_force(mu),
        Excitation::RandomForce => random_force(mu),
        Excitation::RandomGround => random_ground(mu),
        Excitation::HarmonicGround => harmonic_ground(mu),
    }
}

/// |response| of the primary at frequency ratio `r` (see the module docs).
pub fn response(mu: f64, t: Tuning, e: Excitation, r: f64) -> f64 {
    let (f, z) = (t.frequency_ratio, t.damping_ratio);
    let (qr, qi) = (f * f, 2.0 * z * f * r);
    let r2 = r * r;
    // D = (1 - r^2)(q - r^2) - mu q r^2
    let dr = (1.0 - r2) * (qr - r2) - mu * qr * r2;
    let di = (1.0 - r2) * qi - mu * qi * r2;
    let (nr, ni) = match e {
        Excitation::HarmonicForce | Excitation::RandomForce => (qr - r2, qi),
        Excitation::RandomGround | Excitation::HarmonicGround => {
            ((1.0 + mu) * qr - r2, (1.0 + mu) * qi)
        }
    };
    ((nr * nr + ni * ni) / (dr * dr + di * di)).sqrt()
}

/// Largest |response| over r (dense scan, then golden-section refinement of each peak).
pub fn peak(mu: f64, t: Tuning, e: Excitation) -> f64 {
    let h = |r: f64| response(mu, t, e, r);
    let n = 4000;
    let (lo, hi) = (0.3, 2.0);
    let rs: Vec<f64> = (0..=n)
        .map(|k| lo + (hi - lo) * k as f64 / n as f64)
        .collect();
    let mut best: f64 = 0.0;
    for k in 1..n {
        if h(rs[k]) >= h(rs[k - 1]) && h(rs[k]) >= h(rs[k + 1]) {
            best = best.max(-golden(|r| -h(r), rs[k - 1], rs[k + 1], 1e-13).1);
        }
    }
    best
}

/// Integral of |response|^2 over r in (0, inf) (composite Simpson on r = tan(theta)).
pub fn variance(mu: f64, t: Tuning, e: Excitation) -> f64 {
    let n = 40_000;
    let (a, b) = (0.0, 0.5 * PI * (1.0 - 1e-9));
    let step = (b - a) / n as f64;
    let g = |th: f64| {
        let r = th.tan();
        let c = th.cos();
        response(mu, t, e, r).powi(2) / (c * c)
    };
    let mut s = g(a) + g(b);
    for k in 1..n {
        s += if k % 2 == 1 { 4.0 } else { 2.0 } * g(a + k as f64 * step);
    }
    s * step / 3.0
}

/// Golden-section minimum of `f` on [a, b]: (argmin, min).
pub fn golden(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> (f64, f64) {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    while (b - a).abs() > tol * (1.0 + c.abs()) {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    let x = 0.5 * (a + b);
    (x, f(x))
}

/// The numerical optimum of the exact 2-DOF response: nested golden sections over (f, zeta),
/// minimising the peak (harmonic) or the variance (random).
pub fn optimise(mu: f64, e: Excitation) -> Tuning {
    let cost = |f: f64, z: f64| {
        let t = Tuning {
            frequency_ratio: f,
            damping_ratio: z,
        };
        match e {
            Excitation::HarmonicForce | Excitation::HarmonicGround => peak(mu, t, e),
            Excitation::RandomForce | Excitation::RandomGround => variance(mu, t, e),
        }
    };
    let zeta_of = |f: f64| golden(|z| cost(f, z), 1e-3, 0.6, 1e-9);
    let (f, _) = golden(|f| zeta_of(f).1, 0.5, 1.2, 1e-9);
    Tuning {
        frequency_ratio: f,
        damping_ratio: zeta_of(f).0,
    }
}
