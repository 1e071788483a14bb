//! Powers x^y = 2^(y log2 x) for the superquadric gauge, written without branches or
//! tables, so that four run side by side in vector registers ([`crate::dem::lanes`]) and one
//! gives the same bits as four. The gauge takes five a point, two points a contact; libm's
//! log2 and exp2, called one value at a time, were two thirds of its evaluation. Their
//! accuracy is libm's log2-then-exp2's (measured 4.4e-15 against `powf` at worst, libm's
//! pair 4.5e-15, for |y log2 x| up to 60): both round y log2 x, whose error 2^(y log2 x)
//! then magnifies.
//!
//! log2: x = 2^e m with m in [sqrt(1/2), sqrt(2)), and ln m = 2 atanh(t), t = (m - 1) /
//! (m + 1), |t| <= 0.172, by its series to t^21 (the next term is under 1e-19 of the
//! first). exp2: y = k + r with k = round(y), r in [-1/2, 1/2], and 2^r = e^(r ln 2) by its
//! series to the 13th power (the rest under 5e-18). Both series are summed in Estrin's
//! order, which waits on four multiplications where Horner's would wait on a dozen.

/// The bits of sqrt(1/2): x's bits less these, shifted down 52, are the exponent e that puts
/// x / 2^e in [sqrt(1/2), sqrt(2)).
pub(super) const SQRT_HALF_BITS: u64 = 0x3FE6_A09E_667F_3BCD;
/// 1.5 * 2^52: added to a value under 2^51 in size it leaves round(value) in the low bits of
/// the sum, and subtracted again the value rounded to an integer (round half to even).
pub(super) const ROUND: f64 = 6_755_399_441_055_744.0;

/// 1024 << 52: the bits' offset that keeps the exponent's shift logical.
pub(super) const OFFSET: u64 = 1024 << 52;
/// 1 / (2k + 1), k = 0..10: the series of atanh(t) / t in t^2.
pub(super) const LOG2_SERIES: [f64; 11] = [
    1.0,
    1.0 / 3.0,
    1.0 / 5.0,
    1.0 / 7.0,
    1.0 / 9.0,
    1.0 / 11.0,
    1.0 / 13.0,
    1.0 / 15.0,
    1.0 / 17.0,
    1.0 / 19.0,
    1.0 / 21.0,
];
/// 1 / k!, k = 0..13: the series of e^a.
pub(super) const EXP_SERIES: [f64; 14] = [
    1.0,
    1.0,
    1.0 / 2.0,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5040.0,
    1.0 / 40320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];
/// 2 / ln 2: ln m / ln 2 = (2 / ln 2) atanh(t).
pub(super) const TWO_OVER_LN2: f64 = 2.0 / std::f64::consts::LN_2;

/// log2 x for a finite, normal x > 0 (elsewhere an unspecified value: [`pow`] keeps such x
/// away).
#[inline(always)]
pub(super) fn log2(x: f64) -> f64 {
    // The exponent by a logical shift of the bits offset by 1024 << 52, which keeps them
    // positive (AVX2 has no arithmetic shift of 64-bit lanes): e + 1024.
    let b = x.to_bits();
    let biased = b.wrapping_sub(SQRT_HALF_BITS).wrapping_add(OFFSET) >> 52;
    let m = f64::from_bits(b.wrapping_sub(biased << 52).wrapping_add(OFFSET));
    // e as f64 by the rounding constant's bits (there is no vector i64-to-f64 conversion in
    // AVX2).
    let ef = f64::from_bits(ROUND.to_bits().wrapping_add(biased).wrapping_sub(1024)) - ROUND;
    let f = m - 1.0;
    let t = f / (2.0 + f);
    let z = t * t;
    let (z2, z4) = (z * z, z * z * (z * z));
    let z8 = z4 * z4;
    const C: [f64; 11] = LOG2_SERIES;
    let p03 = (C[0] + C[1] * z) + z2 * (C[2] + C[3] * z);
    let p47 = (C[4] + C[5] * z) + z2 * (C[6] + C[7] * z);
    let p810 = (C[8] + C[9] * z) + z2 * C[10];
    let p = p03 + z4 * p47 + z8 * p810;
    // ln m / ln 2 = (2 / ln 2) t p.
    ef + t * TWO_OVER_LN2 * p
}

