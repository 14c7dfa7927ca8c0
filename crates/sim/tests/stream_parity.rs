//! The MCU's streaming fusion and the host's per-window pipeline run one fusion policy
//! (`ratefuse_core::policy`): over the same recording (rest, a ramp, a constant rate; both
//! scenarios) the stream in `f64`, built from the pipeline's own estimators and budgets
//! (`Pipeline::stream_config`), and the pipeline run on the stream's windows give the same
//! per-sensor rates and variances, weights, and fused rate and variance.
//!
//! The stream warm-starts every solve from the previous tick (the encoder slides its
//! derivatives); the pipeline solves each window cold. Both converge to the same optimum, so
//! both are run to a squared Newton decrement of 1e-22 instead of the default 1e-6: what is
//! left is the solvers' convergence, not a difference of policy. Asserted: rates within 1e-6
//! standard errors, weights and variances (relative) within 1e-8, variances within 1e-9 in
//! all but 1 % of the comparisons. Measured (`cargo test --release -p ratefuse-sim --test
//! stream_parity -- --nocapture`; 3 seeds x 2 scenarios, 2 481 windows): rates within 6.3e-9
//! standard errors, variances within 6.8e-9 relative, 16 of about 9 900 comparisons above
//! 1e-9, all in the random-only scenario's degenerate windows, where one of the two solves
//! stops at its frame's precision floor before 1e-22 and takes the information at its last
//! iterate (an encoder at rest, every count equal, whose joint fit collapses to the
//! fixed-scale one: the cold solve stopped at a decrement of 9e-16; the end of the ramp inside
//! a window, a line that does not fit, mixture scale 438: the sliding solve at 2e-16).
//!
//! A window where the stream's encoder solve sits at another local optimum of the likelihood
//! than the cold solve is counted, not compared, and asserted rare (at most 5 a run). With the
//! scale held, the stream no longer slides a joint solve on from an inconsistent window (it
//! had kept fitting the scale where the cold solve holds it: 30 windows after the ramp of
//! seed 1 000 003 once the steady-window gate changed which windows were refitted); measured
//! now, none in the 6 runs.
//!
//! Windows that the host screens for gross outliers are not compared: the stream has no
//! screening stage (the MCU takes its samples as they come), and at the start of the ramp the
//! host's screen takes the last two gyro samples of a window, already 40 and 80 output steps
//! above the rest, for outliers (9-10 windows a run; asserted at most 10).

use ratefuse_core::estimate::FitOptions;
use ratefuse_core::{Options, StreamingFusion};
use ratefuse_sim::experiment::study_calibration;
use ratefuse_sim::pipeline::{Pipeline, RateVar};
use ratefuse_sim::{Motion, Recording, Scenario, Simulator, StandProfile};

/// Samples per window, as on the firmware.
const N: usize = 128;
/// Control rate, Hz.
const CONTROL_HZ: f64 = 1000.0;
/// Encoder capture timer period, s.
const TIMER: f64 = 1e-8;

fn tick_of(t: f64) -> usize {
    (t * CONTROL_HZ + 1e-6).floor() as usize
}

/// The last `N` samples of a stream that arrived by tick `k` (their indices).
fn last_n(times: &[f64], k: usize) -> std::ops::Range<usize> {
    let end = times.iter().position(|&t| tick_of(t) > k).unwrap_or(times.len());
    end.saturating_sub(N)..end
}

struct Worst {
    screened: usize,
    /// Windows whose encoder solves found different local optima: (tick, stream's
    /// log-likelihood minus the cold solve's).
    other_optimum: Vec<(usize, f64)>,
    /// Comparisons whose variances differ by more than 1e-9 relative.
    over_1e9: usize,
    rate_se: f64,
    var_rel: f64,
    weight: f64,
    compared: usize,
}

fn compare(
    what: &str,
    k: usize,
    s: Option<(f64, f64)>,
    h: Option<RateVar>,
    var_tol: f64,
    w: &mut Worst,
) {
    match (s, h) {
        (Some((rate, var)), Some(h)) => {
            let z = (rate - h.rate).abs() / h.variance.sqrt();
            let r = (var / h.variance - 1.0).abs();
            assert!(z <= 1e-6, "tick {k}: {what}: stream {rate} vs pipeline {} ({z} se)", h.rate);
            assert!(r <= var_tol, "tick {k}: {what}: variance {var} vs {} ({r} rel)", h.variance);
            w.over_1e9 += usize::from(r > 1e-9);
            w.rate_se = w.rate_se.max(z);
            w.var_rel = w.var_rel.max(r);
        }
        (None, None) => {}
        (s, h) => panic!("tick {k}: {what}: stream {s:?}, pipeline {h:?}"),
    }
}

