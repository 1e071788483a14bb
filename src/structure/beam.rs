//! A vertical cantilever of Euler-Bernoulli beam elements, clamped at its foot (docs/model.md
//! section 8): cubic Hermite elements with consistent mass, node degrees of freedom (w, w')
//! with w the sway (m) and w' = dw/dy its slope (rad), a tip mass with its rotary inertia.
//! A tip that leans to +x (w' > 0) turns its platform clockwise seen from +z: the floor's
//! tilt is theta = -w'. SI units.

use crate::config::CantileverConfig;
use nalgebra::{DMatrix, DVector};

/// The assembled beam: mass and stiffness over the free degrees of freedom (node 1 at the
/// clamp is removed), the ground influence vector, and the tip's sway and slope indices.
pub struct Assembled {
    /// Mass matrix (kg, kg m, kg m^2).
    pub m: DMatrix<f64>,
    /// Stiffness matrix (N/m, N, N m).
    pub k: DMatrix<f64>,
    /// 1 on sways, 0 on slopes: horizontal ground motion moves every sway alike.
    pub influence: DVector<f64>,
    /// Index of the tip's sway.
    pub sway: usize,
    /// Index of the tip's slope.
    pub slope: usize,
}

/// Bending stiffness E I of the strip about its weak axis, E b t^3 / 12 (N m^2).
pub fn bending_stiffness(c: &CantileverConfig) -> f64 {
    c.youngs_modulus_pa * c.width_m * c.thickness_m.powi(3) / 12.0
}

/// The static tip stiffness 3 E I / L^3 of the clamped strip (N/m).
pub fn tip_stiffness(c: &CantileverConfig) -> f64 {
    3.0 * bending_stiffness(c) / c.length_m.powi(3)
}

/// Mass of the strip itself, rho b t L (kg).
pub fn strip_mass(c: &CantileverConfig) -> f64 {
    c.density_kg_m3 * c.width_m * c.thickness_m * c.length_m
}

/// Assembles the clamped beam with `extra_tip_kg` (kg) added to the tip mass (e.g. the absorber
/// riding on it, for tuning).
pub fn assemble(c: &CantileverConfig, extra_tip_kg: f64) -> Assembled {
    let ne = c.elements;
    let le = c.length_m / ne as f64;
    let ei = bending_stiffness(c);
    let rho_a = c.density_kg_m3 * c.width_m * c.thickness_m;
    let ke = {
        let (a, l) = (ei / le.powi(3), le);
        [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
        ]
        .map(|r| r.map(|x| x * a))
    };
    let me = {
        let (a, l) = (rho_a * le / 420.0, le);
        [
            [156.0, 22.0 * l, 54.0, -13.0 * l],
            [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
            [54.0, 13.0 * l, 156.0, -22.0 * l],
            [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
        ]
        .map(|r| r.map(|x| x * a))
    };
    // Global degrees of freedom 2 i, 2 i + 1 for node i = 0..=ne; node 0 is clamped.
    let n = 2 * ne;
    let (mut m, mut k) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    for e in 0..ne {
        let dofs = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3];
        for a in 0..4 {
            for b in 0..4 {
                if dofs[a] < 2 || dofs[b] < 2 {
                    continue;
                }
                let (i, j) = (dofs[a] - 2, dofs[b] - 2);
                m[(i, j)] += me[a][b];
                k[(i, j)] += ke[a][b];
            }
        }
    }
    let (sway, slope) = (n - 2, n - 1);
    m[(sway, sway)] += c.tip_mass_kg + extra_tip_kg;
    m[(slope, slope)] += c.tip_rotary_inertia_kg_m2;
    let influence = DVector::from_fn(n, |i, _| if i % 2 == 0 { 1.0 } else { 0.0 });
    Assembled {
        m,
        k,
        influence,
        sway,
        slope,
    }
}

/// The tip mass (kg) that puts the first mode of the strip at `f_hz` with `carried_kg` (kg)
/// riding on the tip; None when even no tip mass leaves it below `f_hz`.
pub fn tip_mass_for(c: &CantileverConfig, f_hz: f64, carried_kg: f64) -> Option<f64> {
    let f1 = |tip: f64| {
        let b = CantileverConfig {
            tip_mass_kg: tip,
            ..c.clone()
        };
        let a = assemble(&b, carried_kg);
        super::modes(&a.m, &a.k, a.sway).0[0] / (2.0 * std::f64::consts::PI)
    };
    if f1(0.0) < f_hz {
        return None;
    }
    // The first frequency falls monotonically with the tip mass: bisect.
    let (mut lo, mut hi) = (0.0, 1.0);
    while f1(hi) > f_hz {
        hi *= 2.0;
        if hi > 1e12 {
            return None;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f1(mid) > f_hz {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * hi {
            break;
        }
    }
    Some(0.5 * (lo + hi))
}
