//! The scalar trait: one bound for every numeric routine in the core.
//!
//! `Real` is implemented for `f32` (MCUs with a single-precision FPU) and `f64` (the host).
//! Elementary functions (`exp`, `ln`, `sqrt`, `ln_1p`, `exp_m1`, ...) come from nalgebra's
//! [`RealField`], which in a `no_std` build calls the `libm` crate; the
//! error function and its complement are added here, also from `libm`. Branch points of the
//! special functions that depend on the precision (where `erfc` underflows, where `exp(x^2)`
//! overflows) are constants of the trait.

use nalgebra::RealField;

/// A floating-point scalar the core can compute with: `f32` or `f64`.
pub trait Real: RealField + Copy + Default + core::fmt::Debug + core::fmt::Display {
    /// Machine epsilon (the distance from 1 to the next larger number).
    const EPS: Self;
    /// The smallest positive normal number.
    const TINY: Self;
    /// The largest finite number.
    const HUGE: Self;
    /// Positive infinity.
    const INF: Self;
    /// Not a number.
    const NAN: Self;
    /// Above this argument `erfcx(x)` switches from its table to its asymptotic series (where
    /// ten terms of the series are exact to the precision; at most the table's end, 26).
    const ERFCX_ASYMPTOTIC: Self;
    /// Veltkamp's splitting constant `2^ceil(p/2) + 1` (p the mantissa bits), for exact products.
    const SPLITTER: Self;

    /// `ln 2` split for Cody and Waite's reduction: a head with trailing zero bits (so that
    /// `k LN2_HI` is exact for the exponents `k` of the type) and the rest.
    const LN2_HI: Self;
    /// See [`LN2_HI`](Self::LN2_HI).
    const LN2_LO: Self;
    /// `1.5 2^p` (p the mantissa bits): `(v + M) - M` rounds `v` to an integer, `|v| < 2^(p-1)`.
    const ROUND_MAGIC: Self;
    /// Below this `|x|` the inline `exp` builds `2^k` from its bits (`k` a normal exponent).
    const EXP_INLINE_MAX: Self;
    /// Above this `x`, `exp(-x)` is exactly 0 (below half the smallest subnormal).
    const EXP_NEG_ZERO: Self;

    /// `2^k` for a normal exponent `k` (clamped into the normal range otherwise).
    fn pow2i(k: i32) -> Self;
    /// `(m, k)` with `self = m 2^k`, `m` in `[1, 2)`, for a positive normal `self`.
    fn split_exponent(self) -> (Self, i32);
    /// `self` rounded to the nearest integer (ties to even), as a value and as an `i32`, by
    /// [`ROUND_MAGIC`](Self::ROUND_MAGIC): the integer is read from the bits of `self + M`
    /// without a float-to-integer conversion. Exact for `|self| < 2^22`; beyond that (and for
    /// NaN or infinities) both are unspecified, so the caller tests the value's range first.
    fn round_small(self) -> (Self, i32);
    /// Converts a literal or an `f64` value (rounding to nearest for `f32`).
    fn cst(x: f64) -> Self;
    /// Converts to `f64` (exact for both implementations).
    fn to_f64(self) -> f64;
    /// Converts an integer, rounding to nearest (exactly as `x as f64` then [`cst`](Self::cst)
    /// for `|x| < 2^53`). On the Cortex-M4F the `f32` conversion of a value that fits `i32` is
    /// one instruction; through `f64` it is two software routines (about 70 instructions), and
    /// the encoder converts two integers a sample on every pass over its window.
    fn from_int(x: i64) -> Self;
    /// Converts a count.
    #[inline]
    fn count(n: usize) -> Self {
        match i64::try_from(n) {
            Ok(k) => Self::from_int(k),
            Err(_) => Self::cst(n as f64),
        }
    }
    /// The error function, erf(x) = 2/sqrt(pi) Int_0^x exp(-t^2) dt.
    fn erf(self) -> Self;
    /// The complementary error function 1 - erf(x), accurate in the upper tail.
    fn erfc(self) -> Self;
    /// `true` for NaN.
    #[inline]
    #[allow(clippy::eq_op)]
    fn is_nan(self) -> bool {
        self != self
    }
    /// `true` when the value is neither infinite nor NaN.
    #[inline]
    fn finite(self) -> bool {
        self.is_finite()
    }
    /// The largest power of two not above `self`, for a positive finite `self` (subnormals
    /// included): a scale that multiplies and divides exactly. `+inf` for `+inf` or NaN, 0 for
    /// 0; the sign is dropped.
    fn pow2_floor(self) -> Self;
}

