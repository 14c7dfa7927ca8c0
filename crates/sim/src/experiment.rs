//! The study of the paper's Fig. 2 and Fig. 3, redone (METHOD.md sections 1 and 6).
//!
//! For each scenario (random errors only; with systematic errors), each window length `T`, and
//! each rate of a log-spaced sweep, `trials` independent windows are simulated at constant rate
//! (each trial a fresh stand instance: start angle, and in the systematic scenario its
//! residual biases, scale factors, encoder error phases) and pushed through the
//! pipeline ([`crate::pipeline::Pipeline`]). The tables hold RMS errors over the trials:
//!
//! - per sensor (Fig. 2): gyro `ml`/`mean`, encoder `ml`/`ls`/`two_point`, centripetal
//!   `ml`/`mean` (at the pilot rate), and the tangential accelerometer through a run-up from
//!   rest to the rate (`ml_runup`/`mean_runup`: its rate is the integral of its increments over
//!   consecutive windows of length `T`; it sees no constant rate);
//! - per method (Fig. 3): `ml_fusion`, `ml_fusion_random` (weights without budgets),
//!   `switching`, `mean`, `ivw_classical`, `kalman`, and `crlb`, the root of the bound of the
//!   fused estimate, `1 / sum_k 1 / (CRLB_k + s_k)`: `CRLB_k` the sensor's phase-averaged
//!   Cramér-Rao bound (mean over [`BOUND_TRIALS`] trials), `s_k` the mean square over all trials
//!   of the systematic rate error the simulator drew for it (`systematic_errors`: residual
//!   bias, scale factor and nonlinearity against the nominal calibration, the bias
//!   instability's variance, the encoder's periodic error left after compensation), 0 in the
//!   random-only scenario (the Cramér-Rao bound proper). The systematic part comes from the
//!   errors drawn, not from the budgets the estimators are told.
//!
//! In the systematic scenario each trial's stand calibrates its encoder's harmonics with a
//! run of its own ([`harmonic_cal::RUN_RATE`], [`harmonic_cal::RUN_S`], from a random time of
//! a run twice as long, so that it starts at an angle unrelated to the window's), and the
//! window is estimated with them compensated ([`Pipeline::compensated`]).
//!
//! Determinism: every (scenario, window, rate) point has a seed derived from the run seed and
//! its indices, every trial its own streams ([`crate::rng`]), and the per-trial results are
//! collected in trial order before any sum, so the tables are identical for any thread count.

use std::f64::consts::PI;

use ratefuse_core::tangential::{RateIntegrator, Tangential};
use rayon::prelude::*;

use crate::calibration::{Calibration, identify_encoder_mixture};
use crate::harmonic_cal;
use crate::motion::Motion;
use crate::pipeline::{Pipeline, RateVar, WindowResult};
use crate::profile::StandProfile;
use crate::rng::splitmix64;
use crate::simulate::Simulator;
use crate::stand::Scenario;

/// Degrees per radian.
pub const DEG: f64 = 180.0 / PI;

/// What to run.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyConfig {
    /// Windows per point.
    pub trials: usize,
    /// Run seed.
    pub seed: u64,
    /// Rates, deg/s.
    pub rates_deg_s: Vec<f64>,
    /// Window lengths, s.
    pub windows_s: Vec<f64>,
    /// Duration of the tangential run-up from rest, s.
    pub runup_s: f64,
    /// Scenarios.
    pub scenarios: Vec<Scenario>,
}

impl StudyConfig {
    /// The default study: 13 rates from 1e-3 to 1e3 deg/s, windows 1, 0.1, 0.01 s, both
    /// scenarios, `trials` windows per point.
    pub fn full(trials: usize, seed: u64) -> Self {
        Self {
            trials,
            seed,
            rates_deg_s: (0..13).map(|i| 10f64.powf(-3.0 + 0.5 * f64::from(i))).collect(),
            windows_s: vec![1.0, 0.1, 0.01],
            runup_s: 1.0,
            scenarios: vec![Scenario::RandomOnly, Scenario::WithSystematic],
        }
    }

    /// A quick look: 7 rates (one per decade), the same windows and scenarios.
    pub fn quick(trials: usize, seed: u64) -> Self {
        Self {
            rates_deg_s: (0..7).map(|i| 10f64.powi(i - 3)).collect(),
            ..Self::full(trials, seed)
        }
    }

