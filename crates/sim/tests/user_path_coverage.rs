//! Coverage of the fused 95 % interval on the user's path (issue #16): `simulate` a recording,
//! then `estimate` it with the study calibration of its scenario, as Python's
//! `ratefuse.estimate(ratefuse.simulate(rate, duration, scenario, seed), window,
//! calibration=ratefuse.study_calibration(scenario=scenario))` and the CLI's `ratefuse
//! simulate` + `ratefuse estimate` do. Each window is its own recording with its own seed
//! (derived from scenario, window, rate and trial), `1.05 x` the window long, of which the one
//! full window is estimated; the truth is the simulated constant rate.
//!
//! The calibration is the one `estimate` takes with none given
//! (`ratefuse_sim::defaults::default_calibration` of the recording), the same a user passing
//! `study_calibration(scenario=...)` gets (`defaults`' unit tests and `tests/cli.rs` check
//! that).
//!
//! With systematic errors the user also calibrates the stand's encoder harmonics first, from a
//! rotation of the same stand (`simulate` with the same seed draws the same stand): two
//! revolutions at 360 deg/s, `harmonic_cal::fit_recording`, and the window estimated with them
//! compensated (`Pipeline::compensated`; in Python `Calibration.calibrate_harmonics`).
//!
//! - `user_path_intervals_cover_at_every_point` (about 6 s in release on one core): 1e-3, 0.1,
//!   10 and 1000 deg/s, 1 s and 0.1 s windows, both scenarios, 400 windows each; the fused
//!   interval (`ml_fusion`, `|err| <= 1.959964 sqrt(var)`) must cover within [0.915, 0.985]
//!   (about three binomial standard errors of 0.95 at 400 windows, 0.0109 each) at every
//!   point. It prints a table with the gyro's and the encoder's ML coverage, each with its own
//!   systematic budget (`WindowResult::ml_stated`), and the fused RMS error:
//!
//!   ```text
//!   cargo test --release -p ratefuse-sim --test integration user_path_coverage:: -- --nocapture
//!   ```
//!
//! - `user_path_intervals_cover_random_only` (about 2 s): the same 400 windows at the four
//!   random-only points at 1e-3 and 10 deg/s, within three binomial standard errors at 400
//!   windows, [0.917, 0.983].

use std::fmt::Write as _;

use ratefuse_sim::defaults::default_calibration;
use ratefuse_sim::pipeline::{Pipeline, RateVar};
use ratefuse_sim::rng::splitmix64;
use ratefuse_sim::{Motion, Recording, Scenario, StandProfile, simulate};

/// The two-sided 95 % normal quantile.
const Z95: f64 = 1.959964;
/// The recording's length in windows (the one full window and a little more, as a user
/// simulating "about a window" would).
const LENGTH: f64 = 1.05;

const SCENARIOS: [Scenario; 2] = [Scenario::RandomOnly, Scenario::WithSystematic];
const WINDOWS_S: [f64; 2] = [1.0, 0.1];
const RATES_DEG_S: [f64; 4] = [1e-3, 1e-1, 10.0, 1000.0];

/// Windows a point.
const TRIALS: u64 = 400;
/// The issue's band at 400 windows a point: about three binomial standard errors of 0.95
/// (`band(400)` is [0.917, 0.983]; this is 3.2 of them).
const ISSUE_BAND: (f64, f64) = (0.915, 0.985);

/// Three standard errors of a binomial proportion 0.95 at `n` trials: `3 sqrt(0.95 0.05 / n)`.
fn band(n: usize) -> (f64, f64) {
    let half = 3.0 * (0.95 * 0.05 / n as f64).sqrt();
    (0.95 - half, 0.95 + half)
}

/// The seed of one recording: a bijection of (scenario, window, rate, trial) indices.
fn seed(scenario: usize, window: usize, rate: usize, trial: u64) -> u64 {
    let point = ((scenario * WINDOWS_S.len() + window) * RATES_DEG_S.len() + rate) as u64;
    splitmix64(0x16_u64 << 56 ^ point << 32 ^ trial)
}

/// Coverage of one estimate's 95 % interval, over the windows that have one.
#[derive(Default)]
struct Tally {
    n: usize,
    inside: usize,
    sum_sq: f64,
}

impl Tally {
    fn add(&mut self, e: Option<RateVar>, truth: f64) {
        if let Some(e) = e {
            let err = e.rate - truth;
            self.n += 1;
            self.inside += usize::from(err.abs() <= Z95 * e.variance.sqrt());
            self.sum_sq += err * err;
        }
    }

    fn coverage(&self) -> f64 {
        self.inside as f64 / self.n as f64
    }

    fn rms(&self) -> f64 {
        (self.sum_sq / self.n as f64).sqrt()
    }
}

/// One point of the table.
struct Point {
    scenario: Scenario,
    window_s: f64,
    rate_deg_s: f64,
    fused: Tally,
    gyro: Tally,
    encoder: Tally,
}

/// The recording of `trial` at a point, as `simulate` gives it.
fn recording(profile: &StandProfile, (si, wi, ri): (usize, usize, usize), trial: u64) -> Recording {
    let duration = LENGTH * WINDOWS_S[wi];
    let motion = Motion::Constant { rate: RATES_DEG_S[ri].to_radians(), duration };
    simulate(profile, &motion, SCENARIOS[si], duration, seed(si, wi, ri, trial)).unwrap()
}

