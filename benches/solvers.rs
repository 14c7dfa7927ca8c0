//! Solver latency of the per-sensor ML estimators, ours beside argmin's on the same likelihood,
//! one likelihood pass per sample, and the fused update of all sensors.
//!
//! `cargo bench --bench solvers` (criterion; seeded inputs; nothing here asserts a time). Groups:
//!
//! - `gyro_continuous/N` and `gyro_quantised/N`, N = 16, 128, 1024, 8192: a gyro window of
//!   uniform(+-d) + Gaussian(sigma) errors with `d/sigma = 1` (so that every window is solved:
//!   at `d/sigma = 3` short windows mostly take the closed forms of a collapsed or quantised
//!   window), drawn (continuous output) or rounded to the output grid `2d` (digital output),
//!   fitted for `(omega, ln sigma)`. Ours: Newton and BFGS, cold (the pilot) and warm (from the
//!   estimate of the window one sample earlier), `f64` and `f32`; for quantised windows also
//!   with grouping off (`ungrouped`). argmin 0.11: `argmin_bfgs` (BFGS, More-Thuente line
//!   search, gradient tolerance 1e-8 on the per-sample-normalised objective, identity scaled by
//!   the pilot's variances as its first inverse Hessian) and `argmin_newton` (its Newton method,
//!   which has no convergence test: it runs the number of iterations, found once before
//!   timing, after which its rate agrees with ours to 1e-6 standard errors). Both start from
//!   the same pilot and sum minus the log-likelihood sample by sample with the core's kernel
//!   (`UniformGauss::derivs`); Newton on nalgebra's static types (argmin-math's nalgebra 0.34
//!   backend), BFGS on `Vec<f64>` (that backend lacks the outer product BFGS needs).
//! - `encoder/N`: the encoder's `(theta0, omega, ln lambda)` line through counts near `2^31`
//!   with a 3-component mixture, 10 kHz timestamps; ours as above (Newton/BFGS, cold/warm,
//!   f64/f32) and `newton_slide` (`Encoder::slide_ticks` from the previous window's solve,
//!   updated by the sample that left and the one that entered), argmin's BFGS and Newton on
//!   the same mixture kernel (`GaussMixture::derivs`).
//! - `pass/N`: one value + gradient + Hessian pass, the loop every solver iteration runs
//!   (uniform + Gaussian and mixture kernels, f64 and f32); criterion reports the time per
//!   sample (throughput in elements).
//! - `fused_update`: one tick of `StreamingFusion` (windows of 128; gyro, encoder, centripetal
//!   and tangential samples pushed, every solve warm-started, the fusion), f64 and f32.
//!
//! Ratios between entries of one group come from the same run.

use std::hint::black_box;

use argmin::core::{CostFunction, Error as ArgminError, Executor, Gradient, Hessian};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::newton::Newton;
use argmin::solver::quasinewton::BFGS;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use nalgebra034::{SMatrix as AMat, SVector as AVec};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;
use ratefuse_core::stream::{StreamConfig, StreamingFusion};
use ratefuse_core::{
    Centripetal, Encoder, Estimate, FitOptions, GaussMixture, Gyro, Method, NoiseScale, Real,
    Tangential, UniformGauss,
};

const D: f64 = 6e-5;
const SIGMA: f64 = 6e-5;
const RATE: f64 = 0.1 + 3.7e-5;
const SIZES: [usize; 4] = [16, 128, 1024, 8192];

fn rng(seed: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

/// `n + 1` gyro readings: the first `n` are the previous window, the last `n` the current one.
fn gyro_window(n: usize, quantised: bool, seed: u64) -> Vec<f64> {
    let mut r = rng(seed);
    let noise = Normal::new(0.0, SIGMA).unwrap();
    let dither = rand_distr::Uniform::new(-D, D).unwrap();
    let q = 2.0 * D;
    (0..=n)
        .map(|_| {
            let x = RATE + noise.sample(&mut r);
            // a quantised output's error is uniform(+-d) + Gaussian by rounding; a continuous
            // output with the same law gets its uniform part drawn
            if quantised { (x / q).round() * q } else { x + dither.sample(&mut r) }
        })
        .collect()
}

// ---------------------------------------------------------------- argmin: uniform + Gaussian

struct UgNll<'a> {
    y: &'a [f64],
    law: UniformGauss<f64>,
}

