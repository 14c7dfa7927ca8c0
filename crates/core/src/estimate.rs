//! What every per-sensor estimator returns, and the options they share.
//!
//! An [`Estimate`] carries the value (a rate, or for the tangential sensor an angular
//! acceleration), its variance, the fitted noise scale, the log-likelihood at the estimate, the
//! solver's [`Report`], and [`Flags`] saying which path produced it. The variance is, by
//! default, the observed Fisher information inverted and carried to the reported quantity by the
//! delta method:
//!
//! ```text
//! Cov(theta) = (-d2 L / d theta d theta^T)^{-1}   at the estimate
//! y = M g(omega) + b + e   =>   Var(omega) = Var(mu) / (M g'(omega))^2
//! ```
//!
//! [`VarianceSource`] says where it came from when it did not (expected information for small
//! windows, a closed-form law for a collapsed or non-identifiable fit).

use crate::Real;
use crate::error::{Error, Reason};
use crate::solver::{Options, Report};

/// How the noise scale (`sigma` of a uniform + Gaussian sensor, `lambda` of an encoder's
/// mixture) is treated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NoiseScale<T> {
    /// Estimated jointly with the rate; if the joint fit collapses or is not identifiable, the
    /// estimator falls back to a closed form (see the estimator's docs).
    Estimated,
    /// Estimated jointly with the rate, with this value known from calibration: used in place of
    /// the fit when the fit collapses or is not identifiable (a one-parameter ML), and for the
    /// expected information of small windows.
    Calibrated(T),
    /// Known: only the rate (and the encoder's angle) is fitted, with the scale fixed.
    Known(T),
}

impl<T: Real> NoiseScale<T> {
    /// The calibrated or known value, if any.
    pub fn value(&self) -> Option<T> {
        match *self {
            NoiseScale::Estimated => None,
            NoiseScale::Calibrated(s) | NoiseScale::Known(s) => Some(s),
        }
    }

    /// Checks that a given scale is finite and positive.
    pub(crate) fn validated(self, name: &'static str) -> Result<Self, Error> {
        if let Some(s) = self.value() {
            if !s.finite() {
                return Err(Error::invalid(name, Reason::NotFinite));
            }
            if s <= T::zero() {
                return Err(Error::invalid(name, Reason::NotPositive));
            }
        }
        Ok(self)
    }
}

/// Which solver an estimator runs.
///
/// Non-exhaustive: [`Method::Bfgs`] exists only with the `bfgs` feature (on by default and with
/// `std`), so a match elsewhere must not depend on which features the build unified.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Method {
    /// Damped Newton ([`newton`](crate::solver::newton())): the default, 3-4 passes from a pilot.
    #[default]
    Newton,
    /// BFGS ([`bfgs`](crate::solver::bfgs())); one more pass at the end for the Hessian.
    /// Needs the `bfgs` feature.
    #[cfg(feature = "bfgs")]
    Bfgs,
}

/// Where an estimate's variance came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum VarianceSource {
    /// The observed Fisher information at the estimate.
    Observed,
    /// The expected (calibrated) Fisher information, which was the larger variance: used for
    /// windows shorter than [`FitOptions::with_small_window`] when a calibrated scale is known.
    Expected,
    /// The law of the closed-form fallback (uniform errors for a collapsed noise scale, the
    /// quantisation cell for a non-identifiable fit, least squares for the encoder).
    ClosedForm,
}

/// How an estimate was obtained, beyond the solver's report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[allow(clippy::struct_excessive_bools)]
pub struct Flags {
    /// The joint fit drove the noise scale to zero (or to its floor): the likelihood is flat in
    /// the rate over an interval, so a closed form or a fixed-scale fit was used instead.
    pub scale_collapsed: bool,
    /// The window determines only a ridge of (location, scale) (noise within one or two
    /// quantisation steps, or a near-singular observed information).
    pub not_identifiable: bool,
    /// The rate was fitted with the noise scale fixed (known, or calibrated after a fallback).
    pub scale_fixed: bool,
    /// The estimate carries (almost) no information about the rate: the centripetal sensor near
    /// rest.
    pub uninformative: bool,
    /// The solver ran from the previous estimate (warm start).
    pub warm_start: bool,
    /// The window is not a constant rate: its trend fired the steady-window gate
    /// ([`crate::steady`]: a ramp, a manoeuvre), and the closed form was used instead of the
    /// likelihood: the mean, or the encoder's least-squares line, with that estimator's
    /// variance under the calibrated law (`variance_source` `Expected`) or, where larger, under
    /// the window's scatter about its fitted trend (`ClosedForm`: a jump, a dead reading).
    pub not_steady: bool,
}

