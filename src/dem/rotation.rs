//! Rigid-body rotation of a grain with a full inertia tensor (superquadric grains). The state is the orientation q (a unit
//! quaternion, body to fixed axes) and the angular momentum in the body frame,
//! pi = I omega_body with I = diag(I_1, I_2, I_3) the principal moments (kg m^2).
//!
//! The torque-free flow is split into exact rotations about the three body axes (the
//! symmetric splitting of Dullweber, Leimkuhler and McLachlan 1997): H = sum pi_k^2 / (2 I_k),
//! each part rotates the body about its axis k at pi_k / I_k while pi turns the other way, so
//! the angular momentum in fixed axes, q pi, is kept to rounding by every part; the energy
//! error stays bounded, O(h^2); q stays unit (a product of unit rotations, renormalised).
//! A torque enters as a kick of pi in between (drift-kick-drift, as the grains' positions).
//! Each free rotation also adds the angle it turned, rounded up, to the grain's `turned`,
//! which the pairs' clearances read (through a per-grain copy, `super::shaped_stages`). SI
//! units.

use super::lanes::{Four, Lane};
use crate::V3;
use nalgebra::UnitQuaternion;

/// Orientation and body-frame angular momentum of one rigid grain, with a bound on how far
/// it has turned. One cache line: a pair past its clearance reads the partner's orientation
/// with one load of a line (the clearance itself reads the bounds from the pair stage's
/// dense copy, `ShapedLists::turned`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[repr(align(64))]
pub struct Rotation {
    /// Body to fixed axes.
    pub q: UnitQuaternion<f64>,
    /// Angular momentum in the body frame (kg m^2/s).
    pub pi: V3,
    /// An upper bound on the angle the grain has turned through since `turned` was 0 (rad):
    /// the sum of its turns' angles, rounded up, over every free rotation. The angle between
    /// its orientations at two times is at most the difference of this at the two (the angle
    /// between rotations is a distance, so the turns' angles bound their product's).
    pub turned: f64,
}

impl Rotation {
    /// Orientation `q` and body-frame angular momentum `pi` (kg m^2/s), turned through no
    /// angle yet.
    pub fn new(q: UnitQuaternion<f64>, pi: V3) -> Self {
        Rotation { q, pi, turned: 0.0 }
    }

    /// The bound `turned` (rad) moved on by a turn of at most `angle` (rad,
    /// [`turn_angle`]): with room for the rounding of the sum, an ulp of `turned` (so that
    /// adding to a large `turned` never loses the turn) and a relative 1e-12 of the angle.
    #[inline(always)]
    fn add_turn(turned: f64, angle: f64) -> f64 {
        turned + (angle * (1.0 + 1e-12) + turned * 4.5e-16)
    }

    /// Angular velocity in fixed axes (rad/s) for principal moments `inertia` (kg m^2).
    pub fn omega(&self, inertia: V3) -> V3 {
        self.q * self.pi.component_div(&inertia)
    }

    /// The inertia tensor in fixed axes, R diag(I) R^T, for principal moments `inertia`
    /// (kg m^2).
    pub fn inertia_tensor(&self, inertia: V3) -> nalgebra::Matrix3<f64> {
        let r = self.q.to_rotation_matrix().into_inner();
        r * nalgebra::Matrix3::from_diagonal(&inertia) * r.transpose()
    }

    /// Angular momentum in fixed axes (kg m^2/s).
    pub fn angular_momentum(&self) -> V3 {
        self.q * self.pi
    }

    /// Rotational kinetic energy sum pi_k^2 / (2 I_k) (J).
    pub fn energy(&self, inertia: V3) -> f64 {
        0.5 * self.pi.component_mul(&self.pi).component_div(&inertia).sum()
    }

