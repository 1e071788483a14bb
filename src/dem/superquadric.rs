//! Superquadric grain shapes. In the grain's body frame the surface is f(x) = 0 with
//!   f(x) = (|x / a|^n2 + |y / b|^n2)^(n1 / n2) + |z / c|^n1 - 1,
//! half-axes a, b, c (m) and blockiness exponents n1 (along z) and n2 (in the x-y plane), both
//! >= 2: n1 = n2 = 2 is an ellipsoid, large exponents approach a box. Volume and inertia tensor
//! in closed form with Beta functions (Jaklic, Leonardis and Solina 2000), with
//! eps1 = 2 / n1, eps2 = 2 / n2. SI units.

use crate::V3;
use nalgebra::UnitQuaternion;

/// x^y for x >= 0 as exp2(y log2 x), the way the narrow phase and the support points take
/// their powers: a quarter quicker than libm's `pow`, which keeps extra digits in its
/// logarithm that these powers do not need (10.0-10.4 against 14.0 ns a call over a loop of
/// independent powers, glibc 2.36 on the project's machine, `cargo run --release --example
/// powers_bench`). Its error grows with |y log2 x|: against `pow`,
/// at most 8.6e-15 relative for bases in [0.5, 1.5] (those that place a surface) and 9.8e-14
/// in [1e-3, 1], with exponents in [-2, 98] (2e6 random samples); such a small base's power
/// is summed with terms near 1 that it cannot move. x = 0 gives 0, or 1 for y = 0, as `pow`
/// does (where 0 times log2 0 would be NaN).
#[inline]
pub fn power(x: f64, y: f64) -> f64 {
    if x > 0.0 {
        (y * x.log2()).exp2()
    } else if y == 0.0 {
        1.0
    } else {
        0.0
    }
}

/// A superquadric in its body frame (principal axes along x, y, z).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Superquadric {
    /// Half-axes along x, y, z (m).
    pub half_axes: V3,
    /// Blockiness along z (n1) and in the x-y plane (n2), each >= 2.
    pub blockiness: [f64; 2],
    /// Radius of the smallest sphere about the centre that holds the shape (m).
    bound: f64,
}

impl Superquadric {
    /// A shape from half-axes (m) and exponents; None unless the half-axes are finite and > 0
    /// and the exponents finite and in [2, 100] (beyond 100 the powers lose the surface to
    /// rounding).
    pub fn new(half_axes: V3, n1: f64, n2: f64) -> Option<Self> {
        if !Self::new_ranges_hold(half_axes, n1, n2) {
            return None;
        }
        let mut s = Superquadric {
            half_axes,
            blockiness: [n1, n2],
            bound: 0.0,
        };
        s.bound = s.farthest_from_centre();
        Some(s)
    }

    /// The surface point's greatest distance from the centre (m), searched on the surface's
    /// parametric form (x = a cos^e1(eta) cos^e2(w), y = b cos^e1(eta) sin^e2(w),
    /// z = c sin^e1(eta), e = 2 / n) on a coarse grid and then a fine one about its best,
    /// with a margin of 1e-3 for what lies between the fine points, and never beyond the
    /// box's corner. The grid's error is second order in its spacing, far inside the margin.
    fn farthest_from_centre(&self) -> f64 {
        let (a, [n1, n2]) = (self.half_axes, self.blockiness);
        let (e1, e2) = (2.0 / n1, 2.0 / n2);
        let dist2 = |eta: f64, w: f64| {
            let (ce, se) = (eta.cos().max(0.0), eta.sin().max(0.0));
            let (cw, sw) = (w.cos().max(0.0), w.sin().max(0.0));
            let r = ce.powf(e1);
            let (x, y, z) = (a.x * r * cw.powf(e2), a.y * r * sw.powf(e2), a.z * se.powf(e1));
            x * x + y * y + z * z
        };
        let half_pi = std::f64::consts::FRAC_PI_2;
        let k = 16;
        let search = |e0: f64, e_span: f64, w0: f64, w_span: f64| {
            let mut best = (0.0, e0, w0);
            for p in 0..=k {
                for q in 0..=k {
                    let eta = (e0 + e_span * p as f64 / k as f64).clamp(0.0, half_pi);
                    let w = (w0 + w_span * q as f64 / k as f64).clamp(0.0, half_pi);
                    let d = dist2(eta, w);
                    if d > best.0 {
                        best = (d, eta, w);
                    }
                }
            }
            best
        };
        let h = half_pi / k as f64;
        let (_, eta, w) = search(0.0, half_pi, 0.0, half_pi);
        let (d2, _, _) = search(eta - h, 2.0 * h, w - h, 2.0 * h);
        (d2.sqrt() * (1.0 + 1e-3)).min(a.norm())
    }

