//! Invariance to units and resolution (issue #18 item 1): every estimator gives the same answer,
//! in standard errors, and takes the same number of iterations, whatever the unit of its data.
//!
//! Each property draws one realistic window at the reference unit (`k = 0`), re-expresses it at
//! every scale of the range, fits it cold (no warm start) and warm (from the cold answer of the
//! window advanced by a few samples, as a sliding window is refitted), and compares every scale
//! with the reference:
//!
//! - the rate (taken back to the reference unit) within `TOL_SE` of the reference's standard
//!   error, the standard error itself within `TOL_SE` relative, and the solver's iterations
//!   within 1; the path taken (the estimate's flags) identical.
//!
//! Ranges (docs/accuracy.md, "Invariance to units and resolution"):
//!
//! - encoder: counts and mixture (and `counts_per_rad`) times `2^k`, `k = 0..=30`, through
//!   `estimate` (times in s), `estimate_ticks` and `slide_ticks` (integer ticks), and
//!   `estimate_real` (float angles); times times `10^k`, `k = -6..=6` (the rate taken back by
//!   `10^k`), as float times and as the tick period;
//! - gyro, centripetal and tangential accelerometers, and the location fit itself (noise scale
//!   estimated, calibrated, and known): samples, half width, bias, scale factor and any given
//!   noise scale times `10^k`, `k = -9..=9`.
//!
//! In `f32` the same, wherever `f32` holds the window: the encoder's count differences (at the
//! reference resolution) below `2^24`, which a power-of-two scaling keeps exact, and the rate's
//! own resolution `|omega| 2^-24` at most `MAX_RESOLUTION = 0.01` of its standard error (a
//! window whose rate `f32` cannot resolve to that is skipped: 3 of the 48 encoder cases). Float
//! times and samples carry one rounding of `2^-24` relative, which perturbs the data by
//! `2^-24 |y| / sigma` noise units; the windows here keep `|y| / sigma` below `10^3`, so that is
//! below `1e-4` standard errors per sample. The tolerance is `TOL_SE_F32 = 0.01` standard
//! errors, the `f32` solver's own stopping rule (a squared decrement of `1e-4`,
//! `Options::default_tol_decrement`: two fits of the same window each stopped anywhere within
//! it may differ by that much), plus four roundings of the rate itself (`4 |omega| 2^-24`, see
//! `same`).
//!
//! 48 cases per property, fixed seed; the file runs in about 10 s in release
//! (`cargo test --release -p ratefuse-core --test integration invariance::`). `resolution_table` (ignored:
//! `-- --ignored --nocapture`) prints the before/after table of docs/accuracy.md.

use crate::estimation;

use estimation::{encoder, encoder_mixture, rng, uniform_gauss};
use proptest::prelude::*;
use ratefuse_core::{
    Centripetal, Encoder, Estimate, FitOptions, GaussMixture, Gyro, NoiseScale, Real, Start,
    Tangential, UniformGaussLocation,
};

/// `f64`: the solver stops within 1e-3 standard errors (squared decrement 1e-6) and applies a
/// final Newton step, so two fits of one window agree to far better than this; the bound is
/// the issue's.
const TOL_SE: f64 = 1e-3;
/// `f32`: see the module doc.
const TOL_SE_F32: f64 = 1e-2;

/// `T` holds a window when its rate's resolution `|omega| eps / 2` is at most this many
/// standard errors (always in `f64`; in `f32` the tolerance is then at most
/// `TOL_SE_F32 + 0.04`).
const MAX_RESOLUTION: f64 = 0.01;

/// Proptest cases per property (each case fits 2 x 31 or 2 x 19 windows per configuration).
const CASES: u32 = 48;

/// What one fit reports, in the reference unit.
#[derive(Clone, Copy, Debug)]
struct Fit {
    value: f64,
    se: f64,
    iterations: usize,
    flags: ratefuse_core::Flags,
}

impl Fit {
    fn of<T: Real>(e: &Estimate<T>, to_ref: f64) -> Self {
        Fit {
            value: e.value.to_f64() * to_ref,
            se: e.std_error().to_f64() * to_ref,
            iterations: e.report.iterations,
            flags: e.flags,
        }
    }
}