    /// The torque-free motion over `h` (s): 1 (h/2), 2 (h/2), 3 (h), 2 (h/2), 1 (h/2). The
    /// turns of [`free_lanes`], as four grains at a time take them ([`Rotation::free_each`]),
    /// bit for bit; a grain turning by 1e-2 rad or more in a half step (spinning at some
    /// 8000 rad/s at the benchmark's step) is turned again with the library's sine and cosine.
    pub fn free(&mut self, inertia: V3, h: f64) {
        let q = self.q.into_inner();
        let (mut w, mut v, mut pi) = (q.w, [q.i, q.j, q.k], [self.pi.x, self.pi.y, self.pi.z]);
        let r = Self::rates(inertia, h);
        let mut angle = 0.0;
        if free_lanes(&mut w, &mut v, &mut pi, [r.x, r.y, r.z], &mut angle) {
            self.q = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, v[0], v[1], v[2]));
            self.pi = V3::new(pi[0], pi[1], pi[2]);
            self.turned = Self::add_turn(self.turned, angle);
        } else {
            self.free_wide(inertia, h);
        }
    }

    /// [`Rotation::free`] where a half angle reaches 1e-2 rad: each turn's sine and cosine
    /// from the library where its angle is that large.
    fn free_wide(&mut self, inertia: V3, h: f64) {
        let w = Self::rates(inertia, h);
        let q0 = self.q.into_inner();
        // The axis as a constant, so that each turn compiles to register arithmetic.
        self.about_axis::<0>(w[0]);
        self.about_axis::<1>(w[1]);
        self.about_axis::<2>(2.0 * w[2]);
        self.about_axis::<1>(w[1]);
        self.about_axis::<0>(w[0]);
        self.q.renormalize();
        let q1 = self.q.into_inner();
        let angle = turn_angle(q0.w, [q0.i, q0.j, q0.k], q1.w, [q1.i, q1.j, q1.k]);
        self.turned = Self::add_turn(self.turned, angle);
    }

    /// [`Rotation::free`] for two grains (each as alone).
    pub fn free_two(a: &mut Rotation, b: &mut Rotation, ia: V3, ib: V3, h: f64) {
        a.free(ia, h);
        b.free(ib, h);
    }

    super::cpu::lanes_for_v3! {
        /// [`Rotation::free`] over `h` (s) for each grain of `rot`, `inertia` holding their
        /// principal moments in the same order: four grains at a time in vector lanes (the five
        /// turns wait on each other, so that one grain's leave the core idle between them), in
        /// AVX registers where the CPU has them; each grain as [`Rotation::free`] turns it, bit
        /// for bit.
        pub fn free_each(rot: &mut [Rotation], inertia: &[V3], h: f64) = free_each_here
    }

    /// h / (4 I_k) (s / (kg m^2)): a half turn's angle per unit of pi_k over h / 2. The
    /// reciprocals do not wait on the turns, which then multiply where they divided.
    #[inline(always)]
    fn rates(inertia: V3, h: f64) -> V3 {
        let q = 0.25 * h;
        V3::new(q / inertia[0], q / inertia[1], q / inertia[2])
    }

    /// A torque `tau` (fixed axes, N m) acting for `h` (s): pi += h q^-1 tau.
    #[inline(always)]
    pub fn kick(&mut self, tau: V3, h: f64) {
        self.pi += self.q.inverse() * tau * h;
    }

    /// The exact flow of pi_k^2 / (2 I_k) over h: the body turns by pi_k h / I_k about its
    /// axis k, and pi, seen from the body, turns back by as much; `rate` is h / (2 I_k), so
    /// that the half angle is pi_k rate. The sine and cosine of the half angle by their series
    /// ([`series`]) below 1e-2 rad, else the library's.
    #[inline(always)]
    fn about_axis<const K: usize>(&mut self, rate: f64) {
        let half = self.pi[K] * rate;
        let (s, c) = if half.abs() < 1e-2 { series(half) } else { half.sin_cos() };
        let q = self.q.into_inner();
        let (mut w, mut v, mut pi) = (q.w, [q.i, q.j, q.k], [self.pi.x, self.pi.y, self.pi.z]);
        apply::<f64, K>(&mut w, &mut v, &mut pi, s, c);
        self.q = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w, v[0], v[1], v[2]));
        self.pi = V3::new(pi[0], pi[1], pi[2]);
    }
}