impl Real for f64 {
    const EPS: Self = f64::EPSILON;
    const TINY: Self = f64::MIN_POSITIVE;
    const HUGE: Self = f64::MAX;
    const INF: Self = f64::INFINITY;
    const NAN: Self = f64::NAN;
    const ERFCX_ASYMPTOTIC: Self = 26.0;
    const SPLITTER: Self = 134217729.0;
    const LN2_HI: Self = 6.93147180369123816490e-01;
    const LN2_LO: Self = 1.90821492927058770002e-10;
    const ROUND_MAGIC: Self = 6_755_399_441_055_744.0;
    const EXP_INLINE_MAX: Self = 700.0;
    const EXP_NEG_ZERO: Self = 746.0;

    #[inline]
    fn pow2i(k: i32) -> Self {
        f64::from_bits(((k + 1023).clamp(1, 2046) as u64) << 52)
    }
    #[inline]
    fn round_small(self) -> (Self, i32) {
        let t = self + Self::ROUND_MAGIC;
        // t = 2^52 + 2^51 + k has M's exponent, so their bits differ by k
        let k = t.to_bits().wrapping_sub(Self::ROUND_MAGIC.to_bits()) as i64 as i32;
        (t - Self::ROUND_MAGIC, k)
    }
    fn split_exponent(self) -> (Self, i32) {
        let bits = self.to_bits();
        let k = ((bits >> 52) & 0x7ff) as i32 - 1023;
        (f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | (1023 << 52)), k)
    }

    #[inline]
    fn from_int(x: i64) -> Self {
        x as f64
    }
    #[inline]
    fn cst(x: f64) -> Self {
        x
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline]
    fn erf(self) -> Self {
        libm::erf(self)
    }
    #[inline]
    fn erfc(self) -> Self {
        libm::erfc(self)
    }
    #[inline]
    fn pow2_floor(self) -> Self {
        let bits = self.to_bits();
        let exponent = bits & 0x7ff0_0000_0000_0000;
        if exponent != 0 {
            // NaN has a non-zero mantissa under the all-ones exponent: map it to +inf
            return if exponent == 0x7ff0_0000_0000_0000 {
                f64::INFINITY
            } else {
                f64::from_bits(exponent)
            };
        }
        let mantissa = bits & 0x000f_ffff_ffff_ffff;
        // a subnormal: its highest set bit (none for 0)
        mantissa.checked_ilog2().map_or(0.0, |e| f64::from_bits(1 << e))
    }
}

impl Real for f32 {
    const EPS: Self = f32::EPSILON;
    const TINY: Self = f32::MIN_POSITIVE;
    const HUGE: Self = f32::MAX;
    const INF: Self = f32::INFINITY;
    const NAN: Self = f32::NAN;
    const ERFCX_ASYMPTOTIC: Self = 9.0;
    const SPLITTER: Self = 4097.0;
    const LN2_HI: Self = 6.931_381_225_6e-01;
    const LN2_LO: Self = 9.058_000_614_5e-06;
    const ROUND_MAGIC: Self = 12_582_912.0;
    const EXP_INLINE_MAX: Self = 87.0;
    const EXP_NEG_ZERO: Self = 104.0;

    #[inline]
    fn pow2i(k: i32) -> Self {
        f32::from_bits(((k + 127).clamp(1, 254) as u32) << 23)
    }
    #[inline]
    fn round_small(self) -> (Self, i32) {
        let t = self + Self::ROUND_MAGIC;
        // t = 2^23 + 2^22 + k has M's exponent, so their bits differ by k
        let k = t.to_bits().wrapping_sub(Self::ROUND_MAGIC.to_bits()) as i32;
        (t - Self::ROUND_MAGIC, k)
    }
    fn split_exponent(self) -> (Self, i32) {
        let bits = self.to_bits();
        let k = ((bits >> 23) & 0xff) as i32 - 127;
        (f32::from_bits((bits & 0x007f_ffff) | (127 << 23)), k)
    }