impl CostFunction for UgNll<'_> {
    type Param = AVec<f64, 2>;
    type Output = f64;
    fn cost(&self, p: &AVec<f64, 2>) -> Result<f64, ArgminError> {
        let sigma = p[1].exp();
        let f: f64 = self.y.iter().map(|&y| -self.law.ln_pdf(y - p[0], sigma)).sum();
        if f.is_finite() { Ok(f) } else { Err(ArgminError::msg("non-finite cost")) }
    }
}

impl Gradient for UgNll<'_> {
    type Param = AVec<f64, 2>;
    type Gradient = AVec<f64, 2>;
    fn gradient(&self, p: &AVec<f64, 2>) -> Result<AVec<f64, 2>, ArgminError> {
        let sigma = p[1].exp();
        let (mut gm, mut gl) = (0.0, 0.0);
        for &y in self.y {
            let d = self.law.derivs(y - p[0], sigma);
            gm += d.d_e;
            gl -= d.d_s;
        }
        Ok(AVec::<f64, 2>::new(gm, gl))
    }
}

impl Hessian for UgNll<'_> {
    type Param = AVec<f64, 2>;
    type Hessian = AMat<f64, 2, 2>;
    fn hessian(&self, p: &AVec<f64, 2>) -> Result<AMat<f64, 2, 2>, ArgminError> {
        let sigma = p[1].exp();
        let (mut hmm, mut hml, mut hll) = (0.0, 0.0, 0.0);
        for &y in self.y {
            let d = self.law.derivs(y - p[0], sigma);
            hmm -= d.d_ee;
            hml += d.d_es;
            hll -= d.d_ss;
        }
        Ok(AMat::<f64, 2, 2>::new(hmm, hml, hml, hll))
    }
}

/// The same objective on `Vec<f64>` for argmin's BFGS (its nalgebra backend lacks the outer
/// product BFGS needs); the same kernel code.
struct UgNllVec<'a>(UgNll<'a>);

impl CostFunction for UgNllVec<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, ArgminError> {
        self.0.cost(&AVec::<f64, 2>::new(p[0], p[1]))
    }
}

impl Gradient for UgNllVec<'_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, p: &Vec<f64>) -> Result<Vec<f64>, ArgminError> {
        let g = self.0.gradient(&AVec::<f64, 2>::new(p[0], p[1]))?;
        Ok(vec![g[0], g[1]])
    }
}

/// The pilot both argmin solvers start from: the mean, and `ln` of the standard deviation.
fn ug_start(y: &[f64]) -> (AVec<f64, 2>, AMat<f64, 2, 2>) {
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let var = y.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    let x0 = AVec::<f64, 2>::new(mean, var.sqrt().max(D / 3.0).ln());
    let h0 = AMat::<f64, 2, 2>::new(var / n, 0.0, 0.0, 1.0 / n);
    (x0, h0)
}

fn argmin_ug_bfgs(y: &[f64]) -> f64 {
    let (x0, h0) = ug_start(y);
    let problem = UgNllVec(UgNll { y, law: UniformGauss::new(D).unwrap() });
    let solver = BFGS::new(MoreThuenteLineSearch::new()).with_tolerance_grad(1e-8).unwrap();
    let x0 = vec![x0[0], x0[1]];
    let h0 = vec![vec![h0[(0, 0)], 0.0], vec![0.0, h0[(1, 1)]]];
    let res = Executor::new(problem, solver)
        .configure(|s| s.param(x0).inv_hessian(h0).max_iters(100))
        .run();
    res.ok().and_then(|r| r.state.best_param.map(|p| p[0])).unwrap_or(f64::NAN)
}

