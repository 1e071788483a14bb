//! The arithmetic a contact law is written in once: for one contact ([`f64`]) or for four side
//! by side ([`F4`]), so that the pair stage runs the law over packed contacts in vector
//! registers and every other caller on one contact. Both run the same IEEE operations in the
//! same order (no fused multiply-add, no reordered sums), so a contact's forces are the same
//! bit for bit whichever way it went. A branch of the law becomes a [`Lane::select`] between
//! both outcomes, computed for every lane: a lane that takes one side discards the other,
//! whatever it holds (an infinity or a NaN of a division it did not need included).
//! Units are the caller's.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A number the law computes with: one f64, or several in lanes.
pub trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// Per-lane truth of a comparison.
    type Mask: Copy;
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// Square root, correctly rounded per lane.
    fn sqrt(self) -> Self;
    /// self > o, per lane (false where either is NaN).
    fn gt(self, o: Self) -> Self::Mask;
    /// self < o, per lane (false where either is NaN).
    fn lt(self, o: Self) -> Self::Mask;
    /// self != o, per lane (true where either is NaN).
    fn ne(self, o: Self) -> Self::Mask;
    /// Both masks, per lane.
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// The mask's complement, per lane.
    fn not(m: Self::Mask) -> Self::Mask;
    /// Whether the mask holds in any lane: the law computes a rare outcome (a division and a
    /// root) only where some lane takes it.
    fn any(m: Self::Mask) -> bool;
    /// `a` where `m` holds, `b` elsewhere.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// |self|, per lane (the sign bit cleared).
    fn abs(self) -> Self;
    /// The size of self with the sign of `sign`, per lane (its sign bit: -0 is negative).
    fn copysign(self, sign: Self) -> Self;
    /// self^y for self >= 0, per lane, by [`crate::dem::powers::pow`] (its edges included).
    fn pow(self, y: Self) -> Self;
    /// self where it is greater than `o`, else `o` (so `o` for a NaN self): the law's clamps.
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Self::select(self.gt(o), self, o)
    }
}

impl Lane for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn ne(self, o: Self) -> bool {
        self != o
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a & b
    }
    #[inline(always)]
    fn not(m: bool) -> bool {
        !m
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m { a } else { b }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn pow(self, y: Self) -> Self {
        super::powers::pow(self, y)
    }
}

/// `N` f64 lanes. Each operation is a loop over the lanes, which the compiler turns into
/// vector instructions (two or four lanes each, as the build allows).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(align(32))]
pub struct Fx<const N: usize>(pub [f64; N]);

/// How many contacts the law takes at once: four f64, one AVX2 register. (Eight, two groups
/// interleaved, measured 2 % slower in the pair stage on the project's Zen 3.)
pub const LANES: usize = 4;

/// The lanes the pair stage's law runs in.
pub type F4 = Fx<LANES>;

impl<const N: usize> Fx<N> {
    /// Lane by lane.
    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = [0.0; N];
        for k in 0..N {
            r[k] = f(self.0[k], o.0[k]);
        }
        Fx(r)
    }
    /// Lane by lane, a comparison as a full-width mask.
    #[inline(always)]
    fn cmp(self, o: Self, f: impl Fn(f64, f64) -> bool) -> Mx<N> {
        let mut r = [0i64; N];
        for k in 0..N {
            r[k] = -(f(self.0[k], o.0[k]) as i64);
        }
        Mx(r)
    }
}

macro_rules! fx_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for Fx<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                self.map2(o, |a, b| a $op b)
            }
        }
    };
}
fx_op!(Add, add, +);
fx_op!(Sub, sub, -);
fx_op!(Mul, mul, *);
fx_op!(Div, div, /);

impl<const N: usize> Neg for Fx<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let mut r = self.0;
        for v in &mut r {
            *v = -*v;
        }
        Fx(r)
    }
}

/// Per-lane truth as a full-width integer (all ones or zero), as vector compares leave it.
#[derive(Clone, Copy, Debug)]
pub struct Mx<const N: usize>([i64; N]);


