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

use super::superquadric::{Superquadric, power};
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
        self.frame().eval(x, false).0
    }

    /// Gradient of the gauge at `x`, fixed axes (1/m).
    pub fn gauge_gradient(&self, x: V3) -> V3 {
        self.frame().eval(x, false).1
    }

    /// Hessian of the gauge at `x`, fixed axes (1/m^2), in closed form.
    pub fn gauge_hessian(&self, x: V3) -> Matrix3<f64> {
        self.frame().eval(x, true).2
    }

    fn frame(&self) -> Frame {
        let (a, [n1, n2]) = (self.shape.half_axes, self.shape.blockiness);
        let p = n1 / n2;
        Frame {
            centre: self.centre,
            rot: self.q.to_rotation_matrix().into_inner(),
            n: self.shape.blockiness,
            size: self.shape.bounding_radius(),
            inv_axes: V3::new(1.0 / a.x, 1.0 / a.y, 1.0 / a.z),
            p,
            inv_n1: 1.0 / n1,
            cross: n1 * (p - 1.0) * n2,
            plane: n1 * (n2 - 1.0),
            axial: n1 * (n1 - 1.0),
        }
    }
}

/// A gauge evaluation: the gauge, its gradient (1/m) and Hessian (1/m^2), fixed axes.
type Eval = (f64, V3, Matrix3<f64>);

/// A placed shape with its rotation as a matrix, as the iteration evaluates it, and the
/// constants of its gauge's derivatives taken once: the evaluation then multiplies where it
/// would divide (a division costs some ten multiplications, and each evaluation had fourteen).
#[derive(Clone, Copy)]
struct Frame {
    centre: V3,
    /// Body to fixed axes.
    rot: Matrix3<f64>,
    n: [f64; 2],
    size: f64,
    /// 1 / a, 1 / b, 1 / c (1/m).
    inv_axes: V3,
    /// n1 / n2.
    p: f64,
    /// 1 / n1.
    inv_n1: f64,
    /// n1 (p - 1) n2, n1 (n2 - 1) and n1 (n1 - 1): the Hessian's factors.
    cross: f64,
    plane: f64,
    axial: f64,
}

impl Frame {
    /// The gauge g = F^(1/n1), F = S^(n1/n2) + w^n1, S = u^n2 + v^n2 (u = |x|/a, v = |y|/b,
    /// w = |z|/c in the body frame), its gradient and, with `hessian`, its Hessian, fixed axes.
    /// Five powers in all: each lower power is the next one's factor.
    fn eval(&self, x: V3, hessian: bool) -> Eval {
        let b = self.rot.tr_mul(&(x - self.centre));
        let (ia, [n1, n2], p) = (self.inv_axes, self.n, self.p);
        let (u, v, w) = ((b.x * ia.x).abs(), (b.y * ia.y).abs(), (b.z * ia.z).abs());
        // sign(x) / a, as signum gives it (+1 at +0).
        let (su, sv, sw) = (ia.x * b.x.signum(), ia.y * b.y.signum(), ia.z * b.z.signum());
        // u^(n2-2), u^(n2-1), u^n2 and the same for v; w^(n1-2), w^(n1-1), w^n1.
        let (u2, v2, w2) = (power(u, n2 - 2.0), power(v, n2 - 2.0), power(w, n1 - 2.0));
        let (u1, v1, w1) = (u2 * u, v2 * v, w2 * w);
        let s = u1 * u + v1 * v;
        // S^(p-2), S^(p-1), S^p; zero on the axis, where the terms they multiply vanish.
        // p = 1 (n1 = n2, a common choice) needs no power: S^-1.
        let s2 = if s <= 0.0 {
            0.0
        } else if p == 1.0 {
            1.0 / s
        } else {
            power(s, p - 2.0)
        };
        let (s1, s0) = (s2 * s, s2 * s * s);
        let f = s0 + w1 * w;
        if f.is_nan() || f <= 0.0 {
            // The centre: every direction leaves it at the same rate; no gradient.
            return (0.0, V3::zeros(), Matrix3::zeros());
        }
        let g = power(f, self.inv_n1);
        let inv_f = 1.0 / f;
        let df = V3::new(n1 * s1 * u1 * su, n1 * s1 * v1 * sv, n1 * w1 * sw);
        // grad g = k grad F, k = g / (n1 F); grad F turned to fixed axes once for both.
        let k = g * self.inv_n1 * inv_f;
        let rdf = self.rot * df;
        let grad = rdf * k;
        if !hessian {
            return (g, grad, Matrix3::zeros());
        }
        let cross = self.cross * s2;
        let hxx = cross * u1 * u1 * su * su + self.plane * s1 * u2 * (ia.x * ia.x);
        let hyy = cross * v1 * v1 * sv * sv + self.plane * s1 * v2 * (ia.y * ia.y);
        let hxy = cross * u1 * v1 * su * sv;
        let hzz = self.axial * w2 * (ia.z * ia.z);
        // H_g = k (H_F + (1/n1 - 1) grad F grad F^T / F), turned: k R H_F R^T from H_F's
        // four entries (R's columns r0, r1, r2: the body's axes), and the rank-one part from
        // the turned grad F. Symmetric: six entries.
        let r = &self.rot;
        let (r0, r1, r2) = (r.column(0), r.column(1), r.column(2));
        // A = k R H_F, column by column.
        let a0 = (r0 * hxx + r1 * hxy) * k;
        let a1 = (r0 * hxy + r1 * hyy) * k;
        let a2 = r2 * (hzz * k);
        let e = k * (self.inv_n1 - 1.0) * inv_f;
        let m = |i: usize, j: usize| a0[i] * r[(j, 0)] + a1[i] * r[(j, 1)] + a2[i] * r[(j, 2)] + e * rdf[i] * rdf[j];
        let (m00, m01, m02, m11, m12, m22) = (m(0, 0), m(0, 1), m(0, 2), m(1, 1), m(1, 2), m(2, 2));
        (g, grad, Matrix3::new(m00, m01, m02, m01, m11, m12, m02, m12, m22))
    }

