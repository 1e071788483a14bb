//! Narrow phase between two superquadrics: the midway point (after Podlozhnyuk, Pirker and
//! Kloss 2017), on each shape's gauge function. Lengths in m. The solver's contacts are taken
//! four at a time in vector lanes ([`solver_contacts`]), the same bit for bit as one at a time.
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

use super::lanes::{Four, Lane, P3};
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
        self.frame().eval(x.into(), false).g
    }

    /// Gradient of the gauge at `x`, fixed axes (1/m).
    pub fn gauge_gradient(&self, x: V3) -> V3 {
        self.frame().eval(x.into(), false).grad.into()
    }

    /// Hessian of the gauge at `x`, fixed axes (1/m^2), in closed form.
    pub fn gauge_hessian(&self, x: V3) -> Matrix3<f64> {
        let h = self.frame().eval(x.into(), true).h;
        Matrix3::new(h.xx, h.xy, h.xz, h.xy, h.yy, h.yz, h.xz, h.yz, h.zz)
    }

    #[inline(always)]
    fn frame(&self) -> Frame<f64> {
        let (a, [n1, n2]) = (self.shape.half_axes, self.shape.blockiness);
        let p = n1 / n2;
        Frame {
            centre: self.centre.into(),
            axes: body_axes(&self.q),
            n1,
            n2,
            size: self.shape.bounding_radius(),
            inv_axes: P3 { x: 1.0 / a.x, y: 1.0 / a.y, z: 1.0 / a.z },
            p,
            inv_n1: 1.0 / n1,
            cross: n1 * (p - 1.0) * n2,
            plane: n1 * (n2 - 1.0),
            axial: n1 * (n1 - 1.0),
        }
    }
}

/// A symmetric 3x3 matrix by its six entries (the gauge's Hessian, 1/m^2).
#[derive(Clone, Copy, Debug)]
struct Sym<R> {
    xx: R,
    xy: R,
    xz: R,
    yy: R,
    yz: R,
    zz: R,
}

impl<R: Lane> Sym<R> {
    #[inline(always)]
    fn zero() -> Self {
        let z = R::splat(0.0);
        Sym { xx: z, xy: z, xz: z, yy: z, yz: z, zz: z }
    }
    /// The matrix times `v`.
    #[inline(always)]
    fn mul(&self, v: P3<R>) -> P3<R> {
        P3 {
            x: self.xx * v.x + self.xy * v.y + self.xz * v.z,
            y: self.xy * v.x + self.yy * v.y + self.yz * v.z,
            z: self.xz * v.x + self.yz * v.y + self.zz * v.z,
        }
    }
    /// self + k o.
    #[inline(always)]
    fn add_scaled(&self, o: &Self, k: R) -> Self {
        Sym {
            xx: self.xx + o.xx * k,
            xy: self.xy + o.xy * k,
            xz: self.xz + o.xz * k,
            yy: self.yy + o.yy * k,
            yz: self.yz + o.yz * k,
            zz: self.zz + o.zz * k,
        }
    }
}

/// A gauge evaluation: the gauge, its gradient (1/m) and Hessian (1/m^2), fixed axes; for one
/// point or, in lanes, four.
#[derive(Clone, Copy, Debug)]
struct Ev<R> {
    g: R,
    grad: P3<R>,
    h: Sym<R>,
}

/// A placed shape as the iteration evaluates it, for one pair (`R = f64`) or four side by
/// side (`R = F4`, one pair a lane: the same operations in the same order, so a pair's
/// answer is the same bit for bit whichever way it went). The rotation is kept as the
/// body's axes and the constants of the gauge's derivatives are taken once: the evaluation
/// then multiplies where it would divide (a division costs some ten multiplications).
#[derive(Clone, Copy)]
struct Frame<R> {
    centre: P3<R>,
    /// The body's axes in fixed axes (the columns of its rotation).
    axes: [P3<R>; 3],
    n1: R,
    n2: R,
    /// Bounding radius (m).
    size: R,
    /// 1 / a, 1 / b, 1 / c (1/m).
    inv_axes: P3<R>,
    /// n1 / n2.
    p: R,
    /// 1 / n1.
    inv_n1: R,
    /// n1 (p - 1) n2, n1 (n2 - 1) and n1 (n1 - 1): the Hessian's factors.
    cross: R,
    plane: R,
    axial: R,
}

/// Component `i` of `v`.
#[inline(always)]
fn at<R: Copy>(v: &P3<R>, i: usize) -> R {
    match i {
        0 => v.x,
        1 => v.y,
        _ => v.z,
    }
}

/// The body axes of orientation `q` in fixed axes: its rotation matrix's columns.
#[inline(always)]
fn body_axes(q: &UnitQuaternion<f64>) -> [P3<f64>; 3] {
    let r = q.to_rotation_matrix().into_inner();
    let col = |k: usize| P3 { x: r[(0, k)], y: r[(1, k)], z: r[(2, k)] };
    [col(0), col(1), col(2)]
}

/// Four vectors side by side, a lane each.
#[inline(always)]
fn pack3<R: Four>(v: [V3; 4]) -> P3<R> {
    P3 {
        x: R::from_array([v[0].x, v[1].x, v[2].x, v[3].x]),
        y: R::from_array([v[0].y, v[1].y, v[2].y, v[3].y]),
        z: R::from_array([v[0].z, v[1].z, v[2].z, v[3].z]),
    }
}

