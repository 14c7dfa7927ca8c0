//! Motion profiles of the table: angle, rate and angular acceleration in closed form.
//!
//! A [`Motion`] is a description (deserialisable from TOML, tag `kind`); a [`Trajectory`] is
//! the same motion compiled into pieces for fast evaluation. Every piece is one of two closed
//! forms, with `tau = t - t0` the time since the piece began and `theta0` the angle there:
//!
//! ```text
//! constant acceleration:  theta = theta0 + omega0 tau + alpha tau^2 / 2
//!                         omega = omega0 + alpha tau,           domega/dt = alpha
//! sine in rate:           theta = theta0 + m tau + (A / w) (cos phi - cos(w tau + phi))
//!                         omega = m + A sin(w tau + phi),       domega/dt = A w cos(w tau + phi)
//!                         with w = 2 pi f
//! ```
//!
//! Rest, Constant and Ramp are one constant-acceleration piece each. Steps is a rate held
//! piecewise constant, reached from the previous rate at the acceleration limit `max_accel`
//! (a ramp of `|rate - previous| / max_accel` seconds inside the step's duration; a step too
//! short to reach its rate leaves the table at the rate it did reach). A Sequence runs its
//! segments one after another. Each piece starts at the angle where the previous one ended,
//! so the angle is continuous everywhere; the rate is continuous within Ramp, Sine and Steps
//! and jumps only where a Sequence puts two rates side by side.
//!
//! Before `t = 0` the table turns at its initial rate and after the end at its final rate,
//! with zero acceleration, so `theta(t)` is defined for every `t` (sampling jitter can ask
//! slightly outside `[0, duration]`). The angle starts at 0; the stand instance adds the
//! encoder's start angle.
//!
//! Units: rad, rad/s, rad/s^2, s, Hz.
//!
//! # Examples
//!
//! ```
//! use ratefuse_sim::motion::{Motion, Trajectory};
//!
//! let motion: Motion = toml::from_str(
//!     r#"
//!     kind = "sequence"
//!     [[segments]]
//!     kind = "ramp"
//!     to = 1.0
//!     duration = 2.0
//!     [[segments]]
//!     kind = "constant"
//!     rate = 1.0
//!     duration = 3.0
//!     "#,
//! )
//! .unwrap();
//! let trajectory = Trajectory::new(&motion).unwrap();
//! assert_eq!(trajectory.duration(), 5.0);
//! assert!((trajectory.angle(2.0) - 1.0).abs() < 1e-15); // the ramp's area, 0.5 * 1 * 2
//! assert!((trajectory.angle(5.0) - 4.0).abs() < 1e-15);
//! assert_eq!(motion.rate(1.0), 0.5);
//! ```

use core::f64::consts::TAU;
use core::fmt;
use core::ops::ControlFlow;

use serde::{Deserialize, Serialize};

/// The state of the table at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Angle, rad (0 at `t = 0`).
    pub angle: f64,
    /// Angular rate, rad/s.
    pub rate: f64,
    /// Angular acceleration, rad/s^2.
    pub accel: f64,
}

/// One step of a [`Motion::Steps`] profile.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    /// The rate held during the step, rad/s.
    pub rate: f64,
    /// How long the step lasts, including the ramp into it, s.
    pub duration: f64,
}

/// A motion profile of the table (deserialised from a table with `kind = "..."`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Motion {
    /// The table at rest.
    Rest {
        /// s.
        duration: f64,
    },
    /// A constant rate.
    Constant {
        /// rad/s.
        rate: f64,
        /// s.
        duration: f64,
    },
    /// A linear change of rate from `from` (default 0: a ramp from rest) to `to`.
    Ramp {
        /// Rate at the start, rad/s (default 0).
        #[serde(default)]
        from: f64,
        /// Rate at the end, rad/s.
        to: f64,
        /// s (positive).
        duration: f64,
    },
    /// An oscillation in rate: `omega = mean + amplitude sin(2 pi frequency tau + phase)`.
    Sine {
        /// Mean rate, rad/s (default 0).
        #[serde(default)]
        mean: f64,
        /// Amplitude of the rate, rad/s.
        amplitude: f64,
        /// Hz (positive).
        frequency: f64,
        /// Phase at the start of the segment, rad (default 0).
        #[serde(default)]
        phase: f64,
        /// s.
        duration: f64,
    },
    /// Rates held piecewise constant, each reached at the acceleration limit.
    Steps {
        /// Rate before the first step, rad/s (default 0).
        #[serde(default)]
        initial_rate: f64,
        /// Acceleration limit of the transitions, rad/s^2 (positive).
        max_accel: f64,
        /// The steps, in order.
        steps: Vec<Step>,
    },
    /// Segments run one after another (angle continuous across them).
    Sequence {
        /// The segments, in order (at least one).
        segments: Vec<Motion>,
    },
}