    /// Number of (scenario, window, rate) points.
    pub fn points(&self) -> usize {
        self.scenarios.len() * self.windows_s.len() * self.rates_deg_s.len()
    }
}

/// A row of the per-sensor table.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorRow {
    /// `random_only` or `with_systematic`.
    pub scenario: &'static str,
    /// Window length, s.
    pub window_s: f64,
    /// Rate, deg/s.
    pub rate_deg_s: f64,
    /// `gyro`, `encoder`, `centripetal`, `tangential`.
    pub sensor: &'static str,
    /// Estimator name.
    pub estimator: &'static str,
    /// RMS error, deg/s.
    pub rms_error_deg_s: f64,
    /// Trials that gave an estimate.
    pub n: usize,
    /// Fraction of trials whose error lay within the 95 % interval the estimator states alone:
    /// its random variance plus its sensor's systematic budget
    /// ([`WindowResult::ml_stated`], [`WindowResult::classical_stated`]); NaN for the
    /// two-point difference and the tangential run-up, which state none here.
    pub coverage95: f64,
}

/// A row of the methods table.
#[derive(Clone, Debug, PartialEq)]
pub struct MethodRow {
    /// `random_only` or `with_systematic`.
    pub scenario: &'static str,
    /// Window length, s.
    pub window_s: f64,
    /// Rate, deg/s.
    pub rate_deg_s: f64,
    /// Method name.
    pub method: &'static str,
    /// RMS error, deg/s (for `crlb`, the root of the mean bound).
    pub rms_error_deg_s: f64,
    /// Trials that gave an estimate.
    pub n: usize,
    /// Fraction of trials whose error lay within the reported 95 % interval (NaN where the
    /// method reports no variance).
    pub coverage95: f64,
}

/// The tables of a study.
#[derive(Clone, Debug, PartialEq)]
pub struct Study {
    /// What was run.
    pub config: StudyConfig,
    /// Fig. 2.
    pub sensors: Vec<SensorRow>,
    /// Fig. 3.
    pub methods: Vec<MethodRow>,
    /// The calibration used in each scenario.
    pub calibrations: Vec<(Scenario, Calibration)>,
}

/// The scenario's name in the tables.
pub fn scenario_name(s: Scenario) -> &'static str {
    match s {
        Scenario::RandomOnly => "random_only",
        Scenario::WithSystematic => "with_systematic",
    }
}

fn point_seed(seed: u64, a: usize, b: usize, c: usize) -> u64 {
    splitmix64(splitmix64(splitmix64(seed ^ 0x5EED) ^ a as u64) ^ ((b as u64) << 16 | c as u64))
}

/// Puts the digital sensors' output grids at a random phase for this trial: each one's bias is
/// shifted by `u ~ U(-d, d)` (the sub-step part of a bias is never known in advance of
/// calibration; calibration measures the whole bias), and the readings are later corrected by
/// the same `u`, as a calibrated bias would be. Without it every trial at a rate shares one
/// grid phase, and a rate that happens to sit on a grid value looks better (or worse) than the
/// same rate a fraction of a step away. Returns the shifts (gyro, centripetal, tangential).
fn grid_phase(inst: &mut crate::stand::StandInstance, seed: u64, trial: u64) -> [f64; 3] {
    use rand::RngExt;
    let mut rng =
        crate::rng::stream_rng(splitmix64(seed ^ 0x6A1D), trial, crate::rng::Stream::Systematic);
    let mut shift = |ch: &mut crate::digital::Channel| {
        let u: f64 = rng.random_range(-0.5..0.5) * ch.quantum;
        ch.bias += u;
        u
    };
    [
        shift(inst.gyro.channel_mut()),
        shift(inst.centripetal.channel_mut()),
        shift(inst.tangential.channel_mut()),
    ]
}

/// Draws trial `trial`'s instance, shifts its grids ([`grid_phase`]), samples the window and
/// removes the shifts from the readings.
pub(crate) fn phased_trial(
    sim: &Simulator,
    trial: u64,
    duration: f64,
    inst: &mut crate::stand::StandInstance,
    rec: &mut crate::recording::Recording,
) -> [f64; 3] {
    inst.redraw(sim.profile(), sim.scenario(), sim.seed(), trial);
    let shifts = grid_phase(inst, sim.seed(), trial);
    let [ug, uc, ut] = shifts;
    sim.window_into(inst, trial, 0.0, duration, rec);
    for (samples, u) in [(&mut rec.gyro, ug), (&mut rec.centripetal, uc), (&mut rec.tangential, ut)]
    {
        let t = samples.times().to_vec();
        let v: Vec<f64> = samples.values().iter().map(|&y| y - u).collect();
        if let Some(s) = crate::recording::Samples::from_parts(t, v) {
            *samples = s;
        }
    }
    shifts
}