/// 2^y for y in [-1022, 1023] (elsewhere an unspecified value: [`pow`] keeps such y away).
#[inline(always)]
pub(super) fn exp2(y: f64) -> f64 {
    let kk = y + ROUND;
    let r = y - (kk - ROUND);
    let a = r * std::f64::consts::LN_2;
    let (a2, a4) = (a * a, a * a * (a * a));
    let a8 = a4 * a4;
    const F: [f64; 14] = EXP_SERIES;
    let q03 = (F[0] + F[1] * a) + a2 * (F[2] + F[3] * a);
    let q47 = (F[4] + F[5] * a) + a2 * (F[6] + F[7] * a);
    let q811 = (F[8] + F[9] * a) + a2 * (F[10] + F[11] * a);
    let q1213 = F[12] + F[13] * a;
    let p = (q03 + a4 * q47) + a8 * (q811 + a4 * q1213);
    // Times 2^k: k added to the exponent's bits (p lies in [2^-1/2, 2^1/2], and the range
    // of y keeps the sum a normal number).
    let k = kk.to_bits().wrapping_sub(ROUND.to_bits());
    f64::from_bits(p.to_bits().wrapping_add(k << 52))
}

/// x^y for x >= 0: 1 where y = 0; 0 where x is 0 or below, or NaN, and y is not 0 (the
/// gauge's convention, which a select in its caller may override); 0 where the power
/// underflows below 2^-1022 and infinity where it overflows; infinity, 0 or 1 at x =
/// infinity as y is above, below or at 0. Each case is a select, computed for every value.
#[inline(always)]
pub fn pow(x: f64, y: f64) -> f64 {
    let safe = if x >= f64::MIN_POSITIVE && x < f64::INFINITY { x } else { 1.0 };
    let t = y * log2(safe);
    let core = exp2(t.clamp(-1022.0, 1023.0));
    let v = if t < -1022.0 {
        0.0
    } else if t > 1023.0 {
        f64::INFINITY
    } else {
        core
    };
    let at_inf = if y > 0.0 {
        f64::INFINITY
    } else if y < 0.0 {
        0.0
    } else {
        1.0
    };
    let v = if x == f64::INFINITY { at_inf } else { v };
    // Subnormal x: as 0 (a gauge's coordinate of 1e-308 of a half-axis is on its plane).
    if x >= f64::MIN_POSITIVE {
        v
    } else if y == 0.0 {
        1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rng(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Against libm's powf over the gauge's range and beyond: relative error within 1e-15 per
    /// unit of |y log2 x| (at least 1), as libm's own log2-then-exp2 (whose error grows with
    /// the exponent in the same way).
    #[test]
    fn pow_matches_libm_to_rounding_of_the_exponent() {
        let mut seed = 99u64;
        let (mut worst, mut libm) = (0.0f64, 0.0f64);
        for _ in 0..200_000 {
            let x = 10f64.powf(-8.0 + 10.0 * rng(&mut seed));
            let y = -3.0 + 6.0 * rng(&mut seed);
            let exact = x.powf(y);
            let err = ((pow(x, y) - exact) / exact).abs();
            let scale = (y * x.log2()).abs().max(1.0);
            worst = worst.max(err / scale);
            libm = libm.max((((y * x.log2()).exp2() - exact) / exact).abs() / scale);
        }
        assert!(worst < 1e-15, "worst relative error per unit of the exponent {worst:e} (libm's {libm:e})");
        // The log alone to an absolute 5e-16 (4 units in the last place at 1/2), the power
        // of 2 alone to a relative 5e-16.
        for _ in 0..100_000 {
            let x = 0.5 + rng(&mut seed);
            assert!((log2(x) - x.log2()).abs() < 5e-16, "log2({x})");
            let y = -40.0 + 80.0 * rng(&mut seed);
            assert!(((exp2(y) - y.exp2()) / y.exp2()).abs() < 5e-16, "exp2({y})");
        }
    }

    #[test]
    fn pow_is_exact_where_it_should_be_and_keeps_its_edges() {
        for x in [1e-300, 0.3, 1.0, 2.0, 7.5, 1e300] {
            assert_eq!(pow(x, 0.0), 1.0);
        }
        for y in [-2.5, -1.0, 0.25, 1.0, 3.0, 60.0] {
            assert_eq!(pow(1.0, y), 1.0);
            assert_eq!(pow(0.0, y), 0.0);
            assert_eq!(pow(-1.0, y), 0.0);
            assert_eq!(pow(f64::NAN, y), 0.0);
        }
        assert_eq!(pow(0.0, 0.0), 1.0);
        assert_eq!(pow(2.0, 3.0), 8.0);
        assert_eq!(pow(4.0, 0.5), 2.0);
        assert_eq!(pow(0.5, -10.0), 1024.0);
        assert_eq!(pow(2.0, -1030.0), 0.0);
        assert_eq!(pow(2.0, 1030.0), f64::INFINITY);
        assert_eq!(pow(f64::INFINITY, 0.5), f64::INFINITY);
        assert_eq!(pow(f64::INFINITY, -0.5), 0.0);
        assert_eq!(pow(f64::INFINITY, 0.0), 1.0);
        assert!(pow(3.0, f64::NAN).is_nan());
        // The ends of the exponent's range stay normal numbers.
        assert_eq!(pow(2.0, -1022.0), f64::MIN_POSITIVE);
        assert_eq!(pow(2.0, 1023.0), 2f64.powi(1023));
    }
}