    /// Where the line x0 + t u meets the surface: Newton on g(x0 + t u) = 1, which is
    /// convex in t and nearly linear near the surface. `at_x0` is the gauge, its gradient and
    /// its Hessian at x0, which the midway iteration has: the first step is then the root of
    /// the quadratic they make, with no evaluation, and Newton's quadratic convergence, with
    /// the curvature they give, says when the last step leaves the distance right.
    fn surface_along(&self, x0: V3, u: V3, at_x0: Option<Eval>) -> Option<f64> {
        let mut t = 0.0;
        // Newton's error after a step s is about c s^2 / (2 g'), c = g'' along the line: c is
        // taken from x0 (the line is micrometres long against the grain's curvature), ten
        // times over.
        let mut shrink = f64::INFINITY;
        if let Some(at) = at_x0 {
            let (root, c_over_slope) = quadratic_root(at, u)?;
            t = root;
            shrink = 5.0 * c_over_slope.abs();
        }
        for _ in 0..60 {
            let (g, grad, _) = self.eval(x0 + u * t, false);
            let slope = grad.dot(&u);
            if slope.is_nan() || slope <= 0.0 {
                return None;
            }
            let step = (g - 1.0) / slope;
            t -= step;
            // A step under 1e-7 of the distance leaves the distance right to rounding (Newton
            // converges quadratically), and an overlap of a micrometre to a femtometre; so
            // does a step whose error after it, by the curvature, is under 1e-12 of it.
            let tol = 1e-7 * t.abs() + 1e-13 * self.size;
            if step.abs() <= tol || shrink * step * step <= 1e-12 * t.abs() + 1e-16 * self.size {
                return Some(t);
            }
        }
        None
    }
}

/// Where the line x0 + t u meets the surface g = 1 by the quadratic that the gauge `g`, its
/// gradient and Hessian at x0 make along the line: the root nearest 0 (in the form that keeps
/// its digits), or the linear step where the quadratic has none; with the curvature over the
/// slope along the line (1/m). None where the gauge does not rise along u.
fn quadratic_root((g, grad, h): Eval, u: V3) -> Option<(f64, f64)> {
    let (slope, c) = (grad.dot(&u), u.dot(&(h * u)));
    if !(slope > 0.0) {
        return None;
    }
    let disc = slope * slope - 2.0 * c * (g - 1.0);
    let t = if disc > 0.0 {
        -2.0 * (g - 1.0) / (slope + disc.sqrt())
    } else {
        -(g - 1.0) / slope
    };
    Some((t, c / slope))
}