/// The systematic rate errors (rad/s) this trial's stand makes at `omega`, from its drawn
/// parameters against the calibration's nominal ones: the gyro's `((M - M0) omega + k2 omega^2 +
/// b - b0) / M0`, the centripetal rate's from its accelerometer's (`sqrt((a - b0) / (M0 R)) -
/// omega`), and the encoder's least-squares slope, over this window's sample times, of the
/// periodic angle error the compensation leaves (all of it when `fit` is `None`). The bias
/// instability's variance is added by the caller (its realisation is not kept). What the
/// systematic scenario's bound takes: the errors the simulator draws, not the budgets.
fn systematic_errors(
    inst: &crate::stand::StandInstance,
    shifts: [f64; 3],
    cal: &Calibration,
    fit: Option<&harmonic_cal::HarmonicFit>,
    encoder_times: &[f64],
    omega: f64,
) -> [f64; 3] {
    let g = inst.gyro.channel();
    let (m0, b0) = (cal.gyro.scale_factor, cal.gyro.bias);
    let gyro = (g.ideal(omega) - shifts[0] - (m0 * omega + b0)) / m0;
    let c = inst.centripetal.channel();
    let r = cal.radius;
    let a = c.ideal(omega * omega * r) - shifts[1];
    let centripetal =
        ((a - cal.centripetal.bias) / (cal.centripetal.scale_factor * r)).max(0.0).sqrt()
            * omega.signum()
            - omega;
    // the residual harmonics: the truth less what the calibration subtracts
    let truth = inst.encoder.harmonic_coefficients();
    let residual: Vec<(f64, f64, f64)> = truth
        .iter()
        .map(|&(order, a, b)| {
            let h = fit.and_then(|f| f.harmonics.iter().find(|h| h.order == order));
            let (fa, fb) = h.map_or((0.0, 0.0), |h| (h.sin_rad, h.cos_rad));
            (order as f64, a - fa, b - fb)
        })
        .collect();
    let n = encoder_times.len() as f64;
    let tbar = encoder_times.iter().sum::<f64>() / n.max(1.0);
    let (mut stt, mut sth) = (0.0, 0.0);
    for &t in encoder_times {
        let th = (inst.encoder.start_angle() + omega * t).rem_euclid(std::f64::consts::TAU);
        let h: f64 =
            residual.iter().map(|&(k, a, b)| a * (k * th).sin() + b * (k * th).cos()).sum();
        stt += (t - tbar) * (t - tbar);
        sth += (t - tbar) * h;
    }
    let encoder = if stt > 0.0 { sth / stt } else { 0.0 };
    [gyro, encoder, centripetal]
}

/// Trials per point whose exact bound is computed (it is averaged, and costs a pass over
/// every sample's quantisation grid).
pub const BOUND_TRIALS: usize = 64;

/// The random-error Cramér-Rao bounds of this trial's readings (gyro, encoder, centripetal),
/// averaged over the phase of each output grid (which [`grid_phase`] makes random): the
/// information of a quantised Gaussian reading averaged over its phase is that of the
/// uniform-plus-Gaussian law, `J(d/sigma)/sigma^2` ([`crate::bound`] checks the identity), so
/// this is the van Trees bound for the phase-averaged mean square error the tables report. (The
/// bound at a fixed phase, `1 / I_q(mu)`, is not a bound here: at most phases every estimator
/// of quantised data is biased.) The encoder's noise is its white noise with the jitter at this
/// rate, on a grid of one count.
fn phase_averaged_crlb(
    profile: &StandProfile,
    pipe: &Pipeline,
    rec: &crate::recording::Recording,
    omega: f64,
) -> [f64; 3] {
    let [g, _, c] = pipe.crlb(rec, omega);
    let e = &profile.encoder;
    let k = e.counts_per_revolution() as f64 / std::f64::consts::TAU;
    let noise = (e.noise_arcsec * crate::encoder::RAD_PER_ARCSEC).hypot(omega * e.jitter_s) * k;
    let j = ratefuse_core::fisher::count_information(noise);
    let v = ratefuse_core::fisher::line_slope_variance(j, rec.encoder.times());
    [g, v / (k * k), c]
}

