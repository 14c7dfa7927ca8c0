//! `exp` and `ln` written out for the inner loops of the uniform + Gaussian kernel and of the
//! mixture's log-sum-exp.
//!
//! The `libm` calls cost 7-10 ns each and are opaque to the optimiser; these are short
//! straight-line polynomials that inline into the loop (no call, no table), so the compiler
//! can interleave them with the rest of a sample's arithmetic. Accuracy (tested against
//! `libm` over their ranges in the unit tests below, and through the kernel's mpmath vectors):
//! `exp` within 2 ulp, `ln` within 2 ulp absolute in `ln x` (relative to `max(1, |ln x|)`);
//! outside the ranges they serve (`|x| > 700`, 87 in f32, for `exp`, non-normal `x` for `ln`) they fall
//! back to `libm`, so every input gets the libm answer's meaning (NaN, `inf`, 0, subnormals).
//!
//! - `exp(x) = 2^k exp(r)`, `k = round(x / ln 2)` by the round-to-nearest trick
//!   (`(v + 1.5 2^p) - 1.5 2^p`), `r = x - k ln2_hi - k ln2_lo` (Cody and Waite: `ln2_hi` has
//!   enough trailing zero bits that `k ln2_hi` is exact), `|r| <= ln2 / 2`, and `exp(r)` by its
//!   Taylor polynomial of degree 13 (f64; the first omitted term is below 4e-18) or 7 (f32,
//!   5e-9), summed by Estrin's scheme; `2^k` is built from its bits.
//! - `ln(x) = k ln 2 + ln m`, `x = 2^k m` with `m` in `[sqrt(1/2), sqrt 2)` from the bits, and
//!   `ln m = 2 atanh(s) = 2 s sum_n s^(2n) / (2n + 1)`, `s = (m - 1) / (m + 1)`, `|s| <= 0.1716`:
//!   eleven terms in f64 (the first omitted below 1.5e-17 relative), five in f32.

use crate::Real;

/// `exp(x)`; see the module doc.
#[inline]
pub(crate) fn exp<T: Real>(x: T) -> T {
    if !(x.abs() <= T::EXP_INLINE_MAX) {
        return x.exp();
    }
    exp_in_range(x)
}

/// `exp(x)` for `|x| <= EXP_INLINE_MAX` (the caller's promise; outside, `2^k` is clamped and
/// the value wrong): no branch, for loops the compiler vectorises.
#[inline]
pub(crate) fn exp_in_range<T: Real>(x: T) -> T {
    // k = round(x / ln 2) as a value and an integer (|k| <= 1010 < 2^22)
    let (kf, k) = (x * T::cst(core::f64::consts::LOG2_E)).round_small();
    let r = (x - kf * T::LN2_HI) - kf * T::LN2_LO;
    let r2 = r * r;
    let r4 = r2 * r2;
    let c = |v: f64| T::cst(v);
    let p = if T::EPS < T::cst(1e-10) {
        // degree 13: 1/n! for n = 0..13
        let p01 = c(1.0) + r;
        let p23 = c(0.5) + c(1.0 / 6.0) * r;
        let p45 = c(1.0 / 24.0) + c(1.0 / 120.0) * r;
        let p67 = c(1.0 / 720.0) + c(1.0 / 5040.0) * r;
        let p89 = c(1.0 / 40320.0) + c(1.0 / 362_880.0) * r;
        let p1011 = c(1.0 / 3_628_800.0) + c(1.0 / 39_916_800.0) * r;
        let p1213 = c(1.0 / 479_001_600.0) + c(1.0 / 6_227_020_800.0) * r;
        let q0 = p01 + p23 * r2;
        let q1 = p45 + p67 * r2;
        let q2 = p89 + p1011 * r2;
        let s0 = q0 + q1 * r4;
        let s1 = q2 + p1213 * r4;
        s0 + s1 * (r4 * r4)
    } else {
        let p01 = c(1.0) + r;
        let p23 = c(0.5) + c(1.0 / 6.0) * r;
        let p45 = c(1.0 / 24.0) + c(1.0 / 120.0) * r;
        let p67 = c(1.0 / 720.0) + c(1.0 / 5040.0) * r;
        (p01 + p23 * r2) + (p45 + p67 * r2) * r4
    };
    p * T::pow2i(k)
}