/// The rate's own resolution in `T`, `|omega| eps / 2`, in standard errors of the reference.
fn resolution<T: Real>(reference: &Fit) -> f64 {
    reference.value.abs() * 0.5 * T::EPS.to_f64() / reference.se
}

/// The comparison of a fit with the reference: `Err` names what differs. In `T` the rate is
/// compared within `tol` plus four roundings of itself (the slope's pilot, its ML correction,
/// the time scale, the count scale: `4 |omega| eps / 2`), which is nothing in `f64`.
fn same<T: Real>(what: &str, reference: &Fit, fit: &Fit, tol: f64) -> Result<(), TestCaseError> {
    let tol = tol + 4.0 * resolution::<T>(reference);
    let d = (fit.value - reference.value).abs() / reference.se;
    let s = (fit.se / reference.se - 1.0).abs();
    let it = fit.iterations.abs_diff(reference.iterations);
    prop_assert!(
        d <= tol && s <= tol && it <= 1 && fit.flags == reference.flags,
        "{what}: rate {d:.3e} SE off, SE {s:.3e} relative, {} vs {} iterations, flags {:?} vs {:?}",
        fit.iterations,
        reference.iterations,
        fit.flags,
        reference.flags
    );
    Ok(())
}

/// The encoder's mixture (`encoder_mixture`, standard deviation 10 counts) times `s`.
fn mixture<T: Real>(s: f64) -> GaussMixture<T, 3> {
    let m = encoder_mixture();
    let mu: Vec<T> = m.means().iter().map(|&v| T::cst(v * s)).collect();
    let sd: Vec<T> = m.sigmas().iter().map(|&v| T::cst(v * s)).collect();
    let w: Vec<T> = m.weights().iter().map(|&v| T::cst(v)).collect();
    GaussMixture::new(&w, &mu, &sd).unwrap()
}

/// A reference encoder window: `n + hop` samples at the resolution `res` (the mixture's
/// standard deviation is `10 res` counts: `res = 1/32` is a third of a count), ticks of 1 us
/// every 100 ticks with jitter, a random absolute count and tick origin.
struct EncWindow {
    ticks: Vec<i64>,
    counts: Vec<i64>,
    res: f64,
    n: usize,
    hop: usize,
    noise: NoiseScale<f64>,
}

fn enc_window(seed: u64, n: usize, res_log2: i32, rate: f64, noise: u8) -> EncWindow {
    let res = 2f64.powi(res_log2);
    let mut r = rng(seed);
    let hop = (n / 20).max(1);
    let mix = encoder_mixture();
    let tick0 = (seed % 1_000_003) as i64 * 977;
    let count0 = (seed % 65_537) as i64 * 32_749 - (1 << 30);
    // `rate` rad/s, 1e6 counts/rad at resolution 1 (mixture 10 counts), a window of n * 100 us
    let w = encoder(&mut r, &mix, n + hop, tick0, 100, 20, 1e-6, 0, rate * 1e6, 1.0);
    // the reference counts: the draws at resolution `res` (the same line and error, measured
    // in counts of `1 / res` of these), plus an offset
    let counts: Vec<i64> =
        w.counts.iter().map(|&c| count0 + (c as f64 * res).round() as i64).collect();
    let noise = match noise % 3 {
        0 => NoiseScale::Calibrated(1.0),
        1 => NoiseScale::Estimated,
        _ => NoiseScale::Known(1.0),
    };
    EncWindow { ticks: w.ticks, counts, res, n, hop, noise }
}

fn noise_as<T: Real>(n: NoiseScale<f64>) -> NoiseScale<T> {
    match n {
        NoiseScale::Estimated => NoiseScale::Estimated,
        NoiseScale::Calibrated(l) => NoiseScale::Calibrated(T::cst(l)),
        NoiseScale::Known(l) => NoiseScale::Known(T::cst(l)),
    }
}

/// The encoder at counts times `2^k`: mixture `10 res 2^k` counts, `1e6 res 2^k` counts per
/// radian.
fn enc_at<T: Real>(w: &EncWindow, k: i32) -> Encoder<T, 3> {
    let s = w.res * 2f64.powi(k);
    Encoder::new(mixture::<T>(s), T::cst(1e6 * s)).unwrap().with_noise(noise_as(w.noise)).unwrap()
}

