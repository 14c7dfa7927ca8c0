//! A window whose count never changes (a plateau) under the count law: its rate is 0 and its
//! variance that of the band of lines inside the count's cell (`Encoder`'s plateau rule),
//! checked against the exact flat-prior variance of the slope and for invariance over units,
//! resolutions, time scales, offsets, compensation, entry points, precision and the slide.
//!
//! The reference: the likelihood of `n` equal counts, `L(a, b) = prod_i P(0 | a + b tau_i)`
//! (`P` the interval-censored law, the mixture's continuous error rounded to the nearest count),
//! integrated on a 201 x 201 grid over a box of the band's extent (`1/2 + 7 sigma` each way) or
//! 30 of the smooth regime's standard deviations, whichever is smaller: the slope's variance
//! under a flat prior on the angle and the slope (the count's phase in its cell is uniform from
//! window to window). The grid resolves the band's edges to 0.3 % of its width and a Gaussian
//! posterior to a tenth of its standard deviation, so the reference is good to about 1 %;
//! the bracket asserted is [0.95, 1.85] in standard deviation (the rule's measured range is
//! 0.974-1.759, printed by the first test).

use std::fmt::Write as _;

use proptest::prelude::*;
use ratefuse_core::estimate::NoiseScale;
use ratefuse_core::harmonics::{Compensation, Harmonic};
use ratefuse_core::{Encoder, EncoderSample, GaussMixture};
use statrs::function::erf::erfc;

/// `P(count 0 | line x)` under the mixture `(w, mu, s)` (counts).
fn count_prob(x: f64, mix: &[(f64, f64, f64)]) -> f64 {
    let phi = |z: f64| 0.5 * erfc(-z / std::f64::consts::SQRT_2);
    mix.iter().map(|&(w, mu, s)| w * (phi((0.5 - x - mu) / s) - phi((-0.5 - x - mu) / s))).sum()
}

/// The exact flat-prior variance of the slope (counts per half-window) of `n` equal counts at
/// uniform times.
fn exact_slope_variance(n: usize, mix: &[(f64, f64, f64)]) -> f64 {
    let sd = mix.iter().map(|&(w, mu, s)| w * (s * s + mu * mu)).sum::<f64>().sqrt();
    let tau: Vec<f64> = (0..n).map(|i| -1.0 + 2.0 * i as f64 / (n - 1) as f64).collect();
    let s2: f64 = tau.iter().map(|t| t * t).sum();
    let smooth = (sd * sd + 1.0 / 12.0).sqrt();
    let band = 0.5 + 7.0 * sd;
    let box_b = band.min((30.0 * smooth / s2.sqrt()).max(0.6));
    let box_a = band.min((30.0 * smooth / (n as f64).sqrt()).max(0.6));
    // ln P tabulated finely over every line value the box reaches, linearly interpolated
    let reach = box_a + box_b;
    let m: usize = 40_001;
    let dx = 2.0 * reach / (m - 1) as f64;
    let table: Vec<f64> =
        (0..m).map(|j| count_prob(-reach + j as f64 * dx, mix).max(1e-300).ln()).collect();
    let lnp = |x: f64| {
        let u = ((x + reach) / dx).clamp(0.0, (m - 1) as f64 - 1e-9);
        let j = u.floor() as usize;
        let f = u - j as f64;
        table[j] * (1.0 - f) + table[j + 1] * f
    };
    let g = 201;
    let mut ll = vec![0.0; g * g];
    for (ia, row) in ll.chunks_mut(g).enumerate() {
        let a = -box_a + 2.0 * box_a * ia as f64 / (g - 1) as f64;
        for (ib, v) in row.iter_mut().enumerate() {
            let b = -box_b + 2.0 * box_b * ib as f64 / (g - 1) as f64;
            *v = tau.iter().map(|&t| lnp(a + b * t)).sum();
        }
    }
    let top = ll.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (mut z, mut m1, mut m2) = (0.0, 0.0, 0.0);
    for row in ll.chunks(g) {
        for (ib, &v) in row.iter().enumerate() {
            let b = -box_b + 2.0 * box_b * ib as f64 / (g - 1) as f64;
            let w = (v - top).exp();
            z += w;
            m1 += w * b;
            m2 += w * b * b;
        }
    }
    m2 / z - (m1 / z) * (m1 / z)
}

/// The encoder's plateau answer for `n` equal counts at `dt` s: `(rate, slope variance in
/// counts per half-window)`.
fn plateau_slope<const R: usize>(enc: &Encoder<f64, R>, n: usize, dt: f64, k: f64) -> (f64, f64) {
    let times: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
    let counts = vec![123_456_789_i64; n];
    let est = enc.estimate(&times, &counts, None).unwrap();
    let t_half = 0.5 * (n - 1) as f64 * dt;
    (est.rate.value, est.rate.variance * k * k * t_half * t_half)
}

