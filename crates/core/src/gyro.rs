//! The angular-rate sensor (gyro): the rate by maximum likelihood over a window.
//!
//! `y_i = M omega + b + e_i`, `e ~ uniform(+-d) + N(0, sigma^2)` (METHOD.md sections 1-3), with
//! the scale factor `M`, the bias `b` and the half-step `d` known from calibration. The location
//! `mu = M omega + b` is fitted by [`UniformGaussLocation`](crate::UniformGaussLocation) (jointly with `ln sigma`, or with
//! `sigma` fixed), and
//!
//! ```text
//! omega = (mu - b) / M,        Var(omega) = Var(mu) / M^2
//! ```
//!
//! with `Var(mu)` the inverse observed information (see [`crate::location`] for the collapse
//! and identifiability fallbacks).

use crate::Real;
use crate::affine::{Affine, affine_sensor, nonzero};
use crate::error::Error;
use crate::estimate::Estimate;

/// The gyro's rate estimator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gyro<T> {
    affine: Affine<T>,
}

affine_sensor!(Gyro);

impl<T: Real> Gyro<T> {
    /// A gyro with output half-step `half_width` (`d`), scale factor `M` (output units per
    /// rad/s) and bias `b` (output units); `sigma` estimated.
    ///
    /// # Errors
    /// `InvalidParameter` for `half_width` not finite and positive, `scale_factor` zero or not
    /// finite, `bias` not finite.
    pub fn new(half_width: T, scale_factor: T, bias: T) -> Result<Self, Error> {
        let m = nonzero("scale_factor", scale_factor)?;
        Ok(Self { affine: Affine::new(half_width, m, bias)? })
    }

    /// The Cramér-Rao bound on the variance of the rate from `n` samples at noise `sigma`.
    pub fn crlb(&self, sigma: T, n: usize) -> T {
        self.affine.crlb(sigma, n)
    }

    /// The rate from the window `y`, from the previous estimate `warm` when given (its rate and
    /// noise scale are the starting values).
    ///
    /// # Errors
    /// `TooFewSamples` for an empty window, `NonFiniteSample` for a NaN or infinite sample.
    #[inline]
    pub fn estimate(&self, y: &[T], warm: Option<&Estimate<T>>) -> Result<Estimate<T>, Error> {
        self.affine.fit(y, warm)
    }
}
