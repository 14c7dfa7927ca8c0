//! Solve latency of the gyro's ML rate, ours beside argmin's BFGS on the same likelihood.
//!
//! `cargo bench --bench solvers` (criterion; seeded inputs). For N = 16, 128, 1024, 8192:
//! windows of a digital gyro (quantised at `2d`, `d/sigma = 3`) and of a continuous one (the
//! same uniform(+-d) + Gaussian law, drawn), fitted for `(omega, ln sigma)`:
//!
//! - `newton_cold`, `newton_warm` (from the estimate of the window one sample earlier),
//!   `bfgs_cold`: the core's estimators in `f64`, and `newton_cold_f32`;
//! - `argmin_bfgs`: argmin 0.11's BFGS with More-Thuente line search, started from the same
//!   pilot (mean, log standard deviation), on minus the log-likelihood summed sample by sample
//!   with the core's kernel (`UniformGauss::derivs`), with the identity scaled by `1 / N` as
//!   its first inverse Hessian and at most 100 iterations.
//!
//! Ratios between entries of one group come from the same run. Nothing here asserts a time.

use std::hint::black_box;

use argmin::core::{CostFunction, Error as ArgminError, Executor, Gradient};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::BFGS;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;
use ratefuse_core::{FitOptions, Gyro, Method, NoiseScale, UniformGauss};

const D: f64 = 6e-5;
const SIGMA: f64 = 2e-5;

fn window(n: usize, quantised: bool, seed: u64) -> Vec<f64> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let noise = Normal::new(0.0, SIGMA).unwrap();
    let dither = rand_distr::Uniform::new(-D, D).unwrap();
    let q = 2.0 * D;
    (0..=n)
        .map(|_| {
            let x = 0.1 + 3.7e-5 + noise.sample(&mut rng);
            // the quantised output's error is uniform(+-d) + Gaussian by rounding; a continuous
            // output with the same law gets its uniform part drawn
            if quantised { (x / q).round() * q } else { x + dither.sample(&mut rng) }
        })
        .collect()
}

struct Nll<'a> {
    y: &'a [f64],
    law: UniformGauss<f64>,
}

impl CostFunction for Nll<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, ArgminError> {
        let sigma = p[1].exp();
        let f: f64 = self.y.iter().map(|&y| -self.law.ln_pdf(y - p[0], sigma)).sum();
        if f.is_finite() { Ok(f) } else { Err(ArgminError::msg("non-finite cost")) }
    }
}

impl Gradient for Nll<'_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, p: &Vec<f64>) -> Result<Vec<f64>, ArgminError> {
        let sigma = p[1].exp();
        let (mut gm, mut gl) = (0.0, 0.0);
        for &y in self.y {
            let d = self.law.derivs(y - p[0], sigma);
            gm += d.d_e;
            gl -= d.d_s;
        }
        Ok(vec![gm, gl])
    }
}

fn argmin_bfgs(y: &[f64]) -> f64 {
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let var = y.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    let x0 = vec![mean, (var.sqrt().max(D / 3.0)).ln()];
    let problem = Nll { y, law: UniformGauss::new(D).unwrap() };
    let h0 = vec![vec![SIGMA * SIGMA / n, 0.0], vec![0.0, 1.0 / n]];
    let solver = BFGS::new(MoreThuenteLineSearch::new()).with_tolerance_grad(1e-8).unwrap();
    let res = Executor::new(problem, solver)
        .configure(|s| s.param(x0).inv_hessian(h0).max_iters(100))
        .run();
    res.ok().and_then(|r| r.state.best_param.map(|p| p[0])).unwrap_or(f64::NAN)
}

fn bench(c: &mut Criterion) {
    for quantised in [true, false] {
        let name = if quantised { "gyro_quantised" } else { "gyro_continuous" };
        let mut g = c.benchmark_group(name);
        for n in [16_usize, 128, 1024, 8192] {
            let y = window(n, quantised, n as u64);
            let (now, before) = (&y[1..], &y[..n]);
            let y32: Vec<f32> = now.iter().map(|&v| v as f32).collect();
            let newton = Gyro::new(D, 1.0, 0.0).unwrap().with_noise(NoiseScale::Estimated).unwrap();
            let bfgs = newton.with_options(FitOptions::new().with_method(Method::Bfgs));
            let newton32 = Gyro::new(D as f32, 1.0, 0.0).unwrap();
            let prev = newton.estimate(before, None).unwrap();
            g.bench_with_input(BenchmarkId::new("newton_cold", n), now, |b, y| {
                b.iter(|| newton.estimate(black_box(y), None));
            });
            g.bench_with_input(BenchmarkId::new("newton_warm", n), now, |b, y| {
                b.iter(|| newton.estimate(black_box(y), Some(&prev)));
            });
            g.bench_with_input(BenchmarkId::new("bfgs_cold", n), now, |b, y| {
                b.iter(|| bfgs.estimate(black_box(y), None));
            });
            g.bench_with_input(BenchmarkId::new("newton_cold_f32", n), &y32, |b, y| {
                b.iter(|| newton32.estimate(black_box(y), None));
            });
            g.bench_with_input(BenchmarkId::new("argmin_bfgs", n), now, |b, y| {
                b.iter(|| argmin_bfgs(black_box(y)));
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1));
    targets = bench
}
criterion_main!(benches);
