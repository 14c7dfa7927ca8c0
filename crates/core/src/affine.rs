//! The plumbing of the uniform + Gaussian sensors (gyro, centripetal and tangential
//! accelerometers), written once: an output `y = k x + b + e`, `e ~ uniform(+-d) + N(0,
//! sigma^2)`, of a measured quantity `x` through a known gain `k` and bias `b`.
//!
//! [`Affine`] fits the location `mu = k x + b` with [`UniformGaussLocation`](crate::UniformGaussLocation) and returns `x`:
//!
//! ```text
//! x = (mu - b) / k,        Var(x) = Var(mu) / k^2
//! ```
//!
//! warm-started from a previous estimate of `x` (its value and noise scale). Each sensor adds
//! what is its own (the centripetal rate from `a_n`, the tangential rate integration); the
//! builders (`with_noise`, `with_options`, `location`) are generated once by `affine_sensor!`.

use crate::Real;
use crate::error::{Error, Reason, finite};
use crate::estimate::{Estimate, FitOptions, NoiseScale};
use crate::location::{Start, UniformGaussLocation};

/// Checks a scale factor: finite and non-zero.
pub(crate) fn nonzero<T: Real>(name: &'static str, x: T) -> Result<T, Error> {
    let x = finite(name, x)?;
    if x == T::zero() { Err(Error::invalid(name, Reason::Zero)) } else { Ok(x) }
}

/// A location estimator read through a gain and a bias.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Affine<T> {
    pub(crate) location: UniformGaussLocation<T>,
    gain: T,
    bias: T,
}

impl<T: Real> Affine<T> {
    /// The output half-step `half_width` (`d`), the gain `gain` (output units per unit of the
    /// measured quantity; validated by the caller, which names it) and the bias `bias`.
    pub(crate) fn new(half_width: T, gain: T, bias: T) -> Result<Self, Error> {
        Ok(Self {
            location: UniformGaussLocation::new(half_width)?,
            gain,
            bias: finite("bias", bias)?,
        })
    }

    /// The measured quantity over the window `y`, warm from a previous estimate of it.
    #[inline]
    pub(crate) fn fit(&self, y: &[T], warm: Option<&Estimate<T>>) -> Result<Estimate<T>, Error> {
        let k = self.gain;
        let start = warm.map(|e| Start {
            location: k * e.value + self.bias,
            sigma: Some(e.noise_scale).filter(|s| s.finite() && *s > T::zero()),
        });
        let loc = self.location.fit(y, start)?;
        Estimate { value: (loc.value - self.bias) / k, variance: loc.variance / (k * k), ..loc }
            .checked()
    }

    /// The variance bound of the measured quantity from `n` samples at noise `sigma`.
    pub(crate) fn crlb(&self, sigma: T, n: usize) -> T {
        self.location.expected_variance(sigma, n) / (self.gain * self.gain)
    }
}

/// The builders every affine sensor shares, for a struct with an `affine: Affine<T>` field.
macro_rules! affine_sensor {
    ($name:ident) => {
        impl<T: $crate::Real> $name<T> {
            /// How `sigma` (output units) is treated.
            ///
            /// # Errors
            /// `InvalidParameter { name: "sigma" }` for a given `sigma` that is not finite and
            /// positive.
            pub fn with_noise(
                mut self,
                noise: $crate::estimate::NoiseScale<T>,
            ) -> Result<Self, $crate::Error> {
                self.affine = self.affine.with_noise(noise)?;
                Ok(self)
            }

            /// The fit options.
            #[must_use]
            pub fn with_options(mut self, options: $crate::estimate::FitOptions<T>) -> Self {
                self.affine = self.affine.with_options(options);
                self
            }

            /// The location estimator underneath.
            pub fn location(&self) -> &$crate::location::UniformGaussLocation<T> {
                &self.affine.location
            }
        }
    };
}
pub(crate) use affine_sensor;

impl<T: Real> Affine<T> {
    pub(crate) fn with_noise(mut self, noise: NoiseScale<T>) -> Result<Self, Error> {
        self.location = self.location.with_noise(noise)?;
        Ok(self)
    }

    pub(crate) fn with_options(mut self, options: FitOptions<T>) -> Self {
        self.location = self.location.with_options(options);
        self
    }
}
