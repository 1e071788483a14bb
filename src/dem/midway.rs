//! Narrow phase between two superquadrics: the midway point (after Podlozhnyuk, Pirker and
//! Kloss 2017), on each shape's gauge function. Issue 14's second step: tested on its own, not
//! yet called by the solver. Lengths in m.
//!
//! The gauge g(x) = (f(x) + 1)^(1 / n1) of a superquadric with inside-outside function f is
//! homogeneous of degree one about the centre: the level set g = s is the shape scaled by s.
//! It is convex, so min over x of max(g_A, g_B) is a convex problem; its value lambda is the
//! scale at which the two shapes, each scaled about its own centre, just touch. So the pair
//! overlaps exactly when lambda < 1: the test is exact, not a bound. At the minimiser, the
//! midway point X, g_A = g_B and the gradients are opposite (grad g_A + mu^2 grad g_B = 0),
//! which Newton solves for (X, mu). The contact normal is grad g_A at X; the overlap is the
//! distance between the two surfaces along the normal line through X.
//!
//! Of f itself the level sets are the same but it grows as distance^n: for blocky grains
//! (n = 8) its Newton steps are poorly scaled, which the gauge avoids.

use super::superquadric::Superquadric;
use crate::V3;
use nalgebra::{Matrix3, Matrix4, UnitQuaternion, Vector4};

/// A superquadric placed in the fixed frame: centre (m) and orientation (body to fixed axes).
#[derive(Clone, Copy, Debug)]
pub struct Placed<'a> {
    /// The shape in its body frame.
    pub shape: &'a Superquadric,
    /// Centre (m).
    pub centre: V3,
    /// Body to fixed axes.
    pub q: UnitQuaternion<f64>,
}

impl Placed<'_> {
    /// Gauge g at fixed-frame point `x`: 1 on the surface, the scale of the shape through x (-).
    pub fn gauge(&self, x: V3) -> f64 {
        let b = self.q.inverse_transform_vector(&(x - self.centre));
        (self.shape.inside_outside(b) + 1.0).max(0.0).powf(1.0 / self.shape.blockiness[0])
    }

    /// Gradient of the gauge at `x`, fixed axes (1/m): (1/n1) g^(1 - n1) grad f.
    pub fn gauge_gradient(&self, x: V3) -> V3 {
        let b = self.q.inverse_transform_vector(&(x - self.centre));
        let n1 = self.shape.blockiness[0];
        let g = (self.shape.inside_outside(b) + 1.0).max(f64::MIN_POSITIVE).powf(1.0 / n1);
        self.q * (self.shape.gradient(b) * (g.powf(1.0 - n1) / n1))
    }

    /// Hessian of the gauge at `x` (1/m^2), by central differences of the gradient over a step
    /// of 1e-6 of the grain's size: the midway iteration needs it only to converge, the
    /// answer is checked against the exact residual.
    fn gauge_hessian(&self, x: V3) -> Matrix3<f64> {
        let h = 1e-6 * self.shape.bounding_radius();
        let mut m = Matrix3::zeros();
        for k in 0..3 {
            let mut e = V3::zeros();
            e[k] = h;
            let d = (self.gauge_gradient(x + e) - self.gauge_gradient(x - e)) / (2.0 * h);
            m.set_column(k, &d);
        }
        // Symmetric in exact arithmetic; the differences are not quite.
        (m + m.transpose()) * 0.5
    }

    /// Where the line x0 + t u meets this shape's surface, starting at t = 0: Newton on
    /// g(x0 + t u) = 1, which is convex in t and nearly linear near the surface.
    fn surface_along(&self, x0: V3, u: V3) -> Option<f64> {
        let mut t = 0.0;
        for _ in 0..60 {
            let x = x0 + u * t;
            let r = self.gauge(x) - 1.0;
            let slope = self.gauge_gradient(x).dot(&u);
            if slope.is_nan() || slope <= 0.0 {
                return None;
            }
            let step = r / slope;
            t -= step;
            if step.abs() <= 1e-13 * self.shape.bounding_radius() {
                return Some(t);
            }
        }
        None
    }
}

