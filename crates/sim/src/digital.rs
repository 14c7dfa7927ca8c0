//! What the gyro and the accelerometers share: a digital output and a wandering bias.
//!
//! **Output.** A reading `y` leaves the sensor rounded to the grid of its step `2d` and
//! clipped to its range `+-r`:
//!
//! ```text
//! Q(y) = 2d * clamp(round(y / 2d), -floor(r / 2d), floor(r / 2d))
//! ```
//!
//! With `y = mu + n`, `n ~ N(0, sigma^2)`, the probability of the reading `k 2d` is
//! `Phi((k 2d + d - mu)/sigma) - Phi((k 2d - d - mu)/sigma)`, which is exactly `2d f(e)` with
//! `f` the uniform(+-d) + Gaussian(sigma) density of METHOD.md section 2 at `e = k 2d - mu`:
//! the likelihood of that model is exact for a quantised output. When `mu` is spread over the
//! grid cell (a varying rate, or over stand instances) the error `Q(y) - mu` is distributed as
//! `u + n`, `u ~ U(-d, d)` independent of `n`: mean 0, variance `d^2/3 + sigma^2`. For one fixed
//! `mu` and `sigma << d` it is not: the reading then sits on one or two grid values.
//!
//! **Bias instability** (a time-correlated bias `beta(t)` added to the reading), sampled
//! exactly at the sample times:
//!
//! ```text
//! random walk:           beta(t + dt) = beta(t) + q sqrt(dt) N(0,1),        beta(0) = 0
//! first-order Gauss-Markov (correlation time tau, stationary standard deviation s):
//!                        beta(t + dt) = e^(-dt/tau) beta(t) + s sqrt(1 - e^(-2 dt/tau)) N(0,1)
//!                        beta ~ N(0, s^2) at any time
//! ```
//!
//! A window that starts at `t0` draws `beta(t0)` from its exact marginal (`N(0, q^2 t0)` for
//! the random walk, `N(0, s^2)` for Gauss-Markov) and propagates from there.

use serde::{Deserialize, Serialize};

use rand::RngExt;
use rand_distr::StandardNormal;

use crate::rng::SimRng;

/// One digital channel of a stand instance: `y = Q(M g + k2 g^2 + b + beta(t) + n)`.
///
/// `g` is the true input in output units (rad/s for the gyro, m/s^2 for the accelerometers),
/// `M` the scale factor, `k2` the quadratic nonlinearity coefficient, `b` the bias, `beta` the
/// bias instability and `n ~ N(0, sigma^2)` the white noise; `Q` is the quantiser above.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Channel {
    /// Scale factor `M` of this instance.
    pub scale_factor: f64,
    /// Bias `b` of this instance.
    pub bias: f64,
    /// Quadratic coefficient `k2`, 1/(output unit).
    pub quadratic: f64,
    /// Bias instability (off: [`BiasInstability::None`]).
    pub instability: BiasInstability,
    /// White noise standard deviation `sigma`.
    pub sigma: f64,
    /// Output step `2d`.
    pub quantum: f64,
    /// Saturation: the largest grid index `floor(range / 2d)`.
    pub max_steps: f64,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
}

impl Channel {
    /// The reading before noise, bias instability and quantisation: `M g + k2 g^2 + b`.
    #[inline]
    pub fn ideal(&self, g: f64) -> f64 {
        self.scale_factor * g + self.quadratic * g * g + self.bias
    }

    /// One reading for the true input `g` and the current bias instability `beta`.
    #[inline]
    pub fn read(&self, g: f64, beta: f64, rng: &mut SimRng) -> f64 {
        let n: f64 = rng.sample(StandardNormal);
        quantise(self.ideal(g) + beta + self.sigma * n, self.quantum, self.max_steps)
    }
}

/// Rounds `y` to the grid `k * quantum` and clips `k` to `+-max_steps`.
#[inline]
pub fn quantise(y: f64, quantum: f64, max_steps: f64) -> f64 {
    (y / quantum).round().clamp(-max_steps, max_steps) * quantum
}

/// The largest grid index inside the range: `floor(range / quantum)`.
///
/// Never NaN or negative (0 for a meaningless range), so [`quantise`] cannot panic.
pub fn max_steps(range: f64, quantum: f64) -> f64 {
    (range / quantum).floor().max(0.0)
}

/// The model of a sensor's bias instability (the slowly wandering part of its bias).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum BiasInstability {
    /// No wandering: the bias is constant.
    #[default]
    None,
    /// A random walk of the bias from 0 at `t = 0`.
    RandomWalk {
        /// Its spectral density `q`: the bias spreads as `q sqrt(t)`, units of the output per
        /// sqrt(s).
        density: f64,
    },
    /// A first-order Gauss-Markov process (exponentially correlated).
    GaussMarkov {
        /// Stationary standard deviation, units of the output.
        sigma: f64,
        /// Correlation time, s.
        correlation_time_s: f64,
    },
}

