//! Seeded data for the estimator tests and the efficiency example: uniform + Gaussian sensor
//! windows and encoder windows with a Gaussian-mixture error.
#![allow(dead_code)]

use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;
use ratefuse_core::GaussMixture;

/// The generator every test uses: xoshiro256++ from a 64-bit seed.
pub fn rng(seed: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

/// `n` samples of `location + U(-d, d) + N(0, sigma^2)`.
pub fn uniform_gauss(
    rng: &mut Xoshiro256PlusPlus,
    n: usize,
    location: f64,
    d: f64,
    sigma: f64,
) -> Vec<f64> {
    (0..n)
        .map(|_| {
            let u: f64 = rng.random();
            let z: f64 = StandardNormal.sample(rng);
            location + d * (2.0 * u - 1.0) + sigma * z
        })
        .collect()
}

/// The same, quantised to the output grid of step `2d` (a digital output): the reading is the
/// nearest multiple of `2d` to `location + N(0, sigma^2)`.
pub fn quantised(
    rng: &mut Xoshiro256PlusPlus,
    n: usize,
    location: f64,
    d: f64,
    sigma: f64,
) -> Vec<f64> {
    (0..n)
        .map(|_| {
            let z: f64 = StandardNormal.sample(rng);
            let x = location + sigma * z;
            (x / (2.0 * d)).round() * 2.0 * d
        })
        .collect()
}

/// The 3-component encoder error mixture used by the tests and the table (counts): asymmetric,
/// multi-modal, with components a few counts wide so that rounding to whole counts (variance
/// 1/12) changes each component's variance by less than 0.7 %.
pub fn encoder_mixture() -> GaussMixture<f64, 3> {
    GaussMixture::new(&[0.25, 0.45, 0.30], &[-10.0, 0.0, 14.0], &[4.0, 3.5, 5.0])
        .expect("valid mixture")
}

/// The same mixture in `f32`.
pub fn encoder_mixture_f32() -> GaussMixture<f32, 3> {
    GaussMixture::new(&[0.25, 0.45, 0.30], &[-10.0, 0.0, 14.0], &[4.0, 3.5, 5.0])
        .expect("valid mixture")
}

/// One draw from a mixture.
pub fn mixture_draw<const R: usize>(rng: &mut Xoshiro256PlusPlus, m: &GaussMixture<f64, R>) -> f64 {
    let u: f64 = rng.random();
    let mut acc = 0.0;
    let w = m.weights();
    let k = w
        .iter()
        .position(|&wj| {
            acc += wj;
            u < acc
        })
        .unwrap_or(w.len() - 1);
    let z: f64 = StandardNormal.sample(rng);
    m.means()[k] + m.sigmas()[k] * z
}

/// An encoder window: integer ticks, absolute counts `round(c0 + omega_c t + lambda e)`.
pub struct EncoderWindow {
    pub ticks: Vec<i64>,
    pub times: Vec<f64>,
    pub counts: Vec<i64>,
}

/// `n` encoder readings at ticks `tick0 + i * step (+ jitter)`, tick period `period`, rate
/// `omega_c` counts/s, scale `lambda`, starting near `count0`.
#[allow(clippy::too_many_arguments)]
pub fn encoder(
    rng: &mut Xoshiro256PlusPlus,
    mix: &GaussMixture<f64, 3>,
    n: usize,
    tick0: i64,
    step: i64,
    jitter: i64,
    period: f64,
    count0: i64,
    omega_c: f64,
    lambda: f64,
) -> EncoderWindow {
    let mut ticks = Vec::with_capacity(n);
    let mut k = tick0;
    for i in 0..n {
        if i > 0 {
            let j = if jitter > 0 { rng.random_range(-jitter..=jitter) } else { 0 };
            k += step + j;
        }
        ticks.push(k);
    }
    let times: Vec<f64> = ticks.iter().map(|&k| (k - tick0) as f64 * period).collect();
    let counts = times
        .iter()
        .map(|&t| {
            let e = mixture_draw(rng, mix);
            count0 + (omega_c * t + lambda * e).round() as i64
        })
        .collect();
    EncoderWindow { ticks, times, counts }
}

/// Mean and variance about `truth` (the mean squared error).
pub fn mse(xs: &[f64], truth: f64) -> f64 {
    xs.iter().map(|x| (x - truth) * (x - truth)).sum::<f64>() / xs.len() as f64
}

/// Sample mean.
pub fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}