/// A motion that cannot be evaluated: which field, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MotionError {
    /// Path of the offending field, e.g. `segments[2].duration`.
    pub field: String,
    /// What is wrong with it.
    pub message: String,
}

impl fmt::Display for MotionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() {
            write!(f, "motion: {}", self.message)
        } else {
            write!(f, "motion.{}: {}", self.field, self.message)
        }
    }
}

impl std::error::Error for MotionError {}

/// The closed form of one piece.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    /// `omega = omega0 + alpha tau`.
    ConstantAccel { omega0: f64, alpha: f64 },
    /// `omega = mean + amplitude sin(w tau + phase)`.
    Sine { mean: f64, amplitude: f64, w: f64, phase: f64 },
}

/// One closed-form piece of a trajectory, valid on `[t0, t0 + duration)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    t0: f64,
    duration: f64,
    theta0: f64,
    shape: Shape,
}

impl Piece {
    /// Start time of the piece, s.
    pub fn start(&self) -> f64 {
        self.t0
    }

    /// End time of the piece, s.
    pub fn end(&self) -> f64 {
        self.t0 + self.duration
    }

    /// The state at `tau = t - start()` (the closed forms of the module doc).
    fn eval(&self, tau: f64) -> State {
        match self.shape {
            Shape::ConstantAccel { omega0, alpha } => State {
                angle: self.theta0 + tau * (omega0 + 0.5 * alpha * tau),
                rate: omega0 + alpha * tau,
                accel: alpha,
            },
            Shape::Sine { mean, amplitude, w, phase } => {
                let (s, c) = (w * tau + phase).sin_cos();
                State {
                    angle: self.theta0 + mean * tau + amplitude / w * (phase.cos() - c),
                    rate: mean + amplitude * s,
                    accel: amplitude * w * c,
                }
            }
        }
    }

    /// The state at the end of the piece.
    fn end_state(&self) -> State {
        self.eval(self.duration)
    }
}

/// The cursor that lays pieces end to end while a motion is walked.
#[derive(Debug, Clone, Copy)]
struct Cursor {
    t: f64,
    theta: f64,
    omega: f64,
}

impl Cursor {
    fn emit<S>(&mut self, duration: f64, shape: Shape, sink: &mut S) -> ControlFlow<()>
    where
        S: FnMut(&Piece) -> ControlFlow<()>,
    {
        let piece = Piece { t0: self.t, duration, theta0: self.theta, shape };
        let end = piece.end_state();
        self.t += duration;
        self.theta = end.angle;
        self.omega = end.rate;
        sink(&piece)
    }
}

fn check_duration(field: &str, value: f64) -> Result<(), MotionError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MotionError {
            field: field.to_owned(),
            message: format!("must be a positive number of seconds, got {value}"),
        })
    }
}

/// The largest rate a motion may hold, rad/s (about 5.7e5 deg/s, 95 000 rpm).
///
/// A bound on what can be simulated, far above any rotary table: at a radius of 0.25 m the
/// centripetal acceleration `omega^2 R` is already 2.5e7 m/s^2 here, and the study's rates end
/// at 1e3 deg/s (17 rad/s). Below it every quantity the simulator forms from the rate stays
/// representable: `omega^2 R` for any plausible radius, the angle `omega t` and the encoder's
/// count `omega t K / 2 pi` (below `i64::MAX` for a day at 2^32 counts per revolution); above
/// it `omega^2 R` overflows on the way to 1e154 rad/s and the samples would be NaN.
pub const MAX_RATE: f64 = 1e4;

