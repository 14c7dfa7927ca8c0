//! `f32` against `f64` on the same data: rates within 0.05 standard errors.
//!
//! "The same data": the gyro's samples are generated in `f64`, rounded to `f32`, and both
//! estimators get those values (the `f64` one converted back exactly). The encoder's absolute
//! counts are `i64` near, at and across `2^31` (and negative), its timestamps `i64` ticks far
//! from zero, identical for both; the `f32` times API gets times relative to the window's start.

use crate::estimation;

use estimation::{encoder, encoder_mixture, encoder_mixture_f32, rng, uniform_gauss};
use ratefuse_core::{Centripetal, Encoder, GaussMixture, Gyro, NoiseScale, Tangential};

const TOL: f64 = 0.05;

#[test]
fn gyro_f32_matches_f64() {
    let (d, m, b) = (0.5, 2.0, 0.3);
    let g64 = Gyro::new(d, m, b).unwrap();
    let g32 = Gyro::new(d as f32, m as f32, b as f32).unwrap();
    let mut r = rng(501);
    let (mut compared, mut paths_differ, mut worst) = (0, 0, 0.0_f64);
    for i in 0..120 {
        let n = [10, 50, 200, 1000][i % 4];
        let h = [0.3, 1.0, 3.0, 10.0, 30.0][i % 5];
        let y64: Vec<f64> = uniform_gauss(&mut r, n, m * (0.2 * i as f64 - 5.0) + b, d, d / h)
            .into_iter()
            .map(|v| f64::from(v as f32))
            .collect();
        let y32: Vec<f32> = y64.iter().map(|&v| v as f32).collect();
        let e64 = g64.estimate(&y64, None).unwrap();
        let e32 = g32.estimate(&y32, None).unwrap();
        if e64.flags != e32.flags {
            // a decision at a threshold (collapse, identifiability) went the other way
            paths_differ += 1;
            continue;
        }
        let diff = (f64::from(e32.value) - e64.value).abs() / e64.std_error();
        assert!(diff <= TOL, "dataset {i} (N = {n}, h = {h}): {diff:.4} standard errors");
        worst = worst.max(diff);
        compared += 1;
    }
    eprintln!(
        "gyro: {compared} datasets, worst {worst:.2e} standard errors, {paths_differ} took another path"
    );
    assert!(paths_differ <= 3, "{paths_differ} datasets took different paths in f32");
}

#[test]
fn gyro_known_sigma_and_accelerometers_f32_match_f64() {
    let (d, m, b) = (0.02, 1.1, 0.05);
    let mut r = rng(502);
    let mut worst = 0.0_f64;
    for i in 0..60 {
        let n = [20, 200, 1000][i % 3];
        let sigma = d / [0.5, 2.0, 8.0][i % 3];
        let omega = 2.0 + 0.1 * i as f64;
        let radius = 0.25;
        let y64: Vec<f64> = uniform_gauss(&mut r, n, m * omega * omega * radius + b, d, sigma)
            .into_iter()
            .map(|v| f64::from(v as f32))
            .collect();
        let y32: Vec<f32> = y64.iter().map(|&v| v as f32).collect();
        let c64 = Centripetal::new(d, m, b, radius).unwrap();
        let c32 = Centripetal::new(d as f32, m as f32, b as f32, radius as f32).unwrap();
        let e64 = c64.estimate(&y64, Some(omega), None).unwrap();
        let e32 = c32.estimate(&y32, Some(omega as f32), None).unwrap();
        let diff = (f64::from(e32.rate.value) - e64.rate.value).abs() / e64.rate.std_error();
        assert!(diff <= TOL, "centripetal {i}: {diff:.4} standard errors");
        worst = worst.max(diff);
        let t64 =
            Tangential::new(d, m, b, radius).unwrap().with_noise(NoiseScale::Known(sigma)).unwrap();
        let t32 = Tangential::new(d as f32, m as f32, b as f32, radius as f32)
            .unwrap()
            .with_noise(NoiseScale::Known(sigma as f32))
            .unwrap();
        let e64 = t64.estimate(&y64, None).unwrap();
        let e32 = t32.estimate(&y32, None).unwrap();
        let diff = (f64::from(e32.value) - e64.value).abs() / e64.std_error();
        assert!(diff <= TOL, "tangential {i}: {diff:.4} standard errors");
        worst = worst.max(diff);
    }
    eprintln!("accelerometers: worst {worst:.2e} standard errors");
}

#[test]
fn encoder_f32_matches_f64_with_counts_up_to_2_pow_31() {
    let k = 1.0e6;
    let mix = encoder_mixture();
    let e64 = Encoder::new(mix, k).unwrap();
    let e32 = Encoder::new(encoder_mixture_f32(), k as f32).unwrap();
    let mut r = rng(503);
    let mut worst = 0.0_f64;
    let starts: [i64; 5] = [(1 << 31) - 200_000, 1 << 31, (1 << 31) - 1, -(1 << 31), 3 << 31];
    for i in 0..60 {
        let n = [10, 100, 1000][i % 3];
        let count0 = starts[i % starts.len()];
        let omega = if i % 2 == 0 { 1.9 } else { -1.2 };
        let w = encoder(
            &mut r,
            &mix,
            n,
            9_000_000_000 + i as i64,
            100,
            10,
            1e-6,
            count0,
            omega * k,
            1.0,
        );
        let a = e64.estimate_ticks(&w.ticks, 1e-6, &w.counts, None).unwrap();
        let b = e32.estimate_ticks(&w.ticks, 1e-6_f32, &w.counts, None).unwrap();
        let diff = (f64::from(b.rate.value) - a.rate.value).abs() / a.rate.std_error();
        assert!(diff <= TOL, "encoder (ticks) {i}: {diff:.4} standard errors");
        worst = worst.max(diff);
        // the times API in f32, with times relative to the window's start
        let t32: Vec<f32> = w.times.iter().map(|&t| t as f32).collect();
        let t64: Vec<f64> = t32.iter().map(|&t| f64::from(t)).collect();
        let a = e64.estimate(&t64, &w.counts, None).unwrap();
        let b = e32.estimate(&t32, &w.counts, None).unwrap();
        let diff = (f64::from(b.rate.value) - a.rate.value).abs() / a.rate.std_error();
        assert!(diff <= TOL, "encoder (times) {i}: {diff:.4} standard errors");
        worst = worst.max(diff);
        assert_eq!(a.first_count, w.counts[0]);
    }
    eprintln!("encoder: worst {worst:.2e} standard errors");
}

