//! The stand profile: every parameter of the stand and its sensors, from TOML.
//!
//! A profile is the specification of a stand type (not one physical stand: the per-instance
//! systematic errors are drawn from its budgets, see [`crate::stand`]). The committed
//! `stands/default.toml` is [`StandProfile::default`], field for field, with every value's
//! unit and reason. Its key figures:
//!
//! ```text
//! encoder   C = 32768 lines x 32 = 2^20 counts/rev (1.236 arcsec/count), harmonics 0.5" + 0.2",
//!           interpolation error 0.05", noise 0.2", jitter 5 ns, 1 kHz
//! gyro      sigma = 2e-5 rad/s, 2d = 1.2e-4 rad/s  ->  d/sigma = 3; range 20 rad/s; 1 kHz
//! accel.    R = 0.25 m, sigma = 2e-4 m/s^2, 2d = 1e-4 m/s^2  ->  d/sigma = 0.25; range 150 m/s^2
//! ```
//!
//! Loading rejects unknown fields and validates every value (positive noise scales, radii,
//! rates and counts; finite values), with errors that name the file, the line and the field:
//! `stands/x.toml:12: gyro.sigma: must be positive, got -1`.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::accelerometer::AccelerometerSpec;
use crate::config::{self, ConfigError, FieldError, check};
use crate::digital::BiasInstability;
use crate::encoder::{EncoderSpec, Harmonic};
use crate::gyro::GyroSpec;

/// Everything about a stand type: its geometry and its four sensors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StandProfile {
    /// Name of the profile (written into recordings).
    pub name: String,
    /// Radius of both accelerometers from the axis, m.
    pub radius: f64,
    /// The optical angle encoder.
    pub encoder: EncoderSpec,
    /// The rate gyro.
    pub gyro: GyroSpec,
    /// The centripetal accelerometer.
    pub centripetal: AccelerometerSpec,
    /// The tangential accelerometer.
    pub tangential: AccelerometerSpec,
}

impl Default for StandProfile {
    /// The profile of `stands/default.toml` (see there for the reasons behind each value).
    fn default() -> Self {
        Self {
            name: "default".to_owned(),
            radius: 0.25,
            encoder: EncoderSpec {
                lines: 32768,
                interpolation: 32,
                count_offset: 2_147_483_648,
                harmonics: vec![
                    Harmonic { order: 1, amplitude_arcsec: 0.5 },
                    Harmonic { order: 2, amplitude_arcsec: 0.2 },
                ],
                interpolation_error_arcsec: 0.05,
                noise_arcsec: 0.2,
                jitter_s: 5.0e-9,
                sample_rate_hz: 1000.0,
            },
            gyro: GyroSpec {
                scale_factor: 1.0,
                bias: 1.0e-5,
                scale_factor_budget_ppm: 20.0,
                bias_budget: 5.0e-7,
                nonlinearity_ppm: 10.0,
                bias_instability: BiasInstability::GaussMarkov {
                    sigma: 1.0e-7,
                    correlation_time_s: 100.0,
                },
                sigma: 2.0e-5,
                quantum: 1.2e-4,
                range: 20.0,
                sample_rate_hz: 1000.0,
            },
            centripetal: AccelerometerSpec {
                scale_factor: 1.0,
                bias: 5.0e-4,
                scale_factor_budget_ppm: 20.0,
                bias_budget: 2.0e-4,
                bias_instability: BiasInstability::None,
                sigma: 2.0e-4,
                quantum: 1.0e-4,
                range: 150.0,
                sample_rate_hz: 500.0,
            },
            tangential: AccelerometerSpec {
                scale_factor: 1.0,
                bias: -3.0e-4,
                scale_factor_budget_ppm: 20.0,
                bias_budget: 2.0e-4,
                bias_instability: BiasInstability::None,
                sigma: 2.0e-4,
                quantum: 1.0e-4,
                range: 150.0,
                sample_rate_hz: 500.0,
            },
        }
    }
}

/// Largest counts per revolution accepted: 2^52, so every count converts to `f64` exactly.
pub const MAX_COUNTS_PER_REVOLUTION: u64 = 1 << 52;

