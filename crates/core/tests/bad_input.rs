//! The core's answer to each bad input of the catalogue in `docs/bad-input.md`: the typed
//! [`Error`] (variant, parameter name, reason, index) or the flag an `Ok` estimate carries.
//!
//! Tests named `known_gap_*` would pin behaviour that is weaker than it should be (the doc's
//! "Known gaps" section): they assert what the core does today, so that fixing the gap fails
//! the test and the doc's row is updated with it. The core has none at present.

use ratefuse_core::{
    Candidate, Centripetal, Consistency, Encoder, EncoderSample, Error, GaussMixture, Gyro,
    NoiseScale, RateIntegrator, Reason, StreamConfig, StreamingFusion, Systematic, Tangential,
    UniformGauss, UniformGaussLocation, VarianceSource, baselines, fuse, fuse_checked,
};

const D: f64 = 0.5;

fn gyro() -> Gyro<f64> {
    Gyro::new(D, 1.0, 0.0).unwrap()
}

fn centripetal() -> Centripetal<f64> {
    Centripetal::new(D, 1.0, 0.0, 0.25).unwrap()
}

fn tangential() -> Tangential<f64> {
    Tangential::new(D, 1.0, 0.0, 0.25).unwrap()
}

fn encoder() -> Encoder<f64, 1> {
    Encoder::new(GaussMixture::gaussian(1.0).unwrap(), 100.0).unwrap()
}

fn invalid(name: &'static str, reason: Reason) -> Error {
    Error::InvalidParameter { name, reason }
}

fn cand(rate: f64, variance: f64) -> Candidate<f64> {
    Candidate::new(rate, variance, Systematic::none()).unwrap()
}

/// Every uniform + Gaussian estimator on one window: the gyro, both accelerometers and the
/// location fit underneath them.
fn all_ug(y: &[f64]) -> [Result<(), Error>; 4] {
    [
        gyro().estimate(y, None).map(drop),
        centripetal().estimate(y, Some(1.0), None).map(drop),
        tangential().estimate(y, None).map(drop),
        UniformGaussLocation::new(D).unwrap().fit(y, None).map(drop),
    ]
}

#[test]
fn nan_samples_name_their_index() {
    for r in all_ug(&[0.1, 0.2, f64::NAN, 0.3]) {
        assert_eq!(r, Err(Error::NonFiniteSample { index: 2 }));
    }
    assert_eq!(
        Gyro::new(0.5_f32, 1.0, 0.0).unwrap().estimate(&[f32::NAN, 0.0], None).unwrap_err(),
        Error::NonFiniteSample { index: 0 }
    );
    assert_eq!(Error::NonFiniteSample { index: 2 }.to_string(), "sample 2 is NaN or infinite");
    // encoder: a NaN timestamp, through each entry point
    let enc = encoder();
    assert_eq!(
        enc.estimate(&[0.0, 1.0, f64::NAN], &[0, 1, 2], None).unwrap_err(),
        Error::NonFiniteSample { index: 2 }
    );
    let samples = [
        EncoderSample { time: 0.0, count: 0 },
        EncoderSample { time: f64::NAN, count: 1 },
        EncoderSample { time: 2.0, count: 2 },
    ];
    assert_eq!(
        enc.estimate_samples(&samples, None).unwrap_err(),
        Error::NonFiniteSample { index: 1 }
    );
    // real-valued angles: a NaN or infinite angle, a NaN time, an angle span beyond f64
    for (times, angles, index) in [
        ([0.0, 1.0, 2.0], [0.0, f64::NAN, 2.0], 1),
        ([0.0, 1.0, 2.0], [0.0, 1.0, f64::INFINITY], 2),
        ([f64::NAN, 1.0, 2.0], [0.0, 1.0, 2.0], 0),
    ] {
        assert_eq!(
            enc.estimate_real(&times, &angles, None).unwrap_err(),
            Error::NonFiniteSample { index }
        );
    }
    assert!(matches!(
        enc.estimate_real(&[0.0, 1.0, 2.0], &[-f64::MAX, 0.0, f64::MAX], None).unwrap_err(),
        Error::Degenerate { .. }
    ));
    assert_eq!(
        enc.estimate_real(&[0.0, 1.0], &[0.0, 1.0, 2.0], None).unwrap_err(),
        Error::LengthMismatch { expected: 2, got: 3 }
    );
    assert_eq!(
        enc.estimate_real(&[0.0, 0.0, 1.0], &[0.0, 1.0, 2.0], None).unwrap_err(),
        Error::NonIncreasingTime { index: 1 }
    );
    // a NaN pilot rate for the centripetal sensor is a parameter error
    assert_eq!(
        centripetal().estimate(&[1.0, 2.0], Some(f64::NAN), None).unwrap_err(),
        invalid("pilot_rate", Reason::NotFinite)
    );
}

#[test]
fn infinite_samples_name_their_index() {
    for bad in [f64::INFINITY, f64::NEG_INFINITY] {
        for r in all_ug(&[bad, 0.0]) {
            assert_eq!(r, Err(Error::NonFiniteSample { index: 0 }));
        }
        for r in all_ug(&[0.0, 0.1, bad]) {
            assert_eq!(r, Err(Error::NonFiniteSample { index: 2 }));
        }
        assert_eq!(
            encoder().estimate(&[0.0, bad, 2.0], &[0, 1, 2], None).unwrap_err(),
            Error::NonFiniteSample { index: 1 }
        );
    }
    assert_eq!(
        centripetal().estimate(&[1.0, 2.0], Some(f64::INFINITY), None).unwrap_err(),
        invalid("pilot_rate", Reason::NotFinite)
    );
}

