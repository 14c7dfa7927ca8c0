//! The encoder's sliding-window solve (`Encoder::slide_ticks`): the same answers as a cold
//! solve of every window, in at most 2 likelihood passes a window on average (issue #8), and a
//! clear error, with nothing lost, for windows that do not continue the previous one.
//!
//! The record is one long run of the encoder model (a 3-component mixture, 1e6 counts/rad,
//! ticks of 1 µs every 100 ticks, counts near 2^31); each window of `n` is the previous one
//! advanced by `hop` samples. The passes counted are full likelihood passes over the window
//! (`report.evaluations`); the update itself costs `2 hop` sample terms, reported apart.

use crate::estimation;

use estimation::{EncoderWindow, encoder, encoder_mixture, mean, rng};
use ratefuse_core::{Encoder, EncoderSlide, Error, FitOptions, Method, NoiseScale};

const K: f64 = 1.0e6;
const PERIOD: f64 = 1e-6;

fn record(n: usize, seed: u64) -> EncoderWindow {
    let mix = encoder_mixture();
    encoder(&mut rng(seed), &mix, n, 0, 100, 0, PERIOD, (1 << 31) - 1000, 1.3 * K, 1.0)
}

struct Slid {
    /// Mean full passes a window (the first, cold, window excluded).
    passes: f64,
    /// Fraction of windows solved from the update (the rest renewed the frame or fell back).
    updated: f64,
    /// Largest |rate - cold rate| / SE and |angle - cold angle| / its SE.
    rate_err: f64,
    angle_err: f64,
    /// Largest relative difference of the rate's variance and of lambda from the cold solve's.
    var_err: f64,
    lambda_err: f64,
    /// The same for the warm-started solve of `estimate_ticks` (the existing warm start).
    warm_var_err: f64,
}