impl Flags {
    /// `true` when a fallback path produced the estimate.
    pub fn fallback(&self) -> bool {
        self.scale_collapsed || self.not_identifiable
    }
}

/// A per-sensor estimate with its variance and diagnostics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate<T> {
    /// The estimate: the rate in rad/s (gyro, encoder, centripetal), the angular acceleration in
    /// rad/s^2 (tangential).
    pub value: T,
    /// Its variance (see [`VarianceSource`]); finite and positive in every `Ok` result.
    pub variance: T,
    /// Where the variance came from.
    pub variance_source: VarianceSource,
    /// The fitted (or fixed) noise scale: `sigma` in sensor output units, or the encoder's
    /// `lambda`; 0 when it collapsed and no calibrated value was given.
    pub noise_scale: T,
    /// The log-likelihood at the estimate (of the data in their own units).
    pub log_likelihood: T,
    /// Window length.
    pub samples: usize,
    /// The last solver run.
    pub report: Report<T>,
    /// How the estimate was obtained.
    pub flags: Flags,
}

/// The common name for estimates whose value is a rate.
pub type RateEstimate<T> = Estimate<T>;

impl<T: Real> Estimate<T> {
    /// The standard error `sqrt(variance)`.
    pub fn std_error(&self) -> T {
        self.variance.sqrt()
    }

    /// `Ok(self)` when the value is finite and the variance finite and positive; an estimate
    /// that overflowed (extreme scales) becomes a typed error instead.
    pub(crate) fn checked(self) -> Result<Self, Error> {
        if !self.value.finite() {
            return Err(Error::Degenerate { what: "the estimate is not representable" });
        }
        if !(self.variance.finite() && self.variance > T::zero()) {
            return Err(Error::Degenerate { what: "the variance is not representable" });
        }
        Ok(self)
    }
}

/// Windows shorter than this (with a calibrated noise scale) are fitted with the scale held at
/// its calibrated value: the default of [`FitOptions::with_small_window`], on the MCU and on
/// the host alike.
pub const SMALL_WINDOW: usize = 32;

/// Options shared by the estimators, set builder-style.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitOptions<T> {
    pub(crate) solver: Options<T>,
    pub(crate) method: Method,
    pub(crate) small_window: usize,
    pub(crate) max_scale_ratio: T,
    pub(crate) max_correlation: T,
    pub(crate) grouping: bool,
    /// The steady-window gate ([`crate::steady`]).
    pub(crate) steady_gate: bool,
    /// Standard error of `ln sigma` from calibration (NaN: no prior).
    pub(crate) scale_prior_sd: T,
}

impl<T: Real> Default for FitOptions<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> FitOptions<T> {
    /// Defaults: Newton with [`Options::new`], small windows below [`SMALL_WINDOW`] (32)
    /// samples, a scale floor of
    /// `1e-4` of the reference scale (`d` for a gyro, the pilot `lambda` for an encoder), and
    /// non-identifiability declared at a correlation of 0.999 between location and log-scale.
    pub fn new() -> Self {
        Self {
            solver: Options::new(),
            method: Method::Newton,
            small_window: SMALL_WINDOW,
            max_scale_ratio: T::cst(1e4),
            max_correlation: T::cst(0.999),
            grouping: true,
            steady_gate: true,
            scale_prior_sd: T::NAN,
        }
    }

    /// The solver's tolerances and limits.
    #[must_use]
    pub fn with_solver(mut self, options: Options<T>) -> Self {
        self.solver = options;
        self
    }

    /// Which solver to run.
    #[must_use]
    pub fn with_method(mut self, method: Method) -> Self {
        self.method = method;
        self
    }

    /// Whether a window whose trend the calibrated law cannot explain (a ramp) gets the closed
    /// form ([`crate::steady`], [`Flags::not_steady`]; default `true`, on the MCU and on the
    /// host). Off, such a window is fitted like any other, at far greater cost.
    #[must_use]
    pub fn with_steady_gate(mut self, on: bool) -> Self {
        self.steady_gate = on;
        self
    }

