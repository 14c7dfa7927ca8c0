//! The tangential accelerometer: angular acceleration over a window, and rate increments.
//!
//! `y_i = M R alpha + b + e_i`, `e ~ uniform(+-d) + N(0, sigma^2)`, `a_t = R d omega / dt`
//! (METHOD.md section 3). The sensor carries no information about a constant rate: it enters
//! through a dynamic model. Over a window the angular acceleration `alpha` is a location fitted
//! by [`UniformGaussLocation`](crate::UniformGaussLocation):
//!
//! ```text
//! alpha = (mu - b) / (M R),          Var(alpha) = Var(mu) / (M R)^2
//! ```
//!
//! and a [`RateIntegrator`] carries a rate from a known start through successive windows of
//! durations `T_k` (errors of different windows are independent):
//!
//! ```text
//! omega_k = omega_0 + sum_j alpha_j T_j,     Var(omega_k) = Var(omega_0) + sum_j Var(alpha_j) T_j^2
//! ```

use crate::Real;
use crate::affine::{Affine, affine_sensor, nonzero};
use crate::error::{Error, Reason, finite, positive};
use crate::estimate::Estimate;

/// The tangential accelerometer's estimator of angular acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tangential<T> {
    affine: Affine<T>,
    radius: T,
}

affine_sensor!(Tangential);

impl<T: Real> Tangential<T> {
    /// A tangential accelerometer at radius `R` (m) with output half-step `d`, scale factor
    /// `M` (output units per m/s^2) and bias `b`.
    ///
    /// # Errors
    /// `InvalidParameter` for `half_width` or `radius` not finite and positive, `scale_factor`
    /// zero or not finite, `bias` not finite.
    pub fn new(half_width: T, scale_factor: T, bias: T, radius: T) -> Result<Self, Error> {
        let m = nonzero("scale_factor", scale_factor)?;
        let radius = positive("radius", radius)?;
        // the gain of the angular acceleration, output units per rad/s^2
        Ok(Self { affine: Affine::new(half_width, m * radius, bias)?, radius })
    }

    /// The radius `R`.
    pub fn radius(&self) -> T {
        self.radius
    }

    /// The angular acceleration (rad/s^2) over the window `y`; `warm` starts from a previous
    /// estimate.
    ///
    /// # Errors
    /// `TooFewSamples` for an empty window, `NonFiniteSample` for a NaN or infinite sample.
    #[inline]
    pub fn estimate(&self, y: &[T], warm: Option<&Estimate<T>>) -> Result<Estimate<T>, Error> {
        self.affine.fit(y, warm)
    }
}

/// A rate integrated from a known start by angular-acceleration estimates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateIntegrator<T> {
    rate: T,
    variance: T,
    elapsed: T,
}

impl<T: Real> RateIntegrator<T> {
    /// Starts from the known rate `rate` with variance `variance` (0 for an exactly known
    /// start, such as rest).
    ///
    /// # Errors
    /// `InvalidParameter` for a non-finite rate or a variance that is negative or not finite.
    pub fn new(rate: T, variance: T) -> Result<Self, Error> {
        finite("rate", rate)?;
        finite("variance", variance)?;
        if variance < T::zero() {
            return Err(Error::invalid("variance", Reason::Negative));
        }
        Ok(Self { rate, variance, elapsed: T::zero() })
    }

    /// Adds the increment `alpha T` of a window of duration `T` (s), and its variance
    /// `Var(alpha) T^2`.
    ///
    /// # Errors
    /// `InvalidParameter { name: "duration" }` unless `T` is finite and positive;
    /// `Degenerate` if the accumulated rate or variance overflows (the integrator is unchanged).
    pub fn advance(&mut self, alpha: &Estimate<T>, duration: T) -> Result<(), Error> {
        let dt = positive("duration", duration)?;
        let rate = self.rate + alpha.value * dt;
        let variance = self.variance + alpha.variance * dt * dt;
        if !(rate.finite() && variance.finite()) {
            return Err(Error::Degenerate { what: "the integrated rate overflows" });
        }
        self.rate = rate;
        self.variance = variance;
        self.elapsed += dt;
        Ok(())
    }

    /// The current rate (rad/s).
    pub fn rate(&self) -> T {
        self.rate
    }

    /// Its variance.
    pub fn variance(&self) -> T {
        self.variance
    }

    /// Time integrated since the start (s).
    pub fn elapsed(&self) -> T {
        self.elapsed
    }
}