fn validate_instability(at: &str, model: &BiasInstability) -> Result<(), FieldError> {
    match *model {
        BiasInstability::None => Ok(()),
        BiasInstability::RandomWalk { density } => {
            check::positive(&format!("{at}.density"), density)
        }
        BiasInstability::GaussMarkov { sigma, correlation_time_s } => {
            check::positive(&format!("{at}.sigma"), sigma)?;
            check::positive(&format!("{at}.correlation_time_s"), correlation_time_s)
        }
    }
}

/// The checks shared by the gyro and the accelerometers.
#[allow(clippy::too_many_arguments)]
fn validate_channel(
    at: &str,
    scale_factor: f64,
    bias: f64,
    scale_factor_budget_ppm: f64,
    bias_budget: f64,
    bias_instability: &BiasInstability,
    sigma: f64,
    quantum: f64,
    range: f64,
    sample_rate_hz: f64,
) -> Result<(), FieldError> {
    let f = |name: &str| format!("{at}.{name}");
    check::positive(&f("scale_factor"), scale_factor)?;
    check::finite(&f("bias"), bias)?;
    check::non_negative(&f("scale_factor_budget_ppm"), scale_factor_budget_ppm)?;
    check::non_negative(&f("bias_budget"), bias_budget)?;
    validate_instability(&f("bias_instability"), bias_instability)?;
    check::positive(&f("sigma"), sigma)?;
    check::positive(&f("quantum"), quantum)?;
    check::positive(&f("range"), range)?;
    if range < quantum {
        return Err(FieldError::new(
            f("range"),
            format!("must be at least the quantum {quantum}, got {range}"),
        ));
    }
    check::positive(&f("sample_rate_hz"), sample_rate_hz)
}

impl StandProfile {
    /// Checks every value; the error names the first bad field by its path.
    pub fn validate(&self) -> Result<(), FieldError> {
        check::positive("radius", self.radius)?;

        let e = &self.encoder;
        check::at_least("encoder.lines", e.lines, 1)?;
        check::at_least("encoder.interpolation", e.interpolation, 1)?;
        match e.lines.checked_mul(e.interpolation) {
            Some(c) if c <= MAX_COUNTS_PER_REVOLUTION => {}
            _ => {
                return Err(FieldError::new(
                    "encoder.interpolation",
                    format!(
                        "lines x interpolation must be at most 2^52 counts per revolution, got \
                         {} x {}",
                        e.lines, e.interpolation
                    ),
                ));
            }
        }
        for (i, h) in e.harmonics.iter().enumerate() {
            let at = format!("encoder.harmonics[{i}]");
            if h.order == 0 {
                return Err(FieldError::new(format!("{at}.order"), "must be at least 1, got 0"));
            }
            check::non_negative(&format!("{at}.amplitude_arcsec"), h.amplitude_arcsec)?;
        }
        check::non_negative("encoder.interpolation_error_arcsec", e.interpolation_error_arcsec)?;
        check::non_negative("encoder.noise_arcsec", e.noise_arcsec)?;
        check::non_negative("encoder.jitter_s", e.jitter_s)?;
        check::positive("encoder.sample_rate_hz", e.sample_rate_hz)?;

        let g = &self.gyro;
        validate_channel(
            "gyro",
            g.scale_factor,
            g.bias,
            g.scale_factor_budget_ppm,
            g.bias_budget,
            &g.bias_instability,
            g.sigma,
            g.quantum,
            g.range,
            g.sample_rate_hz,
        )?;
        check::finite("gyro.nonlinearity_ppm", g.nonlinearity_ppm)?;

        for (at, a) in [("centripetal", &self.centripetal), ("tangential", &self.tangential)] {
            validate_channel(
                at,
                a.scale_factor,
                a.bias,
                a.scale_factor_budget_ppm,
                a.bias_budget,
                &a.bias_instability,
                a.sigma,
                a.quantum,
                a.range,
                a.sample_rate_hz,
            )?;
        }
        Ok(())
    }