/// `ln(x)`; see the module doc.
#[inline]
pub(crate) fn ln<T: Real>(x: T) -> T {
    if !(x >= T::TINY && x <= T::HUGE) {
        return x.ln();
    }
    ln_normal(x)
}

/// `ln(x)` for a positive normal finite `x` (the caller's promise): no branch.
#[inline]
pub(crate) fn ln_normal<T: Real>(x: T) -> T {
    let (m, k) = x.split_exponent();
    // m in [1, 2): fold [sqrt 2, 2) onto [sqrt(1/2), 1)
    let big = m > T::cst(core::f64::consts::SQRT_2);
    let m = if big { m * T::cst(0.5) } else { m };
    let k = if big { k + 1 } else { k };
    let f = m - T::one();
    let s = f / (T::cst(2.0) + f);
    let z = s * s;
    let c = |v: f64| T::cst(v);
    let series = if T::EPS < T::cst(1e-10) {
        // sum_{n=0}^{10} z^n / (2n + 1), Estrin
        let z2 = z * z;
        let z4 = z2 * z2;
        let a01 = c(1.0) + c(1.0 / 3.0) * z;
        let a23 = c(1.0 / 5.0) + c(1.0 / 7.0) * z;
        let a45 = c(1.0 / 9.0) + c(1.0 / 11.0) * z;
        let a67 = c(1.0 / 13.0) + c(1.0 / 15.0) * z;
        let a89 = c(1.0 / 17.0) + c(1.0 / 19.0) * z;
        let a10 = c(1.0 / 21.0);
        let b0 = a01 + a23 * z2;
        let b1 = a45 + a67 * z2;
        let b2 = a89 + a10 * z2;
        (b0 + b1 * z4) + b2 * (z4 * z4)
    } else {
        let z2 = z * z;
        (c(1.0) + c(1.0 / 3.0) * z)
            + (c(1.0 / 5.0) + c(1.0 / 7.0) * z) * z2
            + c(1.0 / 9.0) * z2 * z2
    };
    // from_int: one instruction in f32 (an i32 to f32 conversion), not two software routines
    // through f64 on the Cortex-M4F; the same value (k is exact in either type)
    let kf = T::from_int(i64::from(k));
    kf * T::LN2_HI + ((s + s) * series + kf * T::LN2_LO)
}

/// `libm`'s `fmax(x, y)`: `y` where `x` is NaN or below `y`, `x` otherwise (so
/// `max(-0, 0) = -0`), bit for bit, as a compare and a select. `Real::max` is core's `maxnum`,
/// which the Cortex-M4F (no `vmaxnm`) lowers to a call of that very `fmaxf` (10 to 15
/// instructions beside the call; three a sample on the kernel's central path); x86-64 lowers it
/// inline, with the same values except that the sign of a zero from two equal zeros is left
/// open (no such zero reaches the kernel's `max` and `min`: a difference of equal values is +0).
#[inline]
pub(crate) fn max<T: Real>(x: T, y: T) -> T {
    if x.is_nan() || x < y { y } else { x }
}