/// One trial's errors (rad/s) and reported variances.
#[derive(Clone, Copy, Debug, Default)]
struct TrialOut {
    window: WindowResult,
    truth: f64,
    /// The phase-averaged random-error bounds (gyro, encoder, centripetal; NaN past
    /// [`BOUND_TRIALS`]).
    crlb: [f64; 3],
    /// The stand's systematic rate errors ([`systematic_errors`]).
    systematic: [f64; 3],
    tan_ml: Option<f64>,
    tan_mean: Option<f64>,
}

/// The calibration the study uses in `scenario`: the profile's values and budgets, and the
/// encoder mixture identified from a simulated 4 s rotation at 1.6 rad/s (a full turn).
///
/// # Errors
/// The simulator's or the core's message.
pub fn study_calibration(
    profile: &StandProfile,
    scenario: Scenario,
    seed: u64,
) -> Result<Calibration, String> {
    let mixture = identify_encoder_mixture(profile, scenario, 1.6, 4.0, splitmix64(seed ^ 0xCA1))?;
    let mut cal = Calibration::from_profile(profile, scenario, &mixture);
    cal.encoder.counting = true;
    Ok(cal)
}

/// Runs the study; `progress` is called once per finished point.
///
/// # Errors
/// A message when the profile is invalid or an estimator cannot be built.
pub fn run_study(
    profile: &StandProfile,
    cfg: &StudyConfig,
    progress: &(dyn Fn() + Sync),
) -> Result<Study, String> {
    let cals: Vec<Calibration> = cfg
        .scenarios
        .iter()
        .map(|&s| study_calibration(profile, s, cfg.seed))
        .collect::<Result<_, _>>()?;
    run_study_calibrated(profile, cfg, &cals, progress)
}