fn slide(enc: &Encoder<f64, 3>, n: usize, hop: usize, windows: usize, seed: u64) -> Slid {
    let w = record(n + hop * windows, seed);
    let mut state = enc.slide_ticks(&w.ticks[..n], PERIOD, &w.counts[..n], None).unwrap();
    let (mut passes, mut updated) = (vec![], 0);
    let (mut rate_err, mut angle_err, mut var_err, mut lambda_err) =
        (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let mut warm_var_err = 0.0_f64;
    for i in 1..=windows {
        let s = i * hop;
        let (t, c) = (&w.ticks[s..s + n], &w.counts[s..s + n]);
        let left = (&w.ticks[s - hop..s], &w.counts[s - hop..s]);
        let next = enc.slide_ticks(t, PERIOD, c, Some((&state, left.0, left.1))).unwrap();
        let cold = enc.estimate_ticks(t, PERIOD, c, None).unwrap();
        let (e, r) = (&next.estimate, &cold.rate);
        rate_err = rate_err.max((e.rate.value - r.value).abs() / r.std_error());
        angle_err = angle_err.max((e.angle - cold.angle).abs() / cold.angle_variance.sqrt());
        var_err = var_err.max((e.rate.variance / r.variance - 1.0).abs());
        // the same window warm-started the usual way (a pass at the start)
        let warm = enc.estimate_ticks(t, PERIOD, c, Some(&state.estimate)).unwrap();
        warm_var_err = warm_var_err.max((warm.rate.variance / r.variance - 1.0).abs());
        lambda_err = lambda_err.max((e.rate.noise_scale / r.noise_scale - 1.0).abs());
        assert_eq!(e.time, cold.time, "the angle is reported at the window's own mean time");
        assert_eq!(e.first_count, cold.first_count);
        assert_eq!(e.ls_rate, cold.ls_rate);
        assert!(e.rate.flags.warm_start);
        // a solve from the update reports only the passes made after it (often 1)
        if next.from_update() {
            updated += 1;
        }
        passes.push(e.rate.report.evaluations as f64);
        state = next;
    }
    Slid {
        passes: mean(&passes),
        updated: f64::from(updated) / windows as f64,
        rate_err,
        angle_err,
        var_err,
        lambda_err,
        warm_var_err,
    }
}

/// Tolerances: the solvers stop within 1e-3 standard errors of the optimum (squared Newton
/// decrement 1e-6) and then take one more step, so two solves of the same window from
/// different starts agree to well under 1e-3 SE in the rate and the angle (measured: 2e-5),
/// and lambda to 1e-3 relative (measured: 2e-7). The variance is the inverse of the observed
/// information at the last point evaluated, and in a few hard windows (a cold solve of 9
/// passes) the mixture likelihood's curvature changes by a few per cent within 1e-3 SE of the
/// optimum: the usual warm start differs from the cold solve as much (both printed), so the
/// variance is held to 5 % relative, the same bound for both.
#[test]
fn sliding_solves_match_cold_solves_in_at_most_two_passes() {
    let enc = Encoder::new(encoder_mixture(), K).unwrap();
    // (n, hop, windows, seed): one-sample hops, and 5 % of the window
    for (n, hop, windows, seed) in [(100, 1, 600, 71), (1000, 1, 300, 72), (100, 5, 300, 73)] {
        let s = slide(&enc, n, hop, windows, seed);
        eprintln!(
            "N = {n}, hop {hop}: {:.3} passes a window, {:.0} % from the update; \
             max |d rate| {:.1e} SE, |d angle| {:.1e} SE, var {:.1e} (usual warm start {:.1e}), \
             lambda {:.1e}",
            s.passes,
            100.0 * s.updated,
            s.rate_err,
            s.angle_err,
            s.var_err,
            s.warm_var_err,
            s.lambda_err
        );
        assert!(s.rate_err <= 1e-3 && s.angle_err <= 1e-3, "N = {n}, hop {hop}");
        assert!(s.lambda_err <= 1e-3, "N = {n}, hop {hop}");
        assert!(s.var_err <= 0.05 && s.warm_var_err <= 0.05, "N = {n}, hop {hop}");
        // the frame is renewed once the window has moved by more than half its length: one
        // window in n / (2 hop) + 1 is a solve of its own, the rest come from the update
        assert!(s.updated >= 0.85, "N = {n}, hop {hop}: {:.2} updated", s.updated);
        if hop == 1 {
            assert!(s.updated >= 0.9, "N = {n}: {:.2} updated", s.updated);
            assert!(s.passes <= 2.0, "N = {n}: {:.3} passes", s.passes);
        }
    }
}

#[test]
fn f32_slides_match_f32_cold_solves() {
    let mix = encoder_mixture();
    let w = estimation::encoder(
        &mut rng(80),
        &mix,
        300,
        5_000,
        100,
        3,
        PERIOD,
        (1 << 31) - 1000,
        1.3 * K,
        1.0,
    );
    let enc = Encoder::new(estimation::encoder_mixture_f32(), K as f32).unwrap();
    let n = 200;
    let mut state = enc.slide_ticks(&w.ticks[..n], PERIOD as f32, &w.counts[..n], None).unwrap();
    for s in 1..=100 {
        let (t, c) = (&w.ticks[s..s + n], &w.counts[s..s + n]);
        let left = (&w.ticks[s - 1..s], &w.counts[s - 1..s]);
        let next = enc.slide_ticks(t, PERIOD as f32, c, Some((&state, left.0, left.1))).unwrap();
        let cold = enc.estimate_ticks(t, PERIOD as f32, c, None).unwrap();
        // f32: the sums of 200 terms carry about 1e-5 relative rounding, and the two solves
        // sum in different frames; 1e-2 SE is still far below any statistical difference
        let d = (next.estimate.rate.value - cold.rate.value).abs() / cold.rate.std_error();
        assert!(d <= 1e-2, "window {s}: {d:.2e} SE");
        state = next;
    }
}

#[test]
fn a_window_that_does_not_continue_the_previous_one_is_refused() {
    let enc = Encoder::new(encoder_mixture(), K).unwrap();
    let w = record(120, 90);
    let n = 100;
    let state = enc.slide_ticks(&w.ticks[..n], PERIOD, &w.counts[..n], None).unwrap();
    let (t, c) = (&w.ticks[2..n + 2], &w.counts[2..n + 2]);
    let left = Error::invalid("left", ratefuse_core::Reason::OutOfRange);
    let try_slide = |lt: &[i64], lc: &[i64]| enc.slide_ticks(t, PERIOD, c, Some((&state, lt, lc)));
    // the right departures work
    assert!(try_slide(&w.ticks[..2], &w.counts[..2]).is_ok());
    // one departure too few or too many, a wrong count, a wrong tick
    assert_eq!(try_slide(&w.ticks[..1], &w.counts[..1]), Err(left));
    assert_eq!(try_slide(&w.ticks[..3], &w.counts[..3]), Err(left));
    let mut lc = w.counts[..2].to_vec();
    lc[1] += 1;
    assert_eq!(try_slide(&w.ticks[..2], &lc), Err(left));
    let mut lt = w.ticks[..2].to_vec();
    lt[1] -= 1;
    assert_eq!(try_slide(&lt, &w.counts[..2]), Err(left));
    // a changed count inside the shared part
    let mut c2 = c.to_vec();
    c2[40] += 1;
    let r = enc.slide_ticks(t, PERIOD, &c2, Some((&state, &w.ticks[..2], &w.counts[..2])));
    assert_eq!(r, Err(left));
    // mismatched departures, and the window's own checks first
    assert_eq!(
        try_slide(&w.ticks[..2], &w.counts[..1]),
        Err(Error::LengthMismatch { expected: 2, got: 1 })
    );
    let r = enc.slide_ticks(t, -1.0, c, Some((&state, &w.ticks[..2], &w.counts[..2])));
    assert!(matches!(r, Err(Error::InvalidParameter { name: "tick_period", .. })));
    // nothing lost: the state still slides once the right departures are given
    let next = try_slide(&w.ticks[..2], &w.counts[..2]).unwrap();
    let cold = enc.estimate_ticks(t, PERIOD, c, None).unwrap();
    assert!((next.estimate.rate.value - cold.rate.value).abs() <= 1e-3 * cold.rate.std_error());
}

#[test]
fn slides_without_an_update_are_solves_of_their_own() {
    let w = record(140, 91);
    let n = 100;
    // a known lambda (a 2-parameter fit) and BFGS never update; disjoint windows cannot
    let known =
        Encoder::new(encoder_mixture(), K).unwrap().with_noise(NoiseScale::Known(1.0)).unwrap();
    let bfgs = Encoder::new(encoder_mixture(), K)
        .unwrap()
        .with_options(FitOptions::new().with_method(Method::Bfgs));
    for enc in [known, bfgs] {
        let state: EncoderSlide<f64> =
            enc.slide_ticks(&w.ticks[..n], PERIOD, &w.counts[..n], None).unwrap();
        let (t, c) = (&w.ticks[1..=n], &w.counts[1..=n]);
        let next = enc.slide_ticks(t, PERIOD, c, Some((&state, &w.ticks[..1], &w.counts[..1])));
        let warm = enc.estimate_ticks(t, PERIOD, c, Some(&state.estimate)).unwrap();
        let next = next.unwrap();
        assert!(!next.from_update());
        assert_eq!(next.estimate, warm);
    }
    let enc = Encoder::new(encoder_mixture(), K).unwrap();
    // (windows at the small-window size, 32, or above: below it lambda is held, as known)
    let state = enc.slide_ticks(&w.ticks[..40], PERIOD, &w.counts[..40], None).unwrap();
    assert!(state.updatable());
    let (t, c) = (&w.ticks[40..80], &w.counts[40..80]);
    let next = enc.slide_ticks(t, PERIOD, c, Some((&state, &w.ticks[..40], &w.counts[..40])));
    let next = next.unwrap();
    assert!(!state.from_update() && !next.from_update());
    assert_eq!(next.estimate, enc.estimate_ticks(t, PERIOD, c, Some(&state.estimate)).unwrap());
}

/// The scale held (calibrated, under the count law: the stream's encoder): the fixed-scale fit
/// slides as the joint fit does, in fewer passes than the cold fit from a warm start (measured
/// 1.2-1.7 a window against 2.1-2.7) and with the cold fit's answers. Sub-count noise (0.16 and 0.3 counts) and multi-count
/// noise (the 3-component mixture, 3.5-5 counts), 3 to 3 000 counts a window of 128, one-sample
/// hops, 200 windows a case. Tolerances as above: two Newton solves of the same window agree to
/// well under 1e-3 standard errors; the variance, the observed information at the last point
/// evaluated, to 5 %.
#[test]
fn held_scale_slides_match_cold_fixed_scale_solves() {
    fn run<const R: usize>(mix: ratefuse_core::GaussMixture<f64, R>, span: f64, seed: u64) {
        let (n, windows) = (128, 200);
        let enc = Encoder::new(mix, K)
            .unwrap()
            .with_noise(NoiseScale::Calibrated(1.0))
            .unwrap()
            .with_counting(true);
        // counts per window `span`: a rate of span / (n 100 PERIOD) counts a second
        let omega_c = span / (n as f64 * 100.0 * PERIOD);
        let mut r = rng(seed);
        let mut ticks = Vec::new();
        let mut counts = Vec::new();
        for i in 0..(n + windows) as i64 {
            let t = i as f64 * 100.0 * PERIOD;
            let e = estimation::mixture_draw(&mut r, &mix);
            ticks.push(i * 100);
            counts.push((1_i64 << 31) - 1000 + (omega_c * t + e).round() as i64);
        }
        let mut state = enc.slide_ticks(&ticks[..n], PERIOD, &counts[..n], None).unwrap();
        let (mut rate_err, mut var_err, mut updated, mut passes) = (0.0_f64, 0.0_f64, 0, 0);
        let mut warm_passes = 0;
        for s in 1..=windows {
            let (t, c) = (&ticks[s..s + n], &counts[s..s + n]);
            let left = (&ticks[s - 1..s], &counts[s - 1..s]);
            let next = enc.slide_ticks(t, PERIOD, c, Some((&state, left.0, left.1))).unwrap();
            let cold = enc.estimate_ticks(t, PERIOD, c, None).unwrap();
            let (e, k) = (&next.estimate.rate, &cold.rate);
            rate_err = rate_err.max((e.value - k.value).abs() / k.std_error());
            var_err = var_err.max((e.variance / k.variance - 1.0).abs());
            assert!(e.flags.scale_fixed && k.flags.scale_fixed, "span {span}: held");
            let strip = |f: ratefuse_core::Flags| ratefuse_core::Flags { warm_start: false, ..f };
            assert_eq!(strip(e.flags), strip(k.flags), "span {span}, window {s}");
            assert_eq!(e.noise_scale, k.noise_scale);
            updated += usize::from(next.from_update());
            passes += e.report.evaluations;
            // the cold fit from the usual warm start, as the stream made it before
            let warm = enc.estimate_ticks(t, PERIOD, c, Some(&state.estimate)).unwrap();
            warm_passes += warm.rate.report.evaluations;
            state = next;
        }
        let (upd, per) = (updated as f64 / windows as f64, passes as f64 / windows as f64);
        let warm_per = warm_passes as f64 / windows as f64;
        eprintln!(
            "R = {R}, {span} counts a window: {per:.2} passes a window ({warm_per:.2} warm \
             started), {:.0} % from the update; max |d rate| {rate_err:.1e} SE, variance \
             {var_err:.1e}",
            100.0 * upd
        );
        assert!(rate_err <= 1e-3, "span {span}: {rate_err} SE");
        assert!(var_err <= 0.05, "span {span}: variance {var_err}");
        // a fresh frame once the window has moved by half its length (one window in 65)
        assert!(upd >= 0.9, "span {span}: {upd:.2} from the update");
        // fewer passes than the warm-started cold fit (measured: 1.2-1.7 against 2.1-2.7)
        assert!(per + 0.4 <= warm_per, "span {span}: {per:.2} passes against {warm_per:.2}");
    }
    let sub = ratefuse_core::GaussMixture::<f64, 2>::new(&[0.7, 0.3], &[-0.02, 0.05], &[0.16, 0.3])
        .unwrap();
    for (span, seed) in [(3.0, 91), (30.0, 92), (300.0, 93), (3000.0, 94)] {
        run(sub, span, seed);
        run(encoder_mixture(), span, seed + 10);
    }
}