/// `[e(0), e(1), e(2), e(3)]` for an expression `e` in lane `l`, written out: `[0, 1, 2,
/// 3].map(..)` leaves its closure a call of its own, compiled without the caller's AVX.
macro_rules! each_lane {
    (|$l:ident| $e:expr) => {
        [{ let $l = 0usize; $e }, { let $l = 1usize; $e }, { let $l = 2usize; $e }, { let $l = 3usize; $e }]
    };
}
pub(super) use each_lane;

/// Four values side by side from the same field of four structures `$f` (an array of
/// references), as one lane value, or, with `p3`, a 3-vector field's three.
macro_rules! four {
    ($f:ident, p3 $($field:tt)+) => {
        P3 { x: four!($f, $($field)+.x), y: four!($f, $($field)+.y), z: four!($f, $($field)+.z) }
    };
    ($f:ident, $($field:tt)+) => {
        R::from_array([$f[0].$($field)+, $f[1].$($field)+, $f[2].$($field)+, $f[3].$($field)+])
    };
}

impl<R: Four> Frame<R> {
    /// Four frames side by side, a lane each.
    #[inline(always)]
    fn pack(f: [&Frame<f64>; 4]) -> Self {
        Frame {
            centre: four!(f, p3 centre),
            axes: [four!(f, p3 axes[0]), four!(f, p3 axes[1]), four!(f, p3 axes[2])],
            n1: four!(f, n1),
            n2: four!(f, n2),
            size: four!(f, size),
            inv_axes: four!(f, p3 inv_axes),
            p: four!(f, p),
            inv_n1: four!(f, inv_n1),
            cross: four!(f, cross),
            plane: four!(f, plane),
            axial: four!(f, axial),
        }
    }
}

impl<R: Lane> Frame<R> {
    /// The gauge g = F^(1/n1), F = S^(n1/n2) + w^n1, S = u^n2 + v^n2 (u = |x|/a, v = |y|/b,
    /// w = |z|/c in the body frame), its gradient and, with `hessian`, its Hessian, fixed axes.
    /// Five powers in all: each lower power is the next one's factor. Zero, with no
    /// gradient, at the centre (every direction leaves it at the same rate) and where F is
    /// not a number.
    #[inline(always)]
    fn eval(&self, x: P3<R>, hessian: bool) -> Ev<R> {
        let (zero, one, two) = (R::splat(0.0), R::splat(1.0), R::splat(2.0));
        let d = x - self.centre;
        let [c0, c1, c2] = self.axes;
        let b = P3 { x: c0.dot(d), y: c1.dot(d), z: c2.dot(d) };
        let (ia, n1, n2) = (self.inv_axes, self.n1, self.n2);
        let (u, v, w) = ((b.x * ia.x).abs(), (b.y * ia.y).abs(), (b.z * ia.z).abs());
        // sign(x) / a, the sign bit's (+ at +0).
        let (su, sv, sw) = (ia.x.copysign(b.x), ia.y.copysign(b.y), ia.z.copysign(b.z));
        // u^(n2-2), u^(n2-1), u^n2 and the same for v; w^(n1-2), w^(n1-1), w^n1.
        let (u2, v2, w2) = (u.pow(n2 - two), v.pow(n2 - two), w.pow(n1 - two));
        let (u1, v1, w1) = (u2 * u, v2 * v, w2 * w);
        let s = u1 * u + v1 * v;
        // S^(p-2), S^(p-1), S^p; zero on the axis, where the terms they multiply vanish.
        let s2 = R::select(s.gt(zero), s.pow(self.p - two), zero);
        let (s1, s0) = (s2 * s, s2 * s * s);
        let f = s0 + w1 * w;
        let live = f.gt(zero);
        let g = f.pow(self.inv_n1);
        let inv_f = one / f;
        let df = P3 { x: n1 * s1 * u1 * su, y: n1 * s1 * v1 * sv, z: n1 * w1 * sw };
        // grad g = k grad F, k = g / (n1 F); grad F turned to fixed axes once for both.
        let k = g * self.inv_n1 * inv_f;
        let rdf = c0.scale(df.x) + c1.scale(df.y) + c2.scale(df.z);
        let grad = P3::select(live, rdf.scale(k), P3::splat(zero));
        let g = R::select(live, g, zero);
        if !hessian {
            return Ev { g, grad, h: Sym::zero() };
        }
        let cross = self.cross * s2;
        let hxx = cross * u1 * u1 * su * su + self.plane * s1 * u2 * (ia.x * ia.x);
        let hyy = cross * v1 * v1 * sv * sv + self.plane * s1 * v2 * (ia.y * ia.y);
        let hxy = cross * u1 * v1 * su * sv;
        let hzz = self.axial * w2 * (ia.z * ia.z);
        // H_g = k (H_F + (1/n1 - 1) grad F grad F^T / F), turned: k R H_F R^T from H_F's
        // four entries (R's columns c0, c1, c2: the body's axes), and the rank-one part from
        // the turned grad F. Symmetric: six entries.
        // A = k R H_F, column by column.
        let a0 = (c0.scale(hxx) + c1.scale(hxy)).scale(k);
        let a1 = (c0.scale(hxy) + c1.scale(hyy)).scale(k);
        let a2 = c2.scale(hzz * k);
        let e = k * (self.inv_n1 - one) * inv_f;
        // Entry (i, j) (a function, not a closure: a closure is compiled on its own, for the
        // baseline, and the lanes' instructions in it become calls).
        #[inline(always)]
        fn m<R: Lane>(a: [&P3<R>; 3], c: [&P3<R>; 3], rdf: &P3<R>, e: R, live: R::Mask, i: usize, j: usize) -> R {
            let v = at(a[0], i) * at(c[0], j) + at(a[1], i) * at(c[1], j) + at(a[2], i) * at(c[2], j)
                + e * at(rdf, i) * at(rdf, j);
            R::select(live, v, R::splat(0.0))
        }
        let (a, c) = ([&a0, &a1, &a2], [&c0, &c1, &c2]);
        Ev {
            g,
            grad,
            h: Sym {
                xx: m(a, c, &rdf, e, live, 0, 0),
                xy: m(a, c, &rdf, e, live, 0, 1),
                xz: m(a, c, &rdf, e, live, 0, 2),
                yy: m(a, c, &rdf, e, live, 1, 1),
                yz: m(a, c, &rdf, e, live, 1, 2),
                zz: m(a, c, &rdf, e, live, 2, 2),
            },
        }
    }
}

