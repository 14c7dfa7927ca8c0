//! The encoder's held-scale fits through the tabulated count law (`ratefuse_core::count_table`)
//! against the same fits through the exact law (`Encoder::without_count_table`), over windows
//! drawn at sub-count and multi-count noise, one- and two-component laws, held scales, spans
//! from a tenth of a count to thousands, random grid phases and window lengths.
//!
//! Tolerances: the table's slope error is below 1e-4 of the law's curvature scale
//! (`count_table::TOLERANCE`), which moves a rate by about `sqrt(n) 1e-4` standard errors at
//! most (1.6e-3 at n = 256), and the solvers stop within their own tolerance (a squared Newton
//! decrement of 1e-10 here, 1e-5 standard errors); so 5e-3 standard errors for the rate. The
//! curvature error (below 1e-3 of the scale) bounds the variance's relative change by 1e-3;
//! asserted at 3e-3.

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use ratefuse_core::estimate::NoiseScale;
use ratefuse_core::{Encoder, FitOptions, GaussMixture, Options};

fn draw(
    seed: u64,
    n: usize,
    span: f64,
    mix: &GaussMixture<f64, 2>,
    lambda: f64,
) -> (Vec<f64>, Vec<i64>, f64) {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let slope = span / (n - 1) as f64;
    let phase: f64 = rng.random::<f64>() * 1e4;
    let times: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let (w, mu, s) = (mix.weights(), mix.means(), mix.sigmas());
    let counts = (0..n)
        .map(|i| {
            let j = usize::from(w.len() > 1 && rng.random::<f64>() > w[0]);
            let z: f64 = rng.sample(StandardNormal);
            (phase + slope * i as f64 + lambda * (mu[j] + s[j] * z)).round() as i64
        })
        .collect();
    (times, counts, slope / 1e-3)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn tabled_fits_agree_with_the_exact_law(
        seed in any::<u64>(),
        n in 8_usize..=256,
        log_span in -1.0_f64..3.5,
        log_sd in -1.2_f64..0.7,
        second in proptest::bool::ANY,
        lambda in 0.7_f64..1.5,
    ) {
        let sd = 10f64.powf(log_sd);
        let mix = if second {
            GaussMixture::<f64, 2>::new(&[0.7, 0.3], &[-0.1 * sd, 0.25 * sd], &[sd, 2.0 * sd]).unwrap()
        } else {
            GaussMixture::<f64, 2>::new(&[1.0], &[0.0], &[sd]).unwrap()
        };
        let opts = FitOptions::new().with_solver(Options::new().with_tol_decrement(1e-10).unwrap());
        let enc = Encoder::new(mix, 1.0)
            .unwrap()
            .with_noise(NoiseScale::Calibrated(lambda))
            .unwrap()
            .with_counting(true)
            .with_options(opts);
        prop_assume!(enc.count_table().is_some());
        let exact = enc.without_count_table();
        let (times, counts, _) = draw(seed, n, 10f64.powf(log_span), &mix, lambda);
        let a = enc.estimate(&times, &counts, None);
        let b = exact.estimate(&times, &counts, None);
        match (a, b) {
            (Ok(a), Ok(b)) => {
                let se = b.rate.variance.sqrt();
                let z = (a.rate.value - b.rate.value) / se;
                let rv = (a.rate.variance - b.rate.variance).abs() / b.rate.variance;
                prop_assert!(z.abs() <= 5e-3, "rate {} vs {}: {z} se", a.rate.value, b.rate.value);
                prop_assert!(rv <= 3e-3, "variance {} vs {}", a.rate.variance, b.rate.variance);
                prop_assert_eq!(a.rate.flags, b.rate.flags);
            }
            (a, b) => prop_assert_eq!(a.is_ok(), b.is_ok(), "{:?} vs {:?}", a, b),
        }
    }
}

/// The table is built exactly when the count law has a held scale.
#[test]
fn a_table_only_with_the_count_law_and_a_held_scale() {
    let mix = GaussMixture::<f64, 1>::gaussian(0.16).unwrap();
    let enc = Encoder::new(mix, 1.0).unwrap();
    assert!(enc.count_table().is_none(), "no count law");
    assert!(enc.with_counting(true).count_table().is_some(), "calibrated scale 1");
    let est = enc.with_counting(true).with_noise(NoiseScale::Estimated).unwrap();
    assert!(est.count_table().is_none(), "estimated scale");
    let known = est.with_noise(NoiseScale::Known(1.3)).unwrap();
    assert!(known.count_table().is_some(), "known scale");
    assert!(known.with_counting(false).count_table().is_none(), "count law off");
}