/// [`Rotation::free_each`] on lanes of type `R`: a group of four whose half angles all stay
/// under 1e-2 rad is turned in lanes, any other grain by [`Rotation::free`].
#[inline(always)]
fn free_each_here<R: Four>(rot: &mut [Rotation], inertia: &[V3], h: f64) {
    let mut fours = rot.chunks_exact_mut(4);
    for (r, i) in (&mut fours).zip(inertia.chunks_exact(4)) {
        let q = super::midway::each_lane!(|k| r[k].q.into_inner());
        let mut w = R::from_array([q[0].w, q[1].w, q[2].w, q[3].w]);
        let mut v = [
            R::from_array([q[0].i, q[1].i, q[2].i, q[3].i]),
            R::from_array([q[0].j, q[1].j, q[2].j, q[3].j]),
            R::from_array([q[0].k, q[1].k, q[2].k, q[3].k]),
        ];
        let mut pi = [
            R::from_array([r[0].pi.x, r[1].pi.x, r[2].pi.x, r[3].pi.x]),
            R::from_array([r[0].pi.y, r[1].pi.y, r[2].pi.y, r[3].pi.y]),
            R::from_array([r[0].pi.z, r[1].pi.z, r[2].pi.z, r[3].pi.z]),
        ];
        let quarter = R::splat(0.25 * h);
        let rate = [
            quarter / R::from_array([i[0].x, i[1].x, i[2].x, i[3].x]),
            quarter / R::from_array([i[0].y, i[1].y, i[2].y, i[3].y]),
            quarter / R::from_array([i[0].z, i[1].z, i[2].z, i[3].z]),
        ];
        let mut angle = R::splat(0.0);
        let small = free_lanes(&mut w, &mut v, &mut pi, rate, &mut angle);
        if R::any(R::not(small)) {
            for (r, i) in r.iter_mut().zip(i) {
                r.free(*i, h);
            }
            continue;
        }
        // (No closures over lanes: a closure is compiled on its own, without AVX.)
        let (w, v, pi, angle) = (
            w.to_array(),
            [v[0].to_array(), v[1].to_array(), v[2].to_array()],
            [pi[0].to_array(), pi[1].to_array(), pi[2].to_array()],
            angle.to_array(),
        );
        for (k, r) in r.iter_mut().enumerate() {
            r.q = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(w[k], v[0][k], v[1][k], v[2][k]));
            r.pi = V3::new(pi[0][k], pi[1][k], pi[2][k]);
            r.turned = Rotation::add_turn(r.turned, angle[k]);
        }
    }
    let n = fours.into_remainder().len();
    let at = rot.len() - n;
    for (r, i) in rot[at..].iter_mut().zip(&inertia[at..]) {
        r.free(*i, h);
    }
}

/// The five turns of [`Rotation::free`] on lanes (one grain a lane): the quaternion (w, v),
/// the body-frame angular momentum pi and the rates h / (4 I_k) ([`Rotation::rates`]); the
/// quaternion renormalised after. Whether each half angle stayed under 1e-2 rad, where the
/// sine and cosine series hold to rounding. `angle` is set to a bound on the angle turned
/// (rad, [`turn_angle`]).
#[inline(always)]
fn free_lanes<R: Lane>(w: &mut R, v: &mut [R; 3], pi: &mut [R; 3], rate: [R; 3], angle: &mut R) -> R::Mask {
    let (w0, v0) = (*w, *v);
    let mut small = turn::<R, 0>(w, v, pi, rate[0]);
    small = R::and(small, turn::<R, 1>(w, v, pi, rate[1]));
    small = R::and(small, turn::<R, 2>(w, v, pi, R::splat(2.0) * rate[2]));
    small = R::and(small, turn::<R, 1>(w, v, pi, rate[1]));
    small = R::and(small, turn::<R, 0>(w, v, pi, rate[0]));
    let n = (((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]) + *w * *w).sqrt();
    *w = *w / n;
    for c in v.iter_mut() {
        *c = *c / n;
    }
    *angle = turn_angle(w0, v0, *w, *v);
    small
}

