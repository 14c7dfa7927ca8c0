//! The stand's calibration: what the estimators are told about each sensor, and each sensor's
//! systematic error budget (METHOD.md sections 4-5). Serialisable (TOML), versioned.
//!
//! A [`Calibration`] records per sensor the bias, scale factor and error model (half-step `d`
//! and noise `sigma` for the gyro and accelerometers; the Gaussian mixture, in counts, for the
//! encoder) and the systematic budget in the sensor's own units (residual bias, relative
//! scale-factor uncertainty). [`Calibration::budgets`] turns them into rate units with the
//! core's formulas (`ratefuse_core::budget`, the one place they are written); the gyro's scale
//! budget includes its nonlinearity, `(sf_res^2 + nl^2)^(1/2)`, in
//! [`Calibration::from_profile`]. The encoder's periodic terms are a documented heuristic for
//! errors that are a smooth function of the angle (so not independent from sample to sample,
//! which the mixture likelihood assumes).
//!
//! [`Calibration::from_profile`] is the calibration a stand of the given profile would have
//! (its nominal values, and budgets that are zero in the random-only scenario);
//! [`identify_encoder_mixture`] fits the encoder's mixture by EM with BIC from a simulated
//! constant-rate rotation, as a real calibration would from residuals against a reference.

use std::f64::consts::TAU;
use std::path::Path;

use ratefuse_core::budget::{Budgets, EncoderBudget, MAX_PERIODIC, Systematic, TangentialBudget};
use ratefuse_core::{Error as CoreError, GaussMixture};
use serde::{Deserialize, Serialize};

use crate::config::{self, ConfigError, FieldError, check};
use crate::encoder::RAD_PER_ARCSEC;
use crate::harmonic_cal::HarmonicCal;
use crate::motion::Motion;
use crate::profile::StandProfile;
use crate::simulate::Simulator;
use crate::stand::Scenario;

/// The format tag written into every calibration file.
pub const FORMAT: &str = "ratefuse-calibration";
/// The current version of the calibration file format.
pub const VERSION: u32 = 1;

/// A uniform + Gaussian sensor (gyro, accelerometer) as calibrated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UgSensor {
    /// Half the output step `d`, in output units.
    pub half_width: f64,
    /// Noise `sigma` of the Gaussian part, in output units.
    pub sigma: f64,
    /// Scale factor `M` (output units per measured unit).
    pub scale_factor: f64,
    /// Standard error of the scale factor from calibration (0 if not measured).
    #[serde(default)]
    pub scale_factor_se: f64,
    /// Bias `b`, output units.
    pub bias: f64,
    /// Standard error of the bias from calibration (0 if not measured).
    #[serde(default)]
    pub bias_se: f64,
    /// Residual bias budget (1-sigma), output units.
    pub bias_budget: f64,
    /// Residual scale-factor budget (1-sigma), relative.
    pub scale_budget: f64,
    /// Scale-factor nonlinearity (IEEE 952), ppm of full scale.
    #[serde(default)]
    pub nonlinearity_ppm: f64,
    /// Scale-factor asymmetry CW/CCW (IEEE 952), ppm.
    #[serde(default)]
    pub asymmetry_ppm: f64,
}

/// The encoder as calibrated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EncoderCal {
    /// Counts per revolution.
    pub counts_per_revolution: u64,
    /// Lines per revolution (the period of the interpolation error).
    pub lines: u64,
    /// Error mixture weights.
    pub weights: Vec<f64>,
    /// Error mixture means, counts.
    pub means: Vec<f64>,
    /// Error mixture standard deviations, counts.
    pub sigmas: Vec<f64>,
    /// White angle noise, rad (1-sigma).
    pub noise_rad: f64,
    /// Periodic angle errors `(period, amplitude)` in rad, for the budget.
    pub periodic: Vec<[f64; 2]>,
    /// Whether the mixture is the reading's continuous error, the counts its rounding, fitted
    /// under the exact count law (`Encoder::with_counting`); `false` (the default, and what a
    /// file without the field means) for a mixture of the rounded residuals themselves.
    #[serde(default)]
    pub counting: bool,
    /// The count at zero scale angle (the reference of the harmonics' phases).
    #[serde(default)]
    pub count_offset: i64,
    /// Calibrated periodic angle errors, subtracted from every count before the rate is
    /// estimated; their standard errors stay in the budget ([`crate::harmonic_cal`]).
    #[serde(default)]
    pub harmonics: Vec<HarmonicCal>,
}