/// `trials` windows at one point, each simulated and estimated as a user does.
fn point(
    profile: &StandProfile,
    pipe: &Pipeline,
    (si, wi, ri): (usize, usize, usize),
    trials: u64,
) -> Point {
    let (scenario, window_s, rate_deg_s) = (SCENARIOS[si], WINDOWS_S[wi], RATES_DEG_S[ri]);
    let rate = rate_deg_s.to_radians();
    let mut p = Point {
        scenario,
        window_s,
        rate_deg_s,
        fused: Tally::default(),
        gyro: Tally::default(),
        encoder: Tally::default(),
    };
    for trial in 0..trials {
        let rec = recording(profile, (si, wi, ri), trial);
        // with systematic errors the user first calibrates the stand's encoder harmonics from a
        // rotation of the same stand (the same seed draws the same stand): two revolutions at
        // 360 deg/s
        let own = (scenario == Scenario::WithSystematic).then(|| {
            let motion = Motion::Constant { rate: std::f64::consts::TAU, duration: 2.0 };
            let run = simulate(profile, &motion, scenario, 2.0, seed(si, wi, ri, trial)).unwrap();
            let fit = ratefuse_sim::harmonic_cal::fit_recording(&run, pipe.calibration()).unwrap();
            pipe.compensated(&fit.harmonics).unwrap()
        });
        let pipe = own.as_ref().unwrap_or(pipe);
        let windows = pipe.run_windows(&rec, window_s);
        assert_eq!(windows.len(), 1, "{scenario} {window_s} s {rate_deg_s} deg/s trial {trial}");
        let r = &windows[0].2;
        p.fused.add(r.ml_fusion, rate);
        p.gyro.add(r.ml_stated.gyro, rate);
        p.encoder.add(r.ml_stated.encoder, rate);
    }
    p
}

/// Runs the points, prints their table, and returns the points whose fused coverage is
/// outside `(lo, hi)` or that lack a fused estimate in some window.
fn run(points: &[(usize, usize, usize)], trials: u64, (lo, hi): (f64, f64)) -> Vec<String> {
    let profile = StandProfile::default();
    // the calibration `estimate` takes with none given, from a recording of the scenario: the
    // study calibration a user passing `study_calibration(scenario=...)` gets
    let pipes: Vec<Option<Pipeline>> = (0..SCENARIOS.len())
        .map(|si| {
            let &first = points.iter().find(|p| p.0 == si)?;
            let d = default_calibration(&profile, Some(&recording(&profile, first, 0))).unwrap();
            assert_eq!(d.scenario, SCENARIOS[si], "{}", d.why);
            Some(Pipeline::new(&d.calibration).unwrap())
        })
        .collect();
    let mut table = format!(
        "user path, {trials} windows a point, fused band [{lo:.3}, {hi:.3}]\n\
         | scenario | window_s | rate_deg_s | n | fused | gyro | encoder | fused_rms_deg_s |\n\
         |---|---|---|---|---|---|---|---|\n"
    );
    let mut failures = Vec::new();
    for &(si, wi, ri) in points {
        let pipe = pipes[si].as_ref().unwrap();
        let p = point(&profile, pipe, (si, wi, ri), trials);
        let _ = writeln!(
            table,
            "| {} | {} | {:e} | {} | {:.4} | {:.4} ({}) | {:.4} ({}) | {:.3e} |",
            p.scenario,
            p.window_s,
            p.rate_deg_s,
            p.fused.n,
            p.fused.coverage(),
            p.gyro.coverage(),
            p.gyro.n,
            p.encoder.coverage(),
            p.encoder.n,
            p.fused.rms().to_degrees(),
        );
        let cov = p.fused.coverage();
        if p.fused.n != trials as usize || !(lo..=hi).contains(&cov) {
            failures.push(format!(
                "{} {} s {:e} deg/s: fused coverage {cov:.4} over {} of {trials} windows",
                p.scenario, p.window_s, p.rate_deg_s, p.fused.n
            ));
        }
    }
    eprintln!("{table}");
    failures
}

/// The issue's test: every point, 400 windows each, the issue's band [`ISSUE_BAND`].
#[test]
fn user_path_intervals_cover_at_every_point() {
    let mut points = Vec::new();
    for si in 0..SCENARIOS.len() {
        for wi in 0..WINDOWS_S.len() {
            for ri in 0..RATES_DEG_S.len() {
                points.push((si, wi, ri));
            }
        }
    }
    let failures = run(&points, TRIALS, ISSUE_BAND);
    let (lo, hi) = ISSUE_BAND;
    assert!(failures.is_empty(), "fused coverage outside [{lo:.3}, {hi:.3}]:\n{failures:#?}");
}

/// The points that hold today, by default: random-only at 1e-3 and 10 deg/s, 1 s and 0.1 s
/// windows, the full test's 400 windows at each, with the band of three standard errors of a
/// binomial proportion 0.95 at 400 trials (3 x 0.0109: [0.917, 0.983]).
#[test]
fn user_path_intervals_cover_random_only() {
    let points = [(0, 0, 0), (0, 0, 2), (0, 1, 0), (0, 1, 2)];
    let failures = run(&points, TRIALS, band(TRIALS as usize));
    assert!(failures.is_empty(), "{failures:#?}");
}