fn argmin_ug_newton(y: &[f64], iters: u64) -> f64 {
    let (x0, _) = ug_start(y);
    let problem = UgNll { y, law: UniformGauss::new(D).unwrap() };
    let res = Executor::new(problem, Newton::<f64>::new())
        .configure(|s| s.param(x0).max_iters(iters))
        .run();
    res.ok().and_then(|r| r.state.param.map(|p| p[0])).unwrap_or(f64::NAN)
}

// ---------------------------------------------------------------- argmin: encoder mixture line

/// Counts relative to the first, times centred; `(a, b, ln lambda)` with `c = a + b tau`.
struct MixNll<'a> {
    tau: &'a [f64],
    c: &'a [f64],
    mix: GaussMixture<f64, 3>,
}

impl MixNll<'_> {
    fn pass(&self, p: &AVec<f64, 3>) -> (f64, AVec<f64, 3>, AMat<f64, 3, 3>) {
        let lambda = p[2].exp();
        let mut f = 0.0;
        let mut g = AVec::<f64, 3>::zeros();
        let mut h = AMat::<f64, 3, 3>::zeros();
        for (&t, &c) in self.tau.iter().zip(self.c) {
            let d = self.mix.derivs(c - p[0] - p[1] * t, lambda);
            f -= d.ln_f;
            g += AVec::<f64, 3>::new(d.d_e, t * d.d_e, -d.d_l);
            let (ee, el) = (-d.d_ee, d.d_el);
            h += AMat::<f64, 3, 3>::new(
                ee,
                t * ee,
                el,
                t * ee,
                t * t * ee,
                t * el,
                el,
                t * el,
                -d.d_ll,
            );
        }
        (f, g, h)
    }
}

impl CostFunction for MixNll<'_> {
    type Param = AVec<f64, 3>;
    type Output = f64;
    fn cost(&self, p: &AVec<f64, 3>) -> Result<f64, ArgminError> {
        let lambda = p[2].exp();
        let f: f64 = self
            .tau
            .iter()
            .zip(self.c)
            .map(|(&t, &c)| -self.mix.ln_pdf(c - p[0] - p[1] * t, lambda))
            .sum();
        if f.is_finite() { Ok(f) } else { Err(ArgminError::msg("non-finite cost")) }
    }
}

impl Gradient for MixNll<'_> {
    type Param = AVec<f64, 3>;
    type Gradient = AVec<f64, 3>;
    fn gradient(&self, p: &AVec<f64, 3>) -> Result<AVec<f64, 3>, ArgminError> {
        Ok(self.pass(p).1)
    }
}

impl Hessian for MixNll<'_> {
    type Param = AVec<f64, 3>;
    type Hessian = AMat<f64, 3, 3>;
    fn hessian(&self, p: &AVec<f64, 3>) -> Result<AMat<f64, 3, 3>, ArgminError> {
        Ok(self.pass(p).2)
    }
}

/// The same objective on `Vec<f64>` for argmin's BFGS.
struct MixNllVec<'a>(MixNll<'a>);

impl CostFunction for MixNllVec<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, ArgminError> {
        self.0.cost(&AVec::<f64, 3>::new(p[0], p[1], p[2]))
    }
}

impl Gradient for MixNllVec<'_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, p: &Vec<f64>) -> Result<Vec<f64>, ArgminError> {
        let g = self.0.gradient(&AVec::<f64, 3>::new(p[0], p[1], p[2]))?;
        Ok(vec![g[0], g[1], g[2]])
    }
}

/// An encoder window: ticks (1 us), absolute counts near 2^31, `n + 1` samples.
struct EncWindow {
    ticks: Vec<i64>,
    counts: Vec<i64>,
}

const K: f64 = 1.0e6; // counts per rad
const PERIOD: f64 = 1e-6;
const OMEGA: f64 = 1.3;

