//! The grouped (quantised) likelihood gives the per-sample answer: a digital output's samples
//! repeat on its grid `k 2d`, and summing the likelihood once per distinct value with its count
//! is the same sum with equal terms added first.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;
use ratefuse_core::{FitOptions, Gyro, NoiseScale};

fn quantised(n: usize, mu: f64, sigma: f64, step: f64, seed: u64) -> Vec<f64> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let noise = Normal::new(0.0, sigma).unwrap();
    (0..n).map(|_| ((mu + noise.sample(&mut rng)) / step).round() * step).collect()
}

/// Over 200 seeded quantised windows (d/sigma from 0.5 to 5, N = 128), the grouped and the
/// per-sample fits agree to 1e-12 relative in the rate and its variance: only the order of
/// the additions differs, and Newton's answer moves by the rounding of the sums.
#[test]
fn grouped_fit_equals_per_sample_fit() {
    let mut worst = 0.0_f64;
    for seed in 0..200_u64 {
        let h = 0.5 + 4.5 * (seed as f64 / 199.0);
        let (d, sigma) = (0.5e-4, 0.5e-4 / h);
        let y = quantised(128, 0.3e-4 + 1e-6 * seed as f64, sigma, 2.0 * d, seed);
        for noise in
            [NoiseScale::Estimated, NoiseScale::Calibrated(sigma), NoiseScale::Known(sigma)]
        {
            let make = |grouping| {
                Gyro::new(d, 1.0, 0.0)
                    .unwrap()
                    .with_noise(noise)
                    .unwrap()
                    .with_options(FitOptions::new().with_grouping(grouping))
            };
            let a = make(true).estimate(&y, None).unwrap();
            let b = make(false).estimate(&y, None).unwrap();
            let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1e-300);
            let se = b.variance.sqrt();
            worst = worst.max((a.value - b.value).abs() / se).max(rel(a.variance, b.variance));
            assert_eq!(a.flags, b.flags, "seed {seed}");
        }
    }
    assert!(worst < 1e-12, "worst relative difference {worst:e}");
}

/// Continuous data (off the grid) are summed per sample: grouping changes nothing.
#[test]
fn continuous_data_are_not_grouped() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let noise = Normal::new(0.0, 1.0).unwrap();
    let y: Vec<f64> = (0..100).map(|_| noise.sample(&mut rng)).collect();
    let g = |grouping| {
        Gyro::new(0.1, 1.0, 0.0)
            .unwrap()
            .with_options(FitOptions::new().with_grouping(grouping))
            .estimate(&y, None)
            .unwrap()
    };
    assert_eq!(g(true), g(false));
}
