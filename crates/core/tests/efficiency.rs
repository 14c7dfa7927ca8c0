//! Efficiency at N = 1000: mean squared error of the rate over seeded replicates divided by the
//! Cramér-Rao bound. The full table (4000 replicates per cell, N = 10, 100, 1000) is the
//! example `efficiency_table` (docs/efficiency.md).
//!
//! Tolerance. With `R` replicates the estimated ratio has a relative standard error of about
//! `sqrt(2/R)` (the squared error of a nearly normal estimate has variance `2 MSE^2`). The fast
//! test uses `R = 300` and asserts `ratio <= 1.10 (1 + 3 sqrt(2/R)) = 1.37`: a real loss of
//! efficiency (the sample mean is at 3.1 for h = 10, the least-squares slope at 2.4 for the
//! encoder) fails it, and a correct estimator passes with probability above 0.998 per cell. The
//! release-only test (`cargo test -p ratefuse-core --release -- --ignored`) uses at least the
//! issue's 2000 replicates and the bound 1.10 itself.
//!
//! h = 100 is the hard case (docs/efficiency.md). With `sigma` estimated from the window alone,
//! about 5 % of windows of 1000 samples have a range below `2d`, where the joint ML does not
//! exist (`sigma -> 0`): the ratio is 1.11-1.14. On a calibrated stand the calibration's `sigma`
//! and its standard error enter as a prior on `ln sigma` (`FitOptions::with_scale_prior`); with
//! a calibrated `sigma` that is itself 5 % off (drawn per replicate) the ratio is that of the
//! known-`sigma` fit, 1.05. The heavy tail of the h = 100 errors makes the ratio's sampling error
//! about twice `sqrt(2/R)`, so that row uses 4000 replicates in the release-only test.

use crate::estimation;

use estimation::{encoder, encoder_mixture, mse, rng, uniform_gauss};
use rand_distr::{Distribution, StandardNormal};
use ratefuse_core::{Encoder, FitOptions, Gyro, NoiseScale};

const N: usize = 1000;

/// What the gyro fit knows about `sigma`.
#[derive(Clone, Copy)]
enum Sigma {
    Estimated,
    Known,
    /// Calibrated with this relative error: drawn per replicate, and told to the fit as a prior.
    CalibratedWithin(f64),
}

fn gyro_ratio(h: f64, mode: Sigma, reps: usize, seed: u64) -> f64 {
    let (d, m, b, omega) = (0.5, 2.0, 0.3, 1.7);
    let sigma = d / h;
    let base = Gyro::new(d, m, b).unwrap();
    let mut r = rng(seed);
    let est: Vec<f64> = (0..reps)
        .map(|_| {
            let y = uniform_gauss(&mut r, N, m * omega + b, d, sigma);
            let gyro = match mode {
                Sigma::Estimated => base,
                Sigma::Known => base.with_noise(NoiseScale::Known(sigma)).unwrap(),
                Sigma::CalibratedWithin(sd) => {
                    let z: f64 = StandardNormal.sample(&mut r);
                    base.with_noise(NoiseScale::Calibrated(sigma * (sd * z).exp()))
                        .unwrap()
                        .with_options(FitOptions::new().with_scale_prior(sd).unwrap())
                }
            };
            gyro.estimate(&y, None).unwrap().value
        })
        .collect();
    mse(&est, omega) / base.crlb(sigma, N)
}

fn encoder_ratio(reps: usize, seed: u64) -> f64 {
    let (k, omega) = (1.0e6, 1.3);
    let mix = encoder_mixture();
    let enc = Encoder::new(mix, k).unwrap().with_noise(NoiseScale::Estimated).unwrap();
    let mut r = rng(seed);
    let mut crlb = 0.0;
    let est: Vec<f64> = (0..reps)
        .map(|_| {
            let w = encoder(&mut r, &mix, N, 0, 100, 0, 1e-6, (1 << 31) - 500_000, omega * k, 1.0);
            crlb = enc.crlb(1.0, &w.times);
            enc.estimate_ticks(&w.ticks, 1e-6, &w.counts, None).unwrap().rate.value
        })
        .collect();
    mse(&est, omega) / crlb
}

fn bound(reps: usize) -> f64 {
    1.10 * (1.0 + 3.0 * (2.0 / reps as f64).sqrt())
}

#[test]
fn ml_is_efficient_at_n_1000() {
    let reps = 300;
    let b = bound(reps);
    for (label, ratio) in [
        ("gyro h = 1", gyro_ratio(1.0, Sigma::Estimated, reps, 11)),
        ("gyro h = 10", gyro_ratio(10.0, Sigma::Estimated, reps, 12)),
        ("gyro h = 100, sigma known", gyro_ratio(100.0, Sigma::Known, reps, 13)),
        (
            "gyro h = 100, sigma calibrated to 5 %",
            gyro_ratio(100.0, Sigma::CalibratedWithin(0.05), reps, 15),
        ),
        ("encoder", encoder_ratio(reps, 14)),
    ] {
        eprintln!("{label}: MSE / CRLB = {ratio:.3} (bound {b:.3})");
        assert!(ratio <= b, "{label}: MSE / CRLB = {ratio:.3} > {b:.3}");
    }
}

/// The bound with its replicate count: release only (about 40 s).
#[test]
#[ignore = "release-only Monte Carlo: cargo test -p ratefuse-core --release -- --ignored"]
fn ml_is_within_ten_percent_of_the_bound_at_n_1000() {
    let reps = 2000;
    for (label, ratio, limit) in [
        ("gyro h = 0.01", gyro_ratio(0.01, Sigma::Estimated, reps, 21), 1.10),
        ("gyro h = 1", gyro_ratio(1.0, Sigma::Estimated, reps, 22), 1.10),
        ("gyro h = 10", gyro_ratio(10.0, Sigma::Estimated, reps, 23), 1.10),
        ("gyro h = 100, sigma known", gyro_ratio(100.0, Sigma::Known, 2 * reps, 24), 1.10),
        (
            "gyro h = 100, sigma calibrated to 5 %",
            gyro_ratio(100.0, Sigma::CalibratedWithin(0.05), 2 * reps, 27),
            1.10,
        ),
        // from the window alone: the joint ML does not exist in ~5 % of these windows
        ("gyro h = 100, sigma estimated", gyro_ratio(100.0, Sigma::Estimated, reps, 25), 1.25),
        ("encoder", encoder_ratio(reps, 26), 1.10),
    ] {
        eprintln!("{label}: MSE / CRLB = {ratio:.3} (limit {limit})");
        assert!(ratio <= limit, "{label}: MSE / CRLB = {ratio:.3} > {limit}");
    }
}