/// A rate: finite and at most [`MAX_RATE`] in magnitude.
fn check_rate(field: &str, value: f64) -> Result<(), MotionError> {
    check_finite(field, value)?;
    if value.abs() <= MAX_RATE {
        Ok(())
    } else {
        Err(MotionError {
            field: field.to_owned(),
            message: format!("must be at most {MAX_RATE:e} rad/s in magnitude, got {value:e}"),
        })
    }
}

fn check_finite(field: &str, value: f64) -> Result<(), MotionError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(MotionError {
            field: field.to_owned(),
            message: format!("must be finite, got {value}"),
        })
    }
}

fn join(prefix: &str, field: &str) -> String {
    if prefix.is_empty() { field.to_owned() } else { format!("{prefix}.{field}") }
}

impl From<MotionError> for crate::config::FieldError {
    fn from(e: MotionError) -> Self {
        Self::new(e.field, e.message)
    }
}

impl Motion {
    /// Parses and validates a motion from a TOML document whose root is the motion (`kind =
    /// ...` at the top); errors name `source_name`, the line and the field.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, crate::ConfigError> {
        crate::config::from_toml_str(text, source_name, |m: &Motion| {
            m.validate().map_err(Into::into)
        })
    }

    /// Checks that every duration and frequency is positive, every value finite, and every
    /// rate (a sine's peak `|mean| + |amplitude|` included) at most [`MAX_RATE`] in magnitude.
    pub fn validate(&self) -> Result<(), MotionError> {
        self.validate_at("")
    }

    fn validate_at(&self, at: &str) -> Result<(), MotionError> {
        match self {
            Self::Rest { duration } => check_duration(&join(at, "duration"), *duration),
            Self::Constant { rate, duration } => {
                check_rate(&join(at, "rate"), *rate)?;
                check_duration(&join(at, "duration"), *duration)
            }
            Self::Ramp { from, to, duration } => {
                check_rate(&join(at, "from"), *from)?;
                check_rate(&join(at, "to"), *to)?;
                check_duration(&join(at, "duration"), *duration)
            }
            Self::Sine { mean, amplitude, frequency, phase, duration } => {
                check_rate(&join(at, "mean"), *mean)?;
                check_rate(&join(at, "amplitude"), *amplitude)?;
                let peak = mean.abs() + amplitude.abs();
                if peak > MAX_RATE {
                    return Err(MotionError {
                        field: join(at, "amplitude"),
                        message: format!(
                            "the peak rate |mean| + |amplitude| = {peak:e} rad/s must be at most \
                             {MAX_RATE:e}"
                        ),
                    });
                }
                check_finite(&join(at, "phase"), *phase)?;
                if !(frequency.is_finite() && *frequency > 0.0) {
                    return Err(MotionError {
                        field: join(at, "frequency"),
                        message: format!("must be a positive number of Hz, got {frequency}"),
                    });
                }
                check_duration(&join(at, "duration"), *duration)
            }
            Self::Steps { initial_rate, max_accel, steps } => {
                check_rate(&join(at, "initial_rate"), *initial_rate)?;
                if !(max_accel.is_finite() && *max_accel > 0.0) {
                    return Err(MotionError {
                        field: join(at, "max_accel"),
                        message: format!("must be a positive rad/s^2, got {max_accel}"),
                    });
                }
                if steps.is_empty() {
                    return Err(MotionError {
                        field: join(at, "steps"),
                        message: "needs at least one step".to_owned(),
                    });
                }
                for (i, step) in steps.iter().enumerate() {
                    check_rate(&join(at, &format!("steps[{i}].rate")), step.rate)?;
                    check_duration(&join(at, &format!("steps[{i}].duration")), step.duration)?;
                }
                Ok(())
            }
            Self::Sequence { segments } => {
                if segments.is_empty() {
                    return Err(MotionError {
                        field: join(at, "segments"),
                        message: "needs at least one segment".to_owned(),
                    });
                }
                for (i, segment) in segments.iter().enumerate() {
                    segment.validate_at(&join(at, &format!("segments[{i}]")))?;
                }
                Ok(())
            }
        }
    }

    /// Total duration, s (the sum of the segments' durations).
    pub fn duration(&self) -> f64 {
        match self {
            Self::Rest { duration }
            | Self::Constant { duration, .. }
            | Self::Ramp { duration, .. }
            | Self::Sine { duration, .. } => *duration,
            Self::Steps { steps, .. } => steps.iter().map(|s| s.duration).sum(),
            Self::Sequence { segments } => segments.iter().map(Motion::duration).sum(),
        }
    }

    /// The rate at `t = 0`, rad/s.
    pub fn initial_rate(&self) -> f64 {
        match self {
            Self::Rest { .. } => 0.0,
            Self::Constant { rate, .. } => *rate,
            Self::Ramp { from, .. } => *from,
            Self::Sine { mean, amplitude, phase, .. } => mean + amplitude * phase.sin(),
            Self::Steps { initial_rate, .. } => *initial_rate,
            Self::Sequence { segments } => segments.first().map_or(0.0, Motion::initial_rate),
        }
    }

    /// Walks the pieces of the motion in time order, laying them end to end from `cursor`.
    fn walk<S>(&self, cursor: &mut Cursor, sink: &mut S) -> ControlFlow<()>
    where
        S: FnMut(&Piece) -> ControlFlow<()>,
    {
        match self {
            Self::Rest { duration } => {
                cursor.emit(*duration, Shape::ConstantAccel { omega0: 0.0, alpha: 0.0 }, sink)
            }
            Self::Constant { rate, duration } => {
                cursor.emit(*duration, Shape::ConstantAccel { omega0: *rate, alpha: 0.0 }, sink)
            }
            Self::Ramp { from, to, duration } => cursor.emit(
                *duration,
                Shape::ConstantAccel { omega0: *from, alpha: (to - from) / duration },
                sink,
            ),
            Self::Sine { mean, amplitude, frequency, phase, duration } => cursor.emit(
                *duration,
                Shape::Sine {
                    mean: *mean,
                    amplitude: *amplitude,
                    w: TAU * frequency,
                    phase: *phase,
                },
                sink,
            ),
            Self::Steps { initial_rate, max_accel, steps } => {
                cursor.omega = *initial_rate;
                for step in steps {
                    let delta = step.rate - cursor.omega;
                    let ramp = (delta.abs() / max_accel).min(step.duration);
                    let hold = step.duration - ramp;
                    if ramp > 0.0 {
                        let omega0 = cursor.omega;
                        let alpha = max_accel.copysign(delta);
                        cursor.emit(ramp, Shape::ConstantAccel { omega0, alpha }, sink)?;
                        if hold > 0.0 && ramp * max_accel >= delta.abs() {
                            // reached: hold exactly the step's rate (no rounding drift)
                            cursor.omega = step.rate;
                        }
                    }
                    if hold > 0.0 {
                        let omega0 = cursor.omega;
                        cursor.emit(hold, Shape::ConstantAccel { omega0, alpha: 0.0 }, sink)?;
                    }
                }
                ControlFlow::Continue(())
            }
            Self::Sequence { segments } => {
                for segment in segments {
                    segment.walk(cursor, sink)?;
                }
                ControlFlow::Continue(())
            }
        }
    }

    /// The angle, rate and acceleration at `t` (closed forms; no allocation).
    ///
    /// This walks the segments from the start, so it costs O(segments) per call; for repeated
    /// evaluation build a [`Trajectory`] once. On a motion that fails [`Motion::validate`] the
    /// values are unspecified (possibly NaN), but the call does not panic.
    pub fn state(&self, t: f64) -> State {
        let initial = self.initial_rate();
        if t < 0.0 {
            return State { angle: initial * t, rate: initial, accel: 0.0 };
        }
        let mut cursor = Cursor { t: 0.0, theta: 0.0, omega: initial };
        let mut found = None;
        let flow = self.walk(&mut cursor, &mut |piece: &Piece| {
            if t < piece.end() {
                found = Some(piece.eval(t - piece.t0));
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        });
        match (flow, found) {
            (ControlFlow::Break(()), Some(state)) => state,
            _ => State {
                angle: cursor.theta + cursor.omega * (t - cursor.t),
                rate: cursor.omega,
                accel: 0.0,
            },
        }
    }

    /// The angle at `t`, rad.
    pub fn angle(&self, t: f64) -> f64 {
        self.state(t).angle
    }

    /// The rate at `t`, rad/s.
    pub fn rate(&self, t: f64) -> f64 {
        self.state(t).rate
    }

    /// The angular acceleration at `t`, rad/s^2.
    pub fn accel(&self, t: f64) -> f64 {
        self.state(t).accel
    }
}