#[test]
fn subnormal_samples_and_parameters() {
    // a window of subnormals: inside one step (range < 2d), the collapse fallback
    let e = gyro().estimate(&[5e-324, 1e-310, 2e-308], None).unwrap();
    assert!(e.flags.scale_collapsed && e.variance_source == VarianceSource::ClosedForm);
    assert!(e.value.is_finite() && e.variance > 0.0);
    let e = Gyro::new(0.5_f32, 1.0, 0.0).unwrap().estimate(&[1e-45, 1e-40, 0.0], None).unwrap();
    assert!(e.flags.scale_collapsed && e.value.is_finite());
    // a subnormal half-width or known sigma is a valid (if odd) model: finite answers
    let e = Gyro::new(5e-324_f64, 1.0, 0.0).unwrap().estimate(&[0.0, 1.0, 2.0, 0.5], None).unwrap();
    assert!(e.value.is_finite() && e.variance.is_finite() && e.variance > 0.0);
    let known = gyro().with_noise(NoiseScale::Known(5e-324)).unwrap();
    let e = known.estimate(&[0.0, 1.0, 2.0, 0.5], None).unwrap();
    assert!(e.flags.scale_fixed && e.variance.is_finite() && e.variance > 0.0);
    // a subnormal scale factor: the rate is not representable, a typed error
    assert_eq!(
        Gyro::new(0.5, 5e-324, 0.0).unwrap().estimate(&[0.0, 1.0, 2.0, 0.5], None).unwrap_err(),
        Error::Degenerate { what: "the estimate is not representable" }
    );
    // a subnormal mixture scale (its 1 / sigma overflows) is refused by the mixture
    for s in [5e-324, 1e-310] {
        assert_eq!(
            GaussMixture::<f64, 1>::gaussian(s).unwrap_err(),
            invalid("sigmas", Reason::OutOfRange)
        );
    }
    // a tiny normal one (1e-160) is built; its information 1 / sigma^2 overflows, and the
    // encoder refuses it
    let m = GaussMixture::<f64, 1>::gaussian(1e-160).unwrap();
    assert_eq!(
        Encoder::new(m, 1.0).unwrap_err(),
        Error::Degenerate { what: "the mixture's information is not finite" }
    );
    // encoder timestamps 1e-320 apart: the span is not representable in the solver's scaling
    assert_eq!(
        encoder().estimate(&[0.0, 1e-320, 2e-320], &[0, 1, 2], None).unwrap_err(),
        Error::Degenerate { what: "the time span is not representable" }
    );
}

/// A candidate with a subnormal variance is valid for `Candidate::new`; its precision `1 / v`
/// overflows, but the fusion weighs candidates relative to the smallest variance, so it is
/// fused with the good candidate beside it (and dominates it).
#[test]
fn a_subnormal_variance_is_fused() {
    let good = cand(1.0, 1.0);
    for sub in [cand(1.0, 5e-324), cand(1.0, 1e-310)] {
        let f = fuse(&[Some(sub), Some(good)]).unwrap();
        assert_eq!((f.rate, f.variance, f.used, f.chi2), (1.0, sub.variance, 2, 0.0), "{f:?}");
        assert_eq!(f.weights[0], 1.0);
        assert!(f.weights[1] > 0.0 && f.weights[1] < 1e-300);
        let c = fuse_checked(&[Some(sub), Some(good)], &Consistency::new()).unwrap();
        assert_eq!((c.rate, c.excluded, c.offered), (1.0, [false; 2], 2), "{c:?}");
        assert!(c.variance > 0.0 && f64::is_finite(c.variance));
    }
    // at another rate it dominates: the fused rate is its own, chi2 the good one's residual
    let f = fuse(&[Some(cand(2.0, 5e-324)), Some(good)]).unwrap();
    assert_eq!((f.rate, f.chi2), (2.0, 1.0));
    // f32
    let c32 = |r, v| Candidate::new(r, v, Systematic::<f32>::none()).unwrap();
    let f = fuse(&[Some(c32(1.0_f32, 1e-45)), Some(c32(1.0, 1.0))]).unwrap();
    assert_eq!((f.rate, f.variance, f.used), (1.0, 1e-45, 2));
    // two subnormal variances of 5e-324: the fused variance (2.5e-324) rounds to 0
    assert_eq!(
        fuse(&[Some(cand(1.0, 5e-324)), Some(cand(1.0, 5e-324))]).unwrap_err(),
        Error::Degenerate { what: "the fused rate is not representable" }
    );
}