fn mixture() -> GaussMixture<f64, 3> {
    GaussMixture::new(&[0.2, 0.5, 0.3], &[-1.2, 0.1, 0.6333], &[0.5, 0.3, 0.8]).unwrap()
}

fn encoder_window(n: usize, seed: u64) -> EncWindow {
    let mut r = rng(seed);
    let mix = mixture();
    let u = rand_distr::Uniform::new(0.0, 1.0).unwrap();
    let z = Normal::new(0.0, 1.0).unwrap();
    let c0 = (1_i64 << 31) - 500_000;
    let mut ticks = Vec::new();
    let mut counts = Vec::new();
    for i in 0..=n {
        let tick = 100 * i as i64;
        let t = tick as f64 * PERIOD;
        // a draw from the mixture
        let p: f64 = u.sample(&mut r);
        let (mut acc, mut j) = (0.0, 0);
        for (k, &w) in mix.weights().iter().enumerate() {
            acc += w;
            if p <= acc {
                j = k;
                break;
            }
        }
        let e = mix.means()[j] + mix.sigmas()[j] * z.sample(&mut r);
        ticks.push(tick);
        counts.push(c0 + (OMEGA * K * t + e).round() as i64);
    }
    EncWindow { ticks, counts }
}

/// Centred times and relative counts of a window, and the least-squares pilot.
fn enc_frame(ticks: &[i64], counts: &[i64]) -> (Vec<f64>, Vec<f64>, AVec<f64, 3>) {
    let n = ticks.len() as f64;
    let t: Vec<f64> = ticks.iter().map(|&k| (k - ticks[0]) as f64 * PERIOD).collect();
    let tbar = t.iter().sum::<f64>() / n;
    let tau: Vec<f64> = t.iter().map(|x| x - tbar).collect();
    let c: Vec<f64> = counts.iter().map(|&x| (x - counts[0]) as f64).collect();
    let cbar = c.iter().sum::<f64>() / n;
    let stt: f64 = tau.iter().map(|x| x * x).sum();
    let b = tau.iter().zip(&c).map(|(x, y)| x * (y - cbar)).sum::<f64>() / stt;
    let ss: f64 = tau.iter().zip(&c).map(|(x, y)| (y - cbar - b * x).powi(2)).sum();
    let mix = mixture();
    let l0 = ((ss / n).sqrt() / mix.variance().sqrt()).ln();
    (tau, c, AVec::<f64, 3>::new(cbar - mix.mean(), b, l0))
}

fn argmin_enc_bfgs(w: (&[i64], &[i64])) -> f64 {
    let (tau, c, x0) = enc_frame(w.0, w.1);
    let n = tau.len() as f64;
    let stt: f64 = tau.iter().map(|x| x * x).sum();
    let h0 = vec![vec![1.0 / n, 0.0, 0.0], vec![0.0, 1.0 / stt, 0.0], vec![0.0, 0.0, 1.0 / n]];
    let x0 = vec![x0[0], x0[1], x0[2]];
    let problem = MixNllVec(MixNll { tau: &tau, c: &c, mix: mixture() });
    let solver = BFGS::new(MoreThuenteLineSearch::new()).with_tolerance_grad(1e-8).unwrap();
    let res = Executor::new(problem, solver)
        .configure(|s| s.param(x0).inv_hessian(h0).max_iters(200))
        .run();
    res.ok().and_then(|r| r.state.best_param.map(|p| p[1] / K)).unwrap_or(f64::NAN)
}

fn argmin_enc_newton(w: (&[i64], &[i64]), iters: u64) -> f64 {
    let (tau, c, x0) = enc_frame(w.0, w.1);
    let problem = MixNll { tau: &tau, c: &c, mix: mixture() };
    let res = Executor::new(problem, Newton::<f64>::new())
        .configure(|s| s.param(x0).max_iters(iters))
        .run();
    res.ok().and_then(|r| r.state.param.map(|p| p[1] / K)).unwrap_or(f64::NAN)
}

