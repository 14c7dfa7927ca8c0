//! Behaviour of the estimators on the paths METHOD.md section 6 names: collapse, quantised
//! ridges, sigma known from calibration, small windows, the centripetal sign and rest, the
//! tangential integration, the encoder's window-relative arithmetic, warm starts and streaming.

use crate::estimation;

use estimation::{encoder, encoder_mixture, mean, quantised, rng, uniform_gauss};
use ratefuse_core::{
    Centripetal, Encoder, EncoderSample, Error, FitOptions, GaussMixture, Gyro, Method, NoiseScale,
    RateIntegrator, Reason, Tangential, Termination, UniformGaussLocation, VarianceSource, Window,
};

#[test]
fn collapse_falls_back_to_the_midrange_with_the_uniform_law() {
    // range below 2d: the joint ML does not exist
    let (d, m, b) = (0.5_f64, 2.0_f64, 0.1_f64);
    let y = [0.1, 0.5, -0.2, 0.3, 0.05, 0.45, -0.1];
    let e = Gyro::new(d, m, b).unwrap().estimate(&y, None).unwrap();
    assert!(e.flags.scale_collapsed && e.flags.fallback());
    assert_eq!(e.variance_source, VarianceSource::ClosedForm);
    assert_eq!(e.report.termination, Termination::NotRun);
    let midrange = 0.5 * (-0.2_f64 + 0.5);
    assert!((e.value - (midrange - b) / m).abs() < 1e-15);
    let n = y.len() as f64;
    let uniform = 2.0 * d * d / ((n + 1.0) * (n + 2.0));
    assert!((e.variance - uniform / (m * m)).abs() < 1e-15);
    assert_eq!(e.noise_scale, 0.0);
}

#[test]
fn collapse_with_a_calibrated_sigma_fits_the_rate_with_sigma_fixed() {
    let (d, sigma) = (0.5, 0.05);
    let mut r = rng(601);
    let gyro = Gyro::new(d, 1.0, 0.0).unwrap().with_noise(NoiseScale::Calibrated(sigma)).unwrap();
    let mut hits = 0;
    for _ in 0..50 {
        let y = uniform_gauss(&mut r, 12, 0.0, d, sigma);
        let e = gyro.estimate(&y, None).unwrap();
        if e.flags.scale_collapsed {
            hits += 1;
            assert!(e.flags.scale_fixed);
            assert_eq!(e.noise_scale, sigma);
            assert!(e.value.abs() < 0.5);
            assert!(e.variance.is_finite() && e.variance > 0.0);
        }
    }
    assert!(hits > 10, "{hits} collapsed windows");
}

/// The calibration prior on `ln sigma`: the penalised fit exists in a collapsed window, its
/// log-likelihood is the data's alone, it tends to the free fit as the prior widens and to the
/// fixed-sigma fit as it narrows.
#[test]
fn a_calibration_prior_on_sigma_bridges_the_free_and_the_fixed_fit() {
    let (d, sigma) = (0.5, 0.05);
    let mut r = rng(611);
    let base = Gyro::new(d, 1.0, 0.0).unwrap();
    let fixed = base.with_noise(NoiseScale::Calibrated(sigma)).unwrap();
    let with = |sd: f64| fixed.with_options(FitOptions::new().with_scale_prior(sd).unwrap());
    let (mut collapsed, mut regular) = (0, 0);
    for _ in 0..40 {
        let y = uniform_gauss(&mut r, 40, 0.3, d, sigma);
        let range =
            y.iter().copied().fold(f64::MIN, f64::max) - y.iter().copied().fold(f64::MAX, f64::min);
        let p = with(0.05).estimate(&y, None).unwrap();
        assert!(!p.flags.fallback() && !p.flags.scale_fixed, "{:?}", p.flags);
        assert!(p.value.is_finite() && p.variance > 0.0 && p.noise_scale > 0.0);
        // the data's log-likelihood at the reported (rate, sigma), without the prior (the
        // penalty is of order 0.5 here). It is reported at the last evaluated point, and the
        // final Newton correction after it changes it by at most lambda^2 / 2 <= 5e-7.
        let law = ratefuse_core::UniformGauss::new(d).unwrap();
        let ll: f64 = y.iter().map(|&v| law.ln_pdf(v - p.value, p.noise_scale)).sum();
        assert!((ll - p.log_likelihood).abs() < 1e-6, "{ll} {}", p.log_likelihood);
        // a narrow prior is the fixed-sigma fit
        let narrow = with(1e-6).estimate(&y, None).unwrap();
        let f = base.with_noise(NoiseScale::Known(sigma)).unwrap().estimate(&y, None).unwrap();
        assert!((narrow.value - f.value).abs() < 1e-3 * f.std_error(), "{narrow:?} {f:?}");
        if range < 2.0 * d {
            collapsed += 1;
            // the plain calibrated fit falls back here; the prior fit does not
            assert!(fixed.estimate(&y, None).unwrap().flags.scale_collapsed);
        } else {
            regular += 1;
            // a wide prior is the free fit (1e3 in ln sigma: no information)
            let wide = with(1e3).estimate(&y, None).unwrap();
            let free = base.estimate(&y, None).unwrap();
            if !free.flags.fallback() {
                assert!((wide.value - free.value).abs() < 1e-4 * free.std_error());
                // the variances are the observed information at the last evaluated points, which
                // are up to 1e-3 standard errors apart (the decrement tolerance)
                let q = wide.variance / free.variance;
                assert!((q - 1.0).abs() < 1e-2, "{q}");
            }
        }
    }
    assert!(collapsed >= 1 && regular >= 10, "{collapsed} collapsed, {regular} regular");
}

