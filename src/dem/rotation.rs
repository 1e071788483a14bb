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
//! SI units.

use crate::V3;
use nalgebra::UnitQuaternion;

/// Orientation and body-frame angular momentum of one rigid grain.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rotation {
    /// Body to fixed axes.
    pub q: UnitQuaternion<f64>,
    /// Angular momentum in the body frame (kg m^2/s).
    pub pi: V3,
}

impl Rotation {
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

    /// The torque-free motion over `h` (s): 1 (h/2), 2 (h/2), 3 (h), 2 (h/2), 1 (h/2).
    pub fn free(&mut self, inertia: V3, h: f64) {
        let w = Self::rates(inertia, h);
        // The axis as a constant, so that each turn compiles to register arithmetic.
        self.about_axis::<0>(w[0]);
        self.about_axis::<1>(w[1]);
        self.about_axis::<2>(2.0 * w[2]);
        self.about_axis::<1>(w[1]);
        self.about_axis::<0>(w[0]);
        self.q.renormalize();
    }

    /// [`Rotation::free`] for two grains at once, the same operations for each: the five turns
    /// wait on each other, so that one grain's leave the core idle between them, and two
    /// grains' interleaved fill the gaps.
    pub fn free_two(a: &mut Rotation, b: &mut Rotation, ia: V3, ib: V3, h: f64) {
        let (wa, wb) = (Self::rates(ia, h), Self::rates(ib, h));
        a.about_axis::<0>(wa[0]);
        b.about_axis::<0>(wb[0]);
        a.about_axis::<1>(wa[1]);
        b.about_axis::<1>(wb[1]);
        a.about_axis::<2>(2.0 * wa[2]);
        b.about_axis::<2>(2.0 * wb[2]);
        a.about_axis::<1>(wa[1]);
        b.about_axis::<1>(wb[1]);
        a.about_axis::<0>(wa[0]);
        b.about_axis::<0>(wb[0]);
        a.q.renormalize();
        b.q.renormalize();
    }

    /// [`Rotation::free`] over `h` (s) for each grain of `rot`, `inertia` holding their
    /// principal moments in the same order, two grains at a time ([`Rotation::free_two`]).
    pub fn free_each(rot: &mut [Rotation], inertia: &[V3], h: f64) {
        let n = rot.len();
        let mut two = rot.chunks_exact_mut(2);
        for (ab, i) in (&mut two).zip(inertia.chunks_exact(2)) {
            if let ([a, b], [ia, ib]) = (ab, i) {
                Rotation::free_two(a, b, *ia, *ib, h);
            }
        }
        if let [last] = two.into_remainder() {
            last.free(inertia[n - 1], h);
        }
    }

    /// h / (4 I_k) (s / (kg m^2)): a half turn's angle per unit of pi_k over h / 2. The
    /// reciprocals do not wait on the turns, which then multiply where they divided.
    #[inline(always)]
    fn rates(inertia: V3, h: f64) -> V3 {
        let q = 0.25 * h;
        V3::new(q / inertia[0], q / inertia[1], q / inertia[2])
    }

    /// A torque `tau` (fixed axes, N m) acting for `h` (s): pi += h q^-1 tau.
    pub fn kick(&mut self, tau: V3, h: f64) {
        self.pi += self.q.inverse() * tau * h;
    }

    /// The exact flow of pi_k^2 / (2 I_k) over h: the body turns by pi_k h / I_k about its
    /// axis k, and pi, seen from the body, turns back by as much; `rate` is h / (2 I_k), so
    /// that the half angle is pi_k rate. Written out on the
    /// components: a step turns a grain by 1e-4 rad or so, where the sine and cosine of the
    /// half angle come from their series, exact to rounding, without the library's sincos
    /// (below 1e-2 rad: a grain spinning at 8000 rad/s at the benchmark's step).
    #[inline(always)]
    fn about_axis<const K: usize>(&mut self, rate: f64) {
        let k = K;
        let half = self.pi[k] * rate;
        let (s, c) = if half.abs() < 1e-2 {
            // Truncated after x^7 / 7! and x^8 / 8!: the next terms are under 3e-22 of the
            // first. Multiplied by the reciprocals, not divided: a division costs ten
            // multiplications, and there are twenty of them a step.
            const R6: f64 = 1.0 / 6.0;
            const R20: f64 = 1.0 / 20.0;
            const R42: f64 = 1.0 / 42.0;
            const R12: f64 = 1.0 / 12.0;
            const R30: f64 = 1.0 / 30.0;
            const R56: f64 = 1.0 / 56.0;
            let x2 = half * half;
            (
                half * (1.0 - x2 * R6 * (1.0 - x2 * R20 * (1.0 - x2 * R42))),
                1.0 - x2 * 0.5 * (1.0 - x2 * R12 * (1.0 - x2 * R30 * (1.0 - x2 * R56))),
            )
        } else {
            half.sin_cos()
        };
        let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
        // q r, r = (c, s e_k).
        let q = self.q.into_inner();
        let (w, v) = (q.w, q.imag());
        let mut v2 = V3::zeros();
        v2[k] = c * v[k] + s * w;
        v2[k1] = c * v[k1] + s * v[k2];
        v2[k2] = c * v[k2] - s * v[k1];
        self.q =
            UnitQuaternion::new_unchecked(nalgebra::Quaternion::from_parts(c * w - s * v[k], v2));
        // r^-1 pi: pi turned by minus the full angle about e_k (cos = c^2 - s^2, sin = 2 s c).
        let (cf, sf) = (c * c - s * s, 2.0 * s * c);
        let (p1, p2) = (self.pi[k1], self.pi[k2]);
        self.pi[k1] = cf * p1 + sf * p2;
        self.pi[k2] = cf * p2 - sf * p1;
    }
}
