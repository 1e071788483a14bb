//! A vertical cantilever of Euler-Bernoulli beam elements, clamped at its foot (docs/model.md
//! section 8): cubic Hermite elements with consistent mass, node degrees of freedom (w, w')
//! with w the sway (m) and w' = dw/dy its slope (rad), a tip mass with its rotary inertia.
//! A tip that leans to +x (w' > 0) turns its platform clockwise seen from +z: the floor's
//! tilt is theta = -w'. The strip stands upright: the weight above each section compresses it
//! and softens its bending (P-delta, the consistent geometric stiffness of each element).
//! SI units.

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
    /// Compressive load on the tip from the weight of what it carries (N).
    pub tip_load_n: f64,
    /// The quadratic form G of the slope, integral of w'^2 dy = x^T G x over the strip with the
    /// elements' cubic shapes (m^-1 on sways; the geometric stiffness under a unit load). The
    /// strip keeps its length, so its tip drops by x^T G x / 2 (m) as it bends.
    pub slope_form: DMatrix<f64>,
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

/// Euler's buckling load of the clamped strip under a tip load, pi^2 E I / (4 L^2) (N).
pub fn buckling_load(c: &CantileverConfig) -> f64 {
    std::f64::consts::PI.powi(2) * bending_stiffness(c) / (4.0 * c.length_m.powi(2))
}

/// Assembles the clamped beam with `extra_tip_kg` (kg) added to the tip mass (e.g. the absorber
/// riding on it, for tuning). Its weight, the tip mass's, `carried_mass_kg`'s and the strip's own
/// above each element compress the strip under `gravity_m_s2`: K = K_E - K_G.
pub fn assemble(c: &CantileverConfig, extra_tip_kg: f64) -> Assembled {
    let ne = c.elements;
    let le = c.length_m / ne as f64;
    let ei = bending_stiffness(c);
    let rho_a = c.density_kg_m3 * c.width_m * c.thickness_m;
    let tip_load_n =
        c.gravity_m_s2 * (c.tip_mass_kg + extra_tip_kg + c.carried_mass_kg.unwrap_or(0.0));
    // Consistent geometric stiffness of an element under compression n (N), cubic shapes:
    // n / (30 l) [36, 3l, -36, 3l; 3l, 4l^2, -3l, -l^2; ...]. The load varies along the strip;
    // each element takes it at its middle, which converges as O(le^2).
    let kg = |n: f64| {
        let (a, l) = (n / (30.0 * le), le);
        [
            [36.0, 3.0 * l, -36.0, 3.0 * l],
            [3.0 * l, 4.0 * l * l, -3.0 * l, -l * l],
            [-36.0, -3.0 * l, 36.0, -3.0 * l],
            [3.0 * l, -l * l, -3.0 * l, 4.0 * l * l],
        ]
        .map(|r| r.map(|x| x * a))
    };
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
    let mut slope_form = DMatrix::zeros(n, n);
    let ge = kg(1.0);
    for e in 0..ne {
        let above = c.length_m - (e as f64 + 0.5) * le;
        let kge = kg(tip_load_n + c.gravity_m_s2 * rho_a * above);
        let dofs = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3];
        for a in 0..4 {
            for b in 0..4 {
                if dofs[a] < 2 || dofs[b] < 2 {
                    continue;
                }
                let (i, j) = (dofs[a] - 2, dofs[b] - 2);
                m[(i, j)] += me[a][b];
                k[(i, j)] += ke[a][b] - kge[a][b];
                slope_form[(i, j)] += ge[a][b];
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
        tip_load_n,
        slope_form,
    }
}

/// The tip mass (kg) that puts the first mode of the strip at `f_hz` with `carried_kg` (kg)
/// riding on the tip (its inertia and its weight; `c.carried_mass_kg` is not counted again);
/// None when even no tip mass leaves it below `f_hz`. A heavier tip both weighs more and
/// softens the strip, so the frequency still falls monotonically until the strip buckles.
pub fn tip_mass_for(c: &CantileverConfig, f_hz: f64, carried_kg: f64) -> Option<f64> {
    let f1 = |tip: f64| {
        let b = CantileverConfig {
            tip_mass_kg: tip,
            carried_mass_kg: None,
            ..c.clone()
        };
        let a = assemble(&b, carried_kg);
        // Past buckling the lowest eigenvalue is negative and its frequency 0: too slow.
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