/// The solution of j x = b by Gaussian elimination with partial pivoting, written out for
/// the 4x4 Newton matrix of the midway conditions (nalgebra's general LU and its solve took
/// 5 % of a superquadric step); None where a pivot is zero or not finite (a singular
/// matrix), as the general LU's solve.
fn solve4(j: &Matrix4<f64>, b: &Vector4<f64>) -> Option<Vector4<f64>> {
    let mut a = [[0.0f64; 5]; 4];
    for (r, row) in a.iter_mut().enumerate() {
        for c in 0..4 {
            row[c] = j[(r, c)];
        }
        row[4] = b[r];
    }
    // The pivots' reciprocals, kept for the back substitution: four divisions, not eight,
    // on a chain where each waits on the last.
    let mut inv = [0.0f64; 4];
    for k in 0..4 {
        let mut p = k;
        for r in k + 1..4 {
            if a[r][k].abs() > a[p][k].abs() {
                p = r;
            }
        }
        a.swap(k, p);
        let pivot = a[k][k];
        if pivot == 0.0 || !pivot.is_finite() {
            return None;
        }
        inv[k] = 1.0 / pivot;
        for r in k + 1..4 {
            let f = a[r][k] * inv[k];
            for c in k + 1..5 {
                a[r][c] -= f * a[k][c];
            }
        }
    }
    let mut x = [0.0f64; 4];
    for k in (0..4).rev() {
        let mut s = a[k][4];
        for c in k + 1..4 {
            s -= a[k][c] * x[c];
        }
        x[k] = s * inv[k];
    }
    Some(Vector4::new(x[0], x[1], x[2], x[3]))
}

/// True when the boxes of half-axes that hold A and B are apart ([`boxes_gap`] > 0).
pub fn boxes_apart(a: &Placed, b: &Placed) -> bool {
    boxes_gap(a, b) > 0.0
}

/// A lower bound on the distance between A and B (m) from the boxes of half-axes that hold
/// them: the largest separation along the 15 axes of two boxes' separating-axis test (their
/// 3 + 3 face normals and the 9 cross products of their edges, after Gottschalk). Zero or
/// below when no axis separates the boxes. The box holds its superquadric, so a positive gap
/// is a proof, and a distance, that the grains are apart; it costs a few hundred flops
/// against the midway iteration's microseconds.
pub fn boxes_gap(a: &Placed, b: &Placed) -> f64 {
    let (ra, rb) = (
        a.q.to_rotation_matrix().into_inner(),
        b.q.to_rotation_matrix().into_inner(),
    );
    let (ea, eb) = (a.shape.half_axes, b.shape.half_axes);
    // B's axes and centre in A's frame; |R| padded so that near-parallel edges, whose cross
    // product is near zero, do not report a false separation from rounding.
    let r = ra.tr_mul(&rb);
    let t = ra.tr_mul(&(b.centre - a.centre));
    let abs_r = r.map(|x| x.abs() + 1e-12);
    let mut gap = f64::NEG_INFINITY;
    for i in 0..3 {
        let proj_b = eb.x * abs_r[(i, 0)] + eb.y * abs_r[(i, 1)] + eb.z * abs_r[(i, 2)];
        gap = gap.max(t[i].abs() - ea[i] - proj_b);
    }
    for j in 0..3 {
        let proj_a = ea.x * abs_r[(0, j)] + ea.y * abs_r[(1, j)] + ea.z * abs_r[(2, j)];
        let tj = t.x * r[(0, j)] + t.y * r[(1, j)] + t.z * r[(2, j)];
        gap = gap.max(tj.abs() - proj_a - eb[j]);
    }
    for i in 0..3 {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        for j in 0..3 {
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            let ra_ij = ea[i1] * abs_r[(i2, j)] + ea[i2] * abs_r[(i1, j)];
            let rb_ij = eb[j1] * abs_r[(i, j2)] + eb[j2] * abs_r[(i, j1)];
            let tij = t[i2] * r[(i1, j)] - t[i1] * r[(i2, j)];
            let sep = tij.abs() - ra_ij - rb_ij;
            // The cross product of two unit edges has length sin(angle) = sqrt(1 - r_ij^2);
            // the separation along the unit axis is sep over it. Near-parallel edges (length
            // under 1e-3, where rounding in the length matters) only count as apart, at 0.
            let len2 = 1.0 - r[(i, j)] * r[(i, j)];
            if sep > 0.0 {
                gap = gap.max(if len2 > 1e-6 {
                    sep / len2.sqrt() * (1.0 - 1e-9)
                } else {
                    0.0
                });
            }
        }
    }
    gap
}