    /// Whether a shape read back (a state file, a snapshot) is one [`Superquadric::new`]
    /// could have made: half-axes and exponents in its ranges, and a bounding radius between
    /// the largest half-axis and the box's corner, where the farthest point lies. Cheap: the
    /// bound's own search (some 600 points of the surface) is not redone for each grain of a
    /// state.
    pub fn is_sound(&self) -> bool {
        let [n1, n2] = self.blockiness;
        let a = self.half_axes;
        Self::new_ranges_hold(a, n1, n2) && self.bound.is_finite() && self.bound >= a.max() && self.bound <= a.norm()
    }

    fn new_ranges_hold(half_axes: V3, n1: f64, n2: f64) -> bool {
        let ok_axes = half_axes.iter().all(|h| h.is_finite() && *h > 0.0);
        let ok_n = [n1, n2].iter().all(|n| n.is_finite() && (2.0..=100.0).contains(n));
        ok_axes && ok_n
    }

    /// The sphere of radius `r` (m) as a superquadric.
    pub fn sphere(r: f64) -> Option<Self> {
        Self::new(V3::new(r, r, r), 2.0, 2.0)
    }

    /// Inside-outside function f (negative inside, 0 on the surface) at body-frame point `x` (m).
    pub fn inside_outside(&self, x: V3) -> f64 {
        let (a, [n1, n2]) = (self.half_axes, self.blockiness);
        let xy = (x.x / a.x).abs().powf(n2) + (x.y / a.y).abs().powf(n2);
        xy.powf(n1 / n2) + (x.z / a.z).abs().powf(n1) - 1.0
    }

    /// Gradient of f at `x` (1/m): the outward normal's direction on the surface.
    pub fn gradient(&self, x: V3) -> V3 {
        let (a, [n1, n2]) = (self.half_axes, self.blockiness);
        let (u, v, w) = ((x.x / a.x).abs(), (x.y / a.y).abs(), (x.z / a.z).abs());
        let xy = u.powf(n2) + v.powf(n2);
        // d/du of (u^n2 + v^n2)^(n1/n2) = n1 (..)^(n1/n2 - 1) u^(n2 - 1); zero at the axis.
        let outer = if xy > 0.0 { n1 * xy.powf(n1 / n2 - 1.0) } else { 0.0 };
        V3::new(
            outer * u.powf(n2 - 1.0) * x.x.signum() / a.x,
            outer * v.powf(n2 - 1.0) * x.y.signum() / a.y,
            n1 * w.powf(n1 - 1.0) * x.z.signum() / a.z,
        )
    }

    /// Radius of a sphere about the centre that holds the shape (m): the largest half-axis for
    /// an ellipsoid, towards the box corner's distance as the exponents grow.
    pub fn bounding_radius(&self) -> f64 {
        self.bound
    }

    /// The surface point farthest along body-frame direction `d` (any length > 0): the support
    /// point, argmax of d . x over the shape (m). Closed form, nested: in the x-y plane the
    /// n2-superellipse of "radius" rho is met at u_k ~ p_k^(1 / (n2 - 1)) with p = (a d_x, b d_y),
    /// and rho against z by the same rule with n1 (Lagrange on each level).
    pub fn support(&self, d: V3) -> V3 {
        let (a, [n1, n2]) = (self.half_axes, self.blockiness);
        let (p, q, r) = ((a.x * d.x).abs(), (a.y * d.y).abs(), (a.z * d.z).abs());
        // max of p u + q v on u^n + v^n = rho^n is rho (p^m + q^m)^(1/m), m = n / (n - 1).
        // Six powers: with e = 1 / (n - 1), p^m = p p^e, and (p^m + q^m)^(1/m) = S S^(-1/n),
        // the same S^(-1/n) that scales the point.
        let (e1, e2) = (1.0 / (n1 - 1.0), 1.0 / (n2 - 1.0));
        let (pe, qe) = (power(p, e2), power(q, e2));
        let sum2 = p * pe + q * qe;
        let t2 = if sum2 > 0.0 { power(sum2, -1.0 / n2) } else { 0.0 };
        let big_p = sum2 * t2;
        let (bpe, re) = (power(big_p, e1), power(r, e1));
        let sum1 = big_p * bpe + r * re;
        if sum1 == 0.0 {
            return V3::zeros();
        }
        let k1 = power(sum1, -1.0 / n1);
        let (rho, w) = (bpe * k1, re * k1);
        let k2 = rho * t2;
        V3::new(
            a.x * pe * k2 * d.x.signum(),
            a.y * qe * k2 * d.y.signum(),
            a.z * w * d.z.signum(),
        )
    }