#[test]
fn huge_values() {
    let g = gyro();
    // a spread of 1e300: the variance (of order 1e600) is not representable
    let huge = Error::Degenerate { what: "the variance is not representable" };
    assert_eq!(g.estimate(&[1e300, -1e300, 0.0, 5e299], None).unwrap_err(), huge);
    assert_eq!(g.estimate(&[f64::MAX, -f64::MAX, 0.0], None).unwrap_err(), huge);
    let g32 = Gyro::new(0.5_f32, 1.0, 0.0).unwrap();
    assert_eq!(g32.estimate(&[f32::MAX, -f32::MAX, 0.0], None).unwrap_err(), huge);
    assert_eq!(g32.estimate(&[f32::MAX, f32::MAX * 0.5, 0.0, 1.0], None).unwrap_err(), huge);
    // a constant window at 1e300, f64::MAX or f32::MAX: one level, flagged, value exact
    for v in [1e300, f64::MAX] {
        let e = g.estimate(&[v; 10], None).unwrap();
        assert!(e.flags.not_identifiable && e.flags.scale_collapsed);
        assert_eq!((e.value, e.variance), (v, D * D / 3.0));
    }
    let e = g32.estimate(&[f32::MAX; 5], None).unwrap();
    assert!(e.flags.not_identifiable);
    assert_eq!(e.value, f32::MAX);
    // noise of order 1 on an offset of 1e300 vanishes in rounding: the same one-level window
    let y: Vec<f64> = (0..50).map(|i| 1e300 + (f64::from(i) * 0.37).sin()).collect();
    assert!(g.estimate(&y, None).unwrap().flags.not_identifiable);
    // a scale factor of 1e-300 makes the rate's variance overflow
    let tiny_m = Gyro::new(0.5, 1e-300, 0.0).unwrap();
    assert_eq!(tiny_m.estimate(&[0.0, 1.0, 2.0, 0.5, 3.0, -2.0], None).unwrap_err(), huge);
    // encoder timestamps 1e300 s apart, or spanning 2e308 s
    assert_eq!(encoder().estimate(&[0.0, 1e300, 2e300], &[0, 1, 2], None).unwrap_err(), huge);
    assert_eq!(
        encoder().estimate(&[-1e308, 0.0, 1e308], &[0, 1, 2], None).unwrap_err(),
        Error::Degenerate { what: "the time span is not representable" }
    );
    // counts whose differences overflow i64
    assert!(matches!(
        encoder().estimate(&[0.0, 1.0, 2.0], &[i64::MIN, 0, i64::MAX], None),
        Err(Error::Degenerate { .. })
    ));
    // a rate integrator that would overflow refuses the step and keeps its state
    let block = tangential().estimate(&[7.0; 30], None).unwrap();
    let mut integ = RateIntegrator::new(0.0, 0.0).unwrap();
    let big = ratefuse_core::Estimate { value: 1e308, ..block };
    assert_eq!(
        integ.advance(&big, 1e10).unwrap_err(),
        Error::Degenerate { what: "the integrated rate overflows" }
    );
    assert_eq!((integ.rate(), integ.variance()), (0.0, 0.0));
}

/// The collapse fallback's closed-form variance `2 d^2 / ((N+1)(N+2))` overflows for a
/// half-width of 1e300 (f64) or f32::MAX: `Degenerate`, as any other overflowing variance.
#[test]
fn an_overflowing_fallback_variance_is_degenerate() {
    let huge = Error::Degenerate { what: "the variance is not representable" };
    let g = Gyro::new(1e300_f64, 1.0, 0.0).unwrap();
    assert_eq!(g.estimate(&[0.0, 1.0, 2.0, 0.5], None).unwrap_err(), huge);
    let g32 = Gyro::new(f32::MAX, 1.0, 0.0).unwrap();
    assert_eq!(g32.estimate(&[0.0, 1.0], None).unwrap_err(), huge);
    // the location fit and the accelerometers underneath say the same
    let loc = UniformGaussLocation::new(1e300).unwrap();
    assert_eq!(loc.fit(&[0.0, 1.0, 2.0], None).unwrap_err(), huge);
    let t = Tangential::new(1e300, 1.0, 0.0, 0.25).unwrap();
    assert_eq!(t.estimate(&[0.0, 1.0], None).unwrap_err(), huge);
    // a half-width of 1e150 still has a representable variance: Ok, collapsed
    let e = Gyro::new(1e150_f64, 1.0, 0.0).unwrap().estimate(&[0.0, 1.0, 2.0, 0.5], None).unwrap();
    assert!(e.flags.scale_collapsed && e.variance.is_finite() && e.variance > 1e298);
}

