//! Determinism: the same seed gives the same recording; trial windows do not depend on the
//! order or the thread they run on; a seeded run pins exact values (a changed algorithm or
//! seed derivation shows up here as a diff).

use rayon::prelude::*;

use ratefuse_sim::motion::Step;
use ratefuse_sim::{Motion, Recording, Scenario, Simulator, StandProfile, simulate};

fn motion() -> Motion {
    Motion::Sequence {
        segments: vec![
            Motion::Ramp { from: 0.0, to: 2.0, duration: 0.3 },
            Motion::Sine { mean: 2.0, amplitude: 0.5, frequency: 3.0, phase: 0.0, duration: 0.4 },
            Motion::Steps {
                initial_rate: 2.0,
                max_accel: 5.0,
                steps: vec![Step { rate: -1.0, duration: 0.3 }],
            },
        ],
    }
}

/// Bit-level equality (f64 `==` would let -0.0 equal 0.0).
fn same_bits(a: &Recording, b: &Recording) -> bool {
    let bits = |s: &ratefuse_sim::Samples<f64>| {
        s.iter().map(|(t, v)| (t.to_bits(), v.to_bits())).collect::<Vec<_>>()
    };
    a.encoder == b.encoder
        && bits(&a.gyro) == bits(&b.gyro)
        && bits(&a.centripetal) == bits(&b.centripetal)
        && bits(&a.tangential) == bits(&b.tangential)
}

#[test]
fn same_seed_same_recording() {
    let profile = StandProfile::default();
    for scenario in [Scenario::RandomOnly, Scenario::WithSystematic] {
        let a = simulate(&profile, &motion(), scenario, 1.0, 123).unwrap();
        let b = simulate(&profile, &motion(), scenario, 1.0, 123).unwrap();
        let c = simulate(&profile, &motion(), scenario, 1.0, 124).unwrap();
        assert!(same_bits(&a, &b));
        assert_eq!(a, b);
        assert_ne!(a.gyro, c.gyro);
        assert_ne!(a.encoder, c.encoder);
        assert_eq!(a.metadata["seed"], "123");
        assert_eq!(a.metadata["scenario"], scenario.name());
    }
}

/// One trial's window, computed from scratch.
fn trial_window(sim: &Simulator, trial: u64) -> Recording {
    let mut instance = sim.instance(0);
    let mut out = sim.new_recording();
    sim.trial_into(trial, 0.1, 0.5, &mut instance, &mut out);
    out
}

#[test]
fn trial_windows_do_not_depend_on_order_or_threads() {
    let profile = StandProfile::default();
    let sim = Simulator::new(&profile, &motion(), Scenario::WithSystematic, 7).unwrap();
    let trials: Vec<u64> = (0..64).collect();

    // in order, reusing one instance and one buffer (as a Monte Carlo loop does)
    let mut instance = sim.instance(0);
    let mut buffer = sim.new_recording();
    let mut forward = Vec::new();
    for &trial in &trials {
        sim.trial_into(trial, 0.1, 0.5, &mut instance, &mut buffer);
        forward.push(buffer.clone());
    }
    // in reverse, each from scratch
    let mut backward: Vec<Recording> =
        trials.iter().rev().map(|&t| trial_window(&sim, t)).collect();
    backward.reverse();
    // in parallel, on a pool of 3 threads
    let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
    let parallel: Vec<Recording> =
        pool.install(|| trials.par_iter().map(|&t| trial_window(&sim, t)).collect());

    for (i, ((f, b), p)) in forward.iter().zip(&backward).zip(&parallel).enumerate() {
        assert!(same_bits(f, b), "trial {i}: order changed the window");
        assert!(same_bits(f, p), "trial {i}: threads changed the window");
    }
    // and different trials do differ
    assert_ne!(forward[0].gyro, forward[1].gyro);
    assert_ne!(sim.instance(0), sim.instance(1));
}

