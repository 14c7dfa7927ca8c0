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

/// The simulated run as a logger writes it with its angle to `decimals` of a degree (the
/// count at zero scale angle taken off, as a logger's angle reads), time in s and gyro in
/// rad/s with all their digits.
fn angle_log(rec: &ratefuse_sim::Recording, decimals: usize) -> String {
    use std::fmt::Write;
    let mut s = String::from("t,e,g\n");
    let offset = StandProfile::default().encoder.count_offset;
    let deg_per_count = 360.0 / rec.counts_per_revolution as f64;
    for ((t, c), g) in rec.encoder.iter().zip(rec.gyro.values()) {
        let x = (c - offset) as f64 * deg_per_count;
        let _ = writeln!(s, "{t:?},{x:.decimals$},{g:?}");
    }
    s
}

const ANGLE_MAP: &str = "counts_per_revolution = 1048576\nradius_m = 0.25\n[columns]\ntime = \
                         \"t\"\nencoder = \"e\"\ngyro = \"g\"\n[units]\nencoder = \"deg\"\n";

/// The encoder's and the fused 95 % intervals on 0.1 s windows of constant-rate runs logged with
/// the angle to `decimals` of a degree, estimated as `ratefuse estimate` does (the stand's
/// check, then the encoder on the log's own steps where it is coarser than a count):
/// `(encoder covered, fused covered, windows)`.
fn coverage_of_angle_logs(rate_deg_s: f64, decimals: usize, runs: u64) -> (usize, usize, usize) {
    use ratefuse_sim::experiment::{Z95, study_calibration};
    use ratefuse_sim::pipeline::{Pipeline, check_stand, on_log_grid};
    let p = StandProfile::default();
    let cal = study_calibration(&p, Scenario::RandomOnly, 1).unwrap();
    let map = ColumnMap::from_toml_str(ANGLE_MAP, "map.toml").unwrap();
    let motion = Motion::Constant { rate: rate_deg_s / DEG, duration: 1.005 };
    let (mut enc, mut fused, mut n) = (0, 0, 0);
    for seed in 0..runs {
        let sim = simulate(&p, &motion, Scenario::RandomOnly, 1.005, seed).unwrap();
        let text = angle_log(&sim, decimals);
        let rec = map.from_csv_reader(text.as_bytes(), "log.csv").unwrap();
        check_stand(&rec, &cal).unwrap();
        let grid = on_log_grid(&rec, &cal).unwrap();
        assert_eq!(grid.is_some(), decimals < 4, "{decimals} decimals");
        let (rec, cal) = grid.as_ref().map_or((&rec, &cal), |(r, c)| (r, c));
        let pipe = Pipeline::new(cal).unwrap();
        let truth = rate_deg_s / DEG;
        for (_, _, w) in pipe.run_windows(rec, 0.1) {
            let covers = |r: Option<ratefuse_sim::pipeline::RateVar>| {
                let r = r.unwrap();
                usize::from((r.rate - truth).abs() <= Z95 * r.variance.sqrt())
            };
            enc += covers(w.encoder_ml);
            fused += covers(w.ml_fusion);
            n += 1;
        }
    }
    (enc, fused, n)
}

/// An encoder angle logged to 3 decimals of a degree (3.6", 2.9 counts of the default encoder)
/// is estimated on the log's own steps: read as counts rounded from the log, the count law of
/// whole counts took its steps of 2 and 3 counts for the counts themselves and its fused
/// interval covered 0.365-0.755 at these rates (the encoder's 0.33-0.67). Asserted over 200
/// windows a rate (20 runs of ten 0.1 s windows, random errors only): the fused interval
/// within [0.90, 0.99] and the encoder's at least 0.85 (measured on the log's steps: fused
/// 0.945-0.98, encoder 0.86-1.0; 6 decimals, finer than a count, fused 0.95-0.97). A binomial
/// of 200 at 0.95 has a standard error of 0.015: 0.90 is more than three below.
#[test]
fn an_angle_logged_coarser_than_a_count_is_estimated_on_its_own_steps() {
    for rate in [0.37, 1.0, 3.3, 10.7] {
        let (enc, fused, n) = coverage_of_angle_logs(rate, 3, 20);
        assert_eq!(n, 200);
        let (e, f) = (enc as f64 / n as f64, fused as f64 / n as f64);
        assert!((0.90..=0.99).contains(&f) && e >= 0.85, "{rate} deg/s: fused {f}, encoder {e}");
    }
    let (_, fused, n) = coverage_of_angle_logs(1.0, 6, 20);
    assert!(fused as f64 / n as f64 >= 0.90, "6 decimals: {fused}/{n}");
}

/// Each count of a log's step is that step rounded to a count, so the step is recovered
/// exactly, whatever the resolution, the decimals and the count (the preset offset of 2^31
/// and beyond); the calibration follows the grid.
#[test]
fn the_log_steps_are_recovered_exactly_from_their_counts() {
    use ratefuse_sim::experiment::study_calibration;
    use ratefuse_sim::pipeline::on_log_grid;
    let p = StandProfile::default();
    let base = study_calibration(&p, Scenario::RandomOnly, 1).unwrap();
    for &cpr in &[3_600_u64, 1 << 20, 5_000_000, 1 << 26] {
        for &steps in &[360_u64, 3_600, 36_000, 360_000, 100, 10_000, 1_000_000] {
            if steps >= cpr {
                continue;
            }
            let mut cal = base.clone();
            cal.encoder.counts_per_revolution = cpr;
            let mut rec = ratefuse_sim::Recording::new("default", cpr, 0.25);
            rec.metadata.insert(ratefuse_sim::wide::LOG_STEPS_KEY.to_owned(), steps.to_string());
            let ks: Vec<i64> = (-500..500)
                .map(|i: i64| i * 7_919 + i * i)
                .chain([1 << 40, -(1 << 40) + 3, (1_i64 << 31) * steps as i64 / cpr as i64])
                .collect();
            for (i, &k) in ks.iter().enumerate() {
                let c = (i128::from(k) * i128::from(cpr) * 2 + i128::from(steps))
                    .div_euclid(2 * i128::from(steps));
                rec.encoder.push(i as f64 * 1e-3, i64::try_from(c).unwrap());
            }
            let (r, c) = on_log_grid(&rec, &cal).unwrap().unwrap();
            assert_eq!(r.encoder.values(), ks.as_slice(), "cpr {cpr} steps {steps}");
            assert_eq!((r.counts_per_revolution, c.encoder.counts_per_revolution), (steps, steps));
            let g = cpr as f64 / steps as f64;
            let s0 = base.encoder.sigmas[0];
            assert!((c.encoder.sigmas[0] - (s0 * s0 + 1.0 / 12.0).sqrt() / g).abs() < 1e-12);
            assert!(c.encoder.counting);
        }
    }
    // a key that is not a coarser grid is an error, not a silent rescale
    let mut rec = ratefuse_sim::Recording::new("default", 1 << 20, 0.25);
    for bad in ["0", "1048576", "2000000", "x"] {
        rec.metadata.insert(ratefuse_sim::wide::LOG_STEPS_KEY.to_owned(), bad.to_owned());
        assert!(on_log_grid(&rec, &base).is_err(), "{bad}");
    }
}
