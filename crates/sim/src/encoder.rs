//! The optical angle encoder: systematic angle errors, noise, sampling jitter and counting.
//!
//! A sample stamped `t` is latched at `t + delta`, `delta ~ N(0, jitter^2)` (the stamp does not
//! know the jitter), when the scale stands at `theta = theta_s + theta_motion(t + delta)`, with
//! `theta_s` the instance's start angle. The read head reports
//!
//! ```text
//! theta_read = theta + sum_k A_k sin(k theta + phi_k)        graduation/eccentricity harmonics
//!                    + A_i sin(L theta + phi_i)              interpolation error, period 2 pi / L
//!                    + n,  n ~ N(0, sigma_theta^2)           white angle noise
//! count      = round(theta_read * C / (2 pi)) + c0           C = L * interpolation factor
//! ```
//!
//! with `L` the number of lines, `C` the counts per revolution and `c0` the count at zero angle
//! (an `i64`: counts can be large, for a counter preset to 2^31 say). Amplitudes are given in
//! arcsec; the phases `phi_k`, `phi_i` and the start angle are drawn per instance, uniform on
//! `[0, 2 pi)`, from the systematic stream. Under [`Scenario::RandomOnly`] the harmonics and the
//! interpolation error are off (noise, jitter and counting stay).
//!
//! Rounding to the nearest count makes the counting error of a moving scale uniform on
//! `+-1/2` count, variance `q^2/12` with `q = 2 pi / C`.

use core::f64::consts::TAU;

use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::motion::Trajectory;
use crate::rng::SimRng;
use crate::stand::Scenario;

/// Radians per arcsecond.
pub const RAD_PER_ARCSEC: f64 = TAU / 1_296_000.0;

/// One harmonic of the angle-dependent systematic error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Harmonic {
    /// Harmonic number `k` (1 = once per revolution, e.g. eccentricity).
    pub order: u32,
    /// Amplitude `A_k`, arcsec.
    pub amplitude_arcsec: f64,
}

/// The encoder's specification (a section of the stand profile).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EncoderSpec {
    /// Graduation lines per revolution `L`.
    pub lines: u64,
    /// Interpolation factor of the read head (counts per line).
    pub interpolation: u64,
    /// Count at zero angle `c0`.
    pub count_offset: i64,
    /// Angle harmonics of the systematic error.
    pub harmonics: Vec<Harmonic>,
    /// Amplitude of the interpolation error (period one line), arcsec.
    pub interpolation_error_arcsec: f64,
    /// Standard deviation of the white angle noise, arcsec.
    pub noise_arcsec: f64,
    /// Standard deviation of the sampling-time jitter, s.
    pub jitter_s: f64,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
}

impl EncoderSpec {
    /// Counts per revolution `C = lines * interpolation` (saturating).
    pub fn counts_per_revolution(&self) -> u64 {
        self.lines.saturating_mul(self.interpolation)
    }
}

/// A phase uniform on `[0, 2 pi)`.
fn uniform_phase(rng: &mut SimRng) -> f64 {
    TAU * rng.random::<f64>()
}

/// One drawn harmonic: order, amplitude (rad), phase (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
struct DrawnHarmonic {
    order: f64,
    amplitude: f64,
    phase: f64,
}

/// An encoder instance: its specification with the systematic errors of one stand drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Encoder {
    counts_per_revolution: u64,
    counts_per_rad: f64,
    count_offset: i64,
    lines: f64,
    start_angle: f64,
    harmonics: Vec<DrawnHarmonic>,
    interpolation_amplitude: f64,
    interpolation_phase: f64,
    systematic_on: bool,
    noise: f64,
    jitter: f64,
    sample_rate_hz: f64,
}

impl Encoder {
    /// Draws an instance from the systematic stream `rng`.
    ///
    /// The same numbers are drawn under both scenarios (start angle, then one phase per
    /// harmonic, then the interpolation phase), so an instance differs between scenarios only
    /// in what is switched off.
    pub fn draw(spec: &EncoderSpec, scenario: Scenario, rng: &mut SimRng) -> Self {
        let mut encoder = Self {
            counts_per_revolution: 0,
            counts_per_rad: 0.0,
            count_offset: 0,
            lines: 0.0,
            start_angle: 0.0,
            harmonics: Vec::with_capacity(spec.harmonics.len()),
            interpolation_amplitude: 0.0,
            interpolation_phase: 0.0,
            systematic_on: false,
            noise: 0.0,
            jitter: 0.0,
            sample_rate_hz: 0.0,
        };
        encoder.redraw(spec, scenario, rng);
        encoder
    }