    /// Windows shorter than this (with a calibrated scale) are fitted with the scale held at
    /// its calibrated value and report the observed information of the rate at it: a scale
    /// fitted to a few samples makes the interval too narrow, and the expected information
    /// ignores what the window says about the grid's phase (docs/coverage.md). 0 turns it off
    /// (the joint fit at every size).
    #[must_use]
    pub fn with_small_window(mut self, n: usize) -> Self {
        self.small_window = n;
        self
    }

    /// The noise-scale floor, as a ratio: `sigma >= d / ratio` for the uniform + Gaussian
    /// sensors, `lambda >= lambda_pilot / ratio` for the encoder (finite, above 1).
    ///
    /// # Errors
    /// `InvalidParameter { name: "scale_floor_ratio", reason: OutOfRange }` otherwise.
    pub fn with_scale_floor_ratio(mut self, ratio: T) -> Result<Self, Error> {
        if !(ratio.finite() && ratio > T::one()) {
            return Err(Error::invalid("scale_floor_ratio", Reason::OutOfRange));
        }
        self.max_scale_ratio = ratio;
        Ok(self)
    }

    /// The correlation between location and log-scale (from the observed information) above
    /// which the joint fit is declared not identifiable, in `(0, 1)`.
    ///
    /// # Errors
    /// `InvalidParameter { name: "max_correlation", reason: OutOfRange }` otherwise.
    pub fn with_max_correlation(mut self, rho: T) -> Result<Self, Error> {
        if !(rho > T::zero() && rho < T::one()) {
            return Err(Error::invalid("max_correlation", Reason::OutOfRange));
        }
        self.max_correlation = rho;
        Ok(self)
    }

    /// Whether a uniform + Gaussian fit sums its likelihood once per distinct value when the
    /// window lies on the output grid `min + k 2d` (a digital output's samples repeat on it),
    /// instead of once per sample: the same likelihood (terms of equal values added first),
    /// at a cost per distinct value. On by default; windows off the grid (continuous outputs)
    /// or spanning more than [`GROUPS`](crate::location::GROUPS) steps are summed per sample.
    #[must_use]
    pub fn with_grouping(mut self, on: bool) -> Self {
        self.grouping = on;
        self
    }

    /// The standard error of the calibrated noise scale, as a standard deviation of `ln sigma`
    /// (e.g. 0.05 for a scale known to 5 %), for a uniform + Gaussian sensor with
    /// [`NoiseScale::Calibrated`]: the calibration then enters the joint fit as a Gaussian prior
    /// on `ln sigma`,
    ///
    /// ```text
    /// L(mu, s) = sum_i ln f(y_i - mu; e^s) - (s - ln sigma_cal)^2 / (2 sd^2)
    /// ```
    ///
    /// which is, to second order, the likelihood of the calibration record that gave
    /// `sigma_cal`: the fit uses all the data the stand has about `sigma`. The joint maximum then
    /// exists in every window (the penalty stops the `sigma -> 0` collapse of windows whose
    /// range is below `2d`), and the reported variance is the inverse of the penalised
    /// information. Without it (the default) a calibrated `sigma` is used only after a
    /// collapse. The encoder's `lambda` ignores it.
    ///
    /// # Errors
    /// `InvalidParameter { name: "sd_ln_scale" }` unless finite and positive.
    pub fn with_scale_prior(mut self, sd_ln_scale: T) -> Result<Self, Error> {
        self.scale_prior_sd = crate::error::positive("sd_ln_scale", sd_ln_scale)?;
        Ok(self)
    }

    /// The calibrated scale's prior standard deviation in `ln sigma`, if set.
    pub fn scale_prior(&self) -> Option<T> {
        if self.scale_prior_sd.finite() { Some(self.scale_prior_sd) } else { None }
    }

    /// Whether grouping is on.
    pub fn grouping(&self) -> bool {
        self.grouping
    }

    /// The solver options.
    pub fn solver(&self) -> &Options<T> {
        &self.solver
    }

    /// The solver.
    pub fn method(&self) -> Method {
        self.method
    }
}