#[test]
fn quantised_windows_with_one_or_two_levels_are_not_identifiable() {
    let d = 0.5_f64;
    let gyro = Gyro::new(d, 1.0, 0.0).unwrap();
    // one level: mean, cell variance
    let e = gyro.estimate(&[3.0; 20], None).unwrap();
    assert!(e.flags.not_identifiable);
    assert_eq!(e.value, 3.0);
    assert!((e.variance - d * d / 3.0).abs() < 1e-15);
    // two adjacent levels (the ridge): mean, cell variance including the half-range
    let y: Vec<f64> = (0..20).map(|i| if i % 4 == 0 { 4.0 } else { 3.0 }).collect();
    let e = gyro.estimate(&y, None).unwrap();
    assert!(e.flags.not_identifiable && !e.flags.scale_fixed);
    assert!((e.value - mean(&y)).abs() < 1e-12);
    // with sigma from calibration: the one-parameter ML, inside the cell
    let cal = gyro.with_noise(NoiseScale::Calibrated(0.4)).unwrap();
    let e = cal.estimate(&y, None).unwrap();
    assert!(e.flags.not_identifiable && e.flags.scale_fixed);
    assert!(e.value > 3.0 && e.value < 3.5, "{}", e.value);
    assert!(e.variance < d * d / 3.0);
}

#[test]
fn quantised_readings_with_known_sigma_recover_the_rate() {
    // a digital output of step 2d = 1 with noise sigma = 0.4: the UG likelihood at the grid is
    // the exact probability of each reading
    let (d, sigma) = (0.5, 0.4);
    let gyro = Gyro::new(d, 1.0, 0.0).unwrap().with_noise(NoiseScale::Known(sigma)).unwrap();
    let mut r = rng(602);
    let truth = 0.3;
    let mut z = Vec::new();
    for _ in 0..200 {
        let y = quantised(&mut r, 400, truth, d, sigma);
        let e = gyro.estimate(&y, None).unwrap();
        z.push((e.value - truth) / e.std_error());
    }
    let bias = mean(&z);
    let var = z.iter().map(|x| (x - bias) * (x - bias)).sum::<f64>() / z.len() as f64;
    assert!(bias.abs() < 0.25, "bias {bias} standard errors");
    assert!((var - 1.0).abs() < 0.3, "z variance {var}");
}

#[test]
fn known_sigma_is_a_one_parameter_fit() {
    let (d, sigma) = (0.5, 0.2);
    let mut r = rng(603);
    let y = uniform_gauss(&mut r, 200, 1.0, d, sigma);
    let e = Gyro::new(d, 1.0, 0.0)
        .unwrap()
        .with_noise(NoiseScale::Known(sigma))
        .unwrap()
        .estimate(&y, None)
        .unwrap();
    assert!(e.flags.scale_fixed && !e.flags.fallback());
    assert_eq!(e.noise_scale, sigma);
    assert_eq!(e.report.termination, Termination::Converged);
    assert!((e.value - 1.0).abs() < 5.0 * e.std_error());
}