fn run(scenario: Scenario, seed: u64) -> Worst {
    let profile = StandProfile::default();
    let cal = study_calibration(&profile, scenario, seed).unwrap();
    let opts = FitOptions::new().with_solver(Options::new().with_tol_decrement(1e-22).unwrap());
    let pipe = Pipeline::with_options(&cal, opts).unwrap();
    let (rest, ramp, hold, rate) = (0.4, 0.2, 0.5, 0.5);
    let motion = Motion::Sequence {
        segments: vec![
            Motion::Rest { duration: rest },
            Motion::Ramp { from: 0.0, to: rate, duration: ramp },
            Motion::Constant { rate, duration: hold },
        ],
    };
    let duration = rest + ramp + hold;
    let sim = Simulator::new(&profile, &motion, scenario, seed).unwrap();
    let rec = sim.record(duration).unwrap();
    let tan_period = 1.0 / profile.tangential.sample_rate_hz;
    let cfg = pipe.stream_config(TIMER, tan_period);
    let mut stream = Box::new(StreamingFusion::<f64, N, 5>::new(cfg));

    let (gt, gy) = (rec.gyro.times(), rec.gyro.values());
    let (et, ec) = (rec.encoder.times(), rec.encoder.values());
    let ticks: Vec<i64> = et.iter().map(|&t| (t / TIMER).round() as i64).collect();
    let (ct, cy) = (rec.centripetal.times(), rec.centripetal.values());
    let (mut gi, mut ei, mut ci) = (0, 0, 0);
    let mut worst = Worst {
        other_optimum: Vec::new(),
        screened: 0,
        over_1e9: 0,
        rate_se: 0.0,
        var_rel: 0.0,
        weight: 0.0,
        compared: 0,
    };
    let mut phases = [0_usize; 3];
    for k in 0..(duration * CONTROL_HZ).round() as usize {
        while gi < gt.len() && tick_of(gt[gi]) == k {
            stream.push_gyro(gy[gi]).unwrap();
            gi += 1;
        }
        while ei < et.len() && tick_of(et[ei]) == k {
            stream.push_encoder(ticks[ei], ec[ei]).unwrap();
            ei += 1;
        }
        while ci < ct.len() && tick_of(ct[ci]) == k {
            stream.push_centripetal(cy[ci]).unwrap();
            ci += 1;
        }
        let Ok(e) = stream.update() else { continue };
        // windows where both have one: every sensor solved on this tick's window
        if !(e.solved.gyro && e.solved.encoder && e.solved.centripetal) {
            continue;
        }
        let mut w = Recording::new("window", rec.counts_per_revolution, rec.radius);
        for i in last_n(gt, k) {
            w.gyro.push(gt[i], gy[i]);
        }
        for i in last_n(et, k) {
            w.encoder.push(ticks[i] as f64 * TIMER, ec[i]);
        }
        for i in last_n(ct, k) {
            w.centripetal.push(ct[i], cy[i]);
        }
        let host = pipe.run(&w, N as f64 / CONTROL_HZ);
        if host.screen.any() {
            // the host screens each window for gross outliers before the policy; the stream
            // does not (see the module doc): such windows are not the policy's to compare
            worst.screened += 1;
            continue;
        }
        let vt = 1e-8;
        compare("gyro", k, e.gyro.map(|g| (g.value, g.variance)), host.gyro_ml, vt, &mut worst);
        let enc = e.encoder.map(|g| (g.rate.value, g.rate.variance));
        // the cold solve of the same window by the pipeline's own encoder estimator: when the
        // stream's warm, sliding solve sits at another local optimum of the mixture likelihood
        // (a window the line does not fit: the ramp's onset), the two differ by their
        // starting points, not by the policy; such windows are counted, not compared
        let cold = cfg.encoder.estimate(w.encoder.times(), w.encoder.values(), None).ok();
        if let (Some(s), Some(c)) = (e.encoder, cold) {
            let d = s.rate.log_likelihood - c.rate.log_likelihood;
            if d.abs() > 1e-6 {
                worst.other_optimum.push((k, d));
                continue;
            }
        }
        compare("encoder", k, enc, host.encoder_ml, vt, &mut worst);
        let cen = e.centripetal.map(|g| (g.rate.value, g.rate.variance));
        compare("centripetal", k, cen, host.centripetal_ml, vt, &mut worst);
        compare("fused", k, Some((e.rate, e.variance)), host.ml_fusion, vt, &mut worst);
        for ((s, h), name) in e
            .weights
            .into_array()
            .into_iter()
            .zip(host.ml_weights.into_array())
            .zip(["gyro", "encoder", "centripetal", "tangential"])
        {
            let d = (s - h).abs();
            assert!(d <= 1e-8, "tick {k}: weight of the {name}: stream {s} vs pipeline {h}");
            worst.weight = worst.weight.max(d);
        }
        let t = k as f64 / CONTROL_HZ;
        let span = 2.0 * N as f64 / CONTROL_HZ;
        phases[if t < rest {
            0
        } else if t < rest + ramp + span {
            1
        } else {
            2
        }] += 1;
        worst.compared += 1;
    }
    // every regime was compared: at rest, in the ramp and at the constant rate; windows the
    // host screened are the ramp's first few (a kink in the last samples of a window)
    assert!(phases.iter().all(|&p| p >= 20), "{scenario:?}: windows per regime {phases:?}");
    assert!(worst.screened <= 10, "{scenario:?}: {} windows screened", worst.screened);
    worst
}

fn check(scenario: Scenario) {
    for seed in [20240607, 7, 1_000_003] {
        let w = run(scenario, seed);
        eprintln!(
            "{scenario:?} seed {seed}: {} windows compared ({} screened by the host), worst rate \
             {:.1e} se, variance {:.1e} rel ({} above 1e-9), weight {:.1e}",
            w.compared, w.screened, w.rate_se, w.var_rel, w.over_1e9, w.weight
        );
        eprintln!(
            "  encoder at another optimum than the cold solve (tick, d ln L): {:?}",
            w.other_optimum
        );
        assert!(w.other_optimum.len() <= 5, "{scenario:?} seed {seed}: {:?}", w.other_optimum);
        // 4 comparisons a window (gyro, encoder, centripetal, fused): above 1e-9 in at most
        // 1 % of them
        assert!(w.over_1e9 * 100 <= 4 * w.compared, "{scenario:?} seed {seed}: {}", w.over_1e9);
    }
}

#[test]
fn stream_and_pipeline_fuse_alike_random_only() {
    check(Scenario::RandomOnly);
}

#[test]
fn stream_and_pipeline_fuse_alike_with_systematic() {
    check(Scenario::WithSystematic);
}
