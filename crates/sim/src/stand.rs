//! A stand instance: the profile's sensors with one draw of their systematic errors, sampled.
//!
//! [`StandInstance::draw`] takes the systematic stream of `(seed, trial)` (see [`crate::rng`])
//! and draws, in this order and under both scenarios: the encoder's start angle and phases,
//! then the gyro's, the centripetal and the tangential accelerometer's residual bias and
//! scale-factor errors (`N(0, budget^2)` each). [`Scenario`] decides what is switched on, so
//! an instance under [`Scenario::RandomOnly`] is the same instance as under
//! [`Scenario::WithSystematic`] with its systematic errors at zero.
//!
//! [`StandInstance::sample_window`] samples each sensor on its own grid `t_i = i / f` (all
//! `i` with `t_i` in `[start, start + duration)`), writing into the caller's [`Recording`]
//! (cleared first, capacity kept: no allocation once it has grown). Each sensor draws its
//! white noise from its own stream of `(seed, trial)`, and each bias instability from another,
//! so the noise of a trial is the same whatever the scenario, the other sensors or the thread
//! that runs it, and two windows of one trial with the same start are prefixes of each other.

use core::fmt;
use core::ops::Range;
use core::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::accelerometer::{Accelerometer, Axis};
use crate::digital::BiasProcess;
use crate::encoder::Encoder;
use crate::gyro::Gyro;
use crate::motion::Trajectory;
use crate::profile::StandProfile;
use crate::recording::Recording;
use crate::rng::{Stream, stream_rng};

/// Which errors a stand instance carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scenario {
    /// Biases and scale factors exactly at their nominal (calibrated) values; no encoder
    /// harmonics or interpolation error, no gyro nonlinearity, no bias instability. Only white
    /// noise, jitter and quantisation remain.
    RandomOnly,
    /// Residual bias and scale-factor errors drawn per instance from `N(0, budget^2)`,
    /// encoder harmonics and interpolation error, gyro nonlinearity and bias instability on.
    WithSystematic,
}

impl Scenario {
    /// The scenario's name (`random_only`, `with_systematic`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::RandomOnly => "random_only",
            Self::WithSystematic => "with_systematic",
        }
    }
}

impl fmt::Display for Scenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Scenario {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "random_only" => Ok(Self::RandomOnly),
            "with_systematic" => Ok(Self::WithSystematic),
            _ => Err(format!("unknown scenario `{s}` (expected random_only or with_systematic)")),
        }
    }
}

/// The sample indices `i` with `i / rate_hz` in `[start, start + duration)`.
///
/// A tolerance of 1e-9 sample absorbs the rounding of `start * rate_hz`, so a window of
/// `duration * rate_hz` samples (an integer) has exactly that many. Empty for a non-positive
/// or non-finite duration.
pub fn sample_indices(start: f64, duration: f64, rate_hz: f64) -> Range<i64> {
    const EPS: f64 = 1e-9;
    if !(duration > 0.0 && start.is_finite() && duration.is_finite() && rate_hz > 0.0) {
        return 0..0;
    }
    let first = (start * rate_hz - EPS).ceil() as i64;
    let end = ((start + duration) * rate_hz - EPS).ceil() as i64;
    first..end.max(first)
}

/// One stand: the profile's sensors with one draw of their systematic errors.
#[derive(Debug, Clone, PartialEq)]
pub struct StandInstance {
    /// Scenario the instance was drawn under.
    pub scenario: Scenario,
    /// The encoder.
    pub encoder: Encoder,
    /// The rate gyro.
    pub gyro: Gyro,
    /// The centripetal accelerometer.
    pub centripetal: Accelerometer,
    /// The tangential accelerometer.
    pub tangential: Accelerometer,
}

impl StandInstance {
    /// Draws instance `trial` of a (validated) profile under run seed `seed`.
    ///
    /// An invalid profile gives meaningless numbers but no panic; validate it first
    /// ([`StandProfile::validate`], which [`crate::Simulator::new`] does).
    pub fn draw(profile: &StandProfile, scenario: Scenario, seed: u64, trial: u64) -> Self {
        let mut rng = stream_rng(seed, trial, Stream::Systematic);
        let encoder = Encoder::draw(&profile.encoder, scenario, &mut rng);
        let gyro = Gyro::draw(&profile.gyro, scenario, &mut rng);
        let centripetal = Accelerometer::draw(
            &profile.centripetal,
            Axis::Centripetal,
            profile.radius,
            scenario,
            &mut rng,
        );
        let tangential = Accelerometer::draw(
            &profile.tangential,
            Axis::Tangential,
            profile.radius,
            scenario,
            &mut rng,
        );
        Self { scenario, encoder, gyro, centripetal, tangential }
    }