/// A lower bound on the distance between A and B (m) from the plane through `x` normal to
/// A's gauge gradient there ([`direction_gap`] along that normal). Zero or below when the
/// plane does not separate them. With `x` the last midway point of a pair that was apart,
/// the plane separates them while they stay apart, near enough.
pub fn plane_gap(a: &Placed, b: &Placed, x: V3) -> f64 {
    let g = a.frame().eval(x, false).1;
    let len = g.norm();
    if !(len > 0.0 && len.is_finite()) {
        return 0.0;
    }
    direction_gap(a, b, g / len)
}

/// A lower bound on the distance between A and B (m) along the unit direction `u` (from A
/// towards B; any direction will do): the gap between the two shapes' extents along it, by
/// their support values (five powers each, against the midway iteration's dozens), less
/// 1e-12 of itself for a `u` whose length is 1 only to rounding (the gap scales with it).
/// Zero or below when the planes normal to `u` do not separate them. The boxes of half-axes
/// are not tried first: along a near pair's normal they decided none of 989 266 such tests
/// on the bench's spun slice, where the support values decided 97 %.
pub fn direction_gap(a: &Placed, b: &Placed, u: V3) -> f64 {
    let reach = |p: &Placed, d: V3| p.shape.support_value(p.q.inverse() * d);
    let gap = u.dot(&(b.centre - a.centre)) - reach(a, u) - reach(b, -u);
    if gap > 0.0 { gap * (1.0 - 1e-12) } else { gap }
}

/// A lower bound on the distance between A and B (m) from their common scale `level` at
/// the midway point, when it exceeds 1: scaled by lambda about their centres they touch, and
/// a grain scaled by lambda holds the ball of radius (lambda - 1) rho about each of its
/// points, rho the smallest half-axis (the largest ball about the centre inside a
/// superquadric of exponents >= 2). So the grains are at least (lambda - 1)(rho_A + rho_B)
/// apart. Zero or below at lambda <= 1.
pub fn level_gap(a: &Placed, b: &Placed, level: f64) -> f64 {
    // Less 1e-8 for the iteration's own error on lambda, the residual squared (1e-10 at the
    // solver's tolerance), with room.
    (level - 1.0 - 1e-8) * (a.shape.half_axes.min() + b.shape.half_axes.min())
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
    /// The midway point X (m) and the multiplier mu there: where the next step's iteration
    /// starts ([`pair_contact_from`]).
    pub midway: V3,
    /// The multiplier mu of grad g_A + mu^2 grad g_B = 0 (-).
    pub mu: f64,
    /// The common scale lambda at the midway point: < 1 exactly when the pair overlaps.
    pub level: f64,
    /// The overlap per unit of 1 - lambda there, to first order: (1 + mu^2) / |grad g_A|
    /// (m), the sum of the two surfaces' distances from the midway point per unit of scale
    /// (r_A + r_B for spheres).
    pub reach: f64,
    /// Newton iterations taken.
    pub iterations: u32,
    /// The midway conditions' residual where the iteration stopped (dimensionless): at the
    /// last point evaluated, before the step the solver takes unchecked from there
    /// ([`Precision::Solver`]).
    pub residual: f64,
    /// Starts tried after the first ([`pair_contact_or_restart`]).
    pub restarts: u32,
    /// False when the iteration stopped without meeting its tolerance; the solver counts
    /// these and falls back (see [`pair_contact`]).
    pub converged: bool,
}