/// A bound on the angle (rad) of the turn from the unit quaternion (w0, v0) to (w1, v1):
/// the turn p = q1 q0^-1 has the vector part |v_p| = sin(theta / 2), written out (w0 v1 - w1 v0
/// - v1 x v0) so that a small turn is not lost to the cancellation of 1 - w_p^2; for
/// |v_p|^2 <= 1/2, theta <= 2 |v_p| (1 + |v_p|^2) (asin x <= x (1 + x^2) there), with 4e-15
/// for the rounding of v_p; pi beyond.
#[inline(always)]
fn turn_angle<R: Lane>(w0: R, v0: [R; 3], w1: R, v1: [R; 3]) -> R {
    let c = [
        v1[1] * v0[2] - v1[2] * v0[1],
        v1[2] * v0[0] - v1[0] * v0[2],
        v1[0] * v0[1] - v1[1] * v0[0],
    ];
    // (No closure: it would be compiled on its own, without AVX.)
    let p = [
        (w0 * v1[0] - w1 * v0[0]) - c[0],
        (w0 * v1[1] - w1 * v0[1]) - c[1],
        (w0 * v1[2] - w1 * v0[2]) - c[2],
    ];
    let s2 = (p[0] * p[0] + p[1] * p[1]) + p[2] * p[2];
    let bound = R::splat(2.0) * (s2.sqrt() + R::splat(4e-15)) * (R::splat(1.0) + s2);
    R::select(s2.lt(R::splat(0.5)), bound, R::splat(std::f64::consts::PI))
}

/// One exact turn about body axis `K` by the half angle pi_K rate, its sine and cosine by
/// their series; whether the angle is under 1e-2 rad, where the series hold to rounding.
#[inline(always)]
fn turn<R: Lane, const K: usize>(w: &mut R, v: &mut [R; 3], pi: &mut [R; 3], rate: R) -> R::Mask {
    let half = pi[K] * rate;
    let (s, c) = series(half);
    apply::<R, K>(w, v, pi, s, c);
    half.abs().lt(R::splat(1e-2))
}

/// The sine and cosine of `x`, truncated after x^7 / 7! and x^8 / 8!: below 1e-2 rad the
/// next terms are under 3e-22 of the first (a step turns a grain by 1e-4 rad or so).
/// Multiplied by the reciprocals, not divided: a division costs ten multiplications, and
/// there are twenty of them a step.
#[inline(always)]
fn series<R: Lane>(x: R) -> (R, R) {
    const R6: f64 = 1.0 / 6.0;
    const R20: f64 = 1.0 / 20.0;
    const R42: f64 = 1.0 / 42.0;
    const R12: f64 = 1.0 / 12.0;
    const R30: f64 = 1.0 / 30.0;
    const R56: f64 = 1.0 / 56.0;
    let (one, l) = (R::splat(1.0), R::splat);
    let x2 = x * x;
    (
        x * (one - x2 * l(R6) * (one - x2 * l(R20) * (one - x2 * l(R42)))),
        one - x2 * l(0.5) * (one - x2 * l(R12) * (one - x2 * l(R30) * (one - x2 * l(R56)))),
    )
}

/// The turn about body axis `K` by the half angle whose sine and cosine are `s` and `c`:
/// q r with r = (c, s e_K), and pi turned back by the full angle.
#[inline(always)]
fn apply<R: Lane, const K: usize>(w: &mut R, v: &mut [R; 3], pi: &mut [R; 3], s: R, c: R) {
    let (k1, k2) = ((K + 1) % 3, (K + 2) % 3);
    let (w0, v0) = (*w, *v);
    v[K] = c * v0[K] + s * w0;
    v[k1] = c * v0[k1] + s * v0[k2];
    v[k2] = c * v0[k2] - s * v0[k1];
    *w = c * w0 - s * v0[K];
    // r^-1 pi: pi turned by minus the full angle about e_k (cos = c^2 - s^2, sin = 2 s c).
    let (cf, sf) = (c * c - s * s, R::splat(2.0) * s * c);
    let (p1, p2) = (pi[k1], pi[k2]);
    pi[k1] = cf * p1 + sf * p2;
    pi[k2] = cf * p2 - sf * p1;
}