/// [`run_study`] with each scenario's calibration given (`calibrations[i]` for
/// `cfg.scenarios[i]`, as [`study_calibration`] makes them) instead of identified here: a
/// caller that runs points one at a time ([`crate::sweep`]) identifies each once.
///
/// # Errors
/// As [`run_study`], or not one calibration per scenario.
pub fn run_study_calibrated(
    profile: &StandProfile,
    cfg: &StudyConfig,
    calibrations_in: &[Calibration],
    progress: &(dyn Fn() + Sync),
) -> Result<Study, String> {
    if calibrations_in.len() != cfg.scenarios.len() {
        return Err(format!(
            "{} calibrations for {} scenarios",
            calibrations_in.len(),
            cfg.scenarios.len()
        ));
    }
    let mut sensors = Vec::new();
    let mut methods = Vec::new();
    let mut calibrations = Vec::new();
    for (si, &scenario) in cfg.scenarios.iter().enumerate() {
        let cal = calibrations_in[si].clone();
        let pipe = Pipeline::new(&cal).map_err(|e| format!("calibration: {e}"))?;
        let sys = scenario == Scenario::WithSystematic;
        let tangential = *pipe.tangential();
        let name = scenario_name(scenario);
        for (wi, &window) in cfg.windows_s.iter().enumerate() {
            for (ri, &rate_deg) in cfg.rates_deg_s.iter().enumerate() {
                let omega = rate_deg / DEG;
                let seed = point_seed(cfg.seed, si, wi, ri);
                let motion = Motion::Constant { rate: omega, duration: window };
                let sim =
                    Simulator::new(profile, &motion, scenario, seed).map_err(|e| e.to_string())?;
                let runup = Motion::Ramp { from: 0.0, to: omega, duration: cfg.runup_s };
                let sim_up = Simulator::new(profile, &runup, scenario, splitmix64(seed))
                    .map_err(|e| e.to_string())?;
                // each trial's stand calibrates its encoder's harmonics with a run of its own
                // (twice as long as the run: each trial's run starts at a random time of it, so
                // that the angle it starts at is not the window's)
                let run = Motion::Constant {
                    rate: harmonic_cal::RUN_RATE,
                    duration: 2.0 * harmonic_cal::RUN_S,
                };
                let sim_cal = Simulator::new(profile, &run, scenario, splitmix64(seed ^ 0xCA11))
                    .map_err(|e| e.to_string())?;
                let compensate = sys && !cal.periodic_orders().is_empty();
                let outs: Vec<TrialOut> = (0..cfg.trials as u64)
                    .into_par_iter()
                    .map_init(
                        || {
                            (
                                sim.instance(0),
                                sim.new_recording(),
                                sim_up.new_recording(),
                                sim_cal.new_recording(),
                            )
                        },
                        |(inst, rec, rec_up, rec_cal), trial| {
                            let shifts = phased_trial(&sim, trial, window, inst, rec);
                            let fit = compensate
                                .then(|| {
                                    rec_cal.clear_samples();
                                    let u = (splitmix64(sim_cal.seed() ^ trial) >> 11) as f64
                                        / (1u64 << 53) as f64;
                                    inst.sample_encoder(
                                        sim_cal.trajectory(),
                                        sim_cal.seed(),
                                        trial,
                                        u * harmonic_cal::RUN_S,
                                        harmonic_cal::RUN_S,
                                        rec_cal,
                                    );
                                    harmonic_cal::fit_recording(rec_cal, &cal).ok()
                                })
                                .flatten();
                            let own =
                                fit.as_ref().and_then(|f| pipe.compensated(&f.harmonics).ok());
                            let p = own.as_ref().unwrap_or(&pipe);
                            let w = p.run(rec, window);
                            let crlb = if (trial as usize) < BOUND_TRIALS {
                                phase_averaged_crlb(profile, p, rec, omega)
                            } else {
                                [f64::NAN; 3]
                            };
                            let systematic = systematic_errors(
                                inst,
                                shifts,
                                &cal,
                                fit.as_ref(),
                                rec.encoder.times(),
                                omega,
                            );
                            phased_trial(&sim_up, trial, cfg.runup_s, inst, rec_up);
                            let (tan_ml, tan_mean) = runup_rate(&tangential, &cal, rec_up, window);
                            TrialOut {
                                window: w,
                                truth: omega,
                                crlb,
                                systematic,
                                tan_ml: tan_ml.map(|r| r - omega),
                                tan_mean: tan_mean.map(|r| r - omega),
                            }
                        },
                    )
                    .collect();
                progress();
                let row =
                    |sensor,
                     estimator,
                     get: &dyn Fn(&TrialOut) -> Option<f64>,
                     stated: Option<fn(&WindowResult) -> Option<RateVar>>| {
                        let (rms, n) = rms(outs.iter().filter_map(get));
                        SensorRow {
                            scenario: name,
                            window_s: window,
                            rate_deg_s: rate_deg,
                            sensor,
                            estimator,
                            rms_error_deg_s: rms * DEG,
                            n,
                            coverage95: stated.map_or(f64::NAN, |f| {
                                coverage(outs.iter().map(|o| (f(&o.window), o.truth)))
                            }),
                        }
                    };
                let err = |f: fn(&WindowResult) -> Option<RateVar>| {
                    move |o: &TrialOut| f(&o.window).map(|r| r.rate - o.truth)
                };
                sensors.push(row("gyro", "ml", &err(|w| w.gyro_ml), Some(|w| w.ml_stated.gyro)));
                sensors.push(row(
                    "gyro",
                    "mean",
                    &err(|w| w.gyro_mean),
                    Some(|w| w.classical_stated.gyro),
                ));
                sensors.push(row(
                    "encoder",
                    "ml",
                    &err(|w| w.encoder_ml),
                    Some(|w| w.ml_stated.encoder),
                ));
                sensors.push(row(
                    "encoder",
                    "ls",
                    &err(|w| w.encoder_ls),
                    Some(|w| w.classical_stated.encoder),
                ));
                sensors.push(row("encoder", "two_point", &err(|w| w.encoder_2pt), None));
                sensors.push(row(
                    "centripetal",
                    "ml",
                    &err(|w| w.centripetal_ml),
                    Some(|w| w.ml_stated.centripetal),
                ));
                sensors.push(row(
                    "centripetal",
                    "mean",
                    &err(|w| w.centripetal_mean),
                    Some(|w| w.classical_stated.centripetal),
                ));
                sensors.push(row("tangential", "ml_runup", &|o| o.tan_ml, None));
                sensors.push(row("tangential", "mean_runup", &|o| o.tan_mean, None));
                let mrow = |method, get: fn(&WindowResult) -> Option<RateVar>| {
                    let (rms, n) =
                        rms(outs.iter().filter_map(|o| get(&o.window).map(|r| r.rate - o.truth)));
                    let coverage = coverage(outs.iter().map(|o| (get(&o.window), o.truth)));
                    MethodRow {
                        scenario: name,
                        window_s: window,
                        rate_deg_s: rate_deg,
                        method,
                        rms_error_deg_s: rms * DEG,
                        n,
                        coverage95: coverage,
                    }
                };
                methods.push(mrow("ml_fusion", |w| w.ml_fusion));
                methods.push(mrow("ml_fusion_random", |w| w.ml_fusion_random));
                methods.push(mrow("switching", |w| w.switching));
                methods.push(mrow("mean", |w| w.mean));
                methods.push(mrow("ivw_classical", |w| w.ivw_classical));
                methods.push(mrow("kalman", |w| w.kalman));
                // the bound: each sensor's mean random-error bound plus the mean square of its
                // systematic errors as the simulator drew them (with the gyro's bias
                // instability's variance), combined as inverse-variance fusion would
                let bounded: Vec<&TrialOut> =
                    outs.iter().filter(|o| o.crlb.iter().all(|c| c.is_finite())).collect();
                let nb = bounded.len();
                let drift = match profile.gyro.bias_instability {
                    crate::digital::BiasInstability::GaussMarkov { sigma, .. } if sys => sigma,
                    _ => 0.0,
                } / cal.gyro.scale_factor;
                let mb = 1.0
                    / (0..3)
                        .map(|k| {
                            let c =
                                bounded.iter().map(|o| o.crlb[k]).sum::<f64>() / nb.max(1) as f64;
                            let ms = outs.iter().map(|o| o.systematic[k].powi(2)).sum::<f64>()
                                / outs.len().max(1) as f64
                                + if k == 0 { drift * drift } else { 0.0 };
                            1.0 / (c + ms)
                        })
                        .filter(|p| p.is_finite())
                        .sum::<f64>();
                methods.push(MethodRow {
                    scenario: name,
                    window_s: window,
                    rate_deg_s: rate_deg,
                    method: "crlb",
                    rms_error_deg_s: mb.sqrt() * DEG,
                    n: nb,
                    coverage95: f64::NAN,
                });
            }
        }
        calibrations.push((scenario, cal));
    }
    Ok(Study { config: cfg.clone(), sensors, methods, calibrations })
}