    /// The support function h(d) = max of d . x over the shape (m per unit of d), without
    /// the point: the dual norms nest as the shape's do, h = ||(||(p, q)||_m2, r)||_m1 with
    /// (p, q, r) = (a |d_x|, b |d_y|, c |d_z|) and m = n / (n - 1). Five powers where
    /// [`Superquadric::support`] takes six.
    pub fn support_value(&self, d: V3) -> f64 {
        let (a, [n1, n2]) = (self.half_axes, self.blockiness);
        let (p, q, r) = ((a.x * d.x).abs(), (a.y * d.y).abs(), (a.z * d.z).abs());
        let (m1, m2) = (n1 / (n1 - 1.0), n2 / (n2 - 1.0));
        let sum2 = power(p, m2) + power(q, m2);
        power(power(sum2, m1 / m2) + power(r, m1), 1.0 / m1)
    }

    /// An upper bound (m) on the distance from the z axis of any point of the grain at
    /// `centre` (m) turned by `q`: sqrt(rho^2 + 2 rho h + R_b^2), rho the centre's distance from
    /// the axis, h the support function along the radial direction and R_b the bounding
    /// radius, since a point c + s has |c_xy + s_xy|^2 = rho^2 + 2 rho (e . s) + |s_xy|^2.
    /// Five powers against the climbs' dozens in [`Superquadric::farthest_from_axis`]; it
    /// is over the true distance by at most about R_b^2 / (2 rho) (8 um for a 0.8 mm grain in
    /// a 37.5 mm drum), so it spares the climbs of the grains that lie near the wall but
    /// not against it.
    pub fn farthest_from_axis_bound(&self, centre: V3, q: &nalgebra::UnitQuaternion<f64>) -> f64 {
        let rho = centre.xy().norm();
        if !(rho > 0.0) {
            return self.bound;
        }
        let e = V3::new(centre.x / rho, centre.y / rho, 0.0);
        let h = self.support_value(q.inverse() * e);
        (rho * rho + 2.0 * rho * h + self.bound * self.bound).sqrt()
    }

    /// The point of the grain at `centre` (m) turned by `q` (body to fixed axes) that lies
    /// farthest from the z axis, and that distance (m): where it presses on a coaxial cylinder
    /// wall. The support point in the radial direction, then again in its own radial direction,
    /// then by secant steps on the angle about the axis until the depth settles (3-4 passes),
    /// and the same from a tenth of a radian to either side, for a grain that lies on a face
    /// against the wall and has a deepest point each side of it. None for a grain centred on
    /// the axis (every direction is radial).
    pub fn farthest_from_axis(&self, centre: V3, q: &UnitQuaternion<f64>) -> Option<(V3, f64)> {
        self.farthest_from_axis_tracked(centre, q, None).map(|d| (d.point, d.distance))
    }

