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

/// In `f32` an output near 0.1 on a step of 1.2e-4 lies on the grid only to the reading's own
/// rounding (about 1e-4 of a step), which the grid test allows for: the grouped `f32` fit is
/// the per-sample `f32` fit to 1e-3 standard errors (the two sum in a different order, each
/// with `f32` rounding) and within 0.05 standard errors of the `f64` fit, over 100 windows.
#[test]
fn grouped_fit_in_f32_near_a_large_offset() {
    let mut worst: f64 = 0.0;
    let mut worst64: f64 = 0.0;
    for seed in 0..100_u64 {
        let (d, sigma) = (6e-5, 6e-5);
        let y = quantised(128, 0.1 + 1e-6 * seed as f64, sigma, 2.0 * d, 300 + seed);
        let y32: Vec<f32> = y.iter().map(|&v| v as f32).collect();
        let make = |grouping| {
            Gyro::new(d as f32, 1.0, 0.0)
                .unwrap()
                .with_options(FitOptions::new().with_grouping(grouping))
        };
        let a = make(true).estimate(&y32, None).unwrap();
        let b = make(false).estimate(&y32, None).unwrap();
        let c = Gyro::new(d, 1.0, 0.0).unwrap().estimate(&y, None).unwrap();
        worst = worst.max(f64::from((a.value - b.value).abs() / b.std_error()));
        worst64 = worst64.max((f64::from(a.value) - c.value).abs() / c.std_error());
    }
    eprintln!("f32 grouped vs per-sample: {worst:.2e} SE; vs f64: {worst64:.2e} SE");
    assert!(worst < 1e-3, "{worst}");
    assert!(worst64 < 0.05, "{worst64}");
}

/// A window on the grid that spans more than the narrow grouping's 32 steps but holds at most
/// 32 distinct steps (a ramp's first samples after a steady stretch, an outlier code) is
/// grouped too: the grouped and the per-sample fits agree to 1e-9 relative, over steps from
/// 1e-6 to 1e3 (the output's unit), offsets of 0 to 1e4 steps, spans of 33 to 5 000 steps,
/// both noise treatments and with up to 40 distinct steps (beyond 32 it is per sample). Only
/// the order of the additions differs, but a far code's terms are up to `(5000 steps /
/// sigma)^2`, 1e8 times a near one's, so the sums' rounding, and Newton's answer with it, is
/// that much larger than in the narrow test's 1e-12 (measured: 3.3e-10 at worst).
#[test]
fn wide_windows_with_few_codes_group_alike() {
    let mut worst = 0.0_f64;
    let mut cases = 0;
    for seed in 0..240_u64 {
        let step = 10f64.powf(-6.0 + 9.0 * (seed % 10) as f64 / 9.0);
        let d = step / 2.0;
        let sigma = d / (0.5 + (seed % 7) as f64);
        let offset = ((seed * 7919) % 10_000) as f64 * step;
        let mut y = quantised(90, offset + 0.3 * step, sigma, step, seed);
        // a tail of 1 to 30 new codes far from the rest: 33 to 5 000 steps away
        let tail = 1 + (seed % 30) as usize;
        let reach = 33.0 + ((seed * 104_729) % 4967) as f64;
        for k in 0..(128 - y.len()) {
            let j = (k % tail) as f64;
            y.push(offset + (reach - 3.0 * j).round() * step);
        }
        for noise in [NoiseScale::Calibrated(sigma), NoiseScale::Known(sigma)] {
            let make =
                |grouping| {
                    Gyro::new(d, 1.0, 0.0).unwrap().with_noise(noise).unwrap().with_options(
                        FitOptions::new().with_grouping(grouping).with_steady_gate(false),
                    )
                };
            let a = make(true).estimate(&y, None).unwrap();
            let b = make(false).estimate(&y, None).unwrap();
            let rel = |x: f64, y: f64| (x - y).abs() / y.abs().max(1e-300);
            let se = b.variance.sqrt();
            worst = worst.max((a.value - b.value).abs() / se).max(rel(a.variance, b.variance));
            assert_eq!(a.flags, b.flags, "seed {seed}");
            cases += 1;
        }
    }
    assert_eq!(cases, 480);
    assert!(worst < 1e-9, "worst relative difference {worst:e}");
}