/// Valid candidates (any finite rate and positive variance pass `Candidate::new`) at extreme
/// rates: no sum overflows (the weights are relative to the smallest variance), and what is
/// still not representable is a typed error, never an infinite value inside `Ok`.
#[test]
fn extreme_candidates_fuse_to_finite_values_or_an_error() {
    let good = cand(1.0, 1.0);
    let chi2 = Error::Degenerate { what: "the consistency statistic is not representable" };
    for v in [1e-300, 1.5e-10] {
        let far = cand(1e300, v);
        // 1e300 and 1 cannot both be right: chi2 ((1e300)^2 / 1) is not representable
        assert_eq!(fuse(&[Some(far), Some(good)]).unwrap_err(), chi2);
        // the check sets the impossible reading aside (outside the stand's +-50 rad/s)
        let c = fuse_checked(&[Some(far), Some(good)], &Consistency::new()).unwrap();
        assert_eq!((c.rate, c.variance, c.excluded), (1.0, 1.0, [true, false]), "{c:?}");
        assert!(c.failed[0] == 1.0 && c.consistent == 0.0 && !c.conflict, "{c:?}");
        let c = fuse_checked(&[Some(good), Some(far), Some(cand(1.01, 1.0))], &Consistency::new())
            .unwrap();
        assert_eq!(c.excluded, [false, true, false], "{c:?}");
        assert!((c.rate - 1.005).abs() < 1e-12 && c.variance.is_finite(), "{c:?}");
    }
    // beside a candidate that agrees, an extreme rate fuses. (The variances are powers of two,
    // so the fused rate is exactly 1e300: a rounding residual of one ulp, 1.5e284, over a
    // variance of 1e-300 would itself overflow chi2.)
    let (v1, v2) = (2f64.powi(-996), 2f64.powi(-900));
    let f = fuse(&[Some(cand(1e300, v1)), Some(cand(1e300, v2))]).unwrap();
    assert_eq!((f.rate, f.chi2, f.used), (1e300, 0.0, 2));
    assert!(f.variance > 0.0 && f.variance <= v1);
    // two rates at f64::MAX: the weighted mean is taken about the most precise rate, so it holds
    // (a plain weighted sum would overflow); MAX and -MAX differ by more than f64 holds, and
    // the fused rate is not representable
    let max = cand(f64::MAX, 1.0);
    let f = fuse(&[Some(max), Some(max)]).unwrap();
    assert_eq!((f.rate, f.variance, f.chi2), (f64::MAX, 0.5, 0.0));
    let not_repr = Error::Degenerate { what: "the fused rate is not representable" };
    assert_eq!(fuse(&[Some(max), Some(cand(-f64::MAX, 1.0))]).unwrap_err(), not_repr);
    let c = fuse_checked(&[Some(max), Some(max)], &Consistency::new()).unwrap();
    assert_eq!((c.rate, c.excluded, c.conflict), (f64::MAX, [false, false], false), "{c:?}");
    // alone, it passes through
    let f = fuse(&[Some(max), None]).unwrap();
    assert_eq!((f.rate, f.variance, f.chi2), (f64::MAX, 1.0, 0.0));
}

/// `Candidate`'s fields are public, so a candidate can skip `Candidate::new`'s checks. One with a
/// NaN or infinite rate, or a variance that is not finite and positive (even with a budget that
/// would make the total positive), is not usable: weight 0, like `None`.
#[test]
fn a_candidate_that_new_would_refuse_is_not_used() {
    let good = cand(1.0, 1.0);
    let nothing = Error::Degenerate { what: "no usable sensor" };
    let budget = Systematic::new(1.0, 0.0).unwrap();
    for bad in [
        Candidate { rate: f64::NAN, ..good },
        Candidate { rate: f64::INFINITY, ..good },
        Candidate { rate: f64::NEG_INFINITY, ..good },
        Candidate { variance: -0.5, systematic: budget, ..good },
        Candidate { variance: 0.0, systematic: budget, ..good },
        Candidate { variance: f64::NAN, systematic: budget, ..good },
    ] {
        let f = fuse(&[Some(good), Some(bad)]).unwrap();
        assert_eq!((f.rate, f.variance, f.weights, f.used, f.chi2), (1.0, 1.0, [1.0, 0.0], 1, 0.0));
        let c = fuse_checked(&[Some(good), Some(bad)], &Consistency::new()).unwrap();
        assert_eq!((c.rate, c.variance, c.offered, c.weights), (1.0, 1.0, 1, [1.0, 0.0]), "{c:?}");
        // alone, it is no usable sensor
        assert_eq!(fuse(&[Some(bad)]).unwrap_err(), nothing);
        assert_eq!(fuse_checked(&[Some(bad)], &Consistency::new()).unwrap_err(), nothing);
    }
}

#[test]
fn empty_windows_are_too_few_samples() {
    let none = Error::TooFewSamples { needed: 1, got: 0 };
    for r in all_ug(&[]) {
        assert_eq!(r, Err(none));
    }
    let enc = encoder();
    let three = Error::TooFewSamples { needed: 3, got: 0 };
    assert_eq!(enc.estimate(&[], &[], None).unwrap_err(), three);
    assert_eq!(enc.estimate_ticks(&[], 1e-3, &[], None).unwrap_err(), three);
    assert_eq!(enc.estimate_samples(&[], None).unwrap_err(), three);
    let known = enc.with_noise(NoiseScale::Known(1.0)).unwrap();
    assert_eq!(
        known.estimate(&[], &[], None).unwrap_err(),
        Error::TooFewSamples { needed: 2, got: 0 }
    );
    // nothing to fuse
    assert_eq!(
        fuse::<f64, 3>(&[None, None, None]).unwrap_err(),
        Error::Degenerate { what: "no usable sensor" }
    );
    // an empty mixture
    assert_eq!(
        GaussMixture::<f64, 3>::new(&[], &[], &[]).unwrap_err(),
        invalid("weights", Reason::Empty)
    );
    // a stream updated before any window is full
    let cfg = StreamConfig::new(gyro(), encoder(), 1e-3, centripetal(), tangential(), 1e-3);
    let mut s = StreamingFusion::<f64, 8, 1>::new(cfg);
    assert_eq!(s.update().unwrap_err(), Error::TooFewSamples { needed: 8, got: 0 });
    assert_eq!(none.to_string(), "too few samples: need at least 1, got 0");
}

