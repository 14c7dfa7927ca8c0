//! Coverage of the encoder's count-law interval over 10-sample windows (docs/coverage.md, "What
//! they cover now"): the observed information (what the estimator reports), the expected
//! information at the fitted phases, and the flat-prior 95 % width about the estimate on a
//! 61 x 61 grid, for lines of several spans over the window.
//!
//! `cargo run -p ratefuse-core --release --example small_window_coverage`
//!
//! `REPS` sets the windows a span (default 4000). `BOOT=B` adds, per window, a parametric
//! bootstrap of `B` windows drawn from the fitted line under the held law and refitted: the
//! coverage of its basic interval (`2 b - q97.5`, `2 b - q2.5`), of the symmetric interval of
//! the same width about the estimate, and of the normal interval of the replicates' standard
//! deviation (docs/coverage.md quotes `REPS=2000 BOOT=200`; the bootstrap's draws change the
//! windows after the first, so its other columns differ from the default run's).
//!
//! Columns: span (counts over the window), coverage of the reported interval, mean z^2, the
//! grid width's coverage about the estimate and about the grid's mean, the ratio of the grid's
//! standard error to the reported one, the coverage of the grid's posterior standard deviation,
//! the coverage and mean z^2 of the expected information.
#![allow(
    clippy::needless_range_loop,
    clippy::cast_lossless,
    clippy::cast_precision_loss,
    clippy::too_many_arguments,
    clippy::many_single_char_names,
    clippy::similar_names,
    clippy::unwrap_used,
    clippy::suboptimal_flops
)]
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use ratefuse_core::estimate::NoiseScale;
use ratefuse_core::{Encoder, GaussMixture};

#[path = "common/counts.rs"]
mod counts;
use counts::count_information;
use ratefuse_core::UniformGauss;

/// The flat-prior marginal of the slope on a `g x g` grid of lines `a' + b' (t - tbar)` about
/// `(a, b)` (half-widths `sa`, `sb`) under the count law `law` with cell `cell`: its mean, the
/// half-width about `b` holding 95 % of it over 1.96 (a standard error whose normal interval has
/// that width), and its standard deviation.
fn marginal(
    times: &[f64],
    counts: &[f64],
    (a, b): (f64, f64),
    (sa, sb): (f64, f64),
    law: &GaussMixture<f64, 1>,
    cell: &UniformGauss<f64>,
    g: usize,
) -> (f64, f64, f64) {
    let tbar = times.iter().sum::<f64>() / times.len() as f64;
    let node = |i: usize| 2.0 * i as f64 / (g - 1) as f64 - 1.0;
    let mut ll = vec![0.0; g * g];
    let mut mx = f64::NEG_INFINITY;
    for i in 0..g {
        let bb = b + sb * node(i);
        for j in 0..g {
            let aa = a + sa * node(j);
            let l: f64 = times
                .iter()
                .zip(counts)
                .map(|(&t, &c)| law.count_ln_pdf(c - aa - bb * (t - tbar), 1.0, cell))
                .sum();
            ll[i * g + j] = l;
            mx = mx.max(l);
        }
    }
    let marg: Vec<f64> = (0..g).map(|i| (0..g).map(|j| (ll[i * g + j] - mx).exp()).sum()).collect();
    let tot: f64 = marg.iter().sum();
    let mean = (0..g).map(|i| marg[i] * (b + sb * node(i))).sum::<f64>() / tot;
    let var = (0..g).map(|i| marg[i] * (b + sb * node(i) - mean).powi(2)).sum::<f64>() / tot;
    // the half-width about b holding 95 % of the marginal
    let mut pts: Vec<(f64, f64)> = (0..g).map(|i| ((sb * node(i)).abs(), marg[i] / tot)).collect();
    pts.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut acc = 0.0;
    let mut half = f64::NAN;
    for (d, p) in pts {
        if acc + p >= 0.95 {
            half = d;
            break;
        }
        acc += p;
    }
    (mean, half / 1.959_964, var.sqrt())
}