/// The rule's slope standard error over the exact flat-prior one, for one Gaussian of `sigma`
/// 0.002 to 1 count over 3 to 1000 samples and for two two-component laws: within [0.95,
/// 1.85] at every point of the table (printed with `--nocapture`).
#[test]
fn the_plateau_variance_brackets_the_exact_band() {
    let k = 2.0e5;
    let mut worst = (f64::INFINITY, 0.0_f64);
    for &n in &[3_usize, 5, 10, 30, 100, 300, 1000] {
        let mut line = format!("n {n:5}:");
        for &sigma in &[0.002, 0.005, 0.02, 0.05, 0.1, 0.16, 0.25, 0.35, 0.5, 0.7, 1.0] {
            let mix = GaussMixture::<f64, 1>::gaussian(sigma).unwrap();
            let enc = Encoder::new(mix, k).unwrap().with_counting(true);
            let (rate, var) = plateau_slope(&enc, n, 1e-3, k);
            assert_eq!(rate, 0.0, "n {n}, sigma {sigma}: a count that never changes");
            let r = (var / exact_slope_variance(n, &[(1.0, 0.0, sigma)])).sqrt();
            assert!(
                (0.95..=1.85).contains(&r),
                "n {n}, sigma {sigma}: se {r:.3} x the exact band's"
            );
            worst = (worst.0.min(r), worst.1.max(r));
            write!(line, " {sigma}:{r:.2}").unwrap();
        }
        println!("{line}");
    }
    for (w, mu, s) in
        [([0.7, 0.3], [-0.01, 0.025], [0.02, 0.06]), ([0.8, 0.2], [0.0, 0.0], [0.1, 0.4])]
    {
        let mix = GaussMixture::<f64, 2>::new(&w, &mu, &s).unwrap();
        let enc = Encoder::new(mix, k).unwrap().with_counting(true);
        let parts: Vec<(f64, f64, f64)> = (0..2).map(|j| (w[j], mu[j], s[j])).collect();
        for &n in &[5_usize, 50, 500] {
            let (_, var) = plateau_slope(&enc, n, 1e-3, k);
            let r = (var / exact_slope_variance(n, &parts)).sqrt();
            assert!((0.95..=1.85).contains(&r), "mixture {s:?}, n {n}: se {r:.3} x the band's");
            worst = (worst.0.min(r), worst.1.max(r));
        }
    }
    println!("se / exact: {:.3} - {:.3}", worst.0, worst.1);
}

