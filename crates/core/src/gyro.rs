//! The angular-rate sensor (gyro): the rate by maximum likelihood over a window.
//!
//! `y_i = M omega + b + e_i`, `e ~ uniform(+-d) + N(0, sigma^2)` (METHOD.md sections 1-3), with
//! the scale factor `M`, the bias `b` and the half-step `d` known from calibration. The location
//! `mu = M omega + b` is fitted by [`UniformGaussLocation`] (jointly with `ln sigma`, or with
//! `sigma` fixed), and
//!
//! ```text
//! omega = (mu - b) / M,        Var(omega) = Var(mu) / M^2
//! ```
//!
//! with `Var(mu)` the inverse observed information (see [`crate::location`] for the collapse
//! and identifiability fallbacks).

use crate::Real;
use crate::error::{Error, Reason, finite};
use crate::estimate::{Estimate, FitOptions, NoiseScale};
use crate::location::{Start, UniformGaussLocation};

/// The gyro's rate estimator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gyro<T> {
    location: UniformGaussLocation<T>,
    scale_factor: T,
    bias: T,
}

/// Checks a scale factor: finite and non-zero.
pub(crate) fn nonzero<T: Real>(name: &'static str, x: T) -> Result<T, Error> {
    let x = finite(name, x)?;
    if x == T::zero() { Err(Error::invalid(name, Reason::Zero)) } else { Ok(x) }
}

impl<T: Real> Gyro<T> {
    /// A gyro with output half-step `half_width` (`d`), scale factor `M` (output units per
    /// rad/s) and bias `b` (output units); `sigma` estimated.
    ///
    /// # Errors
    /// `InvalidParameter` for `half_width` not finite and positive, `scale_factor` zero or not
    /// finite, `bias` not finite.
    pub fn new(half_width: T, scale_factor: T, bias: T) -> Result<Self, Error> {
        Ok(Self {
            location: UniformGaussLocation::new(half_width)?,
            scale_factor: nonzero("scale_factor", scale_factor)?,
            bias: finite("bias", bias)?,
        })
    }

    /// How `sigma` (output units) is treated.
    ///
    /// # Errors
    /// `InvalidParameter { name: "sigma" }` for a given `sigma` that is not finite and positive.
    pub fn with_noise(mut self, noise: NoiseScale<T>) -> Result<Self, Error> {
        self.location = self.location.with_noise(noise)?;
        Ok(self)
    }

    /// The fit options.
    #[must_use]
    pub fn with_options(mut self, options: FitOptions<T>) -> Self {
        self.location = self.location.with_options(options);
        self
    }

    /// The location estimator underneath.
    pub fn location(&self) -> &UniformGaussLocation<T> {
        &self.location
    }

    /// The Cramér-Rao bound on the variance of the rate from `n` samples at noise `sigma`.
    pub fn crlb(&self, sigma: T, n: usize) -> T {
        self.location.expected_variance(sigma, n) / (self.scale_factor * self.scale_factor)
    }

    /// The rate from the window `y`, from the previous estimate `warm` when given (its rate and
    /// noise scale are the starting values).
    ///
    /// # Errors
    /// `TooFewSamples` for an empty window, `NonFiniteSample` for a NaN or infinite sample.
    pub fn estimate(&self, y: &[T], warm: Option<&Estimate<T>>) -> Result<Estimate<T>, Error> {
        let m = self.scale_factor;
        let start = warm.map(|e| Start {
            location: m * e.value + self.bias,
            sigma: Some(e.noise_scale).filter(|s| s.finite() && *s > T::zero()),
        });
        let loc = self.location.fit(y, start)?;
        Estimate { value: (loc.value - self.bias) / m, variance: loc.variance / (m * m), ..loc }
            .checked()
    }
}