/// `libm`'s `fmin(x, y)`: `x` where `y` is NaN or `x` is below `y`, `y` otherwise (so
/// `min(-0, 0) = 0`), bit for bit; see [`max`].
#[inline]
pub(crate) fn min<T: Real>(x: T, y: T) -> T {
    if y.is_nan() || x < y { x } else { y }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps_f64(a: f64, b: f64) -> f64 {
        ((a - b) / b.abs().max(f64::MIN_POSITIVE)).abs() / f64::EPSILON
    }

    #[test]
    fn exp_matches_libm_to_two_ulp() {
        let mut worst: f64 = 0.0;
        for i in 0..=200_000 {
            let x = -700.0 + 1400.0 * f64::from(i) / 200_000.0;
            worst = worst.max(ulps_f64(exp(x), libm::exp(x)));
        }
        for i in 0..=20_000 {
            let x = -1.0 + 2.0 * f64::from(i) / 20_000.0;
            worst = worst.max(ulps_f64(exp(x), libm::exp(x)));
        }
        assert!(worst <= 2.0, "exp: {worst} ulp");
        let mut worst32: f64 = 0.0;
        for i in 0..=100_000 {
            let x = -87.0 + 174.0 * (i as f32) / 100_000.0;
            let (a, b) = (f64::from(exp(x)), f64::from(libm::expf(x)));
            worst32 = worst32.max(((a - b) / b).abs() / f64::from(f32::EPSILON));
        }
        assert!(worst32 <= 2.0, "expf: {worst32} ulp");
    }

    #[test]
    fn ln_matches_libm_to_two_ulp_absolute() {
        let mut worst: f64 = 0.0;
        let mut x = 1e-300_f64;
        while x < 1e300 {
            for t in [1.0, 1.1, 1.37, 1.414, 1.4143, 1.7, 1.999] {
                let y = x * t;
                let err = (ln(y) - libm::log(y)).abs() / libm::log(y).abs().max(1.0);
                worst = worst.max(err / f64::EPSILON);
            }
            x *= 1.9;
        }
        for i in 1..=100_000 {
            let y = 0.4 + 1.2 * f64::from(i) / 100_000.0;
            let err = (ln(y) - libm::log(y)).abs() / libm::log(y).abs().max(1.0);
            worst = worst.max(err / f64::EPSILON);
        }
        assert!(worst <= 2.0, "ln: {worst} ulp");
        let mut worst32: f64 = 0.0;
        for i in 1..=100_000 {
            let y = 1e-30_f32 * 1.0007_f32.powi(i);
            if !y.is_finite() {
                break;
            }
            let (a, b) = (f64::from(ln(y)), f64::from(libm::logf(y)));
            worst32 = worst32.max((a - b).abs() / b.abs().max(1.0) / f64::from(f32::EPSILON));
        }
        assert!(worst32 <= 2.0, "lnf: {worst32} ulp");
    }

    #[test]
    fn max_and_min_are_libms_bit_for_bit() {
        let v = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-310,
            f64::MAX,
            0.875,
        ];
        for &x in &v {
            for &y in &v {
                assert_eq!(max(x, y).to_bits(), libm::fmax(x, y).to_bits(), "max({x}, {y})");
                assert_eq!(min(x, y).to_bits(), libm::fmin(x, y).to_bits(), "min({x}, {y})");
                let (a, b) = (x as f32, y as f32);
                assert_eq!(max(a, b).to_bits(), libm::fmaxf(a, b).to_bits(), "maxf({a}, {b})");
                assert_eq!(min(a, b).to_bits(), libm::fminf(a, b).to_bits(), "minf({a}, {b})");
                // and what the kernel called before, Real's max and min (core's maxnum and minnum:
                // libm's on the M4F, inline on x86-64, where the sign of a zero result from
                // equal zeros is left open): the same values, NaN where they give NaN
                let same = |p: f64, q: f64| p == q || (p.is_nan() && q.is_nan());
                assert!(same(max(x, y), nalgebra::RealField::max(x, y)), "max({x}, {y})");
                assert!(same(min(x, y), nalgebra::RealField::min(x, y)), "min({x}, {y})");
            }
        }
    }

    #[test]
    fn out_of_range_inputs_get_the_libm_answers() {
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -800.0, 710.0] {
            let (a, b) = (exp(x), libm::exp(x));
            assert!(a == b || (a.is_nan() && b.is_nan()), "exp({x})");
        }
        for x in [f64::NAN, f64::INFINITY, 0.0, -1.0, 1e-310, -0.0] {
            let (a, b) = (ln(x), libm::log(x));
            assert!(a == b || (a.is_nan() && b.is_nan()), "ln({x})");
        }
        assert_eq!(exp(0.0_f64), 1.0);
        assert_eq!(ln(1.0_f64), 0.0);
        assert_eq!(ln(1.0_f32), 0.0);
    }
}
