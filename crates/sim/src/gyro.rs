//! The rate gyro: scale factor, nonlinearity, bias, bias instability, noise, digital output.
//!
//! ```text
//! y = Q( M omega + k2 omega^2 + b + beta(t) + n ),   n ~ N(0, sigma^2)
//! k2 = nonlinearity_ppm * 1e-6 / range               (a quadratic term: at full scale it is
//!                                                     nonlinearity_ppm of the full scale)
//! Q(x) = 2d * clamp(round(x / 2d), -floor(range/2d), floor(range/2d))
//! ```
//!
//! (see [`crate::digital`]). The profile gives the nominal (calibrated) `M0` and `b0`, which the
//! estimators are told, and the 1-sigma budgets of their residual errors. Under
//! [`Scenario::WithSystematic`] an instance has `M = M0 (1 + eps_M)`, `eps_M ~ N(0, budget_M^2)`,
//! `b = b0 + eps_b`, `eps_b ~ N(0, budget_b^2)` (drawn from the systematic stream), the
//! nonlinearity and the bias instability on; under [`Scenario::RandomOnly`] `M = M0`, `b = b0`,
//! `k2 = 0` and no bias instability, so only the white noise and the quantisation remain.
//! The gyro reads the instantaneous rate at the sample time.

use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::digital::{BiasInstability, Channel, max_steps};
use crate::rng::SimRng;
use crate::stand::Scenario;

/// The gyro's specification (a section of the stand profile). Rates in rad/s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GyroSpec {
    /// Nominal (calibrated) scale factor `M0`, output per rad/s.
    pub scale_factor: f64,
    /// Nominal (calibrated) bias `b0`, rad/s.
    pub bias: f64,
    /// 1-sigma residual scale-factor error after calibration, ppm.
    pub scale_factor_budget_ppm: f64,
    /// 1-sigma residual bias after calibration, rad/s.
    pub bias_budget: f64,
    /// Quadratic scale-factor nonlinearity, ppm of full scale (at full scale).
    pub nonlinearity_ppm: f64,
    /// Bias instability (its parameters in rad/s).
    pub bias_instability: BiasInstability,
    /// White noise standard deviation per sample, rad/s.
    pub sigma: f64,
    /// Output step `2d`, rad/s.
    pub quantum: f64,
    /// Measurement range (saturation), +-rad/s.
    pub range: f64,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
}

impl GyroSpec {
    /// The half-step `d = quantum / 2`, rad/s.
    pub fn d(&self) -> f64 {
        0.5 * self.quantum
    }

    /// The ratio `h = d / sigma` of METHOD.md.
    pub fn d_over_sigma(&self) -> f64 {
        self.d() / self.sigma
    }
}

/// A gyro instance: its specification with the systematic errors of one stand drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gyro {
    channel: Channel,
}

impl Gyro {
    /// Draws an instance from the systematic stream `rng` (two normals, drawn under both
    /// scenarios so that instances pair across them).
    pub fn draw(spec: &GyroSpec, scenario: Scenario, rng: &mut SimRng) -> Self {
        let bias_error: f64 = rng.sample(StandardNormal);
        let scale_error: f64 = rng.sample(StandardNormal);
        let systematic = scenario == Scenario::WithSystematic;
        let on = if systematic { 1.0 } else { 0.0 };
        let channel = Channel {
            scale_factor: spec.scale_factor
                * (1.0 + on * spec.scale_factor_budget_ppm * 1e-6 * scale_error),
            bias: spec.bias + on * spec.bias_budget * bias_error,
            quadratic: on * spec.nonlinearity_ppm * 1e-6 / spec.range,
            instability: if systematic { spec.bias_instability } else { BiasInstability::None },
            sigma: spec.sigma,
            quantum: spec.quantum,
            max_steps: max_steps(spec.range, spec.quantum),
            sample_rate_hz: spec.sample_rate_hz,
        };
        Self { channel }
    }

    /// The drawn channel (scale factor, bias, nonlinearity, noise, quantiser).
    pub fn channel(&self) -> &Channel {
        &self.channel
    }

    /// The channel, to change (an experiment shifting the bias within the output grid).
    pub fn channel_mut(&mut self) -> &mut Channel {
        &mut self.channel
    }

    /// One reading at rate `omega` with bias instability `beta`, rad/s.
    #[inline]
    pub fn read(&self, omega: f64, beta: f64, rng: &mut SimRng) -> f64 {
        self.channel.read(omega, beta, rng)
    }
}