    /// As [`Superquadric::farthest_from_axis`], with where its climbs ended, and with `warm`
    /// (the ends of the last step's, [`Deepest::ends`]) climbing only from those: the grain's
    /// one or two deepest points, carried in its body axes, move little in a step, so each
    /// climb takes a pass or two where the three from the radial directions take about four
    /// each. A deepest point born since (a face turning flat against the wall) is found only
    /// by a search without `warm`, which the caller makes every few steps (see
    /// [`super::walls::ClimbTrack`]). None for a grain centred on the axis.
    pub fn farthest_from_axis_tracked(
        &self,
        centre: V3,
        q: &UnitQuaternion<f64>,
        warm: Option<&[ClimbEnd; 2]>,
    ) -> Option<Deepest> {
        let radial = |x: V3| {
            let r = V3::new(x.x, x.y, 0.0);
            let n = r.norm();
            (n > 0.0).then(|| r / n)
        };
        let a = self.half_axes;
        if self.blockiness == [2.0, 2.0] && a.x == a.y && a.y == a.z {
            // A ball: on the radial line, at rho + r, as the sphere code has it.
            let e = radial(centre)?;
            return Some(Deepest {
                point: centre + e * a.x,
                distance: centre.xy().norm() + a.x,
                ends: Default::default(),
                searched: true,
            });
        }
        // One climb from direction `e` (unit, in the x-y plane). With phi the angle of e about
        // the axis, the reach h(phi) = e . x(phi) of the support point x has the slope
        // h' = e_perp . x, and the deepest point is where h' = 0, h'' < 0. Turning e onto x is
        // a Newton step with h'' taken as -h, which crawls beside a face nearly as flat as the
        // wall (where blocky grains' deepest points lie), so from the second pass h'' comes
        // from the last two slopes (a secant), and on the first from `curv0` where the climb
        // goes on from the last step's (its h'' there). Stop when the depth still to gain,
        // |h''| t^2 / 2 for the Newton step t, is under 1e-11 of the grain's size
        // (docs/model.md section 6).
        let (size, eps) = (self.bounding_radius(), 1e-11 * self.bounding_radius());
        let climb = |mut e: V3, curv0: Option<f64>| {
            let mut x = centre;
            let (mut at, mut curv_at) = (e, -size);
            let mut last: Option<(V3, f64)> = None;
            for _ in 0..8 {
                x = centre + q * self.support(q.inverse() * e);
                at = e;
                let perp = V3::new(-e.y, e.x, 0.0);
                let (h, slope) = (e.dot(&x), perp.dot(&x));
                if !(h > 0.0) {
                    // The support point beyond the axis (a grain about the axis): turn onto it.
                    last = None;
                    match radial(x) {
                        Some(next) => e = next,
                        None => break,
                    }
                    continue;
                }
                let secant = match last {
                    Some((e0, s0)) => {
                        let turned = e0.x * e.y - e0.y * e.x;
                        let curv = (slope - s0) / turned;
                        (curv < 0.0 && curv.is_finite()).then_some(curv)
                    }
                    None => curv0.filter(|c| *c < 0.0 && c.is_finite()),
                };
                let curv = secant.unwrap_or(-h);
                curv_at = curv;
                if 0.5 * slope * slope <= eps * -curv {
                    break;
                }
                let plain = slope / h;
                let reach = (30.0 * plain.abs()).min(size / h).max(plain.abs());
                let t = (-slope / curv).clamp(-reach, reach);
                last = Some((e, slope));
                e = (e + perp * t).normalize();
            }
            let end = q.inverse() * at;
            Climbed {
                x,
                r: V3::new(x.x, x.y, 0.0).norm(),
                end: ClimbEnd {
                    dir: [end.x as f32, end.y as f32, end.z as f32],
                    curv: curv_at as f32,
                },
            }
        };
        // Deeper by more than the climbs' own shortfall (about 1e-13 m): where the deepest
        // point is single (a sphere's), the first climb's stands, to rounding.
        let deeper = |a: &Climbed, b: &Climbed| a.r > b.r + 1e-9 * size;
        // Two climbs that ended within a milliradian of each other found the same point.
        let apart = |a: &Climbed, b: &Climbed| {
            let (u, v) = (V3::new(a.x.x, a.x.y, 0.0) / a.r, V3::new(b.x.x, b.x.y, 0.0) / b.r);
            (u.x * v.y - u.y * v.x).abs() > 1e-3
        };
        // At most three climbs, the first `n` of `climbs`.
        let carried = warm.and_then(|ends| {
            let from = |k: usize| {
                let d = ends[k].dir;
                radial(q * V3::new(d[0] as f64, d[1] as f64, d[2] as f64)).map(|e| climb(e, Some(ends[k].curv as f64)))
            };
            let first = from(0)?;
            Some(if ends[1] == ends[0] {
                ([first; 3], 1)
            } else {
                ([first, from(1)?, first], 2)
            })
        });
        let searched = carried.is_none();
        let (climbs, n) = match carried {
            Some(c) => c,
            None => {
                // The climb stops at any stationary point of the distance, and a grain lying
                // on a face against the wall has two deepest points, one each side, with the
                // face's middle, flatter than the wall, a saddle between them (0.26 um
                // shallower for n = 4 in a 10 mm drum). So it starts again a tenth of a
                // radian to either side, and the deepest of the three is taken: with one
                // start, the drum's energy balance missed by the jumps of a grain going from
                // one deepest point to the other (a heap of blocky grains: 7.4e-3 at any step,
                // 6.2e-4 with three, falling as the step squared).
                let e = radial(centre)?;
                let tangent = V3::new(-e.y, e.x, 0.0);
                let side = |t: f64| climb((e + tangent * t).normalize(), None);
                ([climb(e, None), side(-0.1), side(0.1)], 3)
            }
        };
        let climbs = &climbs[..n];
        let mut best = 0;
        for k in 1..climbs.len() {
            if deeper(&climbs[k], &climbs[best]) {
                best = k;
            }
        }
        let b = &climbs[best];
        // The deepest of the others that ended elsewhere, to be climbed again next step.
        let mut other: Option<&Climbed> = None;
        for (k, c) in climbs.iter().enumerate() {
            if k != best && apart(c, b) && other.is_none_or(|o| deeper(c, o)) {
                other = Some(c);
            }
        }
        Some(Deepest {
            point: b.x,
            distance: b.r,
            ends: [b.end, other.map_or(b.end, |o| o.end)],
            searched,
        })
    }