/// A motion compiled into closed-form pieces, evaluated in O(log pieces).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    pieces: Vec<Piece>,
    initial_rate: f64,
    end: State,
    end_time: f64,
}

impl Trajectory {
    /// Compiles a motion (after [`Motion::validate`]).
    pub fn new(motion: &Motion) -> Result<Self, MotionError> {
        motion.validate()?;
        let initial_rate = motion.initial_rate();
        let mut cursor = Cursor { t: 0.0, theta: 0.0, omega: initial_rate };
        let mut pieces = Vec::new();
        let _ = motion.walk(&mut cursor, &mut |piece: &Piece| {
            pieces.push(*piece);
            ControlFlow::Continue(())
        });
        let end = State { angle: cursor.theta, rate: cursor.omega, accel: 0.0 };
        Ok(Self { pieces, initial_rate, end, end_time: cursor.t })
    }

    /// The table at rest for ever (a convenience for tests and calibration at rest).
    pub fn rest() -> Self {
        Self {
            pieces: Vec::new(),
            initial_rate: 0.0,
            end: State { angle: 0.0, rate: 0.0, accel: 0.0 },
            end_time: 0.0,
        }
    }

    /// Total duration of the motion, s.
    pub fn duration(&self) -> f64 {
        self.end_time
    }

