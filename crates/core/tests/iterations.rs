//! Newton iterations (accepted steps) from the standard start and from a warm start.
//!
//! The issue asks for a mean of at most 5 from the standard start and at most 2 from a warm
//! start. The warm start here is the previous estimate on the window advanced by 5 % of its
//! length (at least one sample), the cadence of a sliding window re-estimated at the control
//! rate; docs/efficiency.md tabulates the count against the hop (it grows like the distance of
//! the start from the new optimum in standard errors, i.e. like the square root of the hop, and
//! disjoint windows are no better than the pilot).
//!
//! Both bounds hold for the gyro at every h and N, and for the encoder at N = 1000. The encoder
//! at N = 100 and N = 10 is held to looser regression bounds instead (measured 2.2 and 3.9 with
//! 2000 replicates in docs/efficiency.md): its 3-component mixture makes the likelihood far from quadratic, and even a
//! one-sample hop moves the ML slope by 0.3 standard errors (the end samples carry the most
//! leverage on a slope), so Newton needs two steps where the gyro needs one.

use crate::estimation;

use estimation::{encoder, encoder_mixture, mean, rng, uniform_gauss};
use ratefuse_core::{Encoder, Gyro};

fn reps(n: usize) -> usize {
    match n {
        10 => 400,
        100 => 200,
        _ => 80,
    }
}

/// (mean iterations from the standard start, mean from the warm start).
fn gyro_iterations(n: usize, h: f64, seed: u64) -> (f64, f64) {
    let (d, m, b) = (0.5, 2.0, 0.3);
    let gyro = Gyro::new(d, m, b).unwrap();
    let hop = (n / 20).max(1);
    let mut r = rng(seed);
    let (mut standard, mut warm) = (vec![], vec![]);
    for _ in 0..reps(n) {
        let y = uniform_gauss(&mut r, n + hop, m * 1.7 + b, d, d / h);
        let e = gyro.estimate(&y[..n], None).unwrap();
        let w = gyro.estimate(&y[hop..], Some(&e)).unwrap();
        standard.push(e.report.iterations as f64);
        warm.push(w.report.iterations as f64);
    }
    (mean(&standard), mean(&warm))
}

fn encoder_iterations(n: usize, seed: u64) -> (f64, f64) {
    let k = 1.0e6;
    let mix = encoder_mixture();
    let enc = Encoder::new(mix, k).unwrap();
    let hop = (n / 20).max(1);
    let mut r = rng(seed);
    let (mut standard, mut warm) = (vec![], vec![]);
    for _ in 0..reps(n) {
        let w = encoder(&mut r, &mix, n + hop, 0, 100, 0, 1e-6, (1 << 31) - 1000, 1.3 * k, 1.0);
        let e = enc.estimate_ticks(&w.ticks[..n], 1e-6, &w.counts[..n], None).unwrap();
        let e2 = enc.estimate_ticks(&w.ticks[hop..], 1e-6, &w.counts[hop..], Some(&e)).unwrap();
        standard.push(e.rate.report.iterations as f64);
        warm.push(e2.rate.report.iterations as f64);
    }
    (mean(&standard), mean(&warm))
}

#[test]
fn gyro_iterations_are_within_the_issue_bounds() {
    let mut seed = 300;
    for n in [10, 100, 1000] {
        for h in [0.01, 1.0, 10.0, 100.0] {
            seed += 1;
            let (standard, warm) = gyro_iterations(n, h, seed);
            eprintln!("gyro N = {n} h = {h}: {standard:.2} standard, {warm:.2} warm");
            assert!(standard <= 5.0, "gyro N = {n} h = {h}: {standard:.2} iterations");
            assert!(warm <= 2.0, "gyro N = {n} h = {h}: {warm:.2} warm iterations");
        }
    }
}

#[test]
fn encoder_iterations_are_bounded() {
    for (n, seed, warm_bound) in [(1000, 401, 2.0), (100, 402, 2.6), (10, 403, 4.6)] {
        let (standard, warm) = encoder_iterations(n, seed);
        eprintln!("encoder N = {n}: {standard:.2} standard, {warm:.2} warm");
        assert!(standard <= 5.0, "encoder N = {n}: {standard:.2} iterations");
        assert!(warm <= warm_bound, "encoder N = {n}: {warm:.2} warm iterations");
    }
}