    #[inline]
    fn from_int(x: i64) -> Self {
        // Both arms give the same (correctly rounded) value, and LLVM, seeing that, merges
        // them into the i64 one: on the Cortex-M4F a software `__aeabi_l2f` (about 60
        // instructions) for every count and time of every pass, a quarter of the stream's
        // instructions (measured under QEMU). The barrier keeps the i32 arm one `VCVT`.
        match i32::try_from(x) {
            Ok(v) => core::hint::black_box(v) as f32,
            Err(_) => x as f32,
        }
    }
    #[inline]
    fn cst(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline]
    fn erf(self) -> Self {
        libm::erff(self)
    }
    #[inline]
    fn erfc(self) -> Self {
        libm::erfcf(self)
    }
    #[inline]
    fn pow2_floor(self) -> Self {
        let bits = self.to_bits();
        let exponent = bits & 0x7f80_0000;
        if exponent != 0 {
            return if exponent == 0x7f80_0000 { f32::INFINITY } else { f32::from_bits(exponent) };
        }
        let mantissa = bits & 0x007f_ffff;
        mantissa.checked_ilog2().map_or(0.0, |e| f32::from_bits(1 << e))
    }
}

#[cfg(test)]
mod tests {
    use super::Real;

    #[test]
    fn pow2_floor_is_the_power_of_two_at_or_below() {
        for (x, want) in [
            (1.0, 1.0),
            (1.5, 1.0),
            (0.75, 0.5),
            (3.0e-10, 2f64.powi(-32)),
            (f64::MAX, 2f64.powi(1023)),
            (f64::MIN_POSITIVE, f64::MIN_POSITIVE),
            (5e-324, 5e-324),
            (3e-320, f64::from_bits(1 << 12)),
            (0.0, 0.0),
            (-3.0, 2.0),
            (f64::INFINITY, f64::INFINITY),
            (f64::NAN, f64::INFINITY),
        ] {
            assert_eq!(x.pow2_floor(), want, "{x:e}");
        }
        for (x, want) in [(1.5_f32, 1.0), (f32::MAX, 2f32.powi(127)), (1e-45, 1e-45), (0.0, 0.0)] {
            assert_eq!(x.pow2_floor(), want, "{x:e}");
        }
        assert_eq!(f32::NAN.pow2_floor(), f32::INFINITY);
        // every positive finite value lies in [p, 2p)
        for x in [1e-300, 7.0, 1e300, 1e-310] {
            let p = x.pow2_floor();
            assert!(p <= x && x < 2.0 * p, "{x:e}");
        }
    }

    #[test]
    fn round_small_is_round_ties_even_with_its_integer() {
        let limit = f64::from(1 << 22);
        let mut xs = std::vec![0.0, -0.0, 0.5, 1.5, 2.5, -0.5, -1.5, -2.5, 0.49999999999999994];
        xs.extend([limit - 1.0, limit - 0.5, 1.0 - limit, 0.5 - limit, 31.4999, -31.5000001]);
        xs.extend((0..2000).map(|i| f64::from(i - 1000) * 0.3173 + 1e-9 * f64::from(i)));
        for x in xs {
            let (r, k) = x.round_small();
            assert_eq!(r, x.round_ties_even(), "{x}");
            assert_eq!(f64::from(k), r, "{x}");
            let x32 = x as f32;
            let (r32, k32) = x32.round_small();
            assert_eq!(r32, x32.round_ties_even(), "{x32}");
            assert_eq!(k32 as f32, r32, "{x32}");
        }
    }

    #[test]
    fn exp_of_minus_exp_neg_zero_is_zero() {
        // the lane kernel relies on the kernel's exp(-x) (fastmath::exp, which hands |x| above
        // EXP_INLINE_MAX to libm) being exactly 0 from here on; the smallest subnormal is
        // exp(-744.44) in f64, exp(-103.28) in f32, so not much below either
        use crate::fastmath::exp;
        for x in [f64::EXP_NEG_ZERO, f64::EXP_NEG_ZERO + 0.5, 1e4, f64::INFINITY] {
            assert_eq!(exp(-x), 0.0, "{x}");
        }
        assert!(exp(-744.0_f64) > 0.0);
        for x in [f32::EXP_NEG_ZERO, f32::EXP_NEG_ZERO + 0.5, 1e4, f32::INFINITY] {
            assert_eq!(exp(-x), 0.0, "{x}");
        }
        assert!(exp(-103.0_f32) > 0.0);
    }
}
