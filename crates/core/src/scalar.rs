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
}