/// What the narrow phase found for one pair.
#[derive(Clone, Copy, Debug)]
pub struct PairContact {
    /// Overlap along the normal (m): positive in contact, minus the gap when apart.
    pub overlap: f64,
    /// Unit normal from B towards A (the sphere code's convention, seen from A).
    pub normal: V3,
    /// Contact point (m): midway between the two surfaces along the normal line.
    pub point: V3,
    /// The surface points of A and B on the normal line (m).
    pub points: [V3; 2],
    /// The common scale lambda at the midway point: < 1 exactly when the pair overlaps.
    pub level: f64,
    /// Newton iterations taken.
    pub iterations: u32,
    /// False when the iteration stopped without meeting its tolerance; the solver counts
    /// these and falls back (see [`pair_contact`]).
    pub converged: bool,
}

/// Tolerance of the midway iteration on its residuals: the gauges' difference and the
/// gradients' sum relative to their size.
const TOL: f64 = 1e-12;
/// Most Newton iterations before the pair is reported as not converged.
const MAX_ITER: u32 = 60;

/// The midway point of A and B and the contact there. The start is the point on the line of
/// centres that divides it as the bounding radii do, mu = 1; each Newton step is halved until
/// the residual falls (the problem is convex, so the full step is taken near the answer).
/// Should the iteration not converge (a face-to-face pair can make the Newton matrix near
/// singular; then a least-squares step is taken), the best point found is returned with
/// `converged = false`: the caller counts it.
pub fn pair_contact(a: &Placed, b: &Placed) -> PairContact {
    let (ra, rb) = (a.shape.bounding_radius(), b.shape.bounding_radius());
    let mut x = a.centre + (b.centre - a.centre) * (ra / (ra + rb));
    let mut mu = 1.0;
    let residual = |x: V3, mu: f64| -> (Vector4<f64>, f64) {
        let (ga, gb) = (a.gauge_gradient(x), b.gauge_gradient(x));
        let r1 = ga + gb * (mu * mu);
        let r2 = a.gauge(x) - b.gauge(x);
        // Made dimensionless by the gradients' size (1/m) so the tolerance is relative.
        let s = ga.norm().max(f64::MIN_POSITIVE);
        let norm = (r1 / s).norm().max(r2.abs());
        (Vector4::new(r1.x, r1.y, r1.z, r2), norm)
    };
    let (mut r, mut norm) = residual(x, mu);
    let mut iterations = 0;
    while norm > TOL && iterations < MAX_ITER {
        iterations += 1;
        let (ga, gb) = (a.gauge_gradient(x), b.gauge_gradient(x));
        let h = a.gauge_hessian(x) + b.gauge_hessian(x) * (mu * mu);
        let mut j = Matrix4::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&h);
        j.fixed_view_mut::<3, 1>(0, 3).copy_from(&(gb * (2.0 * mu)));
        j.fixed_view_mut::<1, 3>(3, 0).copy_from(&(ga - gb).transpose());
        let step = j.lu().solve(&(-r)).or_else(|| {
            // Near singular (flat faces meeting): the least-squares step.
            let jt = j.transpose();
            let damp = 1e-12 * (jt * j).trace().max(f64::MIN_POSITIVE);
            (jt * j + Matrix4::identity() * damp).lu().solve(&(-(jt * r)))
        });
        let Some(step) = step else { break };
        let mut t = 1.0;
        let mut moved = false;
        for _ in 0..30 {
            let xn = x + V3::new(step[0], step[1], step[2]) * t;
            let mun = mu + step[3] * t;
            let (rn, nn) = residual(xn, mun);
            if nn.is_finite() && nn < norm {
                (x, mu, r, norm) = (xn, mun, rn, nn);
                moved = true;
                break;
            }
            t *= 0.5;
        }
        if !moved {
            break;
        }
    }
    let converged = norm <= TOL;
    let g = a.gauge_gradient(x);
    let u = g / g.norm().max(f64::MIN_POSITIVE);
    let level = 0.5 * (a.gauge(x) + b.gauge(x));
    // A's surface along +u (towards B), B's along -u (towards A).
    let ta = a.surface_along(x, u);
    let tb = b.surface_along(x, -u);
    let (ta, tb, converged) = match (ta, tb) {
        (Some(ta), Some(tb)) => (ta, tb, converged),
        // No crossing found: the scale law gives the overlap to first order.
        _ => ((1.0 - level) * ra, (1.0 - level) * rb, false),
    };
    let points = [x + u * ta, x - u * tb];
    PairContact {
        overlap: ta + tb,
        normal: -u,
        point: (points[0] + points[1]) * 0.5,
        points,
        level,
        iterations,
        converged,
    }
}