    /// Volume (m^3): 2 a b c eps1 eps2 B(eps1 / 2 + 1, eps1) B(eps2 / 2, eps2 / 2).
    pub fn volume(&self) -> f64 {
        let (a, e1, e2) = (self.half_axes, self.eps1(), self.eps2());
        2.0 * a.x * a.y * a.z * e1 * e2 * beta(e1 / 2.0 + 1.0, e1) * beta(e2 / 2.0, e2 / 2.0)
    }

    /// Principal moments of inertia about the centre for density `rho` (kg/m^3), (I_xx, I_yy,
    /// I_zz) (kg m^2).
    pub fn principal_inertia(&self, rho: f64) -> V3 {
        let (a, e1, e2) = (self.half_axes, self.eps1(), self.eps2());
        let k = 0.5 * rho * a.x * a.y * a.z * e1 * e2;
        // Second moments over the volume: x^2 and y^2 share the latitude factor, z^2 its own.
        let lat_xy = beta(e1 / 2.0, 2.0 * e1 + 1.0);
        let x2 = a.x * a.x * beta(e2 / 2.0, 3.0 * e2 / 2.0) * lat_xy;
        let y2 = a.y * a.y * beta(3.0 * e2 / 2.0, e2 / 2.0) * lat_xy;
        let z2 = 4.0 * a.z * a.z * beta(e2 / 2.0, e2 / 2.0 + 1.0) * beta(3.0 * e1 / 2.0, e1 + 1.0);
        V3::new(k * (y2 + z2), k * (x2 + z2), k * (x2 + y2))
    }

    fn eps1(&self) -> f64 {
        2.0 / self.blockiness[0]
    }

    fn eps2(&self) -> f64 {
        2.0 / self.blockiness[1]
    }
}

/// Where one climb to a grain's deepest point from the axis ended
/// ([`Superquadric::farthest_from_axis_tracked`]): the direction of its last support point's
/// search in the grain's body axes (unit) and the curvature h'' of the reach there (m/rad^2,
/// negative at a deepest point). Single precision: it only places the next step's start.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClimbEnd {
    /// Body-frame direction (-).
    pub dir: [f32; 3],
    /// h'' there (m/rad^2).
    pub curv: f32,
}

/// A grain's point farthest from the axis and where the climbs to it ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deepest {
    /// The point (m, in the frame of the centre given).
    pub point: V3,
    /// Its distance from the axis (m).
    pub distance: f64,
    /// The deepest point's climb end, and the other deepest point's (a grain on a face has
    /// one each side of it), or the first again where there is one.
    pub ends: [ClimbEnd; 2],
    /// Whether it was searched from the radial directions (without `warm`, or where the
    /// ends given could not be climbed from).
    pub searched: bool,
}

/// One climb's answer.
#[derive(Clone, Copy)]
struct Climbed {
    x: V3,
    r: f64,
    end: ClimbEnd,
}

/// Beta function B(x, y) = Gamma(x) Gamma(y) / Gamma(x + y) for x, y > 0.
pub fn beta(x: f64, y: f64) -> f64 {
    (ln_gamma(x) + ln_gamma(y) - ln_gamma(x + y)).exp()
}

/// ln Gamma(x) for x > 0 (Lanczos, g = 7, nine terms: about 15 digits), with the reflection
/// Gamma(x) Gamma(1 - x) = pi / sin(pi x) below 1/2.
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const P: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    use std::f64::consts::PI;
    if x < 0.5 {
        return (PI / (PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let z = x - 1.0;
    let mut s = P[0];
    for (i, p) in P.iter().enumerate().skip(1) {
        s += p / (z + i as f64);
    }
    let t = z + G + 0.5;
    0.5 * (2.0 * PI).ln() + (z + 0.5) * t.ln() - t + s.ln()
}
