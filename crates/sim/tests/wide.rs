//! The example wide log (`stands/wide/log.csv`, written by `examples/wide_log.rs`) read through
//! its column map gives the simulated run it was written from: times, encoder counts and gyro
//! readings bit for bit, the accelerometers (logged in g) within two roundings.

use ratefuse_sim::experiment::DEG;
use ratefuse_sim::wide::ColumnMap;
use ratefuse_sim::{Motion, Scenario, StandProfile, simulate};

fn stands(name: &str) -> String {
    format!("{}/../../stands/wide/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_example_wide_log_is_the_simulated_run() {
    let map = ColumnMap::load(stands("columns.toml")).unwrap();
    let wide = map.read_csv(stands("log.csv")).unwrap();
    // the run named in the log's header: ratefuse simulate --rate 10 --duration 0.5 --seed 18
    let motion = Motion::Constant { rate: 10.0 / DEG, duration: 0.5 };
    let sim =
        simulate(&StandProfile::default(), &motion, Scenario::WithSystematic, 0.5, 18).unwrap();
    assert_eq!((wide.counts_per_revolution, wide.radius), (sim.counts_per_revolution, sim.radius));
    assert_eq!(wide.profile, sim.profile);
    assert_eq!(wide.encoder, sim.encoder);
    assert_eq!(wide.gyro, sim.gyro);
    assert_eq!((wide.encoder.len(), wide.gyro.len()), (500, 500));
    for (w, s) in [(&wide.centripetal, &sim.centripetal), (&wide.tangential, &sim.tangential)] {
        assert_eq!(w.len(), 250);
        assert_eq!(w.times(), s.times());
        for (a, b) in w.values().iter().zip(s.values()) {
            assert!((a - b).abs() <= 2.0 * f64::EPSILON * b.abs(), "{a:?} vs {b:?}");
        }
    }
}