/// The fewest argmin Newton iterations whose rate is within 1e-6 standard errors of ours
/// (`None` if 40 do not get there).
fn newton_iterations(reference: &Estimate<f64>, run: impl Fn(u64) -> f64) -> Option<u64> {
    (1..=40).find(|&k| (run(k) - reference.value).abs() <= 1e-6 * reference.std_error())
}

// ---------------------------------------------------------------- groups

fn gyro(c: &mut Criterion) {
    for quantised in [false, true] {
        let name = if quantised { "gyro_quantised" } else { "gyro_continuous" };
        let mut g = c.benchmark_group(name);
        for n in SIZES {
            let y = gyro_window(n, quantised, n as u64);
            let (now, before) = (&y[1..], &y[..n]);
            let y32: Vec<f32> = now.iter().map(|&v| v as f32).collect();
            let b32: Vec<f32> = before.iter().map(|&v| v as f32).collect();
            let newton = Gyro::new(D, 1.0, 0.0).unwrap().with_noise(NoiseScale::Estimated).unwrap();
            let bfgs = newton.with_options(FitOptions::new().with_method(Method::Bfgs));
            let newton32 = Gyro::new(D as f32, 1.0, 0.0).unwrap();
            let prev = newton.estimate(before, None).unwrap();
            let prev_b = bfgs.estimate(before, None).unwrap();
            let prev32 = newton32.estimate(&b32, None).unwrap();
            let reference = newton.estimate(now, None).unwrap();
            let label = |s: &str| BenchmarkId::new(s, n);
            g.bench_with_input(label("newton_cold"), now, |b, y| {
                b.iter(|| newton.estimate(black_box(y), None));
            });
            g.bench_with_input(label("newton_warm"), now, |b, y| {
                b.iter(|| newton.estimate(black_box(y), Some(&prev)));
            });
            g.bench_with_input(label("bfgs_cold"), now, |b, y| {
                b.iter(|| bfgs.estimate(black_box(y), None));
            });
            g.bench_with_input(label("bfgs_warm"), now, |b, y| {
                b.iter(|| bfgs.estimate(black_box(y), Some(&prev_b)));
            });
            g.bench_with_input(label("newton_cold_f32"), &y32, |b, y| {
                b.iter(|| newton32.estimate(black_box(y), None));
            });
            g.bench_with_input(label("newton_warm_f32"), &y32, |b, y| {
                b.iter(|| newton32.estimate(black_box(y), Some(&prev32)));
            });
            if quantised {
                let ungrouped = newton.with_options(FitOptions::new().with_grouping(false));
                g.bench_with_input(label("newton_cold_ungrouped"), now, |b, y| {
                    b.iter(|| ungrouped.estimate(black_box(y), None));
                });
            }
            g.bench_with_input(label("argmin_bfgs"), now, |b, y| {
                b.iter(|| argmin_ug_bfgs(black_box(y)));
            });
            match newton_iterations(&reference, |k| argmin_ug_newton(now, k)) {
                Some(k) => {
                    eprintln!("{name}/{n}: argmin Newton agrees after {k} iterations");
                    g.bench_with_input(label("argmin_newton"), now, |b, y| {
                        b.iter(|| argmin_ug_newton(black_box(y), k));
                    });
                }
                None => eprintln!("{name}/{n}: argmin Newton does not reach ours in 40 iterations"),
            }
            eprintln!(
                "{name}/{n}: ours {} iterations, {} passes, flags {:?}; argmin BFGS - ours = {:.2e} SE",
                reference.report.iterations,
                reference.report.evaluations,
                reference.flags,
                (argmin_ug_bfgs(now) - reference.value) / reference.std_error()
            );
        }
        g.finish();
    }
}

