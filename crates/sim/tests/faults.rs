//! Fusion with one failed sensor (issue #9): with any one sensor failed, the checked fusion's
//! 95 % interval holds the true rate in at least 93 % of seeded windows.
//!
//! 300 windows of 1 s per (rate, fault) cell, at 0.1, 10 and 1000 deg/s, for the 19 faults of
//! `fault::standard_faults` (17 000 faulted windows). Tolerances: the aggregate over all faulted
//! windows must reach the 0.93 (its sampling error is about 0.2 %); each cell must reach
//! 0.90, four standard errors (`sqrt(0.95 * 0.05 / 300)` = 1.3 %) below the nominal 0.95, so
//! that a fault the check cannot handle fails the test while an honest cell passes. The plain
//! fusion (no check) fails the same test (it is measured beside, and asserted to fall below
//! 0.5 in the worst cell), so the check is what holds the coverage. The full table is the
//! example `fault_table` (docs/faults.md).

use ratefuse_sim::StandProfile;
use ratefuse_sim::fault::{fault_study, standard_faults};

#[test]
fn checked_fusion_survives_any_one_failed_sensor() {
    let profile = StandProfile::default();
    let faults = standard_faults(&profile);
    let rows = fault_study(&profile, &[0.1, 10.0, 1000.0], &faults, 1.0, 300, 20_261_212).unwrap();
    let (mut inside, mut total) = (0.0, 0.0);
    let mut worst_plain: f64 = 1.0;
    for r in &rows {
        let label = r
            .fault
            .map_or("none".to_string(), |f| format!("{} {}", f.sensor.name(), f.kind.name()));
        eprintln!(
            "{:>7} deg/s {label:<28} checked {:.3} plain {:.3}",
            r.rate_deg_s, r.coverage_checked, r.coverage_plain
        );
        assert!(r.coverage_checked >= 0.90, "{label} at {} deg/s: {r:?}", r.rate_deg_s);
        if r.fault.is_some() {
            inside += r.coverage_checked * r.windows as f64;
            total += r.windows as f64;
            worst_plain = worst_plain.min(r.coverage_plain);
        } else {
            // no fault: the check changes nothing
            assert!((r.coverage_checked - r.coverage_plain).abs() < 0.01, "{r:?}");
            assert!(r.conflict == 0.0 && r.wrongly_excluded == 0.0, "{r:?}");
        }
    }
    let agg = inside / total;
    eprintln!("aggregate coverage with one sensor failed: {agg:.4} over {total} windows");
    assert!(agg >= 0.93, "aggregate {agg}");
    assert!(worst_plain < 0.5, "the plain fusion should fail some fault: {worst_plain}");
}

/// Screening drops nothing from clean data: 200 windows at each of five rates and both
/// scenarios (the gate is 6d + 15 sigma + 10 MAD where the law has no mass beyond d + 8 sigma,
/// and a run of equal readings is dropped only below a 1e-9 probability).
#[test]
fn screening_leaves_clean_windows_alone() {
    use ratefuse_sim::experiment::study_calibration;
    use ratefuse_sim::pipeline::Pipeline;
    use ratefuse_sim::{Motion, Scenario, Simulator};
    let profile = StandProfile::default();
    for scenario in [Scenario::RandomOnly, Scenario::WithSystematic] {
        let pipe = Pipeline::new(&study_calibration(&profile, scenario, 7).unwrap()).unwrap();
        for (i, rate) in [0.0_f64, 1e-3, 0.1, 10.0, 1000.0].into_iter().enumerate() {
            let motion = Motion::Constant { rate: rate.to_radians(), duration: 1.0 };
            let sim = Simulator::new(&profile, &motion, scenario, 40 + i as u64).unwrap();
            let (mut inst, mut rec) = (sim.instance(0), sim.new_recording());
            for trial in 0..200 {
                sim.trial_into(trial, 0.0, 1.0, &mut inst, &mut rec);
                let w = pipe.run(&rec, 1.0);
                assert!(!w.screen.any(), "{scenario:?} {rate} deg/s trial {trial}: {:?}", w.screen);
                let c = w.check.unwrap();
                assert!(c.consistent > 0.5 || c.offered < 2, "{rate} {trial}: {c:?}");
            }
        }
    }
}

/// Nor from windows where the rate changes: a rest, a run-up at 2.5 rad/s^2 and a hold (the
/// firmware's profile), windows of 0.1 s stepped across both kinks. The reference of the
/// outlier gate is local and the gate grows with the local rate of change.
#[test]
fn screening_leaves_ramps_and_kinks_alone() {
    use ratefuse_sim::experiment::study_calibration;
    use ratefuse_sim::pipeline::Pipeline;
    use ratefuse_sim::{Motion, Scenario, Simulator};
    let profile = StandProfile::default();
    let scenario = Scenario::WithSystematic;
    let pipe = Pipeline::new(&study_calibration(&profile, scenario, 8).unwrap()).unwrap();
    let motion = Motion::Sequence {
        segments: vec![
            Motion::Rest { duration: 0.4 },
            Motion::Ramp { from: 0.0, to: 0.5, duration: 0.2 },
            Motion::Constant { rate: 0.5, duration: 0.5 },
        ],
    };
    for seed in 0..20 {
        let sim = Simulator::new(&profile, &motion, scenario, 70 + seed).unwrap();
        let rec = sim.record(1.1).unwrap();
        for (t0, _, w) in pipe.run_windows(&rec, 0.1) {
            assert!(!w.screen.any(), "seed {seed}, window at {t0} s: {:?}", w.screen);
        }
    }
}