/// A calibration of the whole stand.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`] of the file.
    pub version: u32,
    /// Profile (or stand) the calibration belongs to.
    pub stand: String,
    /// Radius of the accelerometers, m.
    pub radius: f64,
    /// The gyro.
    pub gyro: UgSensor,
    /// The centripetal accelerometer.
    pub centripetal: UgSensor,
    /// The tangential accelerometer.
    pub tangential: UgSensor,
    /// The encoder.
    pub encoder: EncoderCal,
}

impl Calibration {
    /// The calibration a stand of `profile` has in `scenario`: the profile's nominal values,
    /// its budgets in the systematic scenario (zero in the random-only one), and the encoder
    /// mixture given.
    pub fn from_profile(
        profile: &StandProfile,
        scenario: Scenario,
        mixture: &GaussMixture<f64, 5>,
    ) -> Self {
        let sys = scenario == Scenario::WithSystematic;
        let on = if sys { 1.0 } else { 0.0 };
        let g = &profile.gyro;
        let drift = match g.bias_instability {
            crate::digital::BiasInstability::GaussMarkov { sigma, .. } => sigma,
            _ => 0.0,
        };
        let gyro = UgSensor {
            half_width: g.d(),
            sigma: g.sigma,
            scale_factor: g.scale_factor,
            scale_factor_se: 0.0,
            bias: g.bias,
            bias_se: 0.0,
            bias_budget: on * g.bias_budget.hypot(drift),
            scale_budget: on * 1e-6 * g.scale_factor_budget_ppm.hypot(g.nonlinearity_ppm),
            nonlinearity_ppm: on * g.nonlinearity_ppm,
            asymmetry_ppm: 0.0,
        };
        let acc = |a: &crate::accelerometer::AccelerometerSpec| UgSensor {
            half_width: a.d(),
            sigma: a.sigma,
            scale_factor: a.scale_factor,
            scale_factor_se: 0.0,
            bias: a.bias,
            bias_se: 0.0,
            bias_budget: on * a.bias_budget,
            scale_budget: on * 1e-6 * a.scale_factor_budget_ppm,
            nonlinearity_ppm: 0.0,
            asymmetry_ppm: 0.0,
        };
        let e = &profile.encoder;
        let mut periodic = Vec::new();
        if sys {
            periodic.push([TAU / e.lines as f64, e.interpolation_error_arcsec * RAD_PER_ARCSEC]);
            for h in &e.harmonics {
                periodic.push([TAU / f64::from(h.order), h.amplitude_arcsec * RAD_PER_ARCSEC]);
            }
        }
        Self {
            format: FORMAT.to_owned(),
            version: VERSION,
            stand: profile.name.clone(),
            radius: profile.radius,
            gyro,
            centripetal: acc(&profile.centripetal),
            tangential: acc(&profile.tangential),
            encoder: EncoderCal {
                counts_per_revolution: e.counts_per_revolution(),
                lines: e.lines,
                weights: mixture.weights().to_vec(),
                means: mixture.means().to_vec(),
                sigmas: mixture.sigmas().to_vec(),
                noise_rad: e.noise_arcsec * RAD_PER_ARCSEC,
                periodic,
                counting: false,
                count_offset: e.count_offset,
                harmonics: Vec::new(),
            },
        }
    }

    /// The encoder's mixture (counts).
    ///
    /// # Errors
    /// The core's validation error for an invalid mixture.
    pub fn encoder_mixture(&self) -> Result<GaussMixture<f64, 5>, CoreError> {
        GaussMixture::new(&self.encoder.weights, &self.encoder.means, &self.encoder.sigmas)
    }