    /// The closed-form pieces, in time order (their boundaries are where the acceleration may
    /// jump).
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// The angle, rate and acceleration at `t`.
    #[inline]
    pub fn state(&self, t: f64) -> State {
        if t < 0.0 || self.pieces.is_empty() {
            if t < 0.0 {
                return State { angle: self.initial_rate * t, rate: self.initial_rate, accel: 0.0 };
            }
            return State { angle: self.end.rate * t, rate: self.end.rate, accel: 0.0 };
        }
        if t >= self.end_time {
            return State {
                angle: self.end.angle + self.end.rate * (t - self.end_time),
                rate: self.end.rate,
                accel: 0.0,
            };
        }
        let index = self.pieces.partition_point(|p| p.t0 <= t).saturating_sub(1);
        let piece = &self.pieces[index];
        piece.eval(t - piece.t0)
    }

    /// The angle at `t`, rad.
    #[inline]
    pub fn angle(&self, t: f64) -> f64 {
        self.state(t).angle
    }

    /// The rate at `t`, rad/s.
    #[inline]
    pub fn rate(&self, t: f64) -> f64 {
        self.state(t).rate
    }

    /// The angular acceleration at `t`, rad/s^2.
    #[inline]
    pub fn accel(&self, t: f64) -> f64 {
        self.state(t).accel
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Composite Simpson rule with `n` (even) intervals.
    fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        let h = (b - a) / n as f64;
        let mut sum = f(a) + f(b);
        for i in 1..n {
            let w = if i % 2 == 1 { 4.0 } else { 2.0 };
            sum += w * f(a + h * i as f64);
        }
        sum * h / 3.0
    }