/// Cold and warm fits of the window at counts `2^kc` and ticks of `1e-6 10^kt` s, through
/// `estimate_ticks`, `estimate` (float times), `estimate_real` (float angles) and
/// `slide_ticks`.
fn enc_fits<T: Real>(w: &EncWindow, kc: i32, kt: i32) -> Vec<(&'static str, Fit)> {
    let enc = enc_at::<T>(w, kc);
    let scale = 1i64 << kc;
    let counts: Vec<i64> = w.counts.iter().map(|&c| c * scale).collect();
    let period_f = 1e-6 * 10f64.powi(kt);
    let period = T::cst(period_f);
    let to_ref = 10f64.powi(kt);
    let (n, hop) = (w.n, w.hop);
    let (t0, c0) = (w.ticks[0], counts[0]);
    let times: Vec<T> = w.ticks.iter().map(|&k| T::cst((k - t0) as f64 * period_f)).collect();
    let angles: Vec<T> = counts.iter().map(|&c| T::cst((c - c0) as f64)).collect();
    let (tk, ck) = (&w.ticks, &counts);
    let mut out = vec![];
    let cold = enc.estimate_ticks(&tk[..n], period, &ck[..n], None).unwrap();
    let warm = enc.estimate_ticks(&tk[hop..], period, &ck[hop..], Some(&cold)).unwrap();
    out.push(("ticks cold", Fit::of(&cold.rate, to_ref)));
    out.push(("ticks warm", Fit::of(&warm.rate, to_ref)));
    let cold = enc.estimate(&times[..n], &ck[..n], None).unwrap();
    let warm = enc.estimate(&times[hop..], &ck[hop..], Some(&cold)).unwrap();
    out.push(("times cold", Fit::of(&cold.rate, to_ref)));
    out.push(("times warm", Fit::of(&warm.rate, to_ref)));
    let cold = enc.estimate_real(&times[..n], &angles[..n], None).unwrap();
    let warm = enc.estimate_real(&times[hop..], &angles[hop..], Some(&cold)).unwrap();
    out.push(("real cold", Fit::of(&cold.rate, to_ref)));
    out.push(("real warm", Fit::of(&warm.rate, to_ref)));
    let first = enc.slide_ticks(&tk[..n], period, &ck[..n], None).unwrap();
    let next = enc
        .slide_ticks(&tk[hop..], period, &ck[hop..], Some((&first, &tk[..hop], &ck[..hop])))
        .unwrap();
    out.push(("slide first", Fit::of(&first.estimate.rate, to_ref)));
    out.push(("slide next", Fit::of(&next.estimate.rate, to_ref)));
    out
}

fn check_encoder<T: Real>(w: &EncWindow, tol: f64) -> Result<(), TestCaseError> {
    let reference = enc_fits::<T>(w, 0, 0);
    if reference.iter().any(|(_, r)| resolution::<T>(r) > MAX_RESOLUTION) {
        // T does not hold the window's rate: nothing to compare
        eprintln!("skipped: the rate's resolution in this type is above {MAX_RESOLUTION} SE");
        return Ok(());
    }
    for kc in 1..=30 {
        for ((what, r), (_, f)) in reference.iter().zip(enc_fits::<T>(w, kc, 0)) {
            same::<T>(&format!("{what}, counts x 2^{kc}"), r, &f, tol)?;
        }
    }
    for kt in -6..=6 {
        for ((what, r), (_, f)) in reference.iter().zip(enc_fits::<T>(w, 0, kt)) {
            same::<T>(&format!("{what}, times x 10^{kt}"), r, &f, tol)?;
        }
    }
    Ok(())
}

/// A uniform + Gaussian window: `n + hop` samples, half width `d = 0.5`, `sigma = d / h`, at a
/// location `|mu| / sigma < 300`.
struct UgWindow {
    y: Vec<f64>,
    d: f64,
    sigma: f64,
    m: f64,
    b: f64,
    n: usize,
    hop: usize,
    noise: u8,
}