#[test]
fn windows_of_one_and_two_samples() {
    let g = gyro();
    // one sample: inside one step, the uniform law's variance 2 d^2 / (2 * 3)
    let e = g.estimate(&[0.3], None).unwrap();
    assert!(e.flags.scale_collapsed && e.variance_source == VarianceSource::ClosedForm);
    assert_eq!(e.value, 0.3);
    assert!((e.variance - D * D / 3.0).abs() < 1e-15);
    // two samples within 2d: the midrange, collapsed
    let e = g.estimate(&[0.3, 0.5], None).unwrap();
    assert!(e.flags.scale_collapsed);
    assert!((e.value - 0.4).abs() < 1e-15);
    // two samples further apart than 2d: the joint fit exists
    let e = g.estimate(&[0.3, 2.0], None).unwrap();
    assert!(!e.flags.fallback() && e.variance_source == VarianceSource::Observed);
    for y in [&[0.3][..], &[0.3, 2.0]] {
        assert!(centripetal().estimate(y, Some(1.0), None).is_ok());
        assert!(tangential().estimate(y, None).is_ok());
    }
    // the encoder needs 3 samples (2 with lambda known)
    let enc = encoder();
    assert_eq!(
        enc.estimate(&[0.0], &[0], None).unwrap_err(),
        Error::TooFewSamples { needed: 3, got: 1 }
    );
    assert_eq!(
        enc.estimate(&[0.0, 1.0], &[0, 1], None).unwrap_err(),
        Error::TooFewSamples { needed: 3, got: 2 }
    );
    let known = enc.with_noise(NoiseScale::Known(1.0)).unwrap();
    assert_eq!(
        known.estimate(&[0.0], &[0], None).unwrap_err(),
        Error::TooFewSamples { needed: 2, got: 1 }
    );
    assert!(known.estimate(&[0.0, 1.0], &[0, 100], None).is_ok());
}

#[test]
fn mismatched_lengths() {
    type M = GaussMixture<f64, 3>;
    let enc = encoder();
    let m = Error::LengthMismatch { expected: 3, got: 2 };
    assert_eq!(enc.estimate(&[0.0, 1.0, 2.0], &[0, 1], None).unwrap_err(), m);
    assert_eq!(enc.estimate_ticks(&[0, 1, 2], 1e-3, &[0, 1], None).unwrap_err(), m);
    let m = Error::LengthMismatch { expected: 2, got: 1 };
    assert_eq!(M::new(&[0.5, 0.5], &[0.0], &[1.0, 1.0]).unwrap_err(), m);
    assert_eq!(M::new(&[0.5, 0.5], &[0.0, 1.0], &[1.0]).unwrap_err(), m);
    assert_eq!(m.to_string(), "length mismatch: expected 2, got 1");
}

#[test]
fn non_positive_or_non_finite_half_width() {
    for (d, reason) in [
        (0.0, Reason::NotPositive),
        (-0.5, Reason::NotPositive),
        (f64::NAN, Reason::NotFinite),
        (f64::INFINITY, Reason::NotFinite),
    ] {
        let want = invalid("half_width", reason);
        assert_eq!(Gyro::new(d, 1.0, 0.0).unwrap_err(), want);
        assert_eq!(Centripetal::new(d, 1.0, 0.0, 0.25).unwrap_err(), want);
        assert_eq!(Tangential::new(d, 1.0, 0.0, 0.25).unwrap_err(), want);
        assert_eq!(UniformGauss::new(d).unwrap_err(), want);
        assert_eq!(UniformGaussLocation::new(d).unwrap_err(), want);
    }
    assert_eq!(
        invalid("half_width", Reason::NotPositive).to_string(),
        "half_width must be positive"
    );
}

#[test]
fn non_positive_or_non_finite_sigma() {
    for (s, reason) in [
        (0.0, Reason::NotPositive),
        (-1.0, Reason::NotPositive),
        (f64::NAN, Reason::NotFinite),
        (f64::INFINITY, Reason::NotFinite),
    ] {
        for noise in [NoiseScale::Known(s), NoiseScale::Calibrated(s)] {
            let want = invalid("sigma", reason);
            assert_eq!(gyro().with_noise(noise).unwrap_err(), want);
            assert_eq!(centripetal().with_noise(noise).unwrap_err(), want);
            assert_eq!(tangential().with_noise(noise).unwrap_err(), want);
            // the encoder's scale is lambda
            assert_eq!(encoder().with_noise(noise).unwrap_err(), invalid("lambda", reason));
        }
        // mixture component scales
        assert_eq!(
            GaussMixture::<f64, 2>::new(&[1.0], &[0.0], &[s]).unwrap_err(),
            invalid("sigmas", reason)
        );
    }
    // the kernels are total functions: NaN for a sigma that is not positive and finite
    let ug = UniformGauss::new(1.0_f64).unwrap();
    let mix = GaussMixture::<f64, 1>::gaussian(1.0).unwrap();
    for s in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(ug.ln_pdf(0.0, s).is_nan());
        assert!(mix.ln_pdf(0.0, s).is_nan());
    }
}