    /// Checks, piece by piece, that angle is the integral of rate and rate the integral of
    /// acceleration, and that the angle is continuous at every boundary.
    fn check_integrals(motion: &Motion) {
        let trajectory = Trajectory::new(motion).unwrap();
        let scale = trajectory
            .pieces()
            .iter()
            .map(|p| p.eval(0.0).rate.abs().max(p.end_state().rate.abs()))
            .fold(1.0, f64::max)
            * trajectory.duration().max(1.0);
        for piece in trajectory.pieces() {
            let (a, b) = (piece.start(), piece.end());
            // evaluate inside the piece (the boundary belongs to the next one), by more than
            // an ulp of the time: a short piece late in the motion (5e-4 s at t = 8 s) has
            // (b - a) 1e-12 below one, and its end would round onto the next piece
            let inset = ((b - a) * 1e-12).max(8.0 * f64::EPSILON * b.abs());
            let inner_a = a + inset;
            let inner_b = b - inset;
            // enough Simpson intervals for the oscillations of a sine piece: Simpson's error
            // is about (h w)^4 / 180 of the integrand's amplitude, so 400 intervals a radian
            // of phase keep it near 2e-13 of it (at 20 a radian a 20 Hz sine of 1.8 rad/s
            // over 1 s missed the 1e-9 tolerance: the case in proptest-regressions/motion.txt)
            let phase_span = match piece.shape {
                Shape::Sine { w, .. } => w * (b - a),
                Shape::ConstantAccel { .. } => 0.0,
            };
            let n = 2 * (1000 + (400.0 * phase_span) as usize);
            let d_angle = trajectory.angle(inner_b) - trajectory.angle(inner_a);
            let int_rate = simpson(|t| trajectory.rate(t), inner_a, inner_b, n);
            assert!(
                (d_angle - int_rate).abs() <= 1e-9 * scale,
                "angle vs integral of rate on [{a}, {b}]: {d_angle} vs {int_rate}"
            );
            let d_rate = trajectory.rate(inner_b) - trajectory.rate(inner_a);
            let int_accel = simpson(|t| trajectory.accel(t), inner_a, inner_b, n);
            assert!(
                (d_rate - int_accel).abs() <= 1e-9 * scale,
                "rate vs integral of accel on [{a}, {b}]: {d_rate} vs {int_accel}"
            );
            // continuity of the angle at the end of the piece
            let left = piece.end_state().angle;
            let right = trajectory.angle(b);
            assert!((left - right).abs() <= 1e-12 * scale, "angle jumps at {b}: {left} {right}");
        }
        // Motion::state agrees with the compiled trajectory
        for i in 0..=100 {
            let t = trajectory.duration() * (f64::from(i) / 100.0) * 1.1 - 0.05;
            let (m, c) = (motion.state(t), trajectory.state(t));
            assert!((m.angle - c.angle).abs() <= 1e-12 * scale, "{t}: {m:?} {c:?}");
            assert_eq!(m.rate, c.rate, "{t}");
            assert_eq!(m.accel, c.accel, "{t}");
        }
    }

    #[test]
    fn a_short_ramp_late_in_the_motion_integrates() {
        // proptest's case: a 5e-4 s ramp at t = 8.1 s (the inset of its end must exceed an ulp)
        let steps = [(0.0, 2.633742665247896), (0.0, 2.961000187833757)]
            .into_iter()
            .chain([(-19.247786815029677, 2.53032264579364), (-19.273350104950612, 0.01)])
            .map(|(rate, duration)| Step { rate, duration })
            .collect();
        let motion = Motion::Steps { initial_rate: 0.0, max_accel: 48.43189994835337, steps };
        check_integrals(&Motion::Sequence { segments: vec![motion] });
    }

    fn arb_leaf() -> impl Strategy<Value = Motion> {
        let rate = -20.0..20.0f64;
        let duration = 0.01..5.0f64;
        prop_oneof![
            duration.clone().prop_map(|duration| Motion::Rest { duration }),
            (rate.clone(), duration.clone())
                .prop_map(|(rate, duration)| Motion::Constant { rate, duration }),
            (rate.clone(), rate.clone(), duration.clone())
                .prop_map(|(from, to, duration)| Motion::Ramp { from, to, duration }),
            (rate.clone(), 0.0..5.0f64, 0.01..20.0f64, -4.0..4.0f64, duration.clone()).prop_map(
                |(mean, amplitude, frequency, phase, duration)| Motion::Sine {
                    mean,
                    amplitude,
                    frequency,
                    phase,
                    duration
                }
            ),
            (
                rate.clone(),
                0.1..50.0f64,
                proptest::collection::vec((rate, duration), 1..6).prop_map(|v| v
                    .into_iter()
                    .map(|(rate, duration)| Step { rate, duration })
                    .collect::<Vec<_>>())
            )
                .prop_map(|(initial_rate, max_accel, steps)| Motion::Steps {
                    initial_rate,
                    max_accel,
                    steps
                }),
        ]
    }