#[test]
fn small_windows_hold_a_calibrated_sigma() {
    let (d, sigma) = (0.5, 0.05);
    let gyro = Gyro::new(d, 1.0, 0.0).unwrap().with_noise(NoiseScale::Calibrated(sigma)).unwrap();
    let mut r = rng(604);
    for _ in 0..40 {
        // below the small-window size (32): the rate at the calibrated sigma
        let y = uniform_gauss(&mut r, 20, 0.0, d, sigma);
        let e = gyro.estimate(&y, None).unwrap();
        assert!(e.flags.scale_fixed, "{:?}", e.flags);
        assert!((e.noise_scale - sigma).abs() < 1e-15, "{}", e.noise_scale);
        // at and above it: the joint fit
        let y = uniform_gauss(&mut r, 40, 0.0, d, sigma);
        let e = gyro.estimate(&y, None).unwrap();
        assert!(!e.flags.scale_fixed || e.flags.fallback(), "{:?}", e.flags);
    }
    // turned off: the joint fit at every size
    let off = gyro.with_options(FitOptions::new().with_small_window(0));
    let y = uniform_gauss(&mut r, 20, 0.0, 0.5, 2.0);
    let e = off.estimate(&y, None).unwrap();
    assert!(!e.flags.scale_fixed && e.noise_scale != sigma);
    assert_eq!(e.variance_source, VarianceSource::Observed);
}

#[test]
fn bfgs_and_newton_agree() {
    let mut r = rng(605);
    let newton = Gyro::new(0.5, 1.3, 0.2).unwrap();
    let bfgs = newton.with_options(FitOptions::new().with_method(Method::Bfgs));
    for _ in 0..30 {
        let y = uniform_gauss(&mut r, 150, 1.0, 0.5, 0.3);
        let a = newton.estimate(&y, None).unwrap();
        let b = bfgs.estimate(&y, None).unwrap();
        assert!((a.value - b.value).abs() < 1e-3 * a.std_error());
        assert!((a.variance / b.variance - 1.0).abs() < 1e-2);
        assert!(b.report.evaluations > a.report.evaluations);
    }
}

#[test]
fn centripetal_takes_its_sign_and_variance_from_the_pilot() {
    let (d, m, b, radius) = (0.01, 1.0, 0.0, 0.2);
    let acc = Centripetal::new(d, m, b, radius).unwrap();
    let mut r = rng(606);
    let omega: f64 = -4.0;
    let y = uniform_gauss(&mut r, 500, omega * omega * radius, d, d);
    let e = acc.estimate(&y, Some(-4.1), None).unwrap();
    assert!(e.rate.value < 0.0 && !e.rate.flags.uninformative);
    assert!((e.rate.value - omega).abs() < 5.0 * e.rate.std_error());
    let s = e.acceleration.std_error();
    let want = s * s / (4.0 * radius * radius * 4.1 * 4.1 + 2.5 * radius * s);
    assert!((e.rate.variance - want).abs() < 1e-12 * want);
    // without a pilot: positive, variance at the estimate
    let e = acc.estimate(&y, None, None).unwrap();
    assert!(e.rate.value > 0.0);
    // at rest: uninformative, finite variance of order S/R
    let y = uniform_gauss(&mut r, 500, 0.0, d, d);
    let e = acc.estimate(&y, Some(0.0), None).unwrap();
    assert!(e.rate.flags.uninformative);
    assert!(e.rate.variance.is_finite() && e.rate.variance > 0.0);
    assert!(e.rate.value >= 0.0);
    assert!(acc.estimate(&y, Some(f64::NAN), None).is_err());
}