    /// This calibration for the encoder read on a log's coarser grid of `steps` a revolution
    /// (fewer than its counts; [`crate::pipeline::on_log_grid`]): its counts are then the
    /// log's steps, and what lies under the log's rounding is the reading's continuous error
    /// with the counter's own rounding, a step of `1 / g` of the grid (`g` counts a step): the
    /// mixture's components in steps, each with that rounding's variance `1 / 12` of a count
    /// added (exact in the variance; the shape matters little under a step of several counts),
    /// under the count law of the log's steps. The noise and the harmonics are angles and stay;
    /// the count at zero scale angle is taken to the nearest step.
    pub fn on_log_grid(&self, steps: u64) -> Self {
        let mut cal = self.clone();
        let e = &mut cal.encoder;
        let g = e.counts_per_revolution as f64 / steps as f64;
        // a mixture of rounded residuals already holds the rounding
        let rounding = if e.counting { 1.0 / 12.0 } else { 0.0 };
        e.means = e.means.iter().map(|m| m / g).collect();
        e.sigmas = e.sigmas.iter().map(|s| (s * s + rounding).sqrt() / g).collect();
        let count_rad = TAU / e.counts_per_revolution as f64;
        e.noise_rad = e.noise_rad.hypot(count_rad * rounding.sqrt());
        e.count_offset = (e.count_offset as f64 / g).round() as i64;
        e.counts_per_revolution = steps;
        e.counting = true;
        cal
    }

    /// Counts per radian.
    pub fn counts_per_rad(&self) -> f64 {
        self.encoder.counts_per_revolution as f64 / TAU
    }

    /// The systematic budgets in rate units, by the core's formulas
    /// ([`ratefuse_core::budget`]): each sensor's residual bias and scale-factor budgets
    /// combined with the standard errors of its calibrated bias and scale factor (root sum of
    /// squares), and the encoder's periodic errors.
    ///
    /// # Errors
    /// The core's error for a value it refuses (a calibration that [`validate`](Self::validate)
    /// accepts has none).
    pub fn budgets(&self) -> Result<Budgets<f64>, CoreError> {
        // residual bias and relative scale-factor uncertainty, output units
        let res = |s: &UgSensor| {
            (
                s.bias_budget.hypot(s.bias_se),
                s.scale_budget.hypot(s.scale_factor_se / s.scale_factor),
            )
        };
        let (gb, gs) = res(&self.gyro);
        let (cb, cs) = res(&self.centripetal);
        let (tb, ts) = res(&self.tangential);
        // the uncompensated periodic errors, then what the compensated ones leave
        let periodic: Vec<(f64, f64)> = self
            .encoder
            .periodic
            .iter()
            .map(|p| (p[0], p[1]))
            .chain(
                self.encoder
                    .harmonics
                    .iter()
                    .map(|h| (TAU / h.order as f64, h.residual_amplitude())),
            )
            .collect();
        Ok(Budgets {
            gyro: Systematic::rate_sensor(gb, gs, self.gyro.scale_factor)?,
            encoder: EncoderBudget::new(&periodic)?,
            centripetal: Systematic::centripetal(
                cb,
                cs,
                self.centripetal.scale_factor,
                self.radius,
            )?,
            tangential: TangentialBudget::new(tb, ts, self.tangential.scale_factor, self.radius)?,
        })
    }

    /// The encoder's compensation of its calibrated harmonics, in `T`.
    ///
    /// # Errors
    /// The core's error for harmonics it refuses (a calibration that
    /// [`validate`](Self::validate) accepts has none).
    pub fn compensation<T: ratefuse_core::Real>(
        &self,
    ) -> Result<ratefuse_core::Compensation<T>, CoreError> {
        crate::harmonic_cal::compensation(
            &self.encoder.harmonics,
            self.encoder.counts_per_revolution,
            self.encoder.count_offset,
        )
    }

    /// The orders of the encoder's periodic budget terms whose period is a whole fraction of a
    /// revolution (`2 pi / period` within 1e-6 of an integer): the harmonics a calibration run
    /// can measure and compensate.
    pub fn periodic_orders(&self) -> Vec<u64> {
        self.encoder.periodic.iter().filter_map(|&[period, _]| whole_order(period)).collect()
    }

    /// Measures the encoder's harmonics ([`periodic_orders`](Self::periodic_orders)) from a
    /// constant-rate recording of this stand covering at least one revolution
    /// ([`crate::harmonic_cal::fit_recording`]) and compensates them
    /// ([`compensate`](Self::compensate)); returns the fit.
    ///
    /// # Errors
    /// As [`crate::harmonic_cal::fit_harmonics`]; the calibration is then unchanged.
    pub fn calibrate_harmonics(
        &mut self,
        rec: &crate::Recording,
    ) -> Result<crate::harmonic_cal::HarmonicFit, String> {
        let fit = crate::harmonic_cal::fit_recording(rec, self)?;
        self.compensate(&fit.harmonics);
        Ok(fit)
    }

