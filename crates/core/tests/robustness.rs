//! Arbitrary windows (NaN, infinities, constants, lengths 0, 1, 2, extreme scales) and
//! arbitrary parameters: every call returns `Ok` or a typed `Err`, never panics, and an `Ok`
//! estimate has a finite value and a finite, positive variance.

use proptest::prelude::*;
use ratefuse_core::{
    Candidate, Centripetal, Consistency, Encoder, EncoderSample, Estimate, GaussMixture, Gyro,
    NoiseScale, RateIntegrator, Real, Systematic, Tangential, UniformGaussLocation, Window, fuse,
    fuse_checked,
};

fn special_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0..10.0_f64,
        1 => any::<f64>(),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(f64::MAX),
        1 => Just(-f64::MAX),
        1 => Just(f64::MIN_POSITIVE),
        1 => Just(1e-300),
        1 => Just(1e300),
        1 => -1e-6..1e-6_f64,
        1 => 1e6..1e7_f64,
    ]
}

fn window_f64() -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        4 => prop::collection::vec(special_f64(), 0..24),
        1 => (special_f64(), 0..24_usize).prop_map(|(v, n)| vec![v; n]),
        1 => (special_f64(), special_f64(), 0..24_usize)
            .prop_map(|(a, b, n)| (0..n).map(|i| if i % 3 == 0 { a } else { b }).collect()),
        1 => (special_f64(), 1e-12..1e12_f64, prop::collection::vec(-1.0..1.0_f64, 0..40))
            .prop_map(|(c, s, u)| u.into_iter().map(|x| c + s * x).collect()),
    ]
}

fn noise() -> impl Strategy<Value = NoiseScale<f64>> {
    prop_oneof![
        Just(NoiseScale::Estimated),
        special_f64().prop_map(NoiseScale::Calibrated),
        special_f64().prop_map(NoiseScale::Known),
    ]
}

fn ok_estimate<T: Real>(e: &Estimate<T>) -> Result<(), TestCaseError> {
    prop_assert!(e.value.finite(), "value {:?}", e.value);
    prop_assert!(e.variance.finite() && e.variance > T::zero(), "variance {:?}", e.variance);
    Ok(())
}