#[test]
fn tangential_acceleration_and_integrated_rate() {
    let (d, m, b, radius) = (0.01, 2.0, 0.05, 0.3);
    let acc = Tangential::new(d, m, b, radius).unwrap();
    let mut r = rng(607);
    let mut integ = RateIntegrator::new(1.0, 1e-6).unwrap();
    let (alpha, window) = (0.8, 0.1);
    let mut var_sum = 1e-6;
    for _ in 0..10 {
        let y = uniform_gauss(&mut r, 200, m * radius * alpha + b, d, 0.5 * d);
        let e = acc.estimate(&y, None).unwrap();
        assert!((e.value - alpha).abs() < 5.0 * e.std_error());
        integ.advance(&e, window).unwrap();
        var_sum += e.variance * window * window;
    }
    assert!((integ.rate() - (1.0 + alpha * 1.0)).abs() < 5.0 * integ.variance().sqrt());
    assert!((integ.variance() - var_sum).abs() < 1e-12 * var_sum);
    assert!((integ.elapsed() - 1.0).abs() < 1e-12);
    let e = acc.estimate(&[0.1, 0.2], None).unwrap();
    assert!(integ.advance(&e, 0.0).is_err());
    assert!(integ.advance(&e, f64::NAN).is_err());
    assert!(RateIntegrator::new(0.0, -1.0).is_err());
}

#[test]
fn encoder_recovers_the_rate_from_jittered_timestamps_and_large_counts() {
    let k = 5.0e5;
    let mix = encoder_mixture();
    let enc = Encoder::new(mix, k).unwrap();
    let mut r = rng(608);
    let omega = -2.5;
    let w =
        encoder(&mut r, &mix, 400, 123_456_789_000, 100, 30, 1e-6, (1 << 40) + 17, omega * k, 1.0);
    let e = enc.estimate_ticks(&w.ticks, 1e-6, &w.counts, None).unwrap();
    assert!((e.rate.value - omega).abs() < 5.0 * e.rate.std_error());
    assert!((e.rate.noise_scale - 1.0).abs() < 0.3);
    assert_eq!(e.first_count, w.counts[0]);
    // the three entry points agree
    let t = enc.estimate(&w.times, &w.counts, None).unwrap();
    let samples: Vec<EncoderSample<f64>> = w
        .times
        .iter()
        .zip(&w.counts)
        .map(|(&time, &count)| EncoderSample { time, count })
        .collect();
    let s = enc.estimate_samples(&samples, None).unwrap();
    assert!((t.rate.value - e.rate.value).abs() < 1e-6 * e.rate.std_error());
    assert_eq!(t.rate.value, s.rate.value);
    // the ML beats least squares on this multi-modal error law, on average; here: same ballpark
    assert!((e.ls_rate - omega).abs() < 10.0 * e.rate.std_error());
    // the angle at the mean time, counted from the first count
    let rel = e.angle * k;
    let tbar = mean(&w.times);
    let c_pred = omega * k * tbar;
    assert!((rel - (c_pred - (w.counts[0] - ((1 << 40) + 17)) as f64)).abs() < 30.0);
}

#[test]
fn encoder_errors_are_typed() {
    let mix = GaussMixture::<f64, 1>::gaussian(1.0).unwrap();
    let enc = Encoder::new(mix, 100.0).unwrap();
    assert_eq!(
        enc.estimate(&[0.0, 1.0], &[0], None).unwrap_err(),
        Error::LengthMismatch { expected: 2, got: 1 }
    );
    assert_eq!(
        enc.estimate(&[0.0, 1.0], &[0, 1], None).unwrap_err(),
        Error::TooFewSamples { needed: 3, got: 2 }
    );
    assert_eq!(
        enc.estimate(&[0.0, 1.0, 1.0], &[0, 1, 2], None).unwrap_err(),
        Error::NonIncreasingTime { index: 2 }
    );
    assert_eq!(
        enc.estimate(&[0.0, f64::NAN, 1.0], &[0, 1, 2], None).unwrap_err(),
        Error::NonFiniteSample { index: 1 }
    );
    assert!(matches!(
        enc.estimate(&[0.0, 1.0, 2.0], &[i64::MIN, 0, i64::MAX], None),
        Err(Error::Degenerate { .. })
    ));
    assert!(matches!(
        enc.estimate_ticks(&[0, 1, 2], 0.0, &[0, 1, 2], None),
        Err(Error::InvalidParameter { name: "tick_period", reason: Reason::NotPositive })
    ));
    assert!(Encoder::new(mix, -1.0).is_err());
    // another scale on a built encoder is the encoder built with it (the information kept)
    // (compared as Debug text: an unset option is NaN, and NaN != NaN)
    assert_eq!(
        format!("{:?}", enc.with_counts_per_rad(250.0).unwrap()),
        format!("{:?}", Encoder::new(mix, 250.0).unwrap())
    );
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            enc.with_counts_per_rad(bad),
            Err(Error::InvalidParameter { name: "counts_per_rad", .. })
        ));
    }
    assert!(enc.with_noise(NoiseScale::Known(0.0)).is_err());
    // lambda known: two samples suffice
    let known = enc.with_noise(NoiseScale::Known(1.0)).unwrap();
    assert!(known.estimate(&[0.0, 1.0], &[0, 100], None).is_ok());
}