    /// Draws instance `trial` again into `self`, reusing its allocation (the same result as
    /// [`StandInstance::draw`]).
    pub fn redraw(&mut self, profile: &StandProfile, scenario: Scenario, seed: u64, trial: u64) {
        let mut rng = stream_rng(seed, trial, Stream::Systematic);
        self.scenario = scenario;
        self.encoder.redraw(&profile.encoder, scenario, &mut rng);
        self.gyro = Gyro::draw(&profile.gyro, scenario, &mut rng);
        self.centripetal = Accelerometer::draw(
            &profile.centripetal,
            Axis::Centripetal,
            profile.radius,
            scenario,
            &mut rng,
        );
        self.tangential = Accelerometer::draw(
            &profile.tangential,
            Axis::Tangential,
            profile.radius,
            scenario,
            &mut rng,
        );
    }

    /// Samples the encoder alone over `[start, start + duration)`, appending to `out.encoder`
    /// (the encoder's part of [`sample_window`](Self::sample_window), with the same noise): a
    /// calibration run of the encoder's harmonics needs nothing else.
    pub fn sample_encoder(
        &self,
        trajectory: &Trajectory,
        seed: u64,
        trial: u64,
        start: f64,
        duration: f64,
        out: &mut Recording,
    ) {
        let rate = self.encoder.sample_rate_hz();
        let indices = sample_indices(start, duration, rate);
        out.encoder.reserve(indices.clone().count());
        let mut rng = stream_rng(seed, trial, Stream::Encoder);
        for i in indices {
            let t = i as f64 / rate;
            out.encoder.push(t, self.encoder.read(trajectory, t, &mut rng));
        }
    }

    /// Samples every sensor over `[start, start + duration)` of the trajectory, with the noise
    /// of trial `trial` under run seed `seed`, into `out`.
    ///
    /// `out`'s samples are replaced (its allocation kept), its counts per revolution and
    /// radius set from the instance; its profile name and metadata are left alone. A
    /// non-positive or non-finite duration gives empty streams.
    pub fn sample_window(
        &self,
        trajectory: &Trajectory,
        seed: u64,
        trial: u64,
        start: f64,
        duration: f64,
        out: &mut Recording,
    ) {
        out.clear_samples();
        out.counts_per_revolution = self.encoder.counts_per_revolution();
        out.radius = self.centripetal.radius();

        self.sample_encoder(trajectory, seed, trial, start, duration, out);

        let channel = self.gyro.channel();
        let rate = channel.sample_rate_hz;
        let indices = sample_indices(start, duration, rate);
        out.gyro.reserve(indices.clone().count());
        let mut rng = stream_rng(seed, trial, Stream::Gyro);
        let mut drift_rng = stream_rng(seed, trial, Stream::GyroDrift);
        let mut drift =
            BiasProcess::start(channel.instability, indices.start as f64 / rate, &mut drift_rng);
        for i in indices {
            let t = i as f64 / rate;
            let beta = drift.advance(t, &mut drift_rng);
            out.gyro.push(t, self.gyro.read(trajectory.rate(t), beta, &mut rng));
        }

        for (sensor, samples, noise, drift_stream) in [
            (
                &self.centripetal,
                &mut out.centripetal,
                Stream::Centripetal,
                Stream::CentripetalDrift,
            ),
            (&self.tangential, &mut out.tangential, Stream::Tangential, Stream::TangentialDrift),
        ] {
            let channel = sensor.channel();
            let rate = channel.sample_rate_hz;
            let indices = sample_indices(start, duration, rate);
            samples.reserve(indices.clone().count());
            let mut rng = stream_rng(seed, trial, noise);
            let mut drift_rng = stream_rng(seed, trial, drift_stream);
            let mut drift = BiasProcess::start(
                channel.instability,
                indices.start as f64 / rate,
                &mut drift_rng,
            );
            for i in indices {
                let t = i as f64 / rate;
                let beta = drift.advance(t, &mut drift_rng);
                samples.push(t, sensor.read(&trajectory.state(t), beta, &mut rng));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_indices_count_exactly() {
        assert_eq!(sample_indices(0.0, 1.0, 1000.0), 0..1000);
        assert_eq!(sample_indices(0.1, 0.1, 1000.0), 100..200);
        assert_eq!(sample_indices(0.3, 0.7, 1000.0).count(), 700);
        assert_eq!(sample_indices(0.0005, 0.001, 1000.0), 1..2);
        assert_eq!(sample_indices(0.0, -1.0, 1000.0), 0..0);
        assert_eq!(sample_indices(f64::NAN, 1.0, 1000.0), 0..0);
        assert_eq!(sample_indices(-0.002, 0.004, 1000.0), -2..2);
    }

    #[test]
    fn scenario_names_round_trip() {
        for s in [Scenario::RandomOnly, Scenario::WithSystematic] {
            assert_eq!(s.name().parse::<Scenario>().unwrap(), s);
        }
        assert!("both".parse::<Scenario>().is_err());
    }
}