/// Tolerance of the solver's midway iteration ([`Precision::Solver`]) on its residuals: the
/// gauges' difference and the gradients' sum relative to their size. The normal is then
/// right to 1e-5 rad (a tangential error of 1e-5 of the normal force, against friction's
/// 0.5-0.9), and the common scale, taken as the KKT weights' mean
/// (g_A + mu^2 g_B) / (1 + mu^2), which is stationary at the midway point, to the residual
/// squared, 1e-10 (1e-13 m of overlap on a millimetre grain, 1e-6 of the 0.1 um a sand
/// grain's weight presses into a 600 N/m spring). From the start the last two steps predict
/// ([`crate::dem::MidwayStart`]) a contact took 0.65 Newton iterations in a spun drum slice
/// of sand, against 1.02 at 1e-7 (1.20 at 1e-7 from the last point alone) and 2.1 at 1e-12;
/// the drum's energy books closed as well at either tolerance (3.1e-4 and 3.2e-4). Since
/// the step from a start under [`LINEAR_STEP`] is taken unchecked, the bench's slice needs
/// about 2.14 evaluations of each gauge a solve (1.01 Newton steps, 0.94 of them
/// unchecked), against 3.37 when each step was checked.
const TOL: f64 = 1e-5;
/// The residual at the start (the solver's, [`Precision::Solver`]) from which one Newton step
/// is taken and not checked. Newton's error after a step is about K r^2 for a residual r
/// before it; measured over 1.7 million solves of the bench's spun slice of sand,
/// K <= 10 for 95 % of them, <= 100 for 99.8 % and <= 1000 for all but 127, so from 1e-4 the
/// step leaves a residual under the tolerance (all but 12 of 1.68 million) at the cost of one
/// 4x4 solve, where checking it would take two gauge evaluations. The gradients after the
/// step are their first-order values, right to the same order, and the gauges their
/// second-order ones, so that lambda keeps its digits (6.7e-16 from the exact contact at
/// worst over 2000 turned blocky pairs started nanometres off, tests/superquadric.rs).
const LINEAR_STEP: f64 = 1e-4;
/// Most Newton iterations before the pair is reported as not converged.
const MAX_ITER: u32 = 60;

/// The midway point of A and B and the contact there, from [`cold_start`]. Each Newton step
/// is halved until the residual falls (the problem is convex, so the full step is taken near
/// the answer). Should the iteration not converge (a face-to-face pair can make the Newton matrix near
/// singular; then a least-squares step is taken), the best point found is returned with
/// `converged = false`: the caller counts it.
pub fn pair_contact(a: &Placed, b: &Placed) -> PairContact {
    pair_contact_or_restart(a, b, None, Precision::Exact)
}

/// How closely the midway contact is solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// To rounding: the residuals to 1e-12 and the two surface points on the normal line by
    /// Newton along it, so the overlap along the normal line is exact (the narrow phase's own
    /// answer, which the tests hold to sampling and to the sphere code).
    Exact,
    /// The solver's: the residuals to 1e-5, and from a start the last two steps predict
    /// whose residual is under [`LINEAR_STEP`] one Newton step taken on the gauges' values
    /// there with no evaluation after it (its error is the residual squared, times about
    /// 10), and the surface points from the quadratic the midway
    /// point's gauge, gradient and Hessian make along the normal line, with no further
    /// evaluation. The normal spring reads lambda (to 1e-10), not this overlap, and the
    /// points only place the contact point on the normal line, where the normal force's
    /// torque does not depend on it; their error is third order in the overlap over the
    /// surface's radius of curvature, about 1e-9 m for a 10 um overlap on a 0.1 mm edge
    /// radius.
    Solver,
}

impl Precision {
    fn tol(self) -> f64 {
        match self {
            Precision::Exact => 1e-12,
            Precision::Solver => TOL,
        }
    }
}

/// The midway contact from `start` (or from [`cold_start`] when None); should that not
/// converge, started again from the cold start and then from two more points of the line of
/// centres (where the bounding radii divide it, and its middle). The first that converges
/// is returned, else the one with the smallest residual, marked; `restarts` counts the
/// starts after the first. Of 4000 turned blocky pairs in reach of each other one in about
/// a thousand needs a second start (tests/superquadric.rs).
pub fn pair_contact_or_restart(
    a: &Placed,
    b: &Placed,
    start: Option<(V3, f64)>,
    precision: Precision,
) -> PairContact {
    let first = start.unwrap_or_else(|| cold_start(a, b));
    let mut best = pair_contact_with(a, b, first.0, first.1, precision);
    if best.converged {
        return best;
    }
    let (ra, rb) = (a.shape.bounding_radius(), b.shape.bounding_radius());
    let d = b.centre - a.centre;
    let others = [
        start.map(|_| cold_start(a, b)),
        Some((a.centre + d * (ra / (ra + rb)), 1.0)),
        Some((a.centre + d * 0.5, 1.0)),
    ];
    let mut restarts = 0;
    let mut iterations = best.iterations;
    for (x, mu) in others.into_iter().flatten() {
        restarts += 1;
        let c = pair_contact_with(a, b, x, mu, precision);
        iterations += c.iterations;
        if c.converged || c.residual < best.residual {
            best = c;
        }
        if best.converged {
            break;
        }
    }
    best.restarts = restarts;
    best.iterations = iterations;
    best
}