/// An infinite residual: `ln_pdf` is `-inf` (as for `f64::MAX`, and as the mixture gives), and
/// `derivs` gives the limits as the residual grows.
#[test]
fn uniform_gauss_ln_pdf_of_an_infinite_residual_is_minus_infinity() {
    let ug = UniformGauss::new(1.0_f64).unwrap();
    let inf = f64::INFINITY;
    assert_eq!(ug.ln_pdf(f64::MAX, 1.0), -inf);
    for e in [inf, -inf] {
        assert_eq!(ug.ln_pdf(e, 1.0), -inf);
        assert_eq!(ug.ln_pdf(e, 1e-300), -inf);
    }
    let d = ug.derivs(inf, 2.0);
    assert_eq!((d.ln_f, d.d_e, d.d_s, d.d_ee, d.d_es, d.d_ss), (-inf, -inf, inf, -0.25, inf, -inf));
    let d = ug.derivs(-inf, 2.0);
    assert_eq!((d.d_e, d.d_ee, d.d_es), (inf, -0.25, -inf));
    // the same signs as the largest finite residual's
    let m = ug.derivs(f64::MAX, 2.0);
    assert!(m.d_e < 0.0 && m.d_s > 0.0 && m.d_ee == -0.25 && m.d_es > 0.0 && m.d_ss < 0.0, "{m:?}");
    let ug32 = UniformGauss::new(1.0_f32).unwrap();
    assert_eq!(ug32.ln_pdf(f32::INFINITY, 1.0), f32::NEG_INFINITY);
    assert_eq!(ug32.derivs(f32::NEG_INFINITY, 1.0).d_ee, -1.0);
    let mix = GaussMixture::<f64, 2>::new(&[0.5, 0.5], &[-1.0, 1.0], &[0.5, 0.5]).unwrap();
    assert_eq!(mix.ln_pdf(inf, 1.0), -inf);
}

#[test]
fn non_positive_or_non_finite_radius() {
    for (r, reason) in
        [(0.0, Reason::NotPositive), (-0.25, Reason::NotPositive), (f64::NAN, Reason::NotFinite)]
    {
        let want = invalid("radius", reason);
        assert_eq!(Centripetal::new(D, 1.0, 0.0, r).unwrap_err(), want);
        assert_eq!(Tangential::new(D, 1.0, 0.0, r).unwrap_err(), want);
    }
}

#[test]
fn zero_or_non_finite_scale_factor() {
    for (m, reason) in [
        (0.0, Reason::Zero),
        (-0.0, Reason::Zero),
        (f64::NAN, Reason::NotFinite),
        (f64::NEG_INFINITY, Reason::NotFinite),
    ] {
        let want = invalid("scale_factor", reason);
        assert_eq!(Gyro::new(D, m, 0.0).unwrap_err(), want);
        assert_eq!(Centripetal::new(D, m, 0.0, 0.25).unwrap_err(), want);
        assert_eq!(Tangential::new(D, m, 0.0, 0.25).unwrap_err(), want);
    }
    // a negative scale factor is a sensor mounted the other way: accepted, the rate flips
    let y = [0.0, 1.0, 2.0, 0.5, 3.0, -2.0];
    let pos = Gyro::new(D, 2.0, 0.0).unwrap().estimate(&y, None).unwrap();
    let neg = Gyro::new(D, -2.0, 0.0).unwrap().estimate(&y, None).unwrap();
    assert_eq!((neg.value, neg.variance), (-pos.value, pos.variance));
    // the encoder's counts per radian must be positive
    let mix = GaussMixture::<f64, 1>::gaussian(1.0).unwrap();
    for (k, reason) in [(0.0, Reason::NotPositive), (-1.0, Reason::NotPositive)] {
        assert_eq!(Encoder::new(mix, k).unwrap_err(), invalid("counts_per_rad", reason));
    }
}

/// A zero scale factor is refused with `Reason::Zero`, "must be non-zero": negative scale
/// factors are accepted (see `zero_or_non_finite_scale_factor`), so "positive" would misstate
/// the rule.
#[test]
fn a_zero_scale_factor_is_reported_as_zero() {
    let want = "scale_factor must be non-zero";
    assert_eq!(Gyro::new(D, 0.0, 0.0).unwrap_err().to_string(), want);
    assert_eq!(Centripetal::new(D, 0.0, 0.0, 0.25).unwrap_err().to_string(), want);
    assert_eq!(Tangential::new(D, -0.0, 0.0, 0.25).unwrap_err().to_string(), want);
    assert!(Gyro::new(D, -1.0, 0.0).is_ok());
    // the classical gyro baseline says the same of its `scale`
    let y = [1.0, 2.0];
    assert_eq!(
        baselines::sample_mean_rate(&y, 0.0, 0.0).unwrap_err(),
        invalid("scale", Reason::Zero)
    );
    assert!(baselines::sample_mean_rate(&y, -1.0, 0.0).is_ok());
}

#[test]
fn mixture_weights_zero_negative_or_not_summing_to_one() {
    type M = GaussMixture<f64, 3>;
    let (mu, s) = ([0.0, 1.0], [1.0, 1.0]);
    assert_eq!(M::new(&[1.0, 0.0], &mu, &s).unwrap_err(), invalid("weights", Reason::NotPositive));
    assert_eq!(M::new(&[1.5, -0.5], &mu, &s).unwrap_err(), invalid("weights", Reason::NotPositive));
    assert_eq!(
        M::new(&[0.5, 0.6], &mu, &s).unwrap_err(),
        invalid("weights", Reason::NotNormalised)
    );
    assert_eq!(
        M::new(&[0.4, 0.4], &mu, &s).unwrap_err(),
        invalid("weights", Reason::NotNormalised)
    );
    assert_eq!(
        M::new(&[f64::NAN, 0.5], &mu, &s).unwrap_err(),
        invalid("weights", Reason::NotFinite)
    );
    assert_eq!(
        M::new(&[0.25; 4], &[0.0; 4], &[1.0; 4]).unwrap_err(),
        invalid("weights", Reason::TooMany)
    );
    assert_eq!(
        M::new(&[1.0], &[f64::INFINITY], &[1.0]).unwrap_err(),
        invalid("means", Reason::NotFinite)
    );
    // within the 1e-6 tolerance: accepted and renormalised exactly
    let m = M::new(&[0.5, 0.5 + 1e-7], &mu, &s).unwrap();
    assert!((m.weights().iter().sum::<f64>() - 1.0).abs() < 1e-15);
    assert_eq!(invalid("weights", Reason::NotNormalised).to_string(), "weights must sum to 1");
}