#[test]
fn redraw_equals_draw_and_windows_are_prefixes() {
    let profile = StandProfile::default();
    let sim = Simulator::new(&profile, &motion(), Scenario::WithSystematic, 31).unwrap();
    let mut instance = sim.instance(5);
    instance.redraw(sim.profile(), sim.scenario(), sim.seed(), 9);
    assert_eq!(instance, sim.instance(9));

    let (mut short, mut long) = (sim.new_recording(), sim.new_recording());
    sim.window_into(&instance, 9, 0.2, 0.3, &mut short);
    sim.window_into(&instance, 9, 0.2, 0.6, &mut long);
    assert_eq!(short.gyro.len(), 300);
    assert_eq!(short.encoder.len(), 300);
    assert_eq!(short.centripetal.len(), 150);
    assert_eq!(&long.gyro.values()[..300], short.gyro.values());
    assert_eq!(&long.encoder.values()[..300], short.encoder.values());
    assert_eq!(&long.tangential.values()[..150], short.tangential.values());
    assert_eq!(short.gyro.times()[0], 0.2);
}

#[test]
fn record_is_trial_zero() {
    let profile = StandProfile::default();
    let sim = Simulator::new(&profile, &motion(), Scenario::RandomOnly, 55).unwrap();
    let recording = sim.record(1.0).unwrap();
    let mut window = sim.new_recording();
    sim.window_into(&sim.instance(0), 0, 0.0, 1.0, &mut window);
    assert!(same_bits(&recording, &window));
    assert_eq!(recording.profile, "default");
    assert_eq!(recording.counts_per_revolution, 1 << 20);
    assert!(sim.record(0.0).is_err());
    assert!(sim.record(f64::NAN).is_err());
}

#[test]
fn invalid_inputs_are_errors_not_panics() {
    let mut profile = StandProfile::default();
    profile.gyro.sigma = -1.0;
    let error = simulate(&profile, &motion(), Scenario::RandomOnly, 1.0, 1).unwrap_err();
    assert_eq!(error.to_string(), "profile: gyro.sigma: must be positive, got -1");
    let bad_motion = Motion::Constant { rate: 1.0, duration: 0.0 };
    let error =
        simulate(&StandProfile::default(), &bad_motion, Scenario::RandomOnly, 1.0, 1).unwrap_err();
    assert_eq!(error.to_string(), "motion.duration: must be a positive number of seconds, got 0");
    // a window with a nonsensical duration is empty, not a panic
    let sim = Simulator::new(&StandProfile::default(), &motion(), Scenario::RandomOnly, 1).unwrap();
    let mut out = sim.new_recording();
    sim.window_into(&sim.instance(0), 0, 0.0, -1.0, &mut out);
    assert!(out.gyro.is_empty() && out.encoder.is_empty());
}

/// Value stability: exact outputs of a seeded run. If this fails after a deliberate change
/// of the models or the seed derivation, update the numbers and say so in the change.
#[test]
fn seeded_values_are_pinned() {
    let profile = StandProfile::default();
    let recording = simulate(&profile, &motion(), Scenario::WithSystematic, 1.0, 2024).unwrap();
    let encoder: Vec<i64> = recording.encoder.values()[..3].to_vec();
    let gyro: Vec<u64> = recording.gyro.values()[..3].iter().map(|v| v.to_bits()).collect();
    let centripetal: Vec<u64> =
        recording.centripetal.values()[..3].iter().map(|v| v.to_bits()).collect();
    println!("encoder {encoder:?}\ngyro {gyro:?}\ncentripetal {centripetal:?}");
    assert_eq!(encoder, PINNED_ENCODER);
    assert_eq!(gyro, PINNED_GYRO);
    assert_eq!(centripetal, PINNED_CENTRIPETAL);
}

// encoder re-pinned when the default encoder became 2^20 counts/rev with 0.2" noise
const PINNED_ENCODER: [i64; 3] = [2147848860, 2147848861, 2147848862];
const PINNED_GYRO: [u64; 3] = [0, 4574397654664640956, 4578832079001735041];
const PINNED_CENTRIPETAL: [u64; 3] =
    [4556014321273684781, 4558673246493684322, 4560517920901055277];
