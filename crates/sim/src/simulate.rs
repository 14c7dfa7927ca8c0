//! Running the simulator: whole recordings, and cheap windows for Monte Carlo.
//!
//! A [`Simulator`] holds a validated profile, a compiled trajectory, a scenario and a run
//! seed. Trial `k` of a run is the stand instance drawn from the systematic stream of
//! `(seed, k)` sampled with the noise streams of `(seed, k)` (see [`crate::rng`]), so a
//! Monte Carlo over trials gives the same numbers on one thread or many, in any order:
//!
//! ```text
//! for trial in 0..n (in any order, on any thread):
//!     sim.trial_into(trial, start, duration, &mut instance, &mut window)   // no allocation
//!     estimate from window.gyro.values(), window.encoder.values(), ...
//! ```
//!
//! [`simulate`] is trial 0 from `t = 0`, as one [`Recording`] with its metadata.

use core::fmt;

use crate::config::FieldError;
use crate::defaults::SCENARIO_KEY;
use crate::motion::{Motion, MotionError, Trajectory};
use crate::profile::StandProfile;
use crate::recording::Recording;
use crate::stand::{Scenario, StandInstance};

/// Why a simulation could not be set up.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SimError {
    /// The profile failed validation.
    Profile(FieldError),
    /// The motion failed validation.
    Motion(MotionError),
    /// An argument out of range (which one, and why).
    Argument {
        /// The argument's name.
        name: &'static str,
        /// What is wrong with it.
        message: String,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Profile(e) => write!(f, "profile: {e}"),
            Self::Motion(e) => write!(f, "{e}"),
            Self::Argument { name, message } => write!(f, "{name}: {message}"),
        }
    }
}

impl std::error::Error for SimError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Profile(e) => Some(e),
            Self::Motion(e) => Some(e),
            Self::Argument { .. } => None,
        }
    }
}

/// A stand profile, a motion, a scenario and a run seed: everything a run needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulator {
    profile: StandProfile,
    trajectory: Trajectory,
    scenario: Scenario,
    seed: u64,
}

impl Simulator {
    /// Validates the profile and compiles the motion.
    pub fn new(
        profile: &StandProfile,
        motion: &Motion,
        scenario: Scenario,
        seed: u64,
    ) -> Result<Self, SimError> {
        let trajectory = Trajectory::new(motion).map_err(SimError::Motion)?;
        Self::with_trajectory(profile, trajectory, scenario, seed)
    }

    /// Validates the profile; the trajectory is already compiled.
    pub fn with_trajectory(
        profile: &StandProfile,
        trajectory: Trajectory,
        scenario: Scenario,
        seed: u64,
    ) -> Result<Self, SimError> {
        profile.validate().map_err(SimError::Profile)?;
        Ok(Self { profile: profile.clone(), trajectory, scenario, seed })
    }

    /// The profile.
    pub fn profile(&self) -> &StandProfile {
        &self.profile
    }

    /// The compiled motion.
    pub fn trajectory(&self) -> &Trajectory {
        &self.trajectory
    }

    /// The scenario.
    pub fn scenario(&self) -> Scenario {
        self.scenario
    }

    /// The run seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The stand instance of trial `trial`.
    pub fn instance(&self, trial: u64) -> StandInstance {
        StandInstance::draw(&self.profile, self.scenario, self.seed, trial)
    }

    /// An empty recording with this run's metadata (profile name, counts per revolution,
    /// radius, source, seed, scenario), to be filled by the window methods.
    pub fn new_recording(&self) -> Recording {
        let mut recording = Recording::new(
            self.profile.name.clone(),
            self.profile.encoder.counts_per_revolution(),
            self.profile.radius,
        );
        recording.metadata.insert("source".to_owned(), "simulated".to_owned());
        recording.metadata.insert("seed".to_owned(), self.seed.to_string());
        recording.metadata.insert(SCENARIO_KEY.to_owned(), self.scenario.name().to_owned());
        recording
    }

    /// Samples `instance` over `[start, start + duration)` with the noise of trial `trial`.
    ///
    /// Use this to keep one stand instance and vary only the noise (pass any instance, e.g.
    /// `self.instance(0)`, with trials `0..n`).
    pub fn window_into(
        &self,
        instance: &StandInstance,
        trial: u64,
        start: f64,
        duration: f64,
        out: &mut Recording,
    ) {
        instance.sample_window(&self.trajectory, self.seed, trial, start, duration, out);
    }

    /// Trial `trial` in full: draws its instance into `instance` (allocation reused) and
    /// samples it with its noise into `out`.
    pub fn trial_into(
        &self,
        trial: u64,
        start: f64,
        duration: f64,
        instance: &mut StandInstance,
        out: &mut Recording,
    ) {
        instance.redraw(&self.profile, self.scenario, self.seed, trial);
        instance.sample_window(&self.trajectory, self.seed, trial, start, duration, out);
    }

    /// Trial 0 from `t = 0` for `duration` seconds, as a recording with metadata.
    pub fn record(&self, duration: f64) -> Result<Recording, SimError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(SimError::Argument {
                name: "duration",
                message: format!("must be a positive number of seconds, got {duration}"),
            });
        }
        let mut recording = self.new_recording();
        recording.metadata.insert("trial".to_owned(), "0".to_owned());
        let instance = self.instance(0);
        self.window_into(&instance, 0, 0.0, duration, &mut recording);
        Ok(recording)
    }
}

/// Simulates `duration` seconds of the stand following `motion` (trial 0 of `seed`).
///
/// Deterministic: the same arguments give the same recording, bit for bit.
///
/// # Errors
///
/// An invalid profile or motion, or a non-positive duration.
///
/// # Examples
///
/// ```
/// use ratefuse_sim::{Motion, Scenario, StandProfile, simulate};
///
/// let profile = StandProfile::default();
/// let motion = Motion::Constant { rate: 0.5, duration: 1.0 };
/// let recording = simulate(&profile, &motion, Scenario::RandomOnly, 1.0, 42).unwrap();
/// assert_eq!(recording.gyro.len(), 1000);
/// assert_eq!(recording.centripetal.len(), 500);
/// // at one fixed rate the mean reading is off by up to d (the output sits on its grid)
/// let mean = recording.gyro.values().iter().sum::<f64>() / 1000.0;
/// assert!((mean - 0.5 - profile.gyro.bias).abs() < profile.gyro.d());
/// assert_eq!(recording, simulate(&profile, &motion, Scenario::RandomOnly, 1.0, 42).unwrap());
/// ```
pub fn simulate(
    profile: &StandProfile,
    motion: &Motion,
    scenario: Scenario,
    duration: f64,
    seed: u64,
) -> Result<Recording, SimError> {
    Simulator::new(profile, motion, scenario, seed)?.record(duration)
}