#[test]
fn fusion_candidates_with_zero_negative_or_non_finite_variance() {
    let none = Systematic::none();
    for (v, reason) in [
        (0.0, Reason::NotPositive),
        (-1.0, Reason::NotPositive),
        (f64::INFINITY, Reason::NotFinite),
        (f64::NAN, Reason::NotFinite),
    ] {
        assert_eq!(Candidate::new(1.0, v, none).unwrap_err(), invalid("variance", reason));
    }
    for r in [f64::NAN, f64::INFINITY] {
        assert_eq!(Candidate::new(r, 1.0, none).unwrap_err(), invalid("rate", Reason::NotFinite));
    }
    assert_eq!(Systematic::new(-1.0_f64, 0.0).unwrap_err(), invalid("bias", Reason::Negative));
    assert_eq!(
        Systematic::new(0.0_f64, f64::NAN).unwrap_err(),
        invalid("scale", Reason::NotFinite)
    );
    // a candidate built without `new` whose total variance is not finite and positive is
    // skipped: weight 0, not counted in `used`
    let good = cand(1.0, 1.0);
    for v in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let f = fuse(&[Some(good), Some(Candidate { variance: v, ..good })]).unwrap();
        assert_eq!((f.rate, f.variance, f.weights, f.used), (1.0, 1.0, [1.0, 0.0], 1));
        let c = fuse_checked(
            &[Some(good), Some(Candidate { variance: v, ..good })],
            &Consistency::new(),
        )
        .unwrap();
        assert_eq!((c.rate, c.offered), (1.0, 1));
    }
    let nan_budget = Systematic { bias: f64::NAN, scale: 0.0, inv_rate: 0.0 };
    let f = fuse(&[Some(good), Some(Candidate { systematic: nan_budget, ..good })]).unwrap();
    assert_eq!((f.weights, f.used), ([1.0, 0.0], 1));
}

#[test]
fn duplicated_or_decreasing_encoder_timestamps() {
    let enc = encoder();
    for (times, index) in
        [(&[0.0, 1.0, 1.0][..], 2), (&[0.0, 2.0, 1.0], 2), (&[0.0, 1.0, 2.0, 2.0], 3)]
    {
        let counts: Vec<i64> = (0..times.len() as i64).collect();
        assert_eq!(
            enc.estimate(times, &counts, None).unwrap_err(),
            Error::NonIncreasingTime { index }
        );
        let samples: Vec<EncoderSample<f64>> = times
            .iter()
            .zip(&counts)
            .map(|(&time, &count)| EncoderSample { time, count })
            .collect();
        assert_eq!(
            enc.estimate_samples(&samples, None).unwrap_err(),
            Error::NonIncreasingTime { index }
        );
    }
    for ticks in [[0, 1, 1], [0, 2, 1]] {
        assert_eq!(
            enc.estimate_ticks(&ticks, 1e-3, &[0, 1, 2], None).unwrap_err(),
            Error::NonIncreasingTime { index: 2 }
        );
    }
    // the stream refuses a repeated tick and keeps its window
    let cfg = StreamConfig::new(gyro(), encoder(), 1e-3, centripetal(), tangential(), 1e-3);
    let mut s = StreamingFusion::<f64, 8, 1>::new(cfg);
    s.push_encoder(10, 0).unwrap();
    assert_eq!(s.push_encoder(10, 1).unwrap_err(), Error::NonIncreasingTime { index: 1 });
    assert_eq!(s.push_encoder(9, 1).unwrap_err(), Error::NonIncreasingTime { index: 1 });
    assert_eq!(
        Error::NonIncreasingTime { index: 2 }.to_string(),
        "timestamp 2 is not after the previous one"
    );
}

/// The core does not know a sensor's range: a window pinned at a rail value is a one-level
/// window, flagged `not_identifiable` (and `scale_collapsed`), with the rail as the value and a
/// quantisation cell as its variance. Setting a saturated sensor aside is the pipeline's
/// consistency check (crates/sim/tests/bad_input.rs).
#[test]
fn saturated_outputs_are_one_level_windows() {
    let (m, b, rail) = (2.0, 0.1, 20.0);
    let e = Gyro::new(D, m, b).unwrap().estimate(&[rail; 30], None).unwrap();
    assert!(e.flags.not_identifiable && e.flags.scale_collapsed);
    assert_eq!(e.variance_source, VarianceSource::ClosedForm);
    assert!((e.value - (rail - b) / m).abs() < 1e-15);
    assert!((e.variance - D * D / 3.0 / (m * m)).abs() < 1e-15);
    let c = centripetal().estimate(&[rail; 30], Some(5.0), None).unwrap();
    assert!(c.rate.flags.not_identifiable && !c.rate.flags.uninformative);
    assert_eq!(c.acceleration.value, rail);
    let e = Gyro::new(0.5_f32, 1.0, 0.0).unwrap().estimate(&[f32::MAX; 8], None).unwrap();
    assert!(e.flags.not_identifiable);
    // two rail-adjacent levels (the output toggling at its last step): the same flag
    let e = Gyro::new(D, m, b).unwrap().estimate(&[20.0, 19.0, 20.0, 19.0, 20.0], None).unwrap();
    assert!(e.flags.not_identifiable && !e.flags.scale_collapsed);
}