fn ug_window(seed: u64, n: usize, h: f64, rate: f64, noise: u8) -> UgWindow {
    let mut r = rng(seed);
    let (d, m, b) = (0.5, 2.0, 0.3);
    let sigma = d / h;
    let hop = (n / 20).max(1);
    let y = uniform_gauss(&mut r, n + hop, m * rate + b, d, sigma);
    UgWindow { y, d, sigma, m, b, n, hop, noise }
}

impl UgWindow {
    fn noise<T: Real>(&self, s: f64) -> NoiseScale<T> {
        match self.noise % 3 {
            0 => NoiseScale::Calibrated(T::cst(self.sigma * s)),
            1 => NoiseScale::Estimated,
            _ => NoiseScale::Known(T::cst(self.sigma * s)),
        }
    }
}

/// Cold and warm fits of the gyro, the centripetal and tangential sensors (the same samples
/// read as their outputs) and the location fit at samples times `10^k`.
fn ug_fits<T: Real>(w: &UgWindow, k: i32) -> Vec<(&'static str, Fit)> {
    let s = 10f64.powi(k);
    let y: Vec<T> = w.y.iter().map(|&v| T::cst(v * s)).collect();
    let (d, m, b) = (T::cst(w.d * s), T::cst(w.m * s), T::cst(w.b * s));
    let (n, hop) = (w.n, w.hop);
    let (a, z) = (&y[..n], &y[hop..]);
    let mut out = vec![];
    let gyro = Gyro::new(d, m, b).unwrap().with_noise(w.noise(s)).unwrap();
    let cold = gyro.estimate(a, None).unwrap();
    let warm = gyro.estimate(z, Some(&cold)).unwrap();
    out.push(("gyro cold", Fit::of(&cold, 1.0)));
    out.push(("gyro warm", Fit::of(&warm, 1.0)));
    let radius = T::cst(0.25);
    let c = Centripetal::new(d, m, b, radius).unwrap().with_noise(w.noise(s)).unwrap();
    let cold = c.estimate(a, None, None).unwrap();
    let warm = c.estimate(z, None, Some(&cold)).unwrap();
    out.push(("centripetal cold", Fit::of(&cold.acceleration, 1.0)));
    out.push(("centripetal warm", Fit::of(&warm.acceleration, 1.0)));
    let t = Tangential::new(d, m, b, radius).unwrap().with_noise(w.noise(s)).unwrap();
    let cold = t.estimate(a, None).unwrap();
    let warm = t.estimate(z, Some(&cold)).unwrap();
    out.push(("tangential cold", Fit::of(&cold, 1.0)));
    out.push(("tangential warm", Fit::of(&warm, 1.0)));
    let loc = UniformGaussLocation::new(d)
        .unwrap()
        .with_noise(w.noise(s))
        .unwrap()
        .with_options(FitOptions::new());
    let cold = loc.fit(a, None).unwrap();
    let start =
        Start { location: cold.value, sigma: Some(cold.noise_scale).filter(|v| *v > T::zero()) };
    let warm = loc.fit(z, Some(start)).unwrap();
    out.push(("location cold", Fit::of(&cold, 1.0 / s)));
    out.push(("location warm", Fit::of(&warm, 1.0 / s)));
    out
}

fn check_ug<T: Real>(w: &UgWindow, tol: f64) -> Result<(), TestCaseError> {
    let reference = ug_fits::<T>(w, 0);
    for k in -9..=9 {
        for ((what, r), (_, f)) in reference.iter().zip(ug_fits::<T>(w, k)) {
            same::<T>(&format!("{what}, samples x 10^{k}"), r, &f, tol)?;
        }
    }
    Ok(())
}