fn encoder(c: &mut Criterion) {
    let mut g = c.benchmark_group("encoder");
    for n in SIZES {
        let w = encoder_window(n, 7 + n as u64);
        let (t_now, c_now) = (&w.ticks[1..], &w.counts[1..]);
        let (t_before, c_before) = (&w.ticks[..n], &w.counts[..n]);
        let enc = Encoder::new(mixture(), K).unwrap().with_noise(NoiseScale::Estimated).unwrap();
        let bfgs = enc.with_options(FitOptions::new().with_method(Method::Bfgs));
        let mix32 =
            GaussMixture::<f32, 3>::new(&[0.2, 0.5, 0.3], &[-1.2, 0.1, 0.6333], &[0.5, 0.3, 0.8])
                .unwrap();
        let enc32 =
            Encoder::new(mix32, K as f32).unwrap().with_noise(NoiseScale::Estimated).unwrap();
        let p = PERIOD;
        let prev = enc.estimate_ticks(t_before, p, c_before, None).unwrap();
        let prev_b = bfgs.estimate_ticks(t_before, p, c_before, None).unwrap();
        let prev32 = enc32.estimate_ticks(t_before, p as f32, c_before, None).unwrap();
        let reference = enc.estimate_ticks(t_now, p, c_now, None).unwrap();
        let label = |s: &str| BenchmarkId::new(s, n);
        g.bench_function(label("newton_cold"), |b| {
            b.iter(|| enc.estimate_ticks(black_box(t_now), p, black_box(c_now), None));
        });
        g.bench_function(label("newton_warm"), |b| {
            b.iter(|| enc.estimate_ticks(black_box(t_now), p, black_box(c_now), Some(&prev)));
        });
        // the sliding solve: the previous window's solve updated by the sample that left
        // (w[0]) and the one that entered (w[n])
        let slide = enc.slide_ticks(t_before, p, c_before, None).unwrap();
        let left = (&w.ticks[..1], &w.counts[..1]);
        g.bench_function(label("newton_slide"), |b| {
            b.iter(|| {
                let prev = Some((&slide, left.0, left.1));
                enc.slide_ticks(black_box(t_now), p, black_box(c_now), prev)
            });
        });
        // the count law with the scale held (the stream's and the study's encoder): through
        // the tabulated law and through the exact one, cold; the law a Gaussian of the
        // window's noise variance (the three-component mixture's narrow component is too
        // sharp for the table's 129 nodes over its wide one's support: it gets no table)
        let sd = mixture().variance().sqrt();
        let law = Encoder::new(GaussMixture::<f64, 3>::gaussian(sd).unwrap(), K)
            .unwrap()
            .with_counting(true);
        let exact = law.without_count_table();
        assert!(law.count_table().is_some(), "the bench's mixture has a count table");
        g.bench_function(label("count_law_table"), |b| {
            b.iter(|| law.estimate_ticks(black_box(t_now), p, black_box(c_now), None));
        });
        g.bench_function(label("count_law_exact"), |b| {
            b.iter(|| exact.estimate_ticks(black_box(t_now), p, black_box(c_now), None));
        });
        g.bench_function(label("bfgs_cold"), |b| {
            b.iter(|| bfgs.estimate_ticks(black_box(t_now), p, black_box(c_now), None));
        });
        g.bench_function(label("bfgs_warm"), |b| {
            b.iter(|| bfgs.estimate_ticks(black_box(t_now), p, black_box(c_now), Some(&prev_b)));
        });
        g.bench_function(label("newton_cold_f32"), |b| {
            b.iter(|| enc32.estimate_ticks(black_box(t_now), p as f32, black_box(c_now), None));
        });
        g.bench_function(label("newton_warm_f32"), |b| {
            b.iter(|| {
                enc32.estimate_ticks(black_box(t_now), p as f32, black_box(c_now), Some(&prev32))
            });
        });
        g.bench_function(label("argmin_bfgs"), |b| {
            b.iter(|| argmin_enc_bfgs((black_box(t_now), black_box(c_now))));
        });
        match newton_iterations(&reference.rate, |k| argmin_enc_newton((t_now, c_now), k)) {
            Some(k) => {
                eprintln!("encoder/{n}: argmin Newton agrees after {k} iterations");
                g.bench_function(label("argmin_newton"), |b| {
                    b.iter(|| argmin_enc_newton((black_box(t_now), black_box(c_now)), k));
                });
            }
            None => eprintln!("encoder/{n}: argmin Newton does not reach ours in 40 iterations"),
        }
        eprintln!(
            "encoder/{n}: ours {} iterations, {} passes; argmin BFGS - ours = {:.2e} SE",
            reference.rate.report.iterations,
            reference.rate.report.evaluations,
            (argmin_enc_bfgs((t_now, c_now)) - reference.rate.value) / reference.rate.std_error()
        );
    }
    g.finish();
}