/// The normal quantile of a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Fraction of the estimates whose error lies within their 95 % interval
/// `|rate - truth| <= Z95 sqrt(variance)`, over those present (NaN when none is).
pub fn coverage(results: impl Iterator<Item = (Option<RateVar>, f64)>) -> f64 {
    let (mut inside, mut n) = (0usize, 0usize);
    for (r, truth) in results {
        if let Some(r) = r {
            n += 1;
            inside += usize::from((r.rate - truth).abs() <= Z95 * r.variance.sqrt());
        }
    }
    if n > 0 { inside as f64 / n as f64 } else { f64::NAN }
}

/// RMS and count of an error sequence (summed in order).
fn rms(errs: impl Iterator<Item = f64>) -> (f64, usize) {
    let (mut s, mut n) = (0.0, 0usize);
    for e in errs {
        s += e * e;
        n += 1;
    }
    (if n > 0 { (s / n as f64).sqrt() } else { f64::NAN }, n)
}

/// The tangential sensor's rate after a run-up from rest: angular accelerations over
/// consecutive windows of `window` seconds, integrated from the known start (0) by a
/// [`RateIntegrator`]; by ML and by sample means.
fn runup_rate(
    est: &Tangential<f64>,
    cal: &Calibration,
    rec: &crate::recording::Recording,
    window: f64,
) -> (Option<f64>, Option<f64>) {
    let y = rec.tangential.values();
    let t = &cal.tangential;
    let per = ((window * rec_rate(rec)).round() as usize).max(1);
    let Ok(mut ml) = RateIntegrator::new(0.0, 0.0) else { return (None, None) };
    let mut mean_rate = 0.0;
    let mut ok = true;
    for chunk in y.chunks(per) {
        let dur = chunk.len() as f64 / rec_rate(rec);
        match est.estimate(chunk, None) {
            Ok(a) => ok &= ml.advance(&a, dur).is_ok(),
            Err(_) => ok = false,
        }
        let m = chunk.iter().sum::<f64>() / chunk.len() as f64;
        mean_rate += (m - t.bias) / (t.scale_factor * cal.radius) * dur;
    }
    (ok.then(|| ml.rate()), Some(mean_rate))
}

fn rec_rate(rec: &crate::recording::Recording) -> f64 {
    let t = rec.tangential.times();
    match (t.first(), t.last()) {
        (Some(a), Some(b)) if t.len() > 1 && b > a => (t.len() - 1) as f64 / (b - a),
        _ => 1.0,
    }
}
