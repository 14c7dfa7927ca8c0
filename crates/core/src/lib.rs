#![doc = include_str!("../README.md")]
#![no_std]
// One `unsafe` block: the call of the pass loop's AVX2 copy after the run-time check
// (`UniformGauss::for_each_derivs`, `std` feature on x86-64); nothing else may use it.
#![deny(unsafe_code)]
#![deny(missing_docs)]
// No panic path in the core's own code (issue #9): no unwrap, expect, panic, unreachable, todo
// or unchecked indexing outside tests; the firmware's link-time check (`panic-check`) covers
// what the compiler inlines from dependencies.
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

#[cfg(any(test, feature = "std"))]
extern crate std;

pub mod count_table;
mod erfcx_table;
pub mod error;
mod fastmath;
pub mod fisher;
pub mod mixture;
pub mod scalar;
pub mod special;
mod trig;
pub mod uniform_gauss;

pub use error::{Error, Reason};
pub use mixture::{GaussMixture, MixDerivs};
pub use scalar::Real;
pub use uniform_gauss::{UgDerivs, UniformGauss};

mod affine;
pub mod allan;
pub mod baselines;
pub mod budget;
pub mod calibration;
pub mod em;
pub mod fusion;
pub mod harmonics;
pub mod kalman;

pub use budget::{Budgets, EncoderBudget, Systematic, TangentialBudget};
pub use fusion::{Candidate, Checked, Consistency, Fused, fuse, fuse_checked};
pub use harmonics::{Compensation, Harmonic};
pub use kalman::KalmanCv;

pub mod centripetal;
pub mod encoder;
pub mod estimate;
pub mod gyro;
pub mod location;
pub mod per_sensor;
pub mod policy;
pub mod solver;
pub mod steady;
pub mod stream;
pub mod tangential;
pub mod window;

pub use centripetal::{Centripetal, CentripetalEstimate};
pub use encoder::{Encoder, EncoderEstimate, EncoderSample, EncoderSlide};
pub use estimate::{Estimate, FitOptions, Flags, Method, NoiseScale, RateEstimate, VarianceSource};
pub use gyro::Gyro;
pub use location::{Start, UniformGaussLocation};
pub use per_sensor::{PerSensor, Sensor};
pub use policy::{Offer, Offers, Policy};
pub use solver::{Options, Problem, Report, Solution, Termination};
pub use stream::{StreamConfig, StreamEstimate, StreamingFusion};
pub use tangential::{RateIntegrator, Tangential};
pub use window::Window;
