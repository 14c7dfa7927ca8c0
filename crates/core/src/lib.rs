#![doc = include_str!("../README.md")]
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

#[cfg(any(test, feature = "std"))]
extern crate std;

pub mod error;
pub mod fisher;
pub mod mixture;
pub mod scalar;
pub mod special;
pub mod uniform_gauss;

pub use error::{Error, Reason};
pub use mixture::{GaussMixture, MixDerivs};
pub use scalar::Real;
pub use uniform_gauss::{UgDerivs, UniformGauss};

pub mod allan;
pub mod baselines;
pub mod calibration;
pub mod em;
pub mod fusion;
pub mod kalman;

pub use fusion::{Candidate, Fused, Systematic, fuse};
pub use kalman::KalmanCv;
