//! The steady-window gate (`ratefuse_core::steady`, `Flags::not_steady`): it never fires on a
//! window at constant rate, whatever the error law, the window's length or the unit of its
//! data; it fires on ramps; and the closed form it hands a ramp to states an interval that
//! holds (95 % covers 95 %) for the quantity it estimates: the window's average rate (the
//! uniform + Gaussian sensors' mean) or the rate at the window's mean time (the encoder's
//! least-squares line, exact under constant acceleration).
//!
//! Fixed seeds. Coverage over 2000 windows a case has a Monte Carlo standard error of 0.0049
//! at 0.95, so the bounds [0.935, 0.965] are three standard errors; where the reading is a
//! deterministic function of a ramp (a quantised output, or counts with sub-count noise) the
//! rounding errors of consecutive samples are not independent draws, and the bound is stated
//! per case below (a quantised output with little noise: conservative, 0.998). `cargo test --release -p ratefuse-core --test integration steady::` (about 10 s).

use crate::estimation;

use estimation::{encoder, encoder_mixture, mixture_draw, quantised, rng, uniform_gauss};
use ratefuse_core::{Encoder, FitOptions, GaussMixture, NoiseScale, UniformGaussLocation};

/// A narrow encoder law (0.35 counts with the rounding): its counts are mostly the line's.
fn narrow_mixture() -> GaussMixture<f64, 3> {
    GaussMixture::new(&[0.5, 0.3, 0.2], &[0.0, 0.05, -0.05], &[0.15, 0.2, 0.3]).unwrap()
}

/// Windows per case of the coverage tests.
const TRIALS: usize = 2000;

fn location(d: f64, sigma: f64) -> UniformGaussLocation<f64> {
    UniformGaussLocation::new(d).unwrap().with_noise(NoiseScale::Calibrated(sigma)).unwrap()
}

#[test]
fn steady_windows_are_never_gated() {
    // uniform + Gaussian, continuous and quantised, d/sigma from 0.25 to 10, in three units
    let mut r = rng(20261220);
    let mut windows = 0;
    for &ratio in &[0.25, 1.0, 3.0, 10.0] {
        for &unit in &[1e-6, 1.0, 1e6] {
            let (d, sigma) = (ratio * unit, unit);
            let fit = location(d, sigma);
            for &n in &[8_usize, 10, 32, 128, 1000] {
                for trial in 0..100 {
                    let loc = 3.7 * unit * f64::from(trial);
                    let y = if trial % 2 == 0 {
                        uniform_gauss(&mut r, n, loc, d, sigma)
                    } else {
                        quantised(&mut r, n, loc, d, sigma)
                    };
                    let e = fit.fit(&y, None).unwrap();
                    assert!(!e.flags.not_steady, "gated: d/sigma {ratio}, unit {unit}, n {n}");
                    windows += 1;
                }
            }
        }
    }
    // the encoder under its count law, the scale held: sub-count to many counts a window,
    // narrow (0.35 counts with the rounding) and wide (the tests' 3-component) error laws
    for (mix, label) in [(encoder_mixture(), "wide"), (narrow_mixture(), "narrow")] {
        let enc = Encoder::new(mix, 1.0e5)
            .unwrap()
            .with_counting(true)
            .with_noise(NoiseScale::Calibrated(1.0))
            .unwrap();
        for &n in &[10_usize, 32, 128] {
            for &omega_c in &[3.0, 300.0, 3.0e4, 3.0e6] {
                for _ in 0..50 {
                    let w = encoder(&mut r, &mix, n, 1000, 1000, 3, 1e-6, 7, omega_c, 1.0);
                    let e = enc.estimate_ticks(&w.ticks, 1e-6, &w.counts, None).unwrap();
                    assert!(!e.rate.flags.not_steady, "gated: {label}, n {n}, {omega_c} counts/s");
                    windows += 1;
                }
            }
        }
    }
    assert_eq!(windows, 4 * 3 * 5 * 100 + 2 * 3 * 4 * 50);
}