/// One value + gradient + Hessian pass over `y` with the uniform + Gaussian kernel.
fn ug_pass<T: Real>(law: &UniformGauss<T>, y: &[T], m: T, sigma: T) -> [T; 6] {
    let mut s = [T::zero(); 6];
    for &v in y {
        let d = law.derivs(v - m, sigma);
        s[0] += d.ln_f;
        s[1] += d.d_e;
        s[2] += d.d_s;
        s[3] += d.d_ee;
        s[4] += d.d_es;
        s[5] += d.d_ss;
    }
    s
}

/// The same with the mixture kernel.
fn mix_pass<T: Real>(mix: &GaussMixture<T, 3>, e: &[T], lambda: T) -> [T; 6] {
    let mut s = [T::zero(); 6];
    for &v in e {
        let d = mix.derivs(v, lambda);
        s[0] += d.ln_f;
        s[1] += d.d_e;
        s[2] += d.d_l;
        s[3] += d.d_ee;
        s[4] += d.d_el;
        s[5] += d.d_ll;
    }
    s
}

fn pass(c: &mut Criterion) {
    let mut g = c.benchmark_group("pass");
    for n in [128_usize, 1024] {
        g.throughput(Throughput::Elements(n as u64));
        let y = gyro_window(n, false, 99);
        let y32: Vec<f32> = y.iter().map(|&v| v as f32).collect();
        let law = UniformGauss::new(D).unwrap();
        let law32 = UniformGauss::new(D as f32).unwrap();
        g.bench_function(BenchmarkId::new("uniform_gauss_f64", n), |b| {
            b.iter(|| ug_pass(&law, black_box(&y), RATE, SIGMA));
        });
        g.bench_function(BenchmarkId::new("uniform_gauss_f32", n), |b| {
            b.iter(|| ug_pass(&law32, black_box(&y32), RATE as f32, SIGMA as f32));
        });
        // the solvers' pass: the same sums through `sum_derivs` (four samples at a time)
        let e: Vec<f64> = y.iter().map(|&v| v - RATE).collect();
        let e32: Vec<f32> = y32.iter().map(|&v| v - RATE as f32).collect();
        g.bench_function(BenchmarkId::new("uniform_gauss_lanes_f64", n), |b| {
            b.iter(|| law.sum_derivs(black_box(&e), SIGMA));
        });
        g.bench_function(BenchmarkId::new("uniform_gauss_lanes_f32", n), |b| {
            b.iter(|| law32.sum_derivs(black_box(&e32), SIGMA as f32));
        });
        let mix = mixture();
        let mix32 =
            GaussMixture::<f32, 3>::new(&[0.2, 0.5, 0.3], &[-1.2, 0.1, 0.6333], &[0.5, 0.3, 0.8])
                .unwrap();
        let e: Vec<f64> = (0..n).map(|i| ((i * 7919) % 1000) as f64 / 250.0 - 2.0).collect();
        let e32: Vec<f32> = e.iter().map(|&v| v as f32).collect();
        g.bench_function(BenchmarkId::new("mixture_f64", n), |b| {
            b.iter(|| mix_pass(&mix, black_box(&e), 1.1));
        });
        g.bench_function(BenchmarkId::new("mixture_f32", n), |b| {
            b.iter(|| mix_pass(&mix32, black_box(&e32), 1.1));
        });
    }
    g.finish();
}