    /// Parses and validates a profile from TOML text; `source_name` (usually the file name)
    /// is used in errors.
    ///
    /// # Errors
    ///
    /// Bad TOML, an unknown or missing field, a value of the wrong type, or a value out of
    /// range: a [`ConfigError`] naming `source_name`, the line and the field.
    ///
    /// # Examples
    ///
    /// ```
    /// use ratefuse_sim::profile::StandProfile;
    ///
    /// let text = std::fs::read_to_string("../../stands/default.toml").unwrap();
    /// let bad = text.replace("sigma = 2.0e-5", "sigma = -1.0");
    /// let error = StandProfile::from_toml_str(&bad, "stands/x.toml").unwrap_err();
    /// assert!(error.to_string().ends_with(": gyro.sigma: must be positive, got -1"));
    /// ```
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        config::from_toml_str(text, source_name, Self::validate)
    }

    /// Loads and validates a profile from a TOML file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ConfigError> {
        config::load_toml(path.as_ref(), Self::validate)
    }

    /// The profile as TOML (without the comments of the committed file).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ConfigErrorKind;

    const DEFAULT_TOML: &str = include_str!("../../../stands/default.toml");

    #[test]
    fn committed_default_is_the_default() {
        let loaded = StandProfile::from_toml_str(DEFAULT_TOML, "stands/default.toml").unwrap();
        assert_eq!(loaded, StandProfile::default());
        StandProfile::default().validate().unwrap();
    }

    #[test]
    fn load_reads_the_file() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../stands/default.toml");
        assert_eq!(StandProfile::load(path).unwrap(), StandProfile::default());
        let missing = StandProfile::load("/nonexistent/stand.toml").unwrap_err();
        assert_eq!(missing.kind, ConfigErrorKind::Io);
        assert!(missing.to_string().starts_with("/nonexistent/stand.toml: "));
    }

    #[test]
    fn default_ratios_are_as_documented() {
        let p = StandProfile::default();
        assert!((p.gyro.d_over_sigma() - 3.0).abs() < 1e-12);
        assert!((p.centripetal.d_over_sigma() - 0.25).abs() < 1e-12);
        assert_eq!(p.encoder.counts_per_revolution(), 1 << 20);
        // ranges cover 1000 deg/s
        let omega = 1000f64.to_radians();
        assert!(p.gyro.range > omega);
        assert!(p.centripetal.range > omega * omega * p.radius);
    }

    #[test]
    fn round_trips_through_toml() {
        let p = StandProfile::default();
        let text = p.to_toml_string();
        assert_eq!(StandProfile::from_toml_str(&text, "x").unwrap(), p);
    }

    /// The line of the first occurrence of `needle` in `text`.
    fn line_of(text: &str, needle: &str) -> usize {
        text[..text.find(needle).unwrap()].matches('\n').count() + 1
    }

    #[test]
    fn invalid_value_names_file_line_and_field() {
        let bad = DEFAULT_TOML.replacen("sigma = 2.0e-5", "sigma = -1", 1);
        let line = line_of(&bad, "sigma = -1");
        let error = StandProfile::from_toml_str(&bad, "stands/x.toml").unwrap_err();
        assert_eq!(error.kind, ConfigErrorKind::Invalid);
        assert_eq!(
            error.to_string(),
            format!("stands/x.toml:{line}: gyro.sigma: must be positive, got -1")
        );

        let bad = DEFAULT_TOML.replacen("amplitude_arcsec = 0.2", "amplitude_arcsec = -0.2", 1);
        let line = line_of(&bad, "amplitude_arcsec = -0.2");
        let error = StandProfile::from_toml_str(&bad, "s.toml").unwrap_err();
        assert_eq!(
            error.to_string(),
            format!(
                "s.toml:{line}: encoder.harmonics[1].amplitude_arcsec: must be non-negative, got -0.2"
            )
        );

        let bad = DEFAULT_TOML.replacen("radius = 0.25", "radius = nan", 1);
        let line = line_of(&bad, "radius = nan");
        let error = StandProfile::from_toml_str(&bad, "s.toml").unwrap_err();
        assert_eq!(error.to_string(), format!("s.toml:{line}: radius: must be positive, got NaN"));

        let bad = DEFAULT_TOML.replacen("lines = 32768", "lines = 0", 1);
        let error = StandProfile::from_toml_str(&bad, "s.toml").unwrap_err();
        assert_eq!(error.field.as_deref(), Some("encoder.lines"));
        assert_eq!(error.line, Some(line_of(&bad, "lines = 0")));

        let bad =
            DEFAULT_TOML.replacen("correlation_time_s = 100.0", "correlation_time_s = 0.0", 1);
        let error = StandProfile::from_toml_str(&bad, "s.toml").unwrap_err();
        assert_eq!(error.field.as_deref(), Some("gyro.bias_instability.correlation_time_s"));
        assert_eq!(error.line, Some(line_of(&bad, "correlation_time_s = 0.0")));
    }

    #[test]
    fn unknown_field_names_line_and_field() {
        let bad = DEFAULT_TOML.replacen("sigma = 2.0e-5", "sigma = 2.0e-5\nsigmaa = 1.0", 1);
        let line = line_of(&bad, "sigmaa");
        let error = StandProfile::from_toml_str(&bad, "s.toml").unwrap_err();
        assert_eq!(error.kind, ConfigErrorKind::Parse);
        assert_eq!(error.line, Some(line), "{error}");
        assert_eq!(error.field.as_deref(), Some("gyro.sigmaa"), "{error}");
        assert!(error.message.contains("unknown field `sigmaa`"), "{error}");
    }

    #[test]
    fn unknown_fields_are_rejected_everywhere() {
        let bad = DEFAULT_TOML.replacen(
            "correlation_time_s = 100.0",
            "correlation_time_s = 100.0\nflicker = 1.0",
            1,
        );
        let error = StandProfile::from_toml_str(&bad, "s.toml").unwrap_err();
        assert!(error.message.contains("flicker"), "{error}");
        assert_eq!(error.kind, ConfigErrorKind::Parse);

        let bad = format!("{DEFAULT_TOML}\n[magnetometer]\nsigma = 1.0\n");
        let error = StandProfile::from_toml_str(&bad, "s.toml").unwrap_err();
        assert!(error.message.contains("unknown field `magnetometer`"), "{error}");
        assert_eq!(error.line, Some(line_of(&bad, "[magnetometer]")), "{error}");

        let bad = DEFAULT_TOML.replacen(
            "{ order = 1, amplitude_arcsec = 0.5 }",
            "{ order = 1, amp = 0.5 }",
            1,
        );
        let error = StandProfile::from_toml_str(&bad, "s.toml").unwrap_err();
        assert!(error.message.contains("unknown field `amp`"), "{error}");
        assert_eq!(error.line, Some(line_of(&bad, "amp = 0.5")), "{error}");
    }

    #[test]
    fn wrong_type_names_line_and_field() {
        let bad = DEFAULT_TOML.replacen("quantum = 1.2e-4", "quantum = \"fine\"", 1);
        let line = line_of(&bad, "quantum = \"fine\"");
        let error = StandProfile::from_toml_str(&bad, "s.toml").unwrap_err();
        assert_eq!(error.kind, ConfigErrorKind::Parse);
        assert_eq!(error.line, Some(line), "{error}");
        assert_eq!(error.field.as_deref(), Some("gyro.quantum"), "{error}");
    }

    #[test]
    fn syntax_error_names_the_line() {
        let bad = DEFAULT_TOML.replacen("range = 20.0", "range = = 20.0", 1);
        let line = line_of(&bad, "range = = 20.0");
        let error = StandProfile::from_toml_str(&bad, "s.toml").unwrap_err();
        assert_eq!(error.kind, ConfigErrorKind::Parse);
        assert_eq!(error.line, Some(line), "{error}");
        assert!(error.to_string().starts_with(&format!("s.toml:{line}: ")), "{error}");
    }

    #[test]
    fn missing_field_is_an_error() {
        let bad = DEFAULT_TOML.replacen("nonlinearity_ppm = 10.0", "", 1);
        let error = StandProfile::from_toml_str(&bad, "s.toml").unwrap_err();
        assert!(error.message.contains("missing field `nonlinearity_ppm`"), "{error}");
    }
}