    fn arb_motion() -> impl Strategy<Value = Motion> {
        prop_oneof![
            arb_leaf(),
            proptest::collection::vec(arb_leaf(), 1..5)
                .prop_map(|segments| Motion::Sequence { segments }),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn closed_forms_integrate(motion in arb_motion()) {
            check_integrals(&motion);
        }

        #[test]
        fn steps_rate_is_continuous_and_accel_limited(motion in arb_leaf()) {
            if let Motion::Steps { max_accel, .. } = motion {
                let trajectory = Trajectory::new(&motion).unwrap();
                let n = 5000;
                let dt = trajectory.duration() / f64::from(n);
                let mut previous = trajectory.rate(0.0);
                for i in 1..=n {
                    let t = dt * f64::from(i);
                    let state = trajectory.state(t);
                    prop_assert!(state.accel.abs() <= max_accel * (1.0 + 1e-12));
                    prop_assert!((state.rate - previous).abs() <= max_accel * dt * (1.0 + 1e-9) + 1e-12);
                    previous = state.rate;
                }
            }
        }
    }

    #[test]
    fn sine_derivatives_match_central_differences() {
        let motion =
            Motion::Sine { mean: 0.3, amplitude: 2.0, frequency: 1.7, phase: 0.4, duration: 3.0 };
        let h = 1e-5;
        for i in 1..30 {
            let t = 0.1 * f64::from(i);
            let d_angle = (motion.angle(t + h) - motion.angle(t - h)) / (2.0 * h);
            let d_rate = (motion.rate(t + h) - motion.rate(t - h)) / (2.0 * h);
            assert!((d_angle - motion.rate(t)).abs() < 1e-7, "{t}");
            assert!((d_rate - motion.accel(t)).abs() < 1e-5, "{t}");
        }
    }

    #[test]
    fn steps_reach_and_hold_their_rates() {
        let motion = Motion::Steps {
            initial_rate: 0.0,
            max_accel: 2.0,
            steps: vec![Step { rate: 1.0, duration: 2.0 }, Step { rate: -1.0, duration: 0.5 }],
        };
        let trajectory = Trajectory::new(&motion).unwrap();
        assert_eq!(trajectory.rate(0.25), 0.5);
        assert_eq!(trajectory.accel(0.25), 2.0);
        assert_eq!(trajectory.rate(1.0), 1.0);
        assert_eq!(trajectory.accel(1.0), 0.0);
        // angle after the first step: ramp 0.5 s (area 0.25) then 1.5 s at 1 rad/s
        assert!((trajectory.angle(2.0) - 1.75).abs() < 1e-15);
        // the second step is too short to reach -1 (needs 1 s): it ends at 1 - 2 * 0.5 = 0
        assert!((trajectory.rate(2.5)).abs() < 1e-15);
        assert_eq!(trajectory.accel(2.4), -2.0);
        // after the end: the final rate held, zero acceleration
        assert!((trajectory.rate(10.0)).abs() < 1e-15);
        assert_eq!(trajectory.accel(10.0), 0.0);
    }

    #[test]
    fn outside_the_profile_the_rate_is_held() {
        let motion = Motion::Ramp { from: 1.0, to: 3.0, duration: 2.0 };
        let trajectory = Trajectory::new(&motion).unwrap();
        assert_eq!(trajectory.state(-0.5), State { angle: -0.5, rate: 1.0, accel: 0.0 });
        // angle at the end: (1 + 3) / 2 * 2 = 4
        assert_eq!(trajectory.state(3.0), State { angle: 4.0 + 3.0, rate: 3.0, accel: 0.0 });
        assert_eq!(motion.state(-0.5), trajectory.state(-0.5));
        assert_eq!(motion.state(3.0), trajectory.state(3.0));
    }

    #[test]
    fn invalid_motions_name_the_field() {
        let motion = Motion::Sequence {
            segments: vec![
                Motion::Constant { rate: 1.0, duration: 1.0 },
                Motion::Ramp { from: 0.0, to: 1.0, duration: -2.0 },
            ],
        };
        let error = Trajectory::new(&motion).unwrap_err();
        assert_eq!(error.field, "segments[1].duration");
        assert_eq!(
            error.to_string(),
            "motion.segments[1].duration: must be a positive number of seconds, got -2"
        );
        let nan = Motion::Constant { rate: f64::NAN, duration: 1.0 };
        assert_eq!(nan.validate().unwrap_err().field, "rate");
        let empty = Motion::Sequence { segments: vec![] };
        assert_eq!(empty.validate().unwrap_err().field, "segments");
    }

    #[test]
    fn rates_beyond_the_bound_are_refused() {
        let c = |rate| Motion::Constant { rate, duration: 1.0 };
        assert!(c(MAX_RATE).validate().is_ok() && c(-MAX_RATE).validate().is_ok());
        assert_eq!(
            c(1e300).validate().unwrap_err().to_string(),
            "motion.rate: must be at most 1e4 rad/s in magnitude, got 1e300"
        );
        assert_eq!(c(-2e4).validate().unwrap_err().field, "rate");
        let ramp = Motion::Ramp { from: 0.0, to: 1e5, duration: 1.0 };
        assert_eq!(ramp.validate().unwrap_err().field, "to");
        let sine =
            Motion::Sine { mean: 6e3, amplitude: 5e3, frequency: 1.0, phase: 0.0, duration: 1.0 };
        assert_eq!(
            sine.validate().unwrap_err().to_string(),
            "motion.amplitude: the peak rate |mean| + |amplitude| = 1.1e4 rad/s must be at most 1e4"
        );
        let steps = Motion::Steps {
            initial_rate: 0.0,
            max_accel: 1.0,
            steps: vec![Step { rate: 1.0, duration: 1.0 }, Step { rate: 1e9, duration: 1.0 }],
        };
        assert_eq!(steps.validate().unwrap_err().field, "steps[1].rate");
        let seq = Motion::Sequence { segments: vec![c(1.0), c(f64::MAX)] };
        assert_eq!(seq.validate().unwrap_err().field, "segments[1].rate");
        // the bound keeps the simulated outputs finite
        let rec = crate::simulate(
            &crate::StandProfile::default(),
            &Motion::Constant { rate: MAX_RATE, duration: 0.01 },
            crate::Scenario::RandomOnly,
            0.01,
            1,
        )
        .unwrap();
        assert!(rec.centripetal.values().iter().chain(rec.gyro.values()).all(|v| v.is_finite()));
    }

    #[test]
    fn from_toml_str_names_line_and_field() {
        let text = "kind = \"sequence\"\n[[segments]]\nkind = \"rest\"\nduration = 1.0\n\
                    [[segments]]\nkind = \"ramp\"\nto = 1.0\nduration = -3.0\n";
        let error = Motion::from_toml_str(text, "m.toml").unwrap_err();
        assert_eq!(
            error.to_string(),
            "m.toml:8: segments[1].duration: must be a positive number of seconds, got -3"
        );
        let ok = Motion::from_toml_str("kind = \"constant\"\nrate = 1\nduration = 2\n", "m.toml");
        assert_eq!(ok.unwrap(), Motion::Constant { rate: 1.0, duration: 2.0 });
    }

    #[test]
    fn toml_forms_deserialise() {
        let motion: Motion = toml::from_str(
            r#"
            kind = "steps"
            max_accel = 0.5
            steps = [{ rate = 0.1, duration = 2 }, { rate = -0.1, duration = 2.0 }]
            "#,
        )
        .unwrap();
        assert_eq!(
            motion,
            Motion::Steps {
                initial_rate: 0.0,
                max_accel: 0.5,
                steps: vec![Step { rate: 0.1, duration: 2.0 }, Step { rate: -0.1, duration: 2.0 }],
            }
        );
        let sine: Motion =
            toml::from_str("kind = \"sine\"\namplitude = 1.0\nfrequency = 2.0\nduration = 1.0\n")
                .unwrap();
        assert_eq!(
            sine,
            Motion::Sine { mean: 0.0, amplitude: 1.0, frequency: 2.0, phase: 0.0, duration: 1.0 }
        );
        let unknown = toml::from_str::<Motion>("kind = \"rest\"\nduration = 1.0\nrate = 2.0\n");
        assert!(unknown.is_err());
        let bad_kind = toml::from_str::<Motion>("kind = \"spin\"\nduration = 1.0\n");
        assert!(bad_kind.is_err());
    }
}