    /// Draws again into `self`, reusing its allocation.
    pub fn redraw(&mut self, spec: &EncoderSpec, scenario: Scenario, rng: &mut SimRng) {
        self.counts_per_revolution = spec.counts_per_revolution();
        self.counts_per_rad = self.counts_per_revolution as f64 / TAU;
        self.count_offset = spec.count_offset;
        self.lines = spec.lines as f64;
        self.start_angle = uniform_phase(rng);
        self.harmonics.clear();
        for harmonic in &spec.harmonics {
            self.harmonics.push(DrawnHarmonic {
                order: f64::from(harmonic.order),
                amplitude: harmonic.amplitude_arcsec * RAD_PER_ARCSEC,
                phase: uniform_phase(rng),
            });
        }
        self.interpolation_amplitude = spec.interpolation_error_arcsec * RAD_PER_ARCSEC;
        self.interpolation_phase = uniform_phase(rng);
        self.systematic_on = scenario == Scenario::WithSystematic;
        self.noise = spec.noise_arcsec * RAD_PER_ARCSEC;
        self.jitter = spec.jitter_s;
        self.sample_rate_hz = spec.sample_rate_hz;
    }

    /// Counts per revolution `C`.
    pub fn counts_per_revolution(&self) -> u64 {
        self.counts_per_revolution
    }

    /// The count at zero scale angle `c0`.
    pub fn count_offset(&self) -> i64 {
        self.count_offset
    }

    /// The scale angle at `t = 0`, rad (drawn per instance, uniform on `[0, 2 pi)`).
    pub fn start_angle(&self) -> f64 {
        self.start_angle
    }

    /// Sample rate, Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// The angle-dependent systematic error at scale angle `theta`, rad (0 when off).
    #[inline]
    pub fn systematic_error(&self, theta: f64) -> f64 {
        if !self.systematic_on {
            return 0.0;
        }
        // reduce first, so that L * theta keeps its fractional part
        let theta = theta.rem_euclid(TAU);
        let mut error =
            self.interpolation_amplitude * (self.lines * theta + self.interpolation_phase).sin();
        for h in &self.harmonics {
            error += h.amplitude * (h.order * theta + h.phase).sin();
        }
        error
    }

    /// The periodic errors' coefficients `(order, a, b)` of `a sin(order theta) + b cos(order
    /// theta)`, rad: the harmonics in the profile's order, then the interpolation error (order:
    /// the number of lines). All 0 when the systematic errors are off.
    pub fn harmonic_coefficients(&self) -> Vec<(u64, f64, f64)> {
        let on = if self.systematic_on { 1.0 } else { 0.0 };
        // A sin(k theta + phi) = A cos(phi) sin(k theta) + A sin(phi) cos(k theta)
        let coef = |a: f64, phi: f64| (on * a * phi.cos(), on * a * phi.sin());
        let mut out: Vec<(u64, f64, f64)> = self
            .harmonics
            .iter()
            .map(|h| {
                let (a, b) = coef(h.amplitude, h.phase);
                (h.order as u64, a, b)
            })
            .collect();
        let (a, b) = coef(self.interpolation_amplitude, self.interpolation_phase);
        out.push((self.lines as u64, a, b));
        out
    }

    /// The count for a read angle (scale angle plus errors): `round(theta C / 2 pi) + c0`.
    #[inline]
    pub fn count(&self, theta_read: f64) -> i64 {
        ((theta_read * self.counts_per_rad).round() as i64).saturating_add(self.count_offset)
    }

    /// The sample stamped `t`: latched at `t + jitter`, with errors, counted.
    #[inline]
    pub fn read(&self, trajectory: &Trajectory, t: f64, rng: &mut SimRng) -> i64 {
        let latched = if self.jitter > 0.0 {
            let n: f64 = rng.sample(StandardNormal);
            t + self.jitter * n
        } else {
            t
        };
        let theta = self.start_angle + trajectory.angle(latched);
        let mut read = theta + self.systematic_error(theta);
        if self.noise > 0.0 {
            let n: f64 = rng.sample(StandardNormal);
            read += self.noise * n;
        }
        self.count(read)
    }
}
