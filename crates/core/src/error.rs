//! The core's error type: small, `Copy`, and naming what was wrong.

use core::fmt;

/// Why a parameter was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Reason {
    /// NaN or infinite.
    NotFinite,
    /// Zero or negative where a positive value is required.
    NotPositive,
    /// Zero where any other finite value (of either sign) is accepted: a scale factor.
    Zero,
    /// Negative where a non-negative value is required.
    Negative,
    /// Weights that do not sum to one (within `1e-6` relative).
    NotNormalised,
    /// More items than the fixed capacity holds.
    TooMany,
    /// No items where at least one is required.
    Empty,
    /// Outside the documented range.
    OutOfRange,
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Reason::NotFinite => "must be finite",
            Reason::NotPositive => "must be positive",
            Reason::Zero => "must be non-zero",
            Reason::Negative => "must not be negative",
            Reason::NotNormalised => "must sum to 1",
            Reason::TooMany => "has more entries than the capacity",
            Reason::Empty => "must not be empty",
            Reason::OutOfRange => "is out of range",
        })
    }
}

/// Everything that can stop the core from giving an answer.
///
/// Not converging is not an error: solvers report it in their `Ok` value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// A model or estimator parameter is outside its domain.
    InvalidParameter {
        /// The parameter's name, as in the API (`"half_width"`, `"sigma"`, `"weights"`, ...).
        name: &'static str,
        /// What is wrong with it.
        reason: Reason,
    },
    /// A sample (or timestamp) is NaN or infinite.
    NonFiniteSample {
        /// Position of the first offending sample in the window.
        index: usize,
    },
    /// The window holds fewer samples than the estimator needs.
    TooFewSamples {
        /// The minimum.
        needed: usize,
        /// What was given.
        got: usize,
    },
    /// Two inputs that must have equal lengths do not.
    LengthMismatch {
        /// Length of the first input.
        expected: usize,
        /// Length of the other.
        got: usize,
    },
    /// A fixed-capacity container is full.
    CapacityExceeded {
        /// Its capacity.
        capacity: usize,
    },
    /// Timestamps that do not increase.
    NonIncreasingTime {
        /// Position of the first sample whose time is not after its predecessor's.
        index: usize,
    },
    /// The data determine no answer (for example all samples equal where a spread is needed).
    Degenerate {
        /// What is degenerate.
        what: &'static str,
    },
}

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub const fn invalid(name: &'static str, reason: Reason) -> Self {
        Error::InvalidParameter { name, reason }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::InvalidParameter { name, reason } => write!(f, "{name} {reason}"),
            Error::NonFiniteSample { index } => write!(f, "sample {index} is NaN or infinite"),
            Error::TooFewSamples { needed, got } => {
                write!(f, "too few samples: need at least {needed}, got {got}")
            }
            Error::LengthMismatch { expected, got } => {
                write!(f, "length mismatch: expected {expected}, got {got}")
            }
            Error::CapacityExceeded { capacity } => write!(f, "capacity {capacity} exceeded"),
            Error::NonIncreasingTime { index } => {
                write!(f, "timestamp {index} is not after the previous one")
            }
            Error::Degenerate { what } => write!(f, "degenerate data: {what}"),
        }
    }
}

impl core::error::Error for Error {}

/// Checks that `x` is finite and positive.
#[inline]
pub(crate) fn positive<T: crate::Real>(name: &'static str, x: T) -> Result<T, Error> {
    if !x.finite() {
        Err(Error::invalid(name, Reason::NotFinite))
    } else if x <= T::zero() {
        Err(Error::invalid(name, Reason::NotPositive))
    } else {
        Ok(x)
    }
}

/// Checks that `x` is finite and not negative.
#[inline]
pub(crate) fn non_negative<T: crate::Real>(name: &'static str, x: T) -> Result<T, Error> {
    finite(name, x)?;
    if x < T::zero() { Err(Error::invalid(name, Reason::Negative)) } else { Ok(x) }
}

/// Checks that `x` is finite.
#[inline]
pub(crate) fn finite<T: crate::Real>(name: &'static str, x: T) -> Result<T, Error> {
    if x.finite() { Ok(x) } else { Err(Error::invalid(name, Reason::NotFinite)) }
}