impl Frame<f64> {
    /// Where the line x0 + t u meets the surface: Newton on g(x0 + t u) = 1, which is
    /// convex in t and nearly linear near the surface. `at_x0` is the gauge, its gradient and
    /// its Hessian at x0, which the midway iteration has: the first step is then the root of
    /// the quadratic they make, with no evaluation, and Newton's quadratic convergence, with
    /// the curvature they give, says when the last step leaves the distance right.
    fn surface_along(&self, x0: V3, u: V3, at_x0: Option<Ev<f64>>) -> Option<f64> {
        let mut t = 0.0;
        // Newton's error after a step s is about c s^2 / (2 g'), c = g'' along the line: c is
        // taken from x0 (the line is micrometres long against the grain's curvature), ten
        // times over.
        let mut shrink = f64::INFINITY;
        if let Some(at) = at_x0 {
            let (rises, root, c_over_slope) = quadratic_root(&at, u.into());
            if !rises {
                return None;
            }
            t = root;
            shrink = 5.0 * c_over_slope.abs();
        }
        for _ in 0..60 {
            let e = self.eval((x0 + u * t).into(), false);
            let slope = e.grad.dot(u.into());
            if slope.is_nan() || slope <= 0.0 {
                return None;
            }
            let step = (e.g - 1.0) / slope;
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

/// Where the line x0 + t u meets the surface g = 1 by the quadratic that the gauge, its
/// gradient and Hessian at x0 (`e`) make along the line: whether the gauge rises along u
/// (else there is no root to take), the root nearest 0 (in the form that keeps its digits),
/// or the linear step where the quadratic has none, and the curvature over the slope along
/// the line (1/m).
#[inline(always)]
fn quadratic_root<R: Lane>(e: &Ev<R>, u: P3<R>) -> (R::Mask, R, R) {
    let (zero, one, two) = (R::splat(0.0), R::splat(1.0), R::splat(2.0));
    let (slope, c) = (e.grad.dot(u), u.dot(e.h.mul(u)));
    let rises = slope.gt(zero);
    let gm1 = e.g - one;
    let disc = slope * slope - two * c * gm1;
    let real = disc.gt(zero);
    // Both forms in every lane: a lane with no real root discards the root of its negative
    // discriminant.
    let quadratic = -(two * gm1) / (slope + disc.max(zero).sqrt());
    let t = R::select(real, quadratic, -gm1 / slope);
    (rises, t, c / slope)
}

/// The solution of j x = b by Gaussian elimination with partial pivoting, written out for
/// the 4x4 Newton matrix of the midway conditions (nalgebra's general LU and its solve took
/// 5 % of a superquadric step), for one system or four in lanes: the pivot search is a
/// compare and swap down the column, by selects. The mask is false where a pivot is zero or
/// not finite (a singular matrix), as the general LU's solve refuses it.
#[inline(always)]
fn solve4<R: Lane>(j: &[[R; 4]; 4], b: &[R; 4]) -> (R::Mask, [R; 4]) {
    let (zero, one) = (R::splat(0.0), R::splat(1.0));
    let mut a = [[zero; 5]; 4];
    for (r, row) in a.iter_mut().enumerate() {
        row[..4].copy_from_slice(&j[r]);
        row[4] = b[r];
    }
    // The pivots' reciprocals, kept for the back substitution: four divisions, not eight,
    // on a chain where each waits on the last.
    let mut inv = [zero; 4];
    let mut ok = one.gt(zero);
    for k in 0..4 {
        for r in k + 1..4 {
            let swap = a[r][k].abs().gt(a[k][k].abs());
            for c in k..5 {
                let (top, low) = (a[k][c], a[r][c]);
                a[k][c] = R::select(swap, low, top);
                a[r][c] = R::select(swap, top, low);
            }
        }
        let size = a[k][k].abs();
        ok = R::and(ok, R::and(size.gt(zero), size.lt(R::splat(f64::INFINITY))));
        inv[k] = one / a[k][k];
        for r in k + 1..4 {
            let f = a[r][k] * inv[k];
            for c in k + 1..5 {
                a[r][c] = a[r][c] - f * a[k][c];
            }
        }
    }
    let mut x = [zero; 4];
    for k in (0..4).rev() {
        let mut s = a[k][4];
        for c in k + 1..4 {
            s = s - a[k][c] * x[c];
        }
        x[k] = s * inv[k];
    }
    (ok, x)
}

/// The midway conditions at (x, mu): grad g_A + mu^2 grad g_B (1/m) and g_A - g_B, their size
/// made dimensionless by the gradient's (so that the tolerance is relative), and the two
/// evaluations.
#[derive(Clone, Copy)]
struct Residual<R> {
    r: [R; 4],
    norm: R,
    ea: Ev<R>,
    eb: Ev<R>,
}

#[inline(always)]
fn residual<R: Lane>(fa: &Frame<R>, fb: &Frame<R>, x: P3<R>, mu: R, hessian: bool) -> Residual<R> {
    let (ea, eb) = (fa.eval(x, hessian), fb.eval(x, hessian));
    let r1 = ea.grad + eb.grad.scale(mu * mu);
    let r2 = ea.g - eb.g;
    let len = ea.grad.norm_squared().sqrt().max(R::splat(f64::MIN_POSITIVE));
    let rel = r1.scale(R::splat(1.0) / len);
    let norm = (rel.norm_squared() + r2 * r2).sqrt();
    Residual { r: [r1.x, r1.y, r1.z, r2], norm, ea, eb }
}

/// The Newton matrix of the midway conditions at (x, mu).
#[inline(always)]
fn jacobian<R: Lane>(ea: &Ev<R>, eb: &Ev<R>, mu: R) -> [[R; 4]; 4] {
    let h = ea.h.add_scaled(&eb.h, mu * mu);
    let c = eb.grad.scale(R::splat(2.0) * mu);
    let last = ea.grad - eb.grad;
    [
        [h.xx, h.xy, h.xz, c.x],
        [h.xy, h.yy, h.yz, c.y],
        [h.xz, h.yz, h.zz, c.z],
        [last.x, last.y, last.z, R::splat(0.0)],
    ]
}

/// The solver's contact at the midway point found, per lane ([`Precision::Solver`]'s end):
/// the common scale as the KKT weights' mean, and the two surface points from the quadratic
/// each gauge makes along the normal line.
#[derive(Clone, Copy)]
struct Found<R: Lane> {
    overlap: R,
    normal: P3<R>,
    points: [P3<R>; 2],
    midway: P3<R>,
    mu: R,
    level: R,
    reach: R,
    /// Both surfaces found on the normal line, or, with either missed, the pair apart
    /// (lambda > 1): then the normal line may well miss a shape, and that is no failure.
    found: R::Mask,
}

#[inline(always)]
fn solver_end<R: Lane>(fa: &Frame<R>, fb: &Frame<R>, x: P3<R>, mu: R, ea: &Ev<R>, eb: &Ev<R>) -> Found<R> {
    let one = R::splat(1.0);
    let len = ea.grad.norm_squared().sqrt().max(R::splat(f64::MIN_POSITIVE));
    let u = ea.grad.scale(one / len);
    let mu2 = mu * mu;
    // The Lagrangian's value: first-order errors in x cancel in it (grad g_A + mu^2 grad g_B
    // = 0), where the plain mean of the two gauges would keep them.
    let level = (ea.g + mu2 * eb.g) / (one + mu2);
    // A's surface along +u (towards B), B's along -u (towards A).
    let (a_rises, ta, _) = quadratic_root(ea, u);
    let (b_rises, tb, _) = quadratic_root(eb, -u);
    let both = R::and(a_rises, b_rises);
    // No crossing found: the scale law gives the gap or overlap to first order.
    let ta = R::select(both, ta, (one - level) * fa.size);
    let tb = R::select(both, tb, (one - level) * fb.size);
    let points = [x + u.scale(ta), x - u.scale(tb)];
    Found {
        overlap: ta + tb,
        normal: -u,
        points,
        midway: x,
        mu,
        level,
        reach: (one + mu2) / len,
        found: R::not(R::and(R::not(both), R::not(level.gt(one)))),
    }
}

/// One Newton step from the start (x, mu), taken unchecked where the start's residual is
/// under [`LINEAR_STEP`] (see there), and the contact it gives: per lane, whether the step
/// could be taken (the residual small, the matrix regular, the step finite and within the
/// trust region of [`pair_contact_with`]), the contact, and the residual at the start, from
/// which a lane that could not goes on by checked steps.
#[inline(always)]
fn linear_step<R: Lane>(fa: &Frame<R>, fb: &Frame<R>, x: P3<R>, mu: R) -> (R::Mask, Found<R>, Residual<R>, Next<R>) {
    let res = residual(fa, fb, x, mu, true);
    let (ea, eb) = (&res.ea, &res.eb);
    let (solved, s) = solve4(&jacobian(ea, eb, mu), &[-res.r[0], -res.r[1], -res.r[2], -res.r[3]]);
    let dx = P3 { x: s[0], y: s[1], z: s[2] };
    let mun = mu + s[3];
    let inf = R::splat(f64::INFINITY);
    let mut finite = solved;
    for v in s {
        finite = R::and(finite, v.abs().lt(inf));
    }
    let reach = R::splat(0.25) * (fa.size + fb.size);
    let short = R::not(dx.norm_squared().sqrt().gt(reach));
    let kept = R::and(mun.gt(R::splat(0.25) * mu), mun.lt(R::splat(4.0) * mu));
    let small = R::not(res.norm.gt(R::splat(LINEAR_STEP)));
    let usable = R::and(R::and(finite, short), kept);
    let ok = R::and(usable, small);
    // The gauge to second order (its Hessian is at hand), so that lambda, the KKT weights'
    // mean, keeps its digits; the gradient to first. (No closures in the lanes' code: see
    // `Frame::eval`.)
    #[inline(always)]
    fn moved<R: Lane>(e: &Ev<R>, dx: P3<R>) -> Ev<R> {
        let hdx = e.h.mul(dx);
        Ev { g: e.g + dx.dot(e.grad + hdx.scale(R::splat(0.5))), grad: e.grad + hdx, h: e.h }
    }
    let found = solver_end(fa, fb, x + dx, mun, &moved(ea, dx), &moved(eb, dx));
    (ok, found, res, Next { usable, x: x + dx, mu: mun })
}

/// Where a Newton step from a start led ([`linear_step`]): the point and multiplier, and per
/// lane whether the step was regular, finite and within the trust region, so that the
/// solver may start again from it (a start of any residual is checked where it is taken).
#[derive(Clone, Copy)]
struct Next<R: Lane> {
    usable: R::Mask,
    x: P3<R>,
    mu: R,
}

impl Found<f64> {
    fn contact(&self, iterations: u32, residual: f64, converged: bool) -> PairContact {
        let points = [self.points[0].into(), self.points[1].into()];
        PairContact {
            overlap: self.overlap,
            normal: self.normal.into(),
            point: (points[0] + points[1]) * 0.5,
            points,
            midway: self.midway.into(),
            mu: self.mu,
            level: self.level,
            reach: self.reach,
            iterations,
            residual,
            restarts: 0,
            converged: converged && self.found,
        }
    }
}

impl<R: Four> Found<R> {
    /// Lane `k` as one pair's.
    #[inline(always)]
    fn lane(&self, k: usize) -> Found<f64> {
        let l = |v: R| v.to_array()[k];
        let p = |v: &P3<R>| P3 { x: l(v.x), y: l(v.y), z: l(v.z) };
        Found {
            overlap: l(self.overlap),
            normal: p(&self.normal),
            points: [p(&self.points[0]), p(&self.points[1])],
            midway: p(&self.midway),
            mu: l(self.mu),
            level: l(self.level),
            reach: l(self.reach),
            found: R::mask_lane(self.found, k),
        }
    }
}

/// One pair for [`solver_contacts`]: the two shapes and where the iteration starts (None:
/// the cold start).
#[derive(Clone, Copy)]
pub struct SolverPair<'a> {
    /// The grain the normal points to (A).
    pub a: Placed<'a>,
    /// Its partner (B).
    pub b: Placed<'a>,
    /// The last step's midway point (m) and multiplier, moved on.
    pub start: Option<(V3, f64)>,
}

super::cpu::lanes_for_v3! {
/// The solver's contacts ([`Precision::Solver`]) of `pairs`, in `out` (cleared first), in
/// order: each as [`pair_contact_or_restart`] gives it, bit for bit, but the pairs that start
/// from a last step's point taken four at a time in vector lanes for their first evaluation
/// and unchecked step (almost all of them, on a spun charge): the five powers of each
/// gauge, two thirds of an evaluation, then run four at once. A lane whose start is too far
/// for the unchecked step takes a second round in lanes from where its step led, checked
/// there as any start is (on the bench's slice 3 % of the solves, of which this takes six
/// in seven); a lane that cannot goes the scalar way from its start again. Compiled for
/// x86-64-v3 (four lanes an instruction) where the CPU has it, as the hot stages are
/// (`crate::dem::kernels`).
    pub fn solver_contacts(pairs: &[SolverPair], out: &mut Vec<PairContact>) = solver_contacts_here
}

#[inline(always)]
fn solver_contacts_here<R: Four>(pairs: &[SolverPair], out: &mut Vec<PairContact>) {
    out.clear();
    out.resize(pairs.len(), PairContact::UNSOLVED);
    // The warm pairs' places, four at a time; the cold ones go the scalar way at once.
    let mut group = [0usize; 4];
    let mut held = 0;
    // The pairs whose start was too far for the unchecked step, from where their step
    // led: taken again four at a time once the first round is done.
    let mut again: Vec<(usize, V3, f64)> = Vec::new();
    for (k, p) in pairs.iter().enumerate() {
        if p.start.is_none() {
            out[k] = pair_contact_or_restart(&p.a, &p.b, None, Precision::Solver);
            continue;
        }
        group[held] = k;
        held += 1;
        if held == 4 {
            solve_group::<R>(pairs, &group[..held], None, out, Some(&mut again));
            held = 0;
        }
    }
    if held > 0 {
        solve_group::<R>(pairs, &group[..held], None, out, Some(&mut again));
    }
    for chunk in again.chunks(4) {
        let group = each_lane!(|l| chunk[l.min(chunk.len() - 1)].0);
        let from = each_lane!(|l| { let c = chunk[l.min(chunk.len() - 1)]; (c.1, c.2) });
        solve_group::<R>(pairs, &group[..chunk.len()], Some(from), out, None);
    }
}

/// The pairs at `group` (one to four, warm) in lanes, from their starts or, on the second
/// round, from where their first step led (`from`); each that cannot take the unchecked
/// step from its start, into `again` with where its step led, or, where that step could
/// not be taken or there is no `again` (the second round), the scalar way, which takes the
/// same two rounds (bit for bit) and then checked steps. A lone pair of the first round
/// goes the scalar way at once.
#[inline(always)]
fn solve_group<R: Four>(
    pairs: &[SolverPair],
    group: &[usize],
    from: Option<[(V3, f64); 4]>,
    out: &mut [PairContact],
    mut again: Option<&mut Vec<(usize, V3, f64)>>,
) {
    let scalar = |k: usize| {
        let p = &pairs[k];
        pair_contact_or_restart(&p.a, &p.b, p.start, Precision::Solver)
    };
    if group.len() == 1 && from.is_none() {
        out[group[0]] = scalar(group[0]);
        return;
    }
    // Short groups repeat their first pair in the spare lanes.
    let pick = |l: usize| &pairs[group[l.min(group.len() - 1)]];
    let fa = each_lane!(|l| pick(l).a.frame());
    let fb = each_lane!(|l| pick(l).b.frame());
    let fa4: Frame<R> = Frame::pack([&fa[0], &fa[1], &fa[2], &fa[3]]);
    let fb4: Frame<R> = Frame::pack([&fb[0], &fb[1], &fb[2], &fb[3]]);
    let start = from.unwrap_or_else(|| each_lane!(|l| pick(l).start.unwrap_or((V3::zeros(), 1.0))));
    let x = pack3(each_lane!(|l| start[l].0));
    let mu = R::from_array([start[0].1, start[1].1, start[2].1, start[3].1]);
    let (ok, found, res, next) = linear_step(&fa4, &fb4, x, mu);
    let norm = res.norm.to_array();
    let (nx, ny, nz, nmu) = (next.x.x.to_array(), next.x.y.to_array(), next.x.z.to_array(), next.mu.to_array());
    let round = if from.is_some() { 2 } else { 1 };
    for (l, &k) in group.iter().enumerate() {
        if R::mask_lane(ok, l) {
            out[k] = found.lane(l).contact(round, norm[l], true);
        } else if let Some(again) = again.as_mut().filter(|_| R::mask_lane(next.usable, l)) {
            again.push((k, V3::new(nx[l], ny[l], nz[l]), nmu[l]));
        } else {
            out[k] = scalar(k);
        }
    }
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
#[inline]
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
    let g: V3 = a.frame().eval(x.into(), false).grad.into();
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
    gap_along::<f64>(&Reach::of(a), &Reach::of(b), u.into())
}

/// What a shape's extent along a direction needs: its centre (m), body axes (the rotation's
/// columns), half-axes (m) and the support function's exponents m = n / (n - 1); for one
/// shape or one a lane.
#[derive(Clone, Copy)]
struct Reach<R> {
    centre: P3<R>,
    axes: [P3<R>; 3],
    half_axes: P3<R>,
    n1: R,
    n2: R,
}

impl Reach<f64> {
    #[inline(always)]
    fn of(p: &Placed) -> Self {
        let [n1, n2] = p.shape.blockiness;
        Reach { centre: p.centre.into(), axes: body_axes(&p.q), half_axes: p.shape.half_axes.into(), n1, n2 }
    }
}

impl<R: Four> Reach<R> {
    /// Four shapes side by side.
    #[inline(always)]
    fn pack(f: [&Reach<f64>; 4]) -> Self {
        Reach {
            centre: four!(f, p3 centre),
            axes: [four!(f, p3 axes[0]), four!(f, p3 axes[1]), four!(f, p3 axes[2])],
            half_axes: four!(f, p3 half_axes),
            n1: four!(f, n1),
            n2: four!(f, n2),
        }
    }
}

impl<R: Lane> Reach<R> {
    /// The support function h(d) = max over the shape of d . x about its centre (m), for a
    /// fixed-frame direction `d`: in the body frame (p, q, r) = |a d| componentwise,
    /// h = ((p^m2 + q^m2)^(m1/m2) + r^m1)^(1/m1), m = n / (n - 1); five powers
    /// ([`crate::dem::superquadric::Superquadric::support_value`] by libm's).
    #[inline(always)]
    fn support(&self, d: P3<R>) -> R {
        let one = R::splat(1.0);
        let [c0, c1, c2] = self.axes;
        let a = self.half_axes;
        let (p, q, r) = ((a.x * c0.dot(d)).abs(), (a.y * c1.dot(d)).abs(), (a.z * c2.dot(d)).abs());
        let (m1, m2) = (self.n1 / (self.n1 - one), self.n2 / (self.n2 - one));
        let sum2 = p.pow(m2) + q.pow(m2);
        (sum2.pow(m1 / m2) + r.pow(m1)).pow(one / m1)
    }
}

/// [`direction_gap`] on lanes: A's and B's extents along u, u from A towards B.
#[inline(always)]
fn gap_along<R: Lane>(a: &Reach<R>, b: &Reach<R>, u: P3<R>) -> R {
    let gap = u.dot(b.centre - a.centre) - a.support(u) - b.support(-u);
    R::select(gap.gt(R::splat(0.0)), gap * R::splat(1.0 - 1e-12), gap)
}

super::cpu::lanes_for_v3! {
/// [`direction_gap`] for each (A, B, u) of `tests`, in `gaps` (cleared first), the same bit
/// for bit, four at a time in vector lanes (the support functions' ten powers a test run
/// four at once), in AVX registers where the CPU has them.
    pub fn direction_gaps(tests: &[(Placed, Placed, V3)], gaps: &mut Vec<f64>) = direction_gaps_here
}

#[inline(always)]
fn direction_gaps_here<R: Four>(tests: &[(Placed, Placed, V3)], gaps: &mut Vec<f64>) {
    gaps.clear();
    for group in tests.chunks(4) {
        if group.len() == 1 {
            let (a, b, u) = &group[0];
            gaps.push(direction_gap(a, b, *u));
            continue;
        }
        // Short groups repeat their first test in the spare lanes.
        let pick = |l: usize| &group[l.min(group.len() - 1)];
        let ra = each_lane!(|l| Reach::of(&pick(l).0));
        let rb = each_lane!(|l| Reach::of(&pick(l).1));
        let u = pack3(each_lane!(|l| pick(l).2));
        let (ra, rb): (Reach<R>, Reach<R>) = (Reach::pack([&ra[0], &ra[1], &ra[2], &ra[3]]), Reach::pack([&rb[0], &rb[1], &rb[2], &rb[3]]));
        let g = gap_along(&ra, &rb, u).to_array();
        gaps.extend_from_slice(&g[..group.len()]);
    }
}

/// A lower bound on the distance between A and B (m) from their common scale `level` at
/// the midway point, when it exceeds 1: scaled by lambda about their centres they touch, and
/// a grain scaled by lambda holds the ball of radius (lambda - 1) rho about each of its
/// points, rho the smallest half-axis (the largest ball about the centre inside a
/// superquadric of exponents >= 2). So the grains are at least (lambda - 1)(rho_A + rho_B)
/// apart. Zero or below at lambda <= 1.
#[inline]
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

impl PairContact {
    /// A place holder, overwritten before it is read.
    const UNSOLVED: PairContact = PairContact {
        overlap: f64::NAN,
        normal: V3::new(0.0, 0.0, 0.0),
        point: V3::new(0.0, 0.0, 0.0),
        points: [V3::new(0.0, 0.0, 0.0); 2],
        midway: V3::new(0.0, 0.0, 0.0),
        mu: f64::NAN,
        level: f64::NAN,
        reach: f64::NAN,
        iterations: 0,
        residual: f64::NAN,
        restarts: 0,
        converged: false,
    };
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

super::cpu::compile_for_v3! {
/// The midway contact from `start` (or from [`cold_start`] when None); should that not
/// converge, started again from the cold start and then from two more points of the line of
/// centres (where the bounding radii divide it, and its middle). The first that converges
/// is returned, else the one with the smallest residual, marked; `restarts` counts the
/// starts after the first. Of 4000 turned blocky pairs in reach of each other one in about
/// a thousand needs a second start (tests/superquadric.rs). Compiled for x86-64-v3 where the
/// CPU has it (the pairs the solver's lanes refuse come here, some 3 % of a spun charge's).
    pub fn pair_contact_or_restart = pair_contact_or_restart_body(a: &Placed, b: &Placed, start: Option<(V3, f64)>, precision: Precision) -> PairContact
}

/// [`pair_contact_or_restart`]'s body.
#[inline(always)]
fn pair_contact_or_restart_body(
    a: &Placed,
    b: &Placed,
    start: Option<(V3, f64)>,
    precision: Precision,
) -> PairContact {
    let first = start.unwrap_or_else(|| cold_start(a, b));
    let mut best = pair_contact_with_body(a, b, first.0, first.1, precision);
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
        let c = pair_contact_with_body(a, b, x, mu, precision);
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
#[inline(always)]
pub fn cold_start(a: &Placed, b: &Placed) -> (V3, f64) {
    let d = b.centre - a.centre;
    let (fa, fb) = (a.frame(), b.frame());
    let (ga, gb) = (fa.eval(b.centre.into(), false).g, fb.eval(a.centre.into(), false).g);
    if !(ga > 0.0 && gb > 0.0) {
        let (ra, rb) = (fa.size, fb.size);
        return (a.centre + d * (ra / (ra + rb)), 1.0);
    }
    let (sa, sb) = (1.0 / ga, 1.0 / gb);
    let x = a.centre + d * (sa / (sa + sb));
    let len = |e: Ev<f64>| e.grad.norm_squared().sqrt();
    let (na, nb) = (len(fa.eval(x.into(), false)), len(fb.eval(x.into(), false)));
    let mu = if na > 0.0 && nb > 0.0 { (na / nb).sqrt() } else { 1.0 };
    (x, mu)
}

/// As [`pair_contact`], starting from `x` (m) and `mu`: the last step's midway point, which
/// moves little in one step, so the iteration takes a step or two.
pub fn pair_contact_from(a: &Placed, b: &Placed, x: V3, mu: f64) -> PairContact {
    pair_contact_with(a, b, x, mu, Precision::Exact)
}

super::cpu::compile_for_v3! {
/// As [`pair_contact_from`], solved to `precision`.
    pub fn pair_contact_with = pair_contact_with_body(a: &Placed, b: &Placed, x: V3, mu: f64, precision: Precision) -> PairContact
}

/// [`pair_contact_with`]'s body, inlined whole into [`pair_contact_or_restart`]'s builds.
#[inline(always)]
fn pair_contact_with_body(a: &Placed, b: &Placed, x: V3, mu: f64, precision: Precision) -> PairContact {
    let (fa, fb) = (a.frame(), b.frame());
    let (ra, rb) = (fa.size, fb.size);
    let mut at = None;
    if precision == Precision::Solver {
        // One Newton step with no evaluation after it (see LINEAR_STEP), as
        // [`solver_contacts`] takes it in lanes.
        let (ok, found, res, next) = linear_step(&fa, &fb, x.into(), mu);
        if ok {
            return found.contact(1, res.norm, true);
        }
        // A start too far for the unchecked step (3 % of the bench's solves): the Newton
        // step from it as a start of its own, which the residual there checks (so that one
        // in seven of those goes on as before); the checked iteration from the start should
        // that be too far as well.
        if next.usable {
            let (ok, found, res, _) = linear_step(&fa, &fb, next.x, next.mu);
            if ok {
                return found.contact(2, res.norm, true);
            }
        }
        at = Some(res);
    }
    let (mut x, mut mu) = (x, mu);
    let res = at.unwrap_or_else(|| residual(&fa, &fb, x.into(), mu, true));
    let (mut r, mut norm, mut ea, mut eb) = (res.r, res.norm, res.ea, res.eb);
    let mut iterations = 0;
    let tol = precision.tol();
    while norm > tol && iterations < MAX_ITER {
        iterations += 1;
        let j = jacobian(&ea, &eb, mu);
        let minus_r = r.map(|v| -v);
        let (regular, step) = solve4(&j, &minus_r);
        let step = if regular {
            Some(Vector4::from(step))
        } else {
            // Near singular (flat faces meeting): the least-squares step.
            let j = Matrix4::from_fn(|r, c| j[r][c]);
            let jt = j.transpose();
            let damp = 1e-12 * (jt * j).trace().max(f64::MIN_POSITIVE);
            (jt * j + Matrix4::identity() * damp).lu().solve(&(jt * Vector4::from(minus_r)))
        };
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
            let trial = residual(&fa, &fb, xn.into(), mun, true);
            if trial.norm.is_finite() && trial.norm < norm {
                (x, mu) = (xn, mun);
                (r, norm, ea, eb) = (trial.r, trial.norm, trial.ea, trial.eb);
                moved = true;
                break;
            }
            t *= 0.5;
        }
        if !moved {
            break;
        }
    }
    let converged = norm <= tol;
    if precision == Precision::Solver {
        return solver_end(&fa, &fb, x.into(), mu, &ea, &eb).contact(iterations, norm, converged);
    }
    let grad: V3 = ea.grad.into();
    let u = grad / grad.norm().max(f64::MIN_POSITIVE);
    let level = (ea.g + mu * mu * eb.g) / (1.0 + mu * mu);
    // A's surface along +u (towards B), B's along -u (towards A), by Newton along the line.
    let (along_a, along_b) = (fa.surface_along(x, u, Some(ea)), fb.surface_along(x, -u, Some(eb)));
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
        reach: (1.0 + mu * mu) / grad.norm().max(f64::MIN_POSITIVE),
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
            let rows = [0, 1, 2, 3].map(|r| [0, 1, 2, 3].map(|c| j[(r, c)]));
            let (regular, x) = solve4(&rows, &[b[0], b[1], b[2], b[3]]);
            assert!(regular, "matrix {k}");
            let (x, y) = (Vector4::from(x), j.lu().solve(&b).unwrap());
            let scale = 1.0 + y.norm();
            assert!((x - y).norm() < 1e-9 * scale * j.norm() * j.try_inverse().unwrap().norm(), "matrix {k}");
            assert!((j * x - b).norm() < 1e-12 * (1.0 + j.norm() * x.norm()), "matrix {k}: residual");
        }
        // The second row twice the first: every elimination leaves an exact zero pivot.
        let singular = Matrix4::new(1.0, 2.0, 3.0, 4.0, 2.0, 4.0, 6.0, 8.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        let rows = [0, 1, 2, 3].map(|r| [0, 1, 2, 3].map(|c| singular[(r, c)]));
        assert!(!solve4(&rows, &[1.0; 4]).0);
    }
}