/// The count law with the noise scale estimated: no law to blur the band, so the noiseless
/// band `h^2 / 6` itself, flagged not identifiable.
#[test]
fn with_the_scale_estimated_the_noiseless_band() {
    let k = 1.0e4;
    let mix = GaussMixture::<f64, 1>::gaussian(0.02).unwrap();
    let enc = Encoder::new(mix, k)
        .unwrap()
        .with_counting(true)
        .with_noise(NoiseScale::Estimated)
        .unwrap();
    for &n in &[3_usize, 40, 4000] {
        let (rate, var) = plateau_slope(&enc, n, 1e-3, k);
        assert_eq!(rate, 0.0);
        assert!((var * 24.0 - 1.0).abs() < 1e-12, "n {n}: {var} against 1/24");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// The same plateau in any unit and at any resolution, time scale, absolute count and
    /// compensation, through every entry point, in f32 and f64, cold or slid: the rate exactly
    /// 0; the variance scaling as `1 / (K^2 dt^2)` to rounding (1e-12 relative in f64; in f32
    /// the bound of an `n`-term sum, `(n + 8) eps`), the same from `estimate`, `estimate_samples` and `estimate_ticks`, and the
    /// slide's answer the cold one's bit for bit.
    #[test]
    fn a_plateau_is_the_same_in_every_unit_and_path(
        log_k in -3.0_f64..9.0,
        log_sd in -2.7_f64..0.3,
        second in proptest::bool::ANY,
        lambda in 0.5_f64..2.0,
        n in 3_usize..2000,
        log_dt in -6.0_f64..1.0,
        count in -(1_i64 << 62)..(1_i64 << 62),
        amp in 0.0_f64..0.4,
        phase in 0.0_f64..6.3,
    ) {
        let sd = 10f64.powf(log_sd);
        let mix = if second {
            GaussMixture::<f64, 2>::new(&[0.6, 0.4], &[-0.2 * sd, 0.3 * sd], &[sd, 2.5 * sd]).unwrap()
        } else {
            GaussMixture::<f64, 2>::new(&[1.0], &[0.0], &[sd]).unwrap()
        };
        let k = 10f64.powf(log_k);
        let dt = 10f64.powf(log_dt);
        // `amp` counts of once-per-revolution error (the coefficients are in rad)
        let per_rad = 4.0e6 / std::f64::consts::TAU;
        let h = Harmonic { order: 1, sin: amp * phase.cos() / per_rad, cos: amp * phase.sin() / per_rad };
        let comp = Compensation::new(&[h], 4_000_000, 17).unwrap();
        let enc = Encoder::new(mix, k)
            .unwrap()
            .with_counting(true)
            .with_noise(NoiseScale::Calibrated(lambda))
            .unwrap()
            .with_compensation(comp);
        let times: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let ticks: Vec<i64> = (0..n as i64).map(|i| 1_000 + 3 * i).collect();
        let counts = vec![count; n];
        let a = enc.estimate(&times, &counts, None).unwrap();
        prop_assert_eq!(a.rate.value, 0.0);
        prop_assert!(a.rate.variance > 0.0 && a.rate.variance.is_finite());
        prop_assert!(a.rate.flags.not_identifiable);
        // in counts per half-window: the same whatever K and dt
        let t_half = 0.5 * (n - 1) as f64 * dt;
        let vb = a.rate.variance * k * k * t_half * t_half;
        let unit = Encoder::new(mix, 1.0)
            .unwrap()
            .with_counting(true)
            .with_noise(NoiseScale::Calibrated(lambda))
            .unwrap();
        let ones: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let b = unit.estimate(&ones, &vec![0_i64; n], None).unwrap();
        let vb1 = b.rate.variance * (0.5 * (n - 1) as f64).powi(2);
        prop_assert!((vb / vb1 - 1.0).abs() < 1e-12, "{} vs {}", vb, vb1);
        // the entry points
        let samples: Vec<_> = times
            .iter()
            .zip(&counts)
            .map(|(&time, &count)| EncoderSample { time, count })
            .collect();
        let s = enc.estimate_samples(&samples, None).unwrap();
        // (the reports hold NaN, a closed form's: compared field by field)
        prop_assert_eq!((s.rate.value, s.rate.variance, s.rate.flags), (a.rate.value, a.rate.variance, a.rate.flags));
        prop_assert_eq!((s.angle, s.angle_variance), (a.angle, a.angle_variance));
        let t = enc.estimate_ticks(&ticks, dt / 3.0, &counts, None).unwrap();
        prop_assert_eq!(t.rate.value, 0.0);
        prop_assert!((t.rate.variance / a.rate.variance - 1.0).abs() < 1e-12);
        // f32
        let mix32 = if second {
            GaussMixture::<f32, 2>::new(
                &[0.6, 0.4],
                &[(-0.2 * sd) as f32, (0.3 * sd) as f32],
                &[sd as f32, (2.5 * sd) as f32],
            )
            .unwrap()
        } else {
            GaussMixture::<f32, 2>::new(&[1.0], &[0.0], &[sd as f32]).unwrap()
        };
        let enc32 = Encoder::new(mix32, k as f32)
            .unwrap()
            .with_counting(true)
            .with_noise(NoiseScale::Calibrated(lambda as f32))
            .unwrap();
        let t32 = enc32.estimate_ticks(&ticks, (dt / 3.0) as f32, &counts, None).unwrap();
        prop_assert_eq!(t32.rate.value, 0.0);
        let r32 = f64::from(t32.rate.variance) / a.rate.variance - 1.0;
        // `sum tau^2` in f32: n positive terms summed in order, each a few ulp off (the bound of
        // such a sum, `(n - 1) eps / 2`, plus the terms' own rounding)
        let tol32 = (n + 8) as f64 * f64::from(f32::EPSILON);
        prop_assert!(r32.abs() < tol32, "f32 {r32:e} against {tol32:e}");
        // slid on from the window one sample earlier: the cold answer, bit for bit
        let m = n - 1;
        if n > 3 {
            let prev = enc.slide_ticks(&ticks[..m], dt / 3.0, &counts[..m], None).unwrap();
            let next = enc
                .slide_ticks(&ticks[1..], dt / 3.0, &counts[1..], Some((&prev, &ticks[..1], &counts[..1])))
                .unwrap();
            let cold = enc.estimate_ticks(&ticks[1..], dt / 3.0, &counts[1..], None).unwrap();
            prop_assert_eq!(
                (next.estimate.rate.value, next.estimate.rate.variance, next.estimate.rate.flags),
                (cold.rate.value, cold.rate.variance, cold.rate.flags)
            );
            prop_assert_eq!(next.estimate.angle.to_bits(), cold.angle.to_bits());
        }
    }
}