proptest! {
    // fixed seed: the same cases on every run (a failure is reproduced by the seed alone)
    #![proptest_config(ProptestConfig {
        cases: CASES,
        rng_seed: proptest::test_runner::RngSeed::Fixed(18),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Encoder, f64: sub-count (`2^-5`: standard deviation a third of a count) to multi-count
    /// (`2^3`: 80 counts) resolutions at `k = 0`, so that `2^30` reaches `8.6e10` counts.
    #[test]
    fn encoder_f64_is_invariant(
        seed in any::<u64>(), n in 32usize..=1000, res in -5i32..=3, rate in -2.0f64..2.0,
        noise in 0u8..3,
    ) {
        check_encoder::<f64>(&enc_window(seed, n, res, rate, noise), TOL_SE)?;
    }

    /// Encoder, f32: the same windows (count differences below 2^24 at `k = 0`: at most
    /// `1.3e6 x 0.1 s x 8` counts).
    #[test]
    fn encoder_f32_is_invariant(
        seed in any::<u64>(), n in 32usize..=1000, res in -5i32..=3, rate in -2.0f64..2.0,
        noise in 0u8..3,
    ) {
        check_encoder::<f32>(&enc_window(seed, n, res, rate, noise), TOL_SE_F32)?;
    }

    /// Uniform + Gaussian sensors, f64: `h = d / sigma` from 0.1 to 10, rates with
    /// `|mu| / sigma` below 300.
    #[test]
    fn uniform_gauss_f64_is_invariant(
        seed in any::<u64>(), n in 32usize..=1000, h in 0.1f64..10.0, rate in -3.0f64..3.0,
        noise in 0u8..3,
    ) {
        check_ug::<f64>(&ug_window(seed, n, h, rate, noise), TOL_SE)?;
    }

    /// The same in f32.
    #[test]
    fn uniform_gauss_f32_is_invariant(
        seed in any::<u64>(), n in 32usize..=1000, h in 0.1f64..10.0, rate in -3.0f64..3.0,
        noise in 0u8..3,
    ) {
        check_ug::<f32>(&ug_window(seed, n, h, rate, noise), TOL_SE_F32)?;
    }
}

/// The table of docs/accuracy.md ("Invariance to units and resolution"): cold fits (ticks,
/// calibrated `lambda`, the default) of 200 windows of N = 100 and N = 1000 at counts and
/// mixture times `2^k` (standard deviation `10 x 2^k` counts), against `k = 0`: iterations
/// (mean, max), windows stopped at the iteration limit or by a fallback, and the largest
/// difference in rate (reference standard errors) and in standard error (relative). Run with
/// `--ignored --nocapture`; it fails unless every window matches its reference within
/// `TOL_SE` and the iteration count within 1.
#[test]
#[ignore = "the measurement behind docs/accuracy.md; about 10 s in release"]
fn resolution_table() {
    let mut bad = 0;
    for n in [100, 1000] {
        eprintln!("N = {n}");
        eprintln!(
            "| k | sd (counts) | iterations mean | max | at limit | fallback | rate diff (SE) | SE diff (rel) |"
        );
        let windows: Vec<EncWindow> =
            (0..200).map(|i| enc_window(1800 + i, n, 0, 1.3, 0)).collect();
        let fit = |w: &EncWindow, k: i32| {
            let enc = enc_at::<f64>(w, k);
            let counts: Vec<i64> = w.counts.iter().map(|&c| c << k).collect();
            enc.estimate_ticks(&w.ticks[..n], 1e-6, &counts[..n], None).unwrap().rate
        };
        let reference: Vec<_> = windows.iter().map(|w| fit(w, 0)).collect();
        for k in [0, 4, 8, 10, 12, 14, 16, 20, 24, 30] {
            let (mut sum, mut max, mut limit, mut fallback) = (0, 0, 0, 0);
            let (mut d_max, mut s_max) = (0.0_f64, 0.0_f64);
            for (w, r) in windows.iter().zip(&reference) {
                let e = fit(w, k);
                sum += e.report.iterations;
                max = max.max(e.report.iterations);
                limit +=
                    usize::from(e.report.termination == ratefuse_core::Termination::MaxIterations);
                fallback += usize::from(e.flags.fallback());
                let d = (e.value - r.value).abs() / r.std_error();
                let s = (e.std_error() / r.std_error() - 1.0).abs();
                d_max = d_max.max(d);
                s_max = s_max.max(s);
                if d > TOL_SE || s > TOL_SE || e.report.iterations.abs_diff(r.report.iterations) > 1
                {
                    bad += 1;
                }
            }
            eprintln!(
                "| {k} | {:.3e} | {:.2} | {max} | {limit} | {fallback} | {d_max:.2e} | {s_max:.2e} |",
                10.0 * 2f64.powi(k),
                sum as f64 / 200.0
            );
        }
    }
    assert_eq!(bad, 0, "{bad} windows differ from their reference");
}
