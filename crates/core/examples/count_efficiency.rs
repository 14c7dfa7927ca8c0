//! The encoder's efficiency against the exact bound of whole counts (docs/efficiency.md,
//! "Counts"): ML under the count law (`Encoder::with_counting`) and under a mixture fitted to
//! rounded residuals, against the Cramér-Rao bound of the interval-censored law at each
//! window's own grid phase, for windows whose line spans 0.3 to 300 counts, at sub-count and
//! multi-count noise.
//!
//! `cargo run -p ratefuse-core --release --example count_efficiency`
//!
//! Per replicate: N = 100 samples at unit spacing, a line `m_i = phi + s (i - 49.5) / 99` of
//! span `s` counts with its grid phase `phi` uniform on [0, 1), counts `round(m_i + sigma z_i)`.
//! The bound at that phase is `[J^-1]_bb`, `J = sum_i I(m_i) (1, tau_i)^T (1, tau_i)`, with
//! `I(m) = sum_c (phi(a_c) - phi(b_c))^2 / (sigma^2 (Phi(b_c) - Phi(a_c)))` the information of
//! one count about its mean (`a_c, b_c = (c -+ 1/2 - m) / sigma`); the table's bound is its mean
//! over the replicates (the mean square error averaged over the phase against the bound
//! averaged over it).

use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use ratefuse_core::estimate::NoiseScale;
use ratefuse_core::{Encoder, GaussMixture};

const N: usize = 100;
const REPS: usize = 2000;

#[path = "common/counts.rs"]
mod counts;
use counts::count_information;

fn main() {
    println!(
        "| noise, counts | span, counts | bound, counts/sample | count law: MSE / bound | var. calib. | coverage | rounded mixture: MSE / bound | var. calib. | coverage |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(20_261_220);
    for &sigma in &[0.16_f64, 2.0] {
        // the count law's mixture is the continuous noise; the other is the mixture a fit to
        // rounded residuals at many phases gives (a Gaussian of the rounded variance)
        let cont = GaussMixture::<f64, 1>::gaussian(sigma).unwrap();
        let rounded =
            GaussMixture::<f64, 1>::gaussian((sigma * sigma + 1.0 / 12.0).sqrt()).unwrap();
        let law = Encoder::new(cont, 1.0)
            .unwrap()
            .with_noise(NoiseScale::Calibrated(1.0))
            .unwrap()
            .with_counting(true);
        let plain =
            Encoder::new(rounded, 1.0).unwrap().with_noise(NoiseScale::Calibrated(1.0)).unwrap();
        for &span in &[0.3_f64, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0] {
            let slope = span / (N - 1) as f64;
            let times: Vec<f64> = (0..N).map(|i| i as f64).collect();
            let tbar = 0.5 * (N - 1) as f64;
            let (mut bound, mut se) = (0.0, [0.0; 2]);
            let (mut var, mut inside) = ([0.0; 2], [0usize; 2]);
            for _ in 0..REPS {
                let ph: f64 = rng.random();
                let m: Vec<f64> = times.iter().map(|&t| ph + slope * (t - tbar)).collect();
                let counts: Vec<i64> = m
                    .iter()
                    .map(|&mi| {
                        let z: f64 = rng.sample(StandardNormal);
                        (mi + sigma * z).round() as i64
                    })
                    .collect();
                let (mut j00, mut j01, mut j11) = (0.0, 0.0, 0.0);
                for (&t, &mi) in times.iter().zip(&m) {
                    let info = count_information(mi, sigma);
                    let tau = t - tbar;
                    j00 += info;
                    j01 += info * tau;
                    j11 += info * tau * tau;
                }
                bound += j00 / (j00 * j11 - j01 * j01);
                for (k, enc) in [&law, &plain].into_iter().enumerate() {
                    let e = enc.estimate(&times, &counts, None).unwrap().rate;
                    let err = e.value - slope;
                    se[k] += err * err;
                    var[k] += e.variance;
                    inside[k] += usize::from(err.abs() <= 1.959_964 * e.variance.sqrt());
                }
            }
            let b = bound / REPS as f64;
            let r = |k: usize| se[k] / REPS as f64 / b;
            let v = |k: usize| var[k] / se[k];
            let c = |k: usize| inside[k] as f64 / REPS as f64;
            println!(
                "| {sigma} | {span} | {:.3e} | {:.3} | {:.2} | {:.3} | {:.3} | {:.2} | {:.3} |",
                b,
                r(0),
                v(0),
                c(0),
                r(1),
                v(1),
                c(1)
            );
        }
    }
}