/// A stream of windows of 128: gyro and encoder at 1 kHz, the accelerometers at 500 Hz.
fn stream<T: Real>() -> StreamingFusion<T, 128, 3> {
    let c = |x: f64| T::cst(x);
    let opts = FitOptions::<T>::new();
    let gyro = Gyro::new(c(6e-5), c(1.0), c(1e-5))
        .unwrap()
        .with_noise(NoiseScale::Calibrated(c(2e-5)))
        .unwrap()
        .with_options(opts);
    let mix = GaussMixture::<T, 3>::new(
        &[c(0.2), c(0.5), c(0.3)],
        &[c(-1.2), c(0.1), c(0.6333)],
        &[c(0.5), c(0.3), c(0.8)],
    )
    .unwrap();
    let encoder = Encoder::new(mix, c(K))
        .unwrap()
        .with_noise(NoiseScale::Calibrated(T::one()))
        .unwrap()
        .with_options(opts);
    let centripetal = Centripetal::new(c(5e-5), c(1.0), c(5e-4), c(0.25))
        .unwrap()
        .with_noise(NoiseScale::Calibrated(c(2e-4)))
        .unwrap()
        .with_options(opts);
    let tangential = Tangential::new(c(5e-5), c(1.0), c(-3e-4), c(0.25))
        .unwrap()
        .with_noise(NoiseScale::Calibrated(c(2e-4)))
        .unwrap()
        .with_options(opts);
    StreamingFusion::new(StreamConfig::new(
        gyro,
        encoder,
        c(PERIOD),
        centripetal,
        tangential,
        c(2e-3),
    ))
}

/// Pushes tick `k`'s samples (1 ms per tick; the accelerometers every other tick).
fn push_tick<T: Real>(s: &mut StreamingFusion<T, 128, 3>, k: u64, r: &mut Xoshiro256PlusPlus) {
    let z = Normal::new(0.0, 1.0).unwrap();
    let u = rand_distr::Uniform::new(-1.0, 1.0).unwrap();
    let t = k as f64 * 1e-3;
    let gy = ((OMEGA + 1e-5 + 2e-5 * z.sample(r)) / 1.2e-4).round() * 1.2e-4;
    s.push_gyro(T::cst(gy)).unwrap();
    let count = (1_i64 << 31) + (OMEGA * K * t + 0.5 * z.sample(r)).round() as i64;
    s.push_encoder((k * 1000) as i64, count).unwrap();
    if k.is_multiple_of(2) {
        let a = OMEGA * OMEGA * 0.25 + 5e-4 + 2e-4 * z.sample(r) + 5e-5 * u.sample(r);
        s.push_centripetal(T::cst(a)).unwrap();
        s.push_tangential(T::cst(-3e-4 + 2e-4 * z.sample(r) + 5e-5 * u.sample(r))).unwrap();
    }
}

/// Fills the stream's windows, then times one tick (push + warm update).
fn run_ticks<T: Real>(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
) {
    let mut s = stream::<T>();
    let mut r = rng(5);
    // fill every window, then update once so that the next updates are warm
    for k in 0..300 {
        push_tick(&mut s, k, &mut r);
    }
    s.update().unwrap();
    let mut k = 300;
    g.bench_function(name, |b| {
        b.iter(|| {
            push_tick(&mut s, k, &mut r);
            k += 1;
            black_box(s.update().map(|e| e.rate).ok())
        });
    });
}

fn fused(c: &mut Criterion) {
    let mut g = c.benchmark_group("fused_update");
    run_ticks::<f64>(&mut g, "tick_f64");
    run_ticks::<f32>(&mut g, "tick_f32");
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1));
    targets = gyro, encoder, pass, fused
}
criterion_main!(benches);