/// Coverage of `truth` by `value +- 1.96 se` over windows made by `draw`, and how many were
/// gated.
fn coverage(mut draw: impl FnMut(usize) -> (f64, f64, f64, bool)) -> (f64, usize) {
    let (mut hit, mut gated) = (0_usize, 0_usize);
    for i in 0..TRIALS {
        let (value, se, truth, flag) = draw(i);
        if (value - truth).abs() <= 1.96 * se {
            hit += 1;
        }
        gated += usize::from(flag);
    }
    (hit as f64 / TRIALS as f64, gated)
}

#[test]
fn a_ramps_mean_covers_the_windows_average() {
    // y_i = a + b tau_i + noise: the trend spans 50 to 5000 noise standard deviations
    let mut r = rng(7);
    let n: usize = 128;
    for &(ratio, quantise) in &[(0.25, false), (3.0, false), (3.0, true), (10.0, true)] {
        let (d, sigma) = (ratio * 1e-4, 1e-4);
        let fit = location(d, sigma);
        let sd = (sigma * sigma + d * d / 3.0).sqrt();
        for &span in &[50.0, 5000.0] {
            let (cov, gated) = coverage(|i| {
                let a = 0.37 + 1e-3 * i as f64;
                let mut y =
                    if quantise { vec![0.0; n] } else { uniform_gauss(&mut r, n, 0.0, d, sigma) };
                for (k, v) in y.iter_mut().enumerate() {
                    let tau = 2.0 * k as f64 / (n - 1) as f64 - 1.0;
                    let x = a + 0.5 * span * sd * tau;
                    *v = if quantise { quantised(&mut r, 1, x, d, sigma)[0] } else { *v + x };
                }
                let e = fit.fit(&y, None).unwrap();
                (e.value, e.std_error(), a, e.flags.not_steady)
            });
            assert_eq!(gated, TRIALS, "d/sigma {ratio}, span {span} sd: not every ramp gated");
            eprintln!(
                "uniform + Gaussian d/sigma {ratio}, quantised {quantise}, span {span}: {cov}"
            );
            // continuous: independent errors, the law's variance of a mean is exact (measured
            // 0.947-0.959). Quantised: the rounding of a ramp is a sawtooth of the rate, its
            // mean over the window nearly cancelled, which the law's d^2/3 counts as
            // independent: conservative, slightly where the noise dithers the grid (sigma =
            // d/3: 0.965-0.969), fully where it does not (sigma = d/10: 0.998-0.9995)
            let top = match (quantise, ratio > 3.0) {
                (false, _) => 0.965,
                (true, false) => 0.975,
                (true, true) => 1.0,
            };
            assert!((0.935..=top).contains(&cov), "d/sigma {ratio} q {quantise}: {cov}");
        }
    }
}

#[test]
fn a_ramps_line_covers_the_rate_at_its_mean_time() {
    // counts = round(omega t + alpha t^2 / 2 + e), 128 samples at 1 kHz: the bend
    // alpha (T/2)^2 / 2 of 20 and 2000 of the law's standard deviations (the gate's threshold
    // is a bend of about 7), the tests' wide mixture (10 counts) and a narrow one (0.35)
    let mut r = rng(11);
    let n: usize = 128;
    for (mix, label) in [(encoder_mixture(), "wide"), (narrow_mixture(), "narrow")] {
        let enc = Encoder::new(mix, 1.0)
            .unwrap()
            .with_counting(true)
            .with_noise(NoiseScale::Calibrated(1.0))
            .unwrap();
        let sd = (mix.variance() + 1.0 / 12.0).sqrt();
        for &bend in &[20.0 * sd, 2000.0 * sd] {
            let half = 0.5 * (n - 1) as f64 * 1e-3;
            let alpha = 2.0 * bend / (half * half);
            let (cov, gated) = coverage(|i| {
                let omega = 2.0e4 + 37.0 * i as f64;
                let ticks: Vec<i64> = (0..n).map(|k| k as i64 * 1000).collect();
                let counts: Vec<i64> = ticks
                    .iter()
                    .map(|&k| {
                        let t = k as f64 * 1e-6;
                        let e = mixture_draw(&mut r, &mix);
                        (omega * t + 0.5 * alpha * t * t + e).round() as i64
                    })
                    .collect();
                let e = enc.estimate_ticks(&ticks, 1e-6, &counts, None).unwrap();
                let truth = omega + alpha * e.time;
                (e.rate.value, e.rate.std_error(), truth, e.rate.flags.not_steady)
            });
            assert_eq!(gated, TRIALS, "{label}, bend {bend}: not every ramp gated");
            // measured 0.950-0.958: the rounding is independent enough from sample to sample
            // even under the narrow law, the ramp moving 20 counts a sample
            eprintln!("encoder {label}, bend {bend:.1} counts: {cov}");
            assert!((0.935..=0.965).contains(&cov), "{label}, bend {bend}: coverage {cov}");
        }
    }
}