#[test]
fn stuck_values_are_flagged() {
    // gyro and accelerometers: the one-level window
    for r in [
        gyro().estimate(&[7.0; 30], None).unwrap().flags,
        centripetal().estimate(&[0.0; 30], Some(5.0), None).unwrap().rate.flags,
        tangential().estimate(&[7.0; 30], None).unwrap().flags,
    ] {
        assert!(r.not_identifiable && r.scale_collapsed, "{r:?}");
    }
    // with sigma calibrated the flags stay and the calibrated sigma is used
    let cal = gyro().with_noise(NoiseScale::Calibrated(0.2)).unwrap();
    let e = cal.estimate(&[7.0; 30], None).unwrap();
    assert!(e.flags.not_identifiable && e.flags.scale_fixed && e.noise_scale == 0.2);
    // an encoder whose count does not move: rate 0, flagged
    let e = encoder().estimate(&[0.0, 1.0, 2.0, 3.0], &[5, 5, 5, 5], None).unwrap();
    assert_eq!(e.rate.value, 0.0);
    assert!(e.rate.flags.not_identifiable && e.rate.variance > 0.0);
}

#[test]
fn integrator_refuses_bad_durations_and_starts() {
    let block = tangential().estimate(&[0.1, 0.2], None).unwrap();
    let mut integ = RateIntegrator::new(1.0, 0.0).unwrap();
    for (dt, reason) in
        [(0.0, Reason::NotPositive), (-1.0, Reason::NotPositive), (f64::NAN, Reason::NotFinite)]
    {
        assert_eq!(integ.advance(&block, dt).unwrap_err(), invalid("duration", reason));
    }
    assert_eq!(RateIntegrator::new(f64::NAN, 0.0).unwrap_err(), invalid("rate", Reason::NotFinite));
    assert_eq!(RateIntegrator::new(0.0, -1.0).unwrap_err(), invalid("variance", Reason::Negative));
}

/// Counts exactly on a line, whatever the length, slope, sample interval, first count, noise
/// mode and law: the rate is the line's slope (exactly 0 for a count that does not move, not 0
/// to the rounding of the solver's sums; an asymmetric two-component mixture, so that no
/// symmetry of the law gives the zero); a stuck count where a calibrated scale is held (whole
/// counts under the count law, or a window below the small-window size) is flagged as not
/// identifiable with its scale collapsed.
#[test]
fn counts_on_a_line_give_the_lines_slope() {
    let mix = GaussMixture::<f64, 2>::new(&[0.4, 0.6], &[-1.0, 1.0], &[0.5, 0.7]).unwrap();
    let cpr = 100.0;
    let mut checked = 0;
    for noise in [NoiseScale::Calibrated(1.0), NoiseScale::Known(0.3), NoiseScale::Estimated] {
        for counting in [false, true] {
            let enc = Encoder::new(mix, cpr).unwrap().with_counting(counting);
            let enc = enc.with_noise(noise).unwrap();
            for n in [2usize, 3, 4, 5, 7, 10, 16, 31, 32, 33, 64, 128] {
                for k in [0i64, 1, -1, 3, 1000, -12_345] {
                    for dt in [1e-4, 1e-3, 1.0, 1e3] {
                        for c0 in [0i64, 5, -700_000_000_000, 1 << 40] {
                            let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
                            let c: Vec<i64> = (0..n as i64).map(|i| c0 + k * i).collect();
                            let e = match enc.estimate(&t, &c, None) {
                                Ok(e) => e,
                                Err(Error::TooFewSamples { .. }) => continue,
                                Err(e) => panic!("n={n} k={k} dt={dt} c0={c0}: {e:?}"),
                            };
                            let want = k as f64 / (dt * cpr);
                            let ctx = format!(
                                "{noise:?} counting={counting} n={n} k={k} dt={dt} c0={c0}"
                            );
                            if k == 0 {
                                assert_eq!(e.rate.value, 0.0, "{ctx}");
                            } else {
                                let rel = (e.rate.value - want).abs() / want.abs();
                                assert!(rel <= 1e-13, "{ctx}: {} vs {want}", e.rate.value);
                            }
                            assert!(e.rate.variance > 0.0, "{ctx}");
                            // (a count that moves lies on its line only to the rounding of
                            // the times, so only a stuck count is exactly on one)
                            let held = k == 0
                                && matches!(noise, NoiseScale::Calibrated(_))
                                && (counting || n < 32);
                            let f = e.rate.flags;
                            if held && !counting {
                                assert!(f.not_identifiable && f.scale_collapsed, "{ctx}: {f:?}");
                            }
                            // under the count law a stuck count is a plateau, whatever the
                            // scale's treatment: the band of lines in its cell (no solve)
                            if counting && k == 0 {
                                assert!(f.not_identifiable && !f.scale_collapsed, "{ctx}: {f:?}");
                                assert_eq!(e.rate.variance_source, VarianceSource::ClosedForm);
                            }
                            checked += 1;
                        }
                    }
                }
            }
        }
    }
    // 3 modes x 2 laws x 12 lengths x 6 slopes x 4 intervals x 4 first counts, less the
    // two-sample windows of a calibrated or estimated scale (too few samples: only a known
    // scale fits a line through two)
    assert_eq!(checked, 6912 - 2 * 2 * 6 * 4 * 4, "{checked}");
}