proptest! {
    // 512 cases by default; PROPTEST_CASES=N for a longer hunt
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(512),
        ..ProptestConfig::default()
    })]

    #[test]
    fn gyro_never_panics(
        y in window_f64(), d in special_f64(), m in special_f64(), b in special_f64(),
        noise in noise(), warm in proptest::option::of((special_f64(), special_f64())),
    ) {
        let Ok(g) = Gyro::new(d, m, b) else { return Ok(()) };
        let Ok(g) = g.with_noise(noise) else { return Ok(()) };
        let warm = warm.map(|(v, s)| Estimate { value: v, noise_scale: s, ..dummy() });
        if let Ok(e) = g.estimate(&y, warm.as_ref()) {
            ok_estimate(&e)?;
        }
    }

    #[test]
    fn gyro_f32_never_panics(y in window_f64(), d in special_f64(), noise in noise()) {
        let y32: Vec<f32> = y.iter().map(|&v| v as f32).collect();
        let noise = match noise {
            NoiseScale::Estimated => NoiseScale::Estimated,
            NoiseScale::Calibrated(s) => NoiseScale::Calibrated(s as f32),
            NoiseScale::Known(s) => NoiseScale::Known(s as f32),
        };
        let Ok(g) = Gyro::new(d as f32, 1.0, 0.0) else { return Ok(()) };
        let Ok(g) = g.with_noise(noise) else { return Ok(()) };
        if let Ok(e) = g.estimate(&y32, None) {
            ok_estimate(&e)?;
        }
    }

    #[test]
    fn location_never_panics(y in window_f64(), d in special_f64(), noise in noise()) {
        let Ok(l) = UniformGaussLocation::new(d) else { return Ok(()) };
        let Ok(l) = l.with_noise(noise) else { return Ok(()) };
        if let Ok(e) = l.fit(&y, None) {
            ok_estimate(&e)?;
        }
    }

    #[test]
    fn accelerometers_never_panic(
        y in window_f64(), d in special_f64(), r in special_f64(), pilot in proptest::option::of(special_f64()),
    ) {
        if let Ok(c) = Centripetal::new(d, 1.0, 0.0, r)
            && let Ok(e) = c.estimate(&y, pilot, None)
        {
            ok_estimate(&e.rate)?;
            ok_estimate(&e.acceleration)?;
            let again = c.estimate(&y, pilot, Some(&e));
            prop_assert!(again.is_ok());
        }
        if let Ok(t) = Tangential::new(d, 2.0, 0.1, r)
            && let Ok(e) = t.estimate(&y, None)
        {
            ok_estimate(&e)?;
            let mut integ = RateIntegrator::new(0.0, 0.0).unwrap();
            let _ = integ.advance(&e, 0.01);
            prop_assert!(integ.rate().is_finite() && integ.variance().is_finite());
        }
    }

    #[test]
    fn encoder_never_panics(
        times in prop::collection::vec(special_f64(), 0..20),
        counts in prop::collection::vec(prop_oneof![any::<i64>(), -1000..1000_i64, Just(i64::MAX), Just(i64::MIN)], 0..20),
        period in special_f64(),
        noise in noise(),
        sorted in any::<bool>(),
    ) {
        let mix = GaussMixture::<f64, 3>::new(&[0.25, 0.45, 0.30], &[-10.0, 0.0, 14.0], &[4.0, 3.5, 5.0]).unwrap();
        let Ok(enc) = Encoder::new(mix, 1e4) else { return Ok(()) };
        let Ok(enc) = enc.with_noise(noise) else { return Ok(()) };
        let mut times = times;
        if sorted {
            times.sort_by(f64::total_cmp);
        }
        if let Ok(e) = enc.estimate(&times, &counts, None) {
            ok_estimate(&e.rate)?;
            let _ = enc.estimate(&times, &counts, Some(&e));
        }
        let ticks: Vec<i64> = times.iter().map(|&t| t as i64).collect();
        if let Ok(e) = enc.estimate_ticks(&ticks, period, &counts, None) {
            ok_estimate(&e.rate)?;
        }
        let samples: Vec<EncoderSample<f64>> =
            times.iter().zip(&counts).map(|(&time, &count)| EncoderSample { time, count }).collect();
        if let Ok(e) = enc.estimate_samples(&samples, None) {
            ok_estimate(&e.rate)?;
        }
    }

    #[test]
    fn encoder_linear_counts_with_extreme_offsets(
        start in any::<i64>(), slope in -1_000_000..1_000_000_i64, n in 0..30_usize, tick0 in any::<i64>(),
    ) {
        let mix = GaussMixture::<f32, 1>::gaussian(1.0).unwrap();
        let enc = Encoder::new(mix, 100.0).unwrap();
        let ticks: Vec<i64> = (0..n as i64).map(|i| tick0.wrapping_add(i * 7)).collect();
        let counts: Vec<i64> = (0..n as i64).map(|i| start.wrapping_add(slope.wrapping_mul(i))).collect();
        if let Ok(e) = enc.estimate_ticks(&ticks, 1e-3, &counts, None) {
            ok_estimate(&e.rate)?;
        }
    }

    /// Candidates built with their public fields (no validation: NaN, infinities, zero and
    /// negative variances and budgets, subnormals, `MAX`): an `Ok` fusion has a finite rate, a
    /// finite positive variance, a finite `chi2` and weights in `[0, 1]`.
    #[test]
    fn fusion_never_returns_non_finite_values(
        cands in prop::collection::vec(proptest::option::of((
            special_f64(), special_f64(), special_f64(), special_f64(), special_f64(),
        )), 3),
        tiny in proptest::option::of(prop_oneof![Just(5e-324), Just(1e-310), Just(1e-300)]),
    ) {
        let mut cs: [Option<Candidate<f64>>; 3] = [None; 3];
        for (slot, c) in cs.iter_mut().zip(&cands) {
            *slot = c.map(|(rate, variance, bias, scale, inv_rate)| Candidate {
                rate,
                variance: tiny.unwrap_or(variance),
                systematic: Systematic { bias, scale, inv_rate },
            });
        }
        if let Ok(f) = fuse(&cs) {
            prop_assert!(f.rate.is_finite() && f.chi2.is_finite(), "{f:?}");
            prop_assert!(f.variance.is_finite() && f.variance > 0.0, "{f:?}");
            prop_assert!(f.used >= 1 && f.weights.iter().all(|w| (0.0..=1.0).contains(w)));
        }
        if let Ok(c) = fuse_checked(&cs, &Consistency::new()) {
            prop_assert!(c.rate.is_finite(), "{c:?}");
            prop_assert!(c.variance.is_finite() && c.variance > 0.0, "{c:?}");
            prop_assert!(c.weights.iter().chain(&c.failed).all(|w| w.is_finite()), "{c:?}");
            prop_assert!(c.consistent.is_finite(), "{c:?}");
        }
    }

    #[test]
    fn window_matches_a_deque(ops in prop::collection::vec((0..4_u8, any::<i16>()), 0..200)) {
        let mut w = Window::<i16, 7>::new();
        let mut model = std::collections::VecDeque::new();
        for (op, v) in ops {
            match op {
                0 => {
                    let r = w.push(v);
                    if model.len() < 7 {
                        prop_assert_eq!(r, Ok(()));
                        model.push_back(v);
                    } else {
                        prop_assert_eq!(r, Err(v));
                    }
                }
                1 => {
                    let evicted = w.push_sliding(v);
                    let expect = if model.len() == 7 { model.pop_front() } else { None };
                    model.push_back(v);
                    prop_assert_eq!(evicted, expect);
                }
                2 => prop_assert_eq!(w.pop_oldest(), model.pop_front()),
                _ => {
                    let k = (v.unsigned_abs() % 4) as usize;
                    w.discard_oldest(k);
                    for _ in 0..k.min(model.len()) {
                        model.pop_front();
                    }
                }
            }
            prop_assert_eq!(w.len(), model.len());
            let got: Vec<i16> = w.iter().copied().collect();
            let want: Vec<i16> = model.iter().copied().collect();
            prop_assert_eq!(&got, &want);
            prop_assert_eq!(w.newest().copied(), model.back().copied());
        }
        let want: Vec<i16> = model.iter().copied().collect();
        prop_assert_eq!(w.make_contiguous(), &want[..]);
    }
}

fn dummy() -> Estimate<f64> {
    Gyro::new(0.5, 1.0, 0.0).unwrap().estimate(&[0.1, 0.2, -0.3, 0.0], None).unwrap()
}

#[test]
fn zero_capacity_window_is_safe() {
    let mut w = Window::<f64, 0>::new();
    assert_eq!(w.push(1.0), Err(1.0));
    assert_eq!(w.push_sliding(2.0), Some(2.0));
    assert_eq!(w.pop_oldest(), None);
    assert!(w.make_contiguous().is_empty());
}
