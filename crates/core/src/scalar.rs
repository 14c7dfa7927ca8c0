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
    /// Above this argument `erfcx(x)` switches from `exp(x^2) erfc(x)` to its asymptotic series
    /// (just below where `exp(x^2)` would overflow and `erfc(x)` would lose to subnormals).
    const ERFCX_ASYMPTOTIC: Self;
    /// Veltkamp's splitting constant `2^ceil(p/2) + 1` (p the mantissa bits), for exact products.
    const SPLITTER: Self;

    /// Converts a literal or an `f64` value (rounding to nearest for `f32`).
    fn cst(x: f64) -> Self;
    /// Converts to `f64` (exact for both implementations).
    fn to_f64(self) -> f64;
    /// Converts a count.
    #[inline]
    fn count(n: usize) -> Self {
        Self::cst(n as f64)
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
}