/// `estimate_real` on the same counts as reals (exact in `f64` below `2^52`) is `estimate` bit
/// for bit wherever no least-squares fallback made the estimate (its variance floor at the
/// `1/12` of rounding applies to whole counts only): both solve in the power of two at or
/// below the mixture's standard deviation. With a wider mixture and in degrees (the mixture and
/// `counts_per_rad` in degrees), the same likelihood is solved in another unit, and the two
/// solves agree within the solver's tolerance, from 100 samples on (see the loop for the
/// 10-sample windows): the rate within 1e-6 standard errors and the standard error within 1e-3
/// of itself (measured: both below 1e-10; the margin is for the observed information, taken
/// where each solve stopped, which over 10 samples moved by 1e-4 across the tolerance).
#[test]
fn encoder_real_angles_match_whole_counts() {
    let k = 1.0e6;
    let scaled = |m: &GaussMixture<f64, 3>, u: f64| {
        let means: Vec<f64> = m.means().iter().map(|v| v * u).collect();
        let sigmas: Vec<f64> = m.sigmas().iter().map(|v| v * u).collect();
        GaussMixture::new(m.weights(), &means, &sigmas).unwrap()
    };
    let wide = scaled(&encoder_mixture(), 2.0); // standard deviation 19.8 counts
    let narrow = encoder_mixture(); // 9.9 counts
    let mut r = rng(509);
    let starts: [i64; 4] = [0, (1 << 31) - 200_000, -(3 << 40), (1 << 51) - 5_000_000];
    let deg = 180.0 / core::f64::consts::PI;
    let mut worst = 0.0_f64;
    for i in 0..60 {
        let n = [10, 100, 1000][i % 3];
        let omega = if i % 2 == 0 { 1.9 } else { -1.2 };
        let (mix, k) = if i % 2 == 0 { (narrow, k) } else { (wide, 2.0 * k) };
        let enc = Encoder::new(mix, k).unwrap();
        let w = encoder(&mut r, &mix, n, 0, 100, 10, 1e-6, starts[i % 4], omega * k, 1.0);
        let reals: Vec<f64> = w.counts.iter().map(|&c| c as f64).collect();
        let a = enc.estimate(&w.times, &w.counts, None).unwrap();
        let b = enc.estimate_real(&w.times, &reals, None).unwrap();
        assert!(!a.rate.flags.fallback(), "window {i} fell back");
        assert_eq!(b.first_count, 0);
        let close = |x: &ratefuse_core::EncoderEstimate<f64>, what: &str| {
            let d = (x.rate.value - a.rate.value).abs() / a.rate.std_error();
            let s = (x.rate.std_error() / a.rate.std_error() - 1.0).abs();
            assert!(d <= 1e-6 && s <= 1e-3, "window {i} {what}: {d:.3e} se, se off by {s:.3e}");
            assert_eq!(x.rate.flags, a.rate.flags, "window {i} {what}");
            d.max(s)
        };
        if i % 2 == 0 {
            assert_eq!(a.rate, b.rate, "window {i}");
            assert_eq!(
                (a.angle, a.angle_variance, a.ls_rate),
                (b.angle, b.angle_variance, b.ls_rate)
            );
            // warm starts agree too
            let a2 = enc.estimate(&w.times, &w.counts, Some(&a)).unwrap();
            let b2 = enc.estimate_real(&w.times, &reals, Some(&b)).unwrap();
            assert_eq!(a2.rate, b2.rate, "window {i}, warm");
        } else if n > 10 {
            worst = worst.max(close(&b, "as reals"));
            let dl = (b.rate.log_likelihood - a.rate.log_likelihood).abs();
            assert!(dl <= 1e-6, "window {i}: log-likelihood off by {dl:e}");
        }
        if n == 10 {
            // over 10 samples this three-mode mixture's likelihood has several maxima, and
            // which one Newton reaches depends on its path, which depends on the unit (issue
            // 18, item 1): solves in different units are compared from 100 samples on
            continue;
        }
        // degrees: the same window in another unit
        let u = deg / k; // degrees per count
        let in_deg: Vec<f64> = w.counts.iter().map(|&c| (c - w.counts[0]) as f64 * u).collect();
        let enc_deg = Encoder::new(scaled(&mix, u), deg).unwrap();
        let c = enc_deg.estimate_real(&w.times, &in_deg, None).unwrap();
        worst = worst.max(close(&c, "in degrees"));
    }
    eprintln!("encoder on real angles: worst {worst:.2e} standard errors");
}
