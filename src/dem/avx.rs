//! Four f64 lanes as one AVX register ([`V4`]), for the code compiled for x86-64-v3
//! ([`crate::dem::cpu`]): the same IEEE operations in the same order as one lane ([`f64`])
//! and as [`crate::dem::lanes::F4`], each an AVX instruction. The compiler left most of the
//! narrow phase's arithmetic on `F4` (arrays of four, vectorised as it sees fit) one value
//! an instruction; written with the intrinsics, each operation is one instruction on four.
//! Units are the caller's.
//!
//! A `V4` may only be made and used where the CPU has AVX2 (inside the functions that
//! `cpu::v3` admits): its operations are AVX instructions, whatever the caller's build.

use super::lanes::{Four, Lane};
use core::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Four f64 lanes in an AVX register.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct V4(pub __m256d);

// SAFETY (every `unsafe` below): a V4 exists only where the CPU has AVX2 (see the module).
macro_rules! v4_op {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl $tr for V4 {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                V4(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
v4_op!(Add, add, _mm256_add_pd);
v4_op!(Sub, sub, _mm256_sub_pd);
v4_op!(Mul, mul, _mm256_mul_pd);
v4_op!(Div, div, _mm256_div_pd);

impl Neg for V4 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        V4(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
    }
}

impl Four for V4 {
    #[inline(always)]
    fn from_array(a: [f64; 4]) -> Self {
        V4(unsafe { _mm256_loadu_pd(a.as_ptr()) })
    }
    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        let mut a = [0.0; 4];
        unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
        a
    }
    #[inline(always)]
    fn mask_lane(m: V4, k: usize) -> bool {
        (unsafe { _mm256_movemask_pd(m.0) } >> k) & 1 != 0
    }
}

impl V4 {
    #[inline(always)]
    fn bits(self) -> __m256i {
        unsafe { _mm256_castpd_si256(self.0) }
    }
    #[inline(always)]
    fn of_bits(b: __m256i) -> Self {
        V4(unsafe { _mm256_castsi256_pd(b) })
    }
    #[inline(always)]
    fn ge(self, o: Self) -> V4 {
        V4(unsafe { _mm256_cmp_pd::<_CMP_GE_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn eq(self, o: Self) -> V4 {
        V4(unsafe { _mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, o.0) })
    }
    /// `crate::dem::powers::log2`, lane by lane, the same operations.
    #[inline(always)]
    fn log2(self) -> Self {
        use super::powers::{LOG2_SERIES, OFFSET, ROUND, SQRT_HALF_BITS, TWO_OVER_LN2};
        let s = V4::splat;
        unsafe {
            let b = self.bits();
            let biased = _mm256_srli_epi64::<52>(_mm256_add_epi64(
                _mm256_sub_epi64(b, _mm256_set1_epi64x(SQRT_HALF_BITS as i64)),
                _mm256_set1_epi64x(OFFSET as i64),
            ));
            let m = V4::of_bits(_mm256_add_epi64(
                _mm256_sub_epi64(b, _mm256_slli_epi64::<52>(biased)),
                _mm256_set1_epi64x(OFFSET as i64),
            ));
            let ef = V4::of_bits(_mm256_sub_epi64(
                _mm256_add_epi64(_mm256_set1_epi64x(ROUND.to_bits() as i64), biased),
                _mm256_set1_epi64x(1024),
            )) - s(ROUND);
            // Macros, not closures: a closure is compiled on its own, without AVX.
            macro_rules! c {
                ($k:expr) => {
                    s(LOG2_SERIES[$k])
                };
            }
            let f = m - s(1.0);
            let t = f / (s(2.0) + f);
            let z = t * t;
            let (z2, z4) = (z * z, z * z * (z * z));
            let z8 = z4 * z4;
            let p03 = (c!(0) + c!(1) * z) + z2 * (c!(2) + c!(3) * z);
            let p47 = (c!(4) + c!(5) * z) + z2 * (c!(6) + c!(7) * z);
            let p810 = (c!(8) + c!(9) * z) + z2 * c!(10);
            let p = p03 + z4 * p47 + z8 * p810;
            ef + t * s(TWO_OVER_LN2) * p
        }
    }
    /// `crate::dem::powers::exp2`, lane by lane, the same operations.
    #[inline(always)]
    fn exp2(self) -> Self {
        use super::powers::{EXP_SERIES, ROUND};
        let s = V4::splat;
        let y = self;
        let kk = y + s(ROUND);
        let r = y - (kk - s(ROUND));
        let a = r * s(std::f64::consts::LN_2);
        let (a2, a4) = (a * a, a * a * (a * a));
        let a8 = a4 * a4;
        macro_rules! f {
            ($k:expr) => {
                s(EXP_SERIES[$k])
            };
        }
        let q03 = (f!(0) + f!(1) * a) + a2 * (f!(2) + f!(3) * a);
        let q47 = (f!(4) + f!(5) * a) + a2 * (f!(6) + f!(7) * a);
        let q811 = (f!(8) + f!(9) * a) + a2 * (f!(10) + f!(11) * a);
        let q1213 = f!(12) + f!(13) * a;
        let p = (q03 + a4 * q47) + a8 * (q811 + a4 * q1213);
        unsafe {
            let k = _mm256_sub_epi64(kk.bits(), s(ROUND).bits());
            V4::of_bits(_mm256_add_epi64(p.bits(), _mm256_slli_epi64::<52>(k)))
        }
    }
}

impl Lane for V4 {
    type Mask = V4;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        V4(unsafe { _mm256_set1_pd(x) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        V4(unsafe { _mm256_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn gt(self, o: Self) -> V4 {
        V4(unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn lt(self, o: Self) -> V4 {
        V4(unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn ne(self, o: Self) -> V4 {
        V4(unsafe { _mm256_cmp_pd::<_CMP_NEQ_UQ>(self.0, o.0) })
    }
    #[inline(always)]
    fn and(a: V4, b: V4) -> V4 {
        V4(unsafe { _mm256_and_pd(a.0, b.0) })
    }
    #[inline(always)]
    fn not(m: V4) -> V4 {
        V4(unsafe { _mm256_xor_pd(m.0, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) })
    }
    #[inline(always)]
    fn any(m: V4) -> bool {
        unsafe { _mm256_movemask_pd(m.0) != 0 }
    }
    #[inline(always)]
    fn select(m: V4, a: Self, b: Self) -> Self {
        V4(unsafe { _mm256_blendv_pd(b.0, a.0, m.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        V4(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        unsafe {
            let m = _mm256_set1_pd(-0.0);
            V4(_mm256_or_pd(_mm256_andnot_pd(m, self.0), _mm256_and_pd(m, sign.0)))
        }
    }
    /// `crate::dem::powers::pow`, lane by lane, its selects as blends.
    #[inline(always)]
    fn pow(self, y: Self) -> Self {
        let s = V4::splat;
        let (x, zero, one, inf) = (self, s(0.0), s(1.0), s(f64::INFINITY));
        let normal = x.ge(s(f64::MIN_POSITIVE));
        let safe = V4::select(V4::and(normal, x.lt(inf)), x, one);
        let t = y * safe.log2();
        // t.clamp(-1022, 1023), NaN kept: max and min return their second operand on NaN.
        let clamped = unsafe { V4(_mm256_min_pd(s(1023.0).0, _mm256_max_pd(s(-1022.0).0, t.0))) };
        let core = clamped.exp2();
        let v = V4::select(t.lt(s(-1022.0)), zero, V4::select(t.gt(s(1023.0)), inf, core));
        let at_inf = V4::select(y.gt(zero), inf, V4::select(y.lt(zero), zero, one));
        let v = V4::select(x.eq(inf), at_inf, v);
        V4::select(normal, v, V4::select(y.eq(zero), one, zero))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each operation of the AVX lanes against one f64, bit for bit, NaN, infinities,
    /// zeros and the powers' edges included (where this CPU has AVX2).
    #[test]
    fn avx_lanes_give_what_one_does_bit_for_bit() {
        if !crate::dem::cpu::v3() {
            eprintln!("no AVX2 here: nothing to compare");
            return;
        }
        let xs = [1.5, -0.0, 0.0, f64::NAN, 3.0e-300, 1e-310, f64::INFINITY, -2.25, 7.0, 0.37, 1e300, 2.0];
        let mut ys = vec![0.0, 0.5, -1.0, 1.7, 2.0, -0.3, 1030.0, -1030.0, f64::NAN, f64::INFINITY];
        ys.extend(xs);
        let same = |v: V4, x: f64| v.to_array().iter().all(|r| r.to_bits() == x.to_bits());
        for a in xs {
            for &b in &ys {
                // The operations are compiled into this function's caller only where the
                // features are on: call them through one that has them.
                #[target_feature(enable = "avx2,fma")]
                fn ops(a: f64, b: f64) -> [V4; 10] {
                    let (fa, fb) = (V4::splat(a), V4::splat(b));
                    [
                        fa + fb,
                        fa - fb,
                        fa * fb,
                        fa / fb,
                        -fa,
                        fa.sqrt(),
                        fa.abs(),
                        fa.copysign(fb),
                        fa.abs().pow(fb),
                        V4::select(fa.gt(fb), fa, fb),
                    ]
                }
                // SAFETY: v3() found AVX2 and FMA.
                let v = unsafe { ops(a, b) };
                let want = [a + b, a - b, a * b, a / b, -a, a.sqrt(), a.abs(), a.copysign(b), a.abs().pow(b), if a > b { a } else { b }];
                for (k, (v, w)) in v.iter().zip(want).enumerate() {
                    assert!(same(*v, w), "operation {k} on {a:e}, {b:e}: {:?} against {w:e}", v.to_array());
                }
            }
        }
    }
}