#[test]
fn exactly_collinear_counts_fall_back() {
    let mix = GaussMixture::<f64, 1>::gaussian(1.0).unwrap();
    let counts: Vec<i64> = (0..20).map(|i| 1000 + 37 * i).collect();
    let times: Vec<f64> = (0..20).map(|i| f64::from(i) * 0.01).collect();
    // lambda estimated with nothing calibrated: least squares, rounding variance
    let free = Encoder::new(mix, 1.0).unwrap().with_noise(NoiseScale::Estimated).unwrap();
    let e = free.estimate(&times, &counts, None).unwrap();
    assert!((e.rate.value - 3700.0).abs() < 1e-9);
    assert!(e.rate.variance > 0.0 && e.rate.variance.is_finite());
    // the default (lambda calibrated at 1): a fit with lambda fixed
    let cal = Encoder::new(mix, 1.0).unwrap();
    let e = cal.estimate(&times, &counts, None).unwrap();
    assert!((e.rate.value - 3700.0).abs() < 1e-6);
}

#[test]
fn gyro_errors_are_typed() {
    assert!(matches!(
        Gyro::new(0.0, 1.0, 0.0),
        Err(Error::InvalidParameter { name: "half_width", .. })
    ));
    assert!(matches!(
        Gyro::new(0.5, 0.0, 0.0),
        Err(Error::InvalidParameter { name: "scale_factor", .. })
    ));
    assert!(matches!(
        Gyro::new(0.5, 1.0, f64::NAN),
        Err(Error::InvalidParameter { name: "bias", .. })
    ));
    let g = Gyro::new(0.5, 1.0, 0.0).unwrap();
    assert_eq!(g.estimate(&[], None).unwrap_err(), Error::TooFewSamples { needed: 1, got: 0 });
    assert_eq!(
        g.estimate(&[0.0, f64::INFINITY], None).unwrap_err(),
        Error::NonFiniteSample { index: 1 }
    );
    assert!(g.with_noise(NoiseScale::Calibrated(-1.0)).is_err());
    // lengths 1 and 2 are answered
    assert!(g.estimate(&[0.3], None).is_ok());
    assert!(g.estimate(&[0.3, 2.0], None).is_ok());
    assert!(UniformGaussLocation::new(f64::NAN).is_err());
}

#[test]
fn streaming_with_a_sliding_window_and_warm_starts() {
    let (d, m, b) = (0.5, 1.0, 0.0);
    let gyro = Gyro::new(d, m, b).unwrap();
    let mut r = rng(609);
    let stream = uniform_gauss(&mut r, 2000, 0.7, d, 0.02);
    let mut w = Window::<f64, 200>::new();
    let mut previous = None;
    let (mut warm_iters, mut count) = (0, 0);
    for (i, &y) in stream.iter().enumerate() {
        w.push_sliding(y);
        if w.is_full() && i % 10 == 9 {
            let e = gyro.estimate(w.make_contiguous(), previous.as_ref()).unwrap();
            assert!((e.value - 0.7).abs() < 6.0 * e.std_error());
            if previous.is_some() && !e.flags.fallback() {
                assert!(e.flags.warm_start);
                warm_iters += e.report.iterations;
                count += 1;
            }
            previous = Some(e);
        }
    }
    assert!(count > 100);
    // a 10-sample hop on 200 samples (5 %): the bound
    assert!(warm_iters as f64 / f64::from(count) <= 2.0, "{warm_iters} / {count}");
    // block windows: push refuses when full, clear and refill
    let mut block = Window::<f64, 3>::new();
    assert!(block.push(1.0).is_ok() && block.push(2.0).is_ok() && block.push(3.0).is_ok());
    assert_eq!(block.push(4.0), Err(4.0));
    assert_eq!(block.make_contiguous(), &[1.0, 2.0, 3.0]);
    block.clear();
    assert!(block.is_empty());
}