/// Where the iteration starts without a last step: on the line of centres, where it leaves
/// A's surface and enters B's divide it (each gauge is homogeneous about its centre, so A's
/// surface along the line lies at |d| / g_A(c_B) from c_A), and the multiplier that makes the
/// two gradients there equal in size.
pub fn cold_start(a: &Placed, b: &Placed) -> (V3, f64) {
    let d = b.centre - a.centre;
    let (fa, fb) = (a.frame(), b.frame());
    let (ga, gb) = (fa.eval(b.centre, false).0, fb.eval(a.centre, false).0);
    if !(ga > 0.0 && gb > 0.0) {
        let (ra, rb) = (fa.size, fb.size);
        return (a.centre + d * (ra / (ra + rb)), 1.0);
    }
    let (sa, sb) = (1.0 / ga, 1.0 / gb);
    let x = a.centre + d * (sa / (sa + sb));
    let (na, nb) = (fa.eval(x, false).1.norm(), fb.eval(x, false).1.norm());
    let mu = if na > 0.0 && nb > 0.0 { (na / nb).sqrt() } else { 1.0 };
    (x, mu)
}

/// As [`pair_contact`], starting from `x` (m) and `mu`: the last step's midway point, which
/// moves little in one step, so the iteration takes a step or two.
pub fn pair_contact_from(a: &Placed, b: &Placed, x: V3, mu: f64) -> PairContact {
    pair_contact_with(a, b, x, mu, Precision::Exact)
}

