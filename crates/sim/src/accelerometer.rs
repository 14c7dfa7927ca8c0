//! The centripetal and tangential accelerometers at radius R (quartz-pendulum, Q-Flex-like).
//!
//! With the table axis vertical, gravity is along the axis and neither sensitive axis sees it:
//!
//! ```text
//! centripetal:  g_n = omega^2 R            tangential:  g_t = R domega/dt
//! y = Q( M g + b + beta(t) + n ),          n ~ N(0, sigma^2)
//! ```
//!
//! with `Q` the quantiser of [`crate::digital`] (step `2d`, range `+-r`). As for the gyro, the
//! profile gives the nominal `M0`, `b0` and the 1-sigma budgets of their residual errors;
//! [`Scenario::WithSystematic`] draws `M = M0 (1 + eps_M)`, `b = b0 + eps_b` and turns the bias
//! instability on, [`Scenario::RandomOnly`] keeps `M0`, `b0`. The centripetal reading is
//! blind to the sign of omega; the tangential one sees only changes of rate. Both read the
//! instantaneous motion at the sample time.

use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::digital::{BiasInstability, Channel, max_steps};
use crate::motion::State;
use crate::rng::SimRng;
use crate::stand::Scenario;

/// Which acceleration an accelerometer measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// Along the radius, towards the axis: `omega^2 R`.
    Centripetal,
    /// Along the direction of motion: `R domega/dt`.
    Tangential,
}

impl Axis {
    /// The true acceleration along this axis for the table state, m/s^2.
    #[inline]
    pub fn acceleration(self, state: &State, radius: f64) -> f64 {
        match self {
            Self::Centripetal => state.rate * state.rate * radius,
            Self::Tangential => state.accel * radius,
        }
    }
}

/// An accelerometer's specification (a section of the stand profile). Accelerations in m/s^2.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AccelerometerSpec {
    /// Nominal (calibrated) scale factor `M0`, output per m/s^2.
    pub scale_factor: f64,
    /// Nominal (calibrated) bias `b0`, m/s^2.
    pub bias: f64,
    /// 1-sigma residual scale-factor error after calibration, ppm.
    pub scale_factor_budget_ppm: f64,
    /// 1-sigma residual bias after calibration, m/s^2.
    pub bias_budget: f64,
    /// Bias instability (its parameters in m/s^2).
    pub bias_instability: BiasInstability,
    /// White noise standard deviation per sample, m/s^2.
    pub sigma: f64,
    /// Output step `2d`, m/s^2.
    pub quantum: f64,
    /// Measurement range (saturation), +-m/s^2.
    pub range: f64,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
}

impl AccelerometerSpec {
    /// The half-step `d = quantum / 2`, m/s^2.
    pub fn d(&self) -> f64 {
        0.5 * self.quantum
    }

    /// The ratio `h = d / sigma` of METHOD.md.
    pub fn d_over_sigma(&self) -> f64 {
        self.d() / self.sigma
    }
}

/// An accelerometer instance: its axis, radius and drawn channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accelerometer {
    axis: Axis,
    radius: f64,
    channel: Channel,
}

impl Accelerometer {
    /// Draws an instance from the systematic stream `rng` (two normals, under both scenarios).
    pub fn draw(
        spec: &AccelerometerSpec,
        axis: Axis,
        radius: f64,
        scenario: Scenario,
        rng: &mut SimRng,
    ) -> Self {
        let bias_error: f64 = rng.sample(StandardNormal);
        let scale_error: f64 = rng.sample(StandardNormal);
        let systematic = scenario == Scenario::WithSystematic;
        let on = if systematic { 1.0 } else { 0.0 };
        let channel = Channel {
            scale_factor: spec.scale_factor
                * (1.0 + on * spec.scale_factor_budget_ppm * 1e-6 * scale_error),
            bias: spec.bias + on * spec.bias_budget * bias_error,
            quadratic: 0.0,
            instability: if systematic { spec.bias_instability } else { BiasInstability::None },
            sigma: spec.sigma,
            quantum: spec.quantum,
            max_steps: max_steps(spec.range, spec.quantum),
            sample_rate_hz: spec.sample_rate_hz,
        };
        Self { axis, radius, channel }
    }

    /// The measured axis.
    pub fn axis(&self) -> Axis {
        self.axis
    }

    /// The radius at which it sits, m.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The drawn channel (scale factor, bias, noise, quantiser).
    pub fn channel(&self) -> &Channel {
        &self.channel
    }

    /// The channel, to change (an experiment shifting the bias within the output grid).
    pub fn channel_mut(&mut self) -> &mut Channel {
        &mut self.channel
    }

    /// One reading for the table state with bias instability `beta`, m/s^2.
    #[inline]
    pub fn read(&self, state: &State, beta: f64, rng: &mut SimRng) -> f64 {
        self.channel.read(self.axis.acceleration(state, self.radius), beta, rng)
    }
}