impl<const N: usize> Lane for Fx<N> {
    type Mask = Mx<N>;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Fx([x; N])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        let mut r = self.0;
        for v in &mut r {
            *v = v.sqrt();
        }
        Fx(r)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Mx<N> {
        self.cmp(o, |a, b| a > b)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Mx<N> {
        self.cmp(o, |a, b| a < b)
    }
    #[inline(always)]
    fn ne(self, o: Self) -> Mx<N> {
        self.cmp(o, |a, b| a != b)
    }
    #[inline(always)]
    fn and(a: Mx<N>, b: Mx<N>) -> Mx<N> {
        let mut r = a.0;
        for k in 0..N {
            r[k] &= b.0[k];
        }
        Mx(r)
    }
    #[inline(always)]
    fn not(m: Mx<N>) -> Mx<N> {
        let mut r = m.0;
        for v in &mut r {
            *v = !*v;
        }
        Mx(r)
    }
    #[inline(always)]
    fn any(m: Mx<N>) -> bool {
        m.0.iter().fold(0, |a, &b| a | b) != 0
    }
    #[inline(always)]
    fn select(m: Mx<N>, a: Self, b: Self) -> Self {
        // Bitwise, as a vector blend does: no branch per lane.
        let mut r = [0.0; N];
        for k in 0..N {
            let m = m.0[k] as u64;
            r[k] = f64::from_bits((a.0[k].to_bits() & m) | (b.0[k].to_bits() & !m));
        }
        Fx(r)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let mut r = self.0;
        for v in &mut r {
            *v = v.abs();
        }
        Fx(r)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        let mut r = self.0;
        for k in 0..N {
            r[k] = r[k].copysign(sign.0[k]);
        }
        Fx(r)
    }
    #[inline(always)]
    fn pow(self, y: Self) -> Self {
        // Written out, not through `map2`: passed as a function, the power stayed a call per
        // lane, compiled for the baseline.
        let mut r = [0.0; N];
        for k in 0..N {
            r[k] = super::powers::pow(self.0[k], y.0[k]);
        }
        Fx(r)
    }
}

/// Four lanes filled from and read into arrays: [`F4`], and on x86-64-v3 the AVX register
/// (`crate::dem::avx::V4`).
pub trait Four: Lane {
    /// The four lanes, first to last.
    fn from_array(a: [f64; 4]) -> Self;
    /// The four lanes as an array.
    fn to_array(self) -> [f64; 4];
    /// Lane `k`'s truth of a mask.
    fn mask_lane(m: Self::Mask, k: usize) -> bool;
}

impl Four for F4 {
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        Fx(a)
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        self.0
    }
    #[inline(always)]
    fn mask_lane(m: Mx<4>, k: usize) -> bool {
        m.0[k] != 0
    }
}

/// A 3-vector of lanes: x, y, z.
#[derive(Clone, Copy, Debug)]
pub struct P3<R> {
    pub x: R,
    pub y: R,
    pub z: R,
}

impl<R: Lane> P3<R> {
    /// Every component `v`.
    #[inline(always)]
    pub fn splat(v: R) -> Self {
        P3 { x: v, y: v, z: v }
    }
    /// Sum of the products, as ((x x' + y y') + z z').
    #[inline(always)]
    pub fn dot(self, o: Self) -> R {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Squared length, as [`Self::dot`] with itself.
    #[inline(always)]
    pub fn norm_squared(self) -> R {
        self.dot(self)
    }
    /// Every component times `k`.
    #[inline(always)]
    pub fn scale(self, k: R) -> Self {
        P3 {
            x: self.x * k,
            y: self.y * k,
            z: self.z * k,
        }
    }
    /// `a` where `m` holds, `b` elsewhere.
    #[inline(always)]
    pub fn select(m: R::Mask, a: Self, b: Self) -> Self {
        P3 {
            x: R::select(m, a.x, b.x),
            y: R::select(m, a.y, b.y),
            z: R::select(m, a.z, b.z),
        }
    }
}

impl<R: Lane> Add for P3<R> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        P3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl<R: Lane> Sub for P3<R> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        P3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl<R: Lane> Neg for P3<R> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        P3 {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

impl From<crate::V3> for P3<f64> {
    #[inline(always)]
    fn from(v: crate::V3) -> Self {
        P3 { x: v.x, y: v.y, z: v.z }
    }
}

impl From<P3<f64>> for crate::V3 {
    #[inline(always)]
    fn from(v: P3<f64>) -> Self {
        crate::V3::new(v.x, v.y, v.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_lanes_give_what_one_does_bit_for_bit_nan_and_infinities_included() {
        let xs = [1.5, -0.0, f64::NAN, 3.0e-300, f64::INFINITY, -2.25, 0.0, 7.0];
        for a in xs {
            for b in xs {
                let (fa, fb) = (F4::splat(a), F4::splat(b));
                let same = |x: F4, y: f64| x.0.iter().all(|v| v.to_bits() == y.to_bits());
                assert!(same(fa + fb, a + b) && same(fa - fb, a - b));
                assert!(same(fa * fb, a * b) && same(fa / fb, a / b) && same(-fa, -a));
                assert!(same(fa.sqrt(), a.sqrt()));
                assert!(same(fa.abs(), a.abs()) && same(fa.copysign(fb), a.copysign(b)));
                assert!(same(fa.abs().pow(fb), a.abs().pow(b)));
                assert!(same(fa.max(fb), Lane::max(a, b)));
                let sel = |m: Mx<LANES>| F4::select(m, F4::splat(1.0), F4::splat(2.0)).0[0];
                assert_eq!(sel(fa.gt(fb)), if a > b { 1.0 } else { 2.0 });
                assert_eq!(sel(fa.lt(fb)), if a < b { 1.0 } else { 2.0 });
                assert_eq!(sel(fa.ne(fb)), if a != b { 1.0 } else { 2.0 });
                assert_eq!(sel(F4::and(fa.gt(fb), fb.gt(F4::splat(0.0)))), if a > b && b > 0.0 { 1.0 } else { 2.0 });
            }
        }
    }
}
