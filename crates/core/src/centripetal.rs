//! The centripetal accelerometer: the rate from `a_n = omega^2 R`, with its sign from a pilot.
//!
//! `y_i = M a_n + b + e_i`, `e ~ uniform(+-d) + N(0, sigma^2)`, `a_n = omega^2 R`
//! (METHOD.md section 3). The sensor cannot see the sign of `omega`, and its information about
//! `omega`, proportional to `(2 omega R)^2`, vanishes at rest. So `a_n` is fitted as a plain
//! location by [`UniformGaussLocation`](crate::UniformGaussLocation), and
//!
//! ```text
//! a_n   = (mu - b) / M,                      Var(a_n) = Var(mu) / M^2 = S^2
//! omega = sign(omega_p) sqrt(max(a_n, 0) / R)
//! Var(omega) = S^2 / (4 R^2 omega_p^2 + 2.5 R S)
//! ```
//!
//! with `omega_p` the pilot rate from the other sensors (the variance is taken at the pilot,
//! not at the noisy `omega` itself). The first term of the denominator is the delta method at
//! the pilot; the second keeps the variance finite at rest, where `omega^2 = max(a_n, 0)/R` with
//! `a_n ~ N(0, S^2)` has mean square `S / (R sqrt(2 pi)) ~ 0.4 S/R`. It changes the delta-method
//! variance by less than 1 % once `R omega_p^2 > 60 S`. The estimate is flagged
//! [`uninformative`](crate::Flags::uninformative) when `R omega_p^2 < 3 S`: the centripetal
//! acceleration at the pilot rate is within three standard errors of zero.

use crate::Real;
use crate::affine::{Affine, affine_sensor, nonzero};
use crate::error::{Error, finite, positive};
use crate::estimate::Estimate;

/// The centripetal accelerometer's estimator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Centripetal<T> {
    affine: Affine<T>,
    radius: T,
}

affine_sensor!(Centripetal);

/// The rate from the centripetal sensor, and the acceleration it came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CentripetalEstimate<T> {
    /// The rate (rad/s), its variance at the pilot rate, and the flags.
    pub rate: Estimate<T>,
    /// The centripetal acceleration `a_n` (m/s^2) with its variance.
    pub acceleration: Estimate<T>,
}

impl<T: Real> Centripetal<T> {
    /// A centripetal accelerometer at radius `R` (m) with output half-step `d`, scale factor
    /// `M` (output units per m/s^2) and bias `b`.
    ///
    /// # Errors
    /// `InvalidParameter` for `half_width` or `radius` not finite and positive, `scale_factor`
    /// zero or not finite, `bias` not finite.
    pub fn new(half_width: T, scale_factor: T, bias: T, radius: T) -> Result<Self, Error> {
        let m = nonzero("scale_factor", scale_factor)?;
        let radius = positive("radius", radius)?;
        Ok(Self { affine: Affine::new(half_width, m, bias)?, radius })
    }

    /// The radius `R`.
    pub fn radius(&self) -> T {
        self.radius
    }

    /// The rate from the window `y`. `pilot_rate` (from the other sensors) gives the sign and
    /// the rate at which the variance is taken; without one the sign is `+` and the variance is
    /// taken at the estimate itself. `warm` starts the fit from a previous estimate.
    ///
    /// # Errors
    /// `TooFewSamples` for an empty window, `NonFiniteSample` for a NaN or infinite sample,
    /// `InvalidParameter { name: "pilot_rate" }` for a non-finite pilot.
    pub fn estimate(
        &self,
        y: &[T],
        pilot_rate: Option<T>,
        warm: Option<&CentripetalEstimate<T>>,
    ) -> Result<CentripetalEstimate<T>, Error> {
        if let Some(p) = pilot_rate {
            finite("pilot_rate", p)?;
        }
        let acceleration = self.affine.fit(y, warm.map(|e| &e.acceleration))?;
        let r = self.radius;
        let magnitude = (acceleration.value.max(T::zero()) / r).sqrt();
        let sign = match pilot_rate {
            Some(p) if p < T::zero() => -T::one(),
            _ => T::one(),
        };
        let omega_p = pilot_rate.map_or(magnitude, |p: T| p.max(-p));
        let se = acceleration.std_error();
        let four = T::cst(4.0);
        let variance =
            acceleration.variance / (four * r * r * omega_p * omega_p + T::cst(2.5) * r * se);
        let uninformative = r * omega_p * omega_p < T::cst(3.0) * se;
        let mut flags = acceleration.flags;
        flags.uninformative = uninformative;
        let rate =
            Estimate { value: sign * magnitude, variance, flags, ..acceleration }.checked()?;
        Ok(CentripetalEstimate { rate, acceleration })
    }
}
