//! ratefuse-sim: the rotary-table stand simulator of ratefuse.
//!
//! The physics of a precision rotary table and the four sensors on its platform (METHOD.md
//! section 1), deterministic for a seed whatever the thread count, with parameters from a
//! documented stand profile in TOML, and one CSV format for simulated and real stand logs.
//!
//! ```text
//! stand profile (TOML) --> StandProfile --draw(seed, trial)--> StandInstance (systematic errors)
//! motion (TOML)        --> Motion --> Trajectory (closed forms)       |
//!                                                                      v
//!                                    sample_window(seed, trial) --> Recording <--> CSV
//! ```
//!
//! - [`motion`]: Rest, Constant, Ramp, Sine, Steps, Sequence; `theta(t)`, `omega(t)`,
//!   `domega/dt(t)` in closed form.
//! - [`encoder`], [`gyro`], [`accelerometer`], [`digital`]: the sensor models, each file with
//!   its formula.
//! - [`profile`]: [`StandProfile`] and `stands/default.toml`; [`config`]: TOML errors that name
//!   file, line and field.
//! - [`stand`]: [`Scenario`] and [`StandInstance`]; [`simulate()`] and [`Simulator`]: runs and
//!   Monte Carlo windows; [`rng`]: the seed derivation.
//! - [`recording`]: [`Recording`] and its CSV format (`crates/sim/RECORDING.md`); [`wide`]:
//!   wide logs (a row per tick, a column per sensor, in the logger's units) read through a
//!   column map.
//!
//! Units are SI throughout: rad, rad/s, rad/s^2, m, m/s^2, s (encoder errors in the profile in
//! arcsec, as their field names say).
//!
//! # Examples
//!
//! A Monte Carlo loop that allocates nothing after its first trial, and whose results do not
//! depend on the order of the trials:
//!
//! ```
//! use ratefuse_sim::{Motion, Scenario, Simulator, StandProfile};
//!
//! let profile = StandProfile::default();
//! let motion = Motion::Constant { rate: 1.0, duration: 1.0 };
//! let sim = Simulator::new(&profile, &motion, Scenario::WithSystematic, 2024).unwrap();
//! let mut instance = sim.instance(0);
//! let mut window = sim.new_recording();
//! let mut means = Vec::new();
//! for trial in 0..100 {
//!     sim.trial_into(trial, 0.0, 0.1, &mut instance, &mut window);
//!     let gyro = window.gyro.values();
//!     means.push(gyro.iter().sum::<f64>() / gyro.len() as f64 - profile.gyro.bias);
//! }
//! assert!(means.iter().all(|m| (m - 1.0).abs() < 1e-3));
//! ```

#![deny(missing_docs)]

pub mod accelerometer;
pub mod bound;
pub mod calibrate;
pub mod calibration;
pub mod config;
pub mod count_em;
pub mod defaults;
pub mod digital;
pub mod encoder;
pub mod experiment;
pub mod fault;
pub mod gyro;
pub mod harmonic_cal;
pub mod motion;
pub mod pipeline;
pub mod plot;
pub mod profile;
pub mod recording;
pub mod replay;
pub mod report;
pub mod rng;
mod simulate;
pub mod stand;
pub mod summary;
pub mod sweep;
pub mod table;
pub mod wide;

pub use config::{ConfigError, FieldError};
pub use motion::{Motion, Trajectory};
pub use profile::StandProfile;
pub use recording::{Recording, Samples, Sensor};
pub use simulate::{SimError, Simulator, simulate};
pub use stand::{Scenario, StandInstance};