/// The running state of a bias-instability process over one window.
#[derive(Debug, Clone, Copy)]
pub struct BiasProcess {
    model: BiasInstability,
    value: f64,
    time: f64,
    /// The last step and its two coefficients (`sqrt(dt)` or `e^(-dt/tau)`, and the
    /// innovation scale), reused while the step does not change.
    step: f64,
    decay: f64,
    innovation: f64,
}

impl BiasProcess {
    /// Starts the process at time `t0`, drawing its value there from the exact marginal.
    pub fn start(model: BiasInstability, t0: f64, rng: &mut SimRng) -> Self {
        let value = match model {
            BiasInstability::None => 0.0,
            BiasInstability::RandomWalk { density } => {
                let n: f64 = rng.sample(StandardNormal);
                density * t0.max(0.0).sqrt() * n
            }
            BiasInstability::GaussMarkov { sigma, .. } => {
                let n: f64 = rng.sample(StandardNormal);
                sigma * n
            }
        };
        Self { model, value, time: t0, step: f64::NAN, decay: 0.0, innovation: 0.0 }
    }

    /// Advances to time `t` (not before the current time) and returns the bias there.
    #[inline]
    pub fn advance(&mut self, t: f64, rng: &mut SimRng) -> f64 {
        let dt = t - self.time;
        if dt > 0.0 {
            // a regular grid gives steps equal to within rounding: reuse the coefficients
            let same_step = (dt - self.step).abs() <= 1e-9 * dt; // false while step is NaN
            if !same_step {
                self.step = dt;
                match self.model {
                    BiasInstability::None => {}
                    BiasInstability::RandomWalk { density } => {
                        self.decay = 1.0;
                        self.innovation = density * dt.sqrt();
                    }
                    BiasInstability::GaussMarkov { sigma, correlation_time_s } => {
                        self.decay = (-dt / correlation_time_s).exp();
                        // sigma sqrt(1 - decay^2), without cancellation for small dt / tau
                        self.innovation =
                            sigma * (-(-2.0 * dt / correlation_time_s).exp_m1()).sqrt();
                    }
                }
            }
            if self.model != BiasInstability::None {
                let n: f64 = rng.sample(StandardNormal);
                self.value = self.decay * self.value + self.innovation * n;
            }
            self.time = t;
        }
        self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{Stream, stream_rng};

    #[test]
    fn quantise_rounds_to_the_grid_and_clips() {
        assert_eq!(quantise(0.26, 0.5, 10.0), 0.5);
        assert_eq!(quantise(0.24, 0.5, 10.0), 0.0);
        assert_eq!(quantise(-0.76, 0.5, 10.0), -1.0);
        assert_eq!(quantise(100.0, 0.5, max_steps(2.2, 0.5)), 2.0);
        assert_eq!(quantise(-100.0, 0.5, max_steps(2.2, 0.5)), -2.0);
    }

    #[test]
    fn gauss_markov_has_its_variance_and_correlation() {
        let (sigma, tau, dt) = (3.0, 0.05, 0.01);
        let model = BiasInstability::GaussMarkov { sigma, correlation_time_s: tau };
        let mut rng = stream_rng(1, 0, Stream::Gyro);
        let mut process = BiasProcess::start(model, 0.0, &mut rng);
        let n = 200_000;
        let mut values = Vec::with_capacity(n);
        for i in 0..n {
            values.push(process.advance(dt * i as f64, &mut rng));
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let lag1 = values.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum::<f64>()
            / ((n - 1) as f64 * var);
        let rho = (-dt / tau).exp();
        // correlated samples: the effective sample size is about n (1 - rho) / (1 + rho)
        let n_eff = n as f64 * (1.0 - rho) / (1.0 + rho);
        let se_var = sigma * sigma * (2.0 / n_eff).sqrt();
        assert!((var - sigma * sigma).abs() < 5.0 * se_var, "var {var}");
        assert!((mean).abs() < 5.0 * sigma / n_eff.sqrt(), "mean {mean}");
        assert!((lag1 - rho).abs() < 5.0 * (1.0 - rho * rho) / n_eff.sqrt(), "lag1 {lag1} {rho}");
    }

    #[test]
    fn random_walk_spreads_as_sqrt_t() {
        let (q, t_end) = (0.2, 4.0);
        let model = BiasInstability::RandomWalk { density: q };
        let trials = 20_000;
        let mut end = Vec::with_capacity(trials);
        let mut start = Vec::with_capacity(trials);
        for trial in 0..trials as u64 {
            let mut rng = stream_rng(9, trial, Stream::Gyro);
            // a window from t = 1: the start value has variance q^2 * 1
            let mut process = BiasProcess::start(model, 1.0, &mut rng);
            start.push(process.advance(1.0, &mut rng));
            for i in 1..=30 {
                process.advance(1.0 + 3.0 * f64::from(i) / 30.0, &mut rng);
            }
            end.push(process.advance(t_end, &mut rng));
        }
        let var = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64;
        let tol = 5.0 * (2.0 / trials as f64).sqrt();
        assert!((var(&start) / (q * q) - 1.0).abs() < tol);
        assert!((var(&end) / (q * q * t_end) - 1.0).abs() < tol);
    }
}