/// As [`pair_contact_from`], solved to `precision`.
pub fn pair_contact_with(a: &Placed, b: &Placed, x: V3, mu: f64, precision: Precision) -> PairContact {
    let (fa, fb) = (a.frame(), b.frame());
    let (ra, rb) = (fa.size, fb.size);
    // Residuals of the midway conditions at (x, mu), and their size made dimensionless by the
    // gradient's (1/m), so that the tolerance is relative.
    let residual = |x: V3, mu: f64, hessian: bool| {
        let (ea, eb) = (fa.eval(x, hessian), fb.eval(x, hessian));
        let r1 = ea.1 + eb.1 * (mu * mu);
        let r2 = ea.0 - eb.0;
        let norm = ((r1 / ea.1.norm().max(f64::MIN_POSITIVE)).norm_squared() + r2 * r2).sqrt();
        (Vector4::new(r1.x, r1.y, r1.z, r2), norm, ea, eb)
    };
    let (mut x, mut mu) = (x, mu);
    let (mut r, mut norm, mut ea, mut eb) = residual(x, mu, true);
    let mut iterations = 0;
    let tol = precision.tol();
    // The Newton matrix of the midway conditions at (x, mu).
    let jacobian = |ea: &Eval, eb: &Eval, mu: f64| {
        let h = ea.2 + eb.2 * (mu * mu);
        let mut j = Matrix4::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&h);
        j.fixed_view_mut::<3, 1>(0, 3).copy_from(&(eb.1 * (2.0 * mu)));
        j.fixed_view_mut::<1, 3>(3, 0).copy_from(&(ea.1 - eb.1).transpose());
        j
    };
    let mut linear = false;
    if precision == Precision::Solver && norm <= LINEAR_STEP {
        // One Newton step with no evaluation after it (see LINEAR_STEP): the gauges and
        // gradients moved on by their change over the step from the start's derivatives.
        let step = solve4(&jacobian(&ea, &eb, mu), &(-r));
        if let Some(step) = step.filter(|s| s.iter().all(|v| v.is_finite())) {
            let dx = V3::new(step[0], step[1], step[2]);
            let mun = mu + step[3];
            if dx.norm() <= 0.25 * (ra + rb) && mun > 0.25 * mu && mun < 4.0 * mu {
                // The gauge to second order (its Hessian is at hand), so that lambda, the
                // KKT weights' mean, keeps its digits; the gradient to first.
                let moved = |e: Eval| {
                    let hdx = e.2 * dx;
                    (e.0 + dx.dot(&(e.1 + hdx * 0.5)), e.1 + hdx, e.2)
                };
                (ea, eb, x, mu) = (moved(ea), moved(eb), x + dx, mun);
                iterations = 1;
                linear = true;
            }
        }
    }
    while !linear && norm > tol && iterations < MAX_ITER {
        iterations += 1;
        let j = jacobian(&ea, &eb, mu);
        let step = solve4(&j, &(-r)).or_else(|| {
            // Near singular (flat faces meeting): the least-squares step.
            let jt = j.transpose();
            let damp = 1e-12 * (jt * j).trace().max(f64::MIN_POSITIVE);
            (jt * j + Matrix4::identity() * damp).lu().solve(&(-(jt * r)))
        });
        let Some(step) = step else { break };
        // A trust region: a step of at most a quarter of the two shapes' reach, and a
        // multiplier kept within a factor of 4 and positive (a step that sends mu to zero
        // or below runs off to where B's gradient no longer matters).
        let dx = V3::new(step[0], step[1], step[2]).norm();
        let mut t = (0.25 * (ra + rb) / dx.max(f64::MIN_POSITIVE)).min(1.0);
        if step[3] * t < -0.75 * mu {
            t = 0.75 * mu / -step[3];
        } else if step[3] * t > 3.0 * mu {
            t = 3.0 * mu / step[3];
        }
        let mut moved = false;
        for _ in 0..30 {
            let xn = x + V3::new(step[0], step[1], step[2]) * t;
            let mun = mu + step[3] * t;
            let trial = residual(xn, mun, true);
            if trial.1.is_finite() && trial.1 < norm {
                (x, mu) = (xn, mun);
                (r, norm, ea, eb) = trial;
                moved = true;
                break;
            }
            t *= 0.5;
        }
        if !moved {
            break;
        }
    }
    let converged = linear || norm <= tol;
    let u = ea.1 / ea.1.norm().max(f64::MIN_POSITIVE);
    // The Lagrangian's value: first-order errors in x cancel in it (grad g_A + mu^2 grad g_B
    // = 0), where the plain mean of the two gauges would keep them.
    let level = (ea.0 + mu * mu * eb.0) / (1.0 + mu * mu);
    // A's surface along +u (towards B), B's along -u (towards A).
    let (along_a, along_b) = match precision {
        Precision::Exact => (fa.surface_along(x, u, Some(ea)), fb.surface_along(x, -u, Some(eb))),
        Precision::Solver => (
            quadratic_root(ea, u).map(|r| r.0),
            quadratic_root(eb, -u).map(|r| r.0),
        ),
    };
    let (ta, tb, converged) = match (along_a, along_b) {
        (Some(ta), Some(tb)) => (ta, tb, converged),
        // No crossing found: the scale law gives the gap or overlap to first order. Apart
        // (lambda > 1), the normal line may well miss a shape: that is no failure.
        _ => ((1.0 - level) * ra, (1.0 - level) * rb, converged && level > 1.0),
    };
    let points = [x + u * ta, x - u * tb];
    PairContact {
        overlap: ta + tb,
        normal: -u,
        point: (points[0] + points[1]) * 0.5,
        points,
        midway: x,
        mu,
        level,
        reach: (1.0 + mu * mu) / ea.1.norm().max(f64::MIN_POSITIVE),
        iterations,
        residual: norm,
        restarts: 0,
        converged,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The written-out 4x4 solve against nalgebra's LU on random matrices (a pivot needed
    /// wherever the leading entry is small), the residual to rounding, and None for a
    /// singular matrix.
    #[test]
    fn solve4_matches_the_general_lu_and_refuses_a_singular_matrix() {
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for k in 0..2000 {
            let mut j = Matrix4::from_fn(|_, _| next());
            if k % 3 == 0 {
                j[(0, 0)] = 1e-14 * next();
            }
            let b = Vector4::new(next(), next(), next(), next());
            let (x, y) = (solve4(&j, &b).unwrap(), j.lu().solve(&b).unwrap());
            let scale = 1.0 + y.norm();
            assert!((x - y).norm() < 1e-9 * scale * j.norm() * j.try_inverse().unwrap().norm(), "matrix {k}");
            assert!((j * x - b).norm() < 1e-12 * (1.0 + j.norm() * x.norm()), "matrix {k}: residual");
        }
        // The second row twice the first: every elimination leaves an exact zero pivot.
        let singular = Matrix4::new(1.0, 2.0, 3.0, 4.0, 2.0, 4.0, 6.0, 8.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        assert!(solve4(&singular, &Vector4::new(1.0, 1.0, 1.0, 1.0)).is_none());
    }
}