    /// Compensates the harmonics `fit` measured: they replace the periodic budget terms of the
    /// same orders (what is left of them is their standard errors).
    pub fn compensate(&mut self, harmonics: &[HarmonicCal]) {
        self.encoder.periodic.retain(|&[period, _]| {
            whole_order(period).is_none_or(|n| harmonics.iter().all(|h| h.order != n))
        });
        self.encoder.harmonics = harmonics.to_vec();
    }

    /// The per-sample information of the encoder's integer counts about the line (counts^-2),
    /// from the reading's white noise ([`ratefuse_core::fisher::count_information`]; 0, no
    /// floor, for a noiseless reading).
    pub fn encoder_count_information(&self) -> f64 {
        ratefuse_core::fisher::count_information(self.encoder.noise_rad * self.counts_per_rad())
    }

    /// Checks every field (finite, positive where it must be, a valid mixture).
    ///
    /// # Errors
    /// The first field at fault.
    pub fn validate(&self) -> Result<(), FieldError> {
        if self.format != FORMAT {
            return Err(FieldError::new("format", format!("must be \"{FORMAT}\"")));
        }
        if self.version != VERSION {
            return Err(FieldError::new(
                "version",
                format!("version {} is not supported (this build reads {VERSION})", self.version),
            ));
        }
        check::positive("radius", self.radius)?;
        for (name, s) in [
            ("gyro", &self.gyro),
            ("centripetal", &self.centripetal),
            ("tangential", &self.tangential),
        ] {
            check::positive(&format!("{name}.half_width"), s.half_width)?;
            check::positive(&format!("{name}.sigma"), s.sigma)?;
            check::finite(&format!("{name}.scale_factor"), s.scale_factor)?;
            if s.scale_factor == 0.0 {
                return Err(FieldError::new(format!("{name}.scale_factor"), "must not be 0"));
            }
            check::finite(&format!("{name}.bias"), s.bias)?;
            for (f, v) in [
                ("scale_factor_se", s.scale_factor_se),
                ("bias_se", s.bias_se),
                ("bias_budget", s.bias_budget),
                ("scale_budget", s.scale_budget),
            ] {
                check::non_negative(&format!("{name}.{f}"), v)?;
            }
        }
        if self.encoder.counts_per_revolution == 0 {
            return Err(FieldError::new("encoder.counts_per_revolution", "must be positive"));
        }
        check::non_negative("encoder.noise_rad", self.encoder.noise_rad)?;
        let terms = self.encoder.periodic.len() + self.encoder.harmonics.len();
        if terms > MAX_PERIODIC {
            return Err(FieldError::new(
                "encoder.periodic",
                format!(
                    "at most {MAX_PERIODIC} periodic terms and compensated harmonics together \
                     (this has {terms})"
                ),
            ));
        }
        for (i, h) in self.encoder.harmonics.iter().enumerate() {
            if h.order == 0 {
                return Err(FieldError::new(
                    format!("encoder.harmonics[{i}].order"),
                    "must be positive",
                ));
            }
            for (f, v) in [("sin_rad", h.sin_rad), ("cos_rad", h.cos_rad)] {
                check::finite(&format!("encoder.harmonics[{i}].{f}"), v)?;
            }
            for (f, v) in [("sin_se_rad", h.sin_se_rad), ("cos_se_rad", h.cos_se_rad)] {
                check::non_negative(&format!("encoder.harmonics[{i}].{f}"), v)?;
            }
        }
        for (i, [period, amp]) in self.encoder.periodic.iter().enumerate() {
            check::non_negative(&format!("encoder.periodic[{i}] period"), *period)?;
            check::non_negative(&format!("encoder.periodic[{i}] amplitude"), *amp)?;
        }
        self.encoder_mixture()
            .map_err(|e| FieldError::new("encoder.weights/means/sigmas", e.to_string()))?;
        Ok(())
    }

    /// Parses and validates a calibration from TOML text (`source_name` names it in errors).
    ///
    /// # Errors
    /// A [`ConfigError`] naming the source, line and field.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        config::from_toml_str(text, source_name, Self::validate)
    }

    /// Loads and validates a calibration file.
    ///
    /// # Errors
    /// A [`ConfigError`] naming the file, line and field.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        config::load_toml(path, Self::validate)
    }

    /// The calibration as TOML.
    ///
    /// # Errors
    /// A serialisation error message (not expected for a valid calibration).
    pub fn to_toml_string(&self) -> Result<String, String> {
        toml::to_string_pretty(self).map_err(|e| e.to_string())
    }
}