#[test]
fn the_gate_off_fits_the_ramp_as_before() {
    // with_steady_gate(false): the joint fit, as any window; the same ramp gated and not
    let mut r = rng(3);
    let n: usize = 128;
    let (d, sigma) = (3e-4, 1e-4);
    let mut y = uniform_gauss(&mut r, n, 0.5, d, sigma);
    for (k, v) in y.iter_mut().enumerate() {
        *v += 0.1 * (k as f64 / n as f64 - 0.5);
    }
    let on = location(d, sigma).fit(&y, None).unwrap();
    let off = location(d, sigma)
        .with_options(FitOptions::new().with_steady_gate(false))
        .fit(&y, None)
        .unwrap();
    assert!(on.flags.not_steady && !off.flags.not_steady);
    // the joint fit inflates sigma to the trend: its interval is far wider (here 100x)
    assert!(off.std_error() > 10.0 * on.std_error(), "{} vs {}", off.std_error(), on.std_error());
}

#[test]
fn a_jump_is_gated_with_its_scatter_not_the_laws_variance() {
    // a step of 1000 noise standard deviations in the middle (a fault, not a ramp): the gate
    // fires, and the interval is the scatter's about the fitted trend, far wider than the law's
    let mut r = rng(5);
    let n: usize = 128;
    let (d, sigma) = (3e-4, 1e-4);
    let sd = (sigma * sigma + d * d / 3.0_f64).sqrt();
    let mut y = uniform_gauss(&mut r, n, 0.5, d, sigma);
    for v in y.iter_mut().skip(n / 2) {
        *v += 1000.0 * sd;
    }
    let e = location(d, sigma).fit(&y, None).unwrap();
    assert!(e.flags.not_steady);
    let law_se = sd / (n as f64).sqrt();
    // the step's scatter about a quadratic is of the step's order: 100x the law's here
    assert!(e.std_error() > 30.0 * law_se, "{} vs {law_se}", e.std_error());
    // the encoder: counts that go dead (read 0) two thirds into a window at 2e4 counts/s
    let mix = encoder_mixture();
    let enc = Encoder::new(mix, 1.0)
        .unwrap()
        .with_counting(true)
        .with_noise(NoiseScale::Calibrated(1.0))
        .unwrap();
    let ticks: Vec<i64> = (0..n).map(|k| k as i64 * 1000).collect();
    let counts: Vec<i64> = ticks
        .iter()
        .enumerate()
        .map(|(i, &k)| {
            let e = mixture_draw(&mut r, &mix);
            if i > 2 * n / 3 { 0 } else { (2.0e4 * k as f64 * 1e-6 + e).round() as i64 }
        })
        .collect();
    let e = enc.estimate_ticks(&ticks, 1e-6, &counts, None).unwrap();
    // the law's standard error of a least-squares slope: sd / sqrt(sum (t - tbar)^2)
    let times: Vec<f64> = ticks.iter().map(|&k| k as f64 * 1e-6).collect();
    let tbar = times.iter().sum::<f64>() / n as f64;
    let stt: f64 = times.iter().map(|t| (t - tbar) * (t - tbar)).sum();
    let law_se = (mix.variance() + 1.0 / 12.0).sqrt() / stt.sqrt();
    assert!(e.rate.flags.not_steady);
    assert!(e.rate.std_error() > 10.0 * law_se, "{} vs {law_se}", e.rate.std_error());
}