fn main() {
    let n = 10;
    let sigma = 0.16;
    let reps: usize = std::env::var("REPS").ok().and_then(|v| v.parse().ok()).unwrap_or(4000);
    let boot: usize = std::env::var("BOOT").ok().and_then(|v| v.parse().ok()).unwrap_or(0);
    let enc = Encoder::new(GaussMixture::<f64, 1>::gaussian(sigma).unwrap(), 1.0)
        .unwrap()
        .with_noise(NoiseScale::Calibrated(1.0))
        .unwrap()
        .with_counting(true);
    let law = GaussMixture::<f64, 1>::gaussian(sigma).unwrap();
    let cell = UniformGauss::new(0.5).unwrap();
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
    println!("span  cov_ml  mean_z2  cov_marg(ml centre) cov_marg(mean centre) sd_ratio");
    for &span in &[
        0.03,
        0.3,
        1.0,
        3.0,
        10.0,
        29.0,
        291.0,
        2912.0,
        2621.4,
        8288.1,
        2621.4 + 9.0 * 0.23,
        8288.1 - 9.0 * 0.4,
    ] {
        let slope = span / (n - 1) as f64;
        let times: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let (mut bb, mut bs, mut bv) = (0, 0, 0);
        let (mut inside, mut z2s, mut inm, mut inmm, mut ratio, mut inp, mut ine, mut z2e) =
            (0, 0.0, 0, 0, 0.0, 0, 0, 0.0);
        for _ in 0..reps {
            let ph: f64 = rng.random::<f64>() * 1000.0;
            let counts: Vec<i64> = times
                .iter()
                .map(|&t| {
                    let z: f64 = rng.sample(StandardNormal);
                    (ph + slope * t + sigma * z).round() as i64
                })
                .collect();
            let e = enc.estimate(&times, &counts, None).unwrap();
            let z = (e.rate.value - slope) / e.rate.variance.sqrt();
            if z.abs() < 1.959964 {
                inside += 1;
            }
            z2s += z * z;
            let cf: Vec<f64> = counts.iter().map(|&c| (c - counts[0]) as f64).collect();
            // the estimate's angle is at the window's mean time, 4.5
            let a = e.angle;
            let sa = 0.5 + 5.0 * sigma;
            let sb = 2.0 * sa / 4.5;
            let (mean, sd, psd) =
                marginal(&times, &cf, (a, e.rate.value), (sa, sb), &law, &cell, 61);
            if ((e.rate.value - slope) / sd).abs() < 1.959964 {
                inm += 1;
            }
            if ((mean - slope) / sd).abs() < 1.959964 {
                inmm += 1;
            }
            ratio += sd / e.rate.variance.sqrt();
            if ((e.rate.value - slope) / psd).abs() < 1.959964 {
                inp += 1;
            }
            // expected information at the fitted phases
            let (mut j00, mut j01, mut j11) = (0.0, 0.0, 0.0);
            for &t in &times {
                let m = a + e.rate.value * (t - 4.5);
                let i = count_information(m, sigma);
                let tau = t - 4.5;
                j00 += i;
                j01 += i * tau;
                j11 += i * tau * tau;
            }
            let vexp = j00 / (j00 * j11 - j01 * j01);
            let ze = (e.rate.value - slope) / vexp.sqrt();
            if ze.abs() < 1.959964 {
                ine += 1;
            }
            z2e += ze * ze;
            if boot > 0 {
                let mut d: Vec<f64> = (0..boot)
                    .filter_map(|_| {
                        let bc: Vec<i64> = times
                            .iter()
                            .map(|&t| {
                                let z: f64 = rng.sample(StandardNormal);
                                (counts[0] as f64 + a + e.rate.value * (t - 4.5) + sigma * z)
                                    .round() as i64
                            })
                            .collect();
                        enc.estimate(&times, &bc, None).ok().map(|x| x.rate.value - e.rate.value)
                    })
                    .collect();
                d.sort_by(f64::total_cmp);
                let q = |p: f64| d[((d.len() - 1) as f64 * p).round() as usize];
                let (lo, hi) = (q(0.025), q(0.975));
                // basic bootstrap interval and the symmetric one of its width
                if e.rate.value - hi <= slope && slope <= e.rate.value - lo {
                    bb += 1;
                }
                let sdb = (hi - lo) / (2.0 * 1.959964);
                if ((e.rate.value - slope) / sdb).abs() < 1.959964 {
                    bs += 1;
                }
                let var = d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64;
                if ((e.rate.value - slope) / var.sqrt()).abs() < 1.959964 {
                    bv += 1;
                }
            }
        }
        let r = reps as f64;
        println!(
            "{span:8} {:.4} {:.3} {:.4} {:.4} {:.3} post_sd {:.4} expected {:.4} z2e {:.3}",
            inside as f64 / r,
            z2s / r,
            inm as f64 / r,
            inmm as f64 / r,
            ratio / r,
            inp as f64 / r,
            ine as f64 / r,
            z2e / r
        );
        if boot > 0 {
            println!(
                "    bootstrap: basic {:.4} symmetric {:.4} sd {:.4}",
                bb as f64 / r,
                bs as f64 / r,
                bv as f64 / r
            );
        }
    }
}