/// The cycles per revolution of a periodic error of `period` (rad), when that is a whole number
/// (within 1e-6).
fn whole_order(period: f64) -> Option<u64> {
    let n = TAU / period;
    let r = n.round();
    (period > 0.0 && r >= 1.0 && (n - r).abs() < 1e-6 * r).then_some(r as u64)
}

/// Identifies the encoder's continuous error mixture (counts) by EM for whole counts
/// ([`crate::count_em::fit_count_mixture`], BIC over up to 3 components) from the
/// residuals of a straight line fitted to `duration` seconds of a constant-rate rotation at
/// `rate` rad/s (a full turn or more sees every angle).
///
/// # Errors
/// The simulator's or the core's error message.
pub fn identify_encoder_mixture(
    profile: &StandProfile,
    scenario: Scenario,
    rate: f64,
    duration: f64,
    seed: u64,
) -> Result<GaussMixture<f64, 5>, String> {
    let motion = Motion::Constant { rate, duration };
    let sim = Simulator::new(profile, &motion, scenario, seed).map_err(|e| e.to_string())?;
    let mut inst = sim.instance(0);
    let mut rec = sim.new_recording();
    sim.trial_into(0, 0.0, duration, &mut inst, &mut rec);
    // the residuals of the line and of the periodic errors the calibration compensates
    let orders = Calibration::from_profile(
        profile,
        scenario,
        &GaussMixture::gaussian(1.0).map_err(|e| e.to_string())?,
    )
    .periodic_orders();
    let e = &profile.encoder;
    let fit = crate::harmonic_cal::fit_harmonics(
        rec.encoder.times(),
        rec.encoder.values(),
        e.counts_per_revolution(),
        e.count_offset,
        &orders,
    )?;
    Ok(crate::count_em::fit_count_mixture(&fit.residuals, 3)?.mixture)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cal(scenario: Scenario) -> Calibration {
        let m = GaussMixture::new(&[0.5, 0.5], &[-0.25, 0.25], &[0.2, 0.2]).unwrap();
        Calibration::from_profile(&StandProfile::default(), scenario, &m)
    }

    #[test]
    fn round_trips_through_toml_and_validates() {
        let c = cal(Scenario::WithSystematic);
        let text = c.to_toml_string().unwrap();
        let back = Calibration::from_toml_str(&text, "mem").unwrap();
        assert_eq!(back, c);
        let bad = text.replace("version = 1", "version = 9");
        let err = Calibration::from_toml_str(&bad, "cal.toml").unwrap_err().to_string();
        assert!(err.contains("cal.toml") && err.contains("version"), "{err}");
    }

    #[test]
    fn random_only_has_no_systematic_budget() {
        let c = cal(Scenario::RandomOnly).budgets().unwrap();
        assert_eq!(c, Budgets::none());
        let s = cal(Scenario::WithSystematic).budgets().unwrap();
        assert!(s.gyro.variance_at(10.0) > 0.0);
        assert!(s.centripetal.variance_at(10.0) > 0.0);
        // the encoder's periodic terms average out over many periods
        let slow = s.encoder.systematic(1e-3, 1.0).bias;
        let fast = s.encoder.systematic(10.0, 1.0).bias / 10.0;
        assert!(fast < slow / 1e-3, "{fast} {slow}");
        // more periodic terms than a stream holds are refused at validation, naming the field
        let mut many = cal(Scenario::WithSystematic);
        many.encoder.periodic = vec![[1e-3, 1e-6]; MAX_PERIODIC + 1];
        let e = many.validate().unwrap_err().to_string();
        assert!(e.contains("encoder.periodic"), "{e}");
    }

    #[test]
    fn identifies_a_mixture_from_a_rotation() {
        let p = StandProfile::default();
        let m = identify_encoder_mixture(&p, Scenario::WithSystematic, 1.6, 4.0, 3).unwrap();
        // the residual spread is the encoder's systematic error, of order its harmonics
        let sd_counts = m.variance().sqrt();
        let q_arcsec = 1_296_000.0 / p.encoder.counts_per_revolution() as f64;
        let sd_arcsec = sd_counts * q_arcsec;
        assert!(sd_arcsec > 0.2 && sd_arcsec < 1.0, "sd {sd_arcsec} arcsec");
    }
}
