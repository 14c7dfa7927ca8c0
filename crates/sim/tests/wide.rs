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
fn coverage_of_angle_logs(rate_deg_s: f64, decimals: usize, runs: u64) -> (u32, u32, u32) {
    use ratefuse_sim::experiment::study_calibration;
    use ratefuse_sim::pipeline::{check_stand, on_log_grid};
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
        let [e, _, f, k] = covered(rec, cal, rate_deg_s / DEG);
        (enc, fused, n) = (enc + e, fused + f, n + k);
    }
    (enc, fused, n)
}

/// Over the 0.1 s windows of `rec` estimated with `cal`: how many of the encoder's, the gyro's
/// and the fused 95 % intervals cover `truth` (rad/s), and the windows.
fn covered(
    rec: &ratefuse_sim::Recording,
    cal: &ratefuse_sim::calibration::Calibration,
    truth: f64,
) -> [u32; 4] {
    use ratefuse_sim::experiment::Z95;
    let pipe = ratefuse_sim::pipeline::Pipeline::new(cal).unwrap();
    let mut out = [0; 4];
    for (_, _, w) in pipe.run_windows(rec, 0.1) {
        for (k, r) in [w.encoder_ml, w.gyro_ml, w.ml_fusion].into_iter().enumerate() {
            let r = r.unwrap();
            out[k] += u32::from((r.rate - truth).abs() <= Z95 * r.variance.sqrt());
        }
        out[3] += 1;
    }
    out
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
        let (e, f) = (f64::from(enc) / f64::from(n), f64::from(fused) / f64::from(n));
        assert!((0.90..=0.99).contains(&f) && e >= 0.85, "{rate} deg/s: fused {f}, encoder {e}");
    }
    let (_, fused, n) = coverage_of_angle_logs(1.0, 6, 20);
    assert!(f64::from(fused) / f64::from(n) >= 0.90, "6 decimals: {fused}/{n}");
}

/// The simulated run as a single-precision logger writes it: the angle in degrees from
/// `start` (a table that has turned for a while) rounded to an `f32`, printed in its shortest
/// form (numpy's, pandas', Rust's `{}`) or, `fixed`, to 6 decimals (C's `%.6f` of a `float`).
fn single_angle_log(rec: &ratefuse_sim::Recording, start: f64, fixed: bool) -> String {
    use std::fmt::Write;
    let mut s = String::from("t,e,g\n");
    let offset = StandProfile::default().encoder.count_offset;
    let deg_per_count = 360.0 / rec.counts_per_revolution as f64;
    for ((t, c), g) in rec.encoder.iter().zip(rec.gyro.values()) {
        let x = (start + (c - offset) as f64 * deg_per_count) as f32;
        let _ = if fixed {
            writeln!(s, "{t:?},{:.6},{g:?}", f64::from(x))
        } else {
            writeln!(s, "{t:?},{x},{g:?}")
        };
    }
    s
}

/// An angle logged in single precision is marked with the grid of its largest number (one
/// unit in its last place, 2^-23 of its binade) and its steps a revolution (360 / 2^-k), in its
/// shortest form, to 6 decimals and from arrays of `f32`s alike, whatever the distance turned,
/// and read as the counts of its float32s (the same from text and arrays); `on_log_grid` takes
/// it to those steps, with the warning. The same run logged in double precision to 6
/// decimals, or in single precision where its grid is finer than a count, is not marked.
#[test]
fn an_angle_logged_in_single_precision_is_marked_and_warned() {
    use ratefuse_sim::experiment::study_calibration;
    use ratefuse_sim::pipeline::{log_grid_warning, on_log_grid};
    use ratefuse_sim::wide::{Column, LOG_GRID_KEY, LOG_SINGLE_KEY, LOG_STEPS_KEY};
    let p = StandProfile::default();
    let cal = study_calibration(&p, Scenario::RandomOnly, 1).unwrap();
    let map = ColumnMap::from_toml_str(ANGLE_MAP, "map.toml").unwrap();
    let motion = Motion::Constant { rate: 3.0 / DEG, duration: 0.5 };
    let sim = simulate(&p, &motion, Scenario::RandomOnly, 0.5, 7).unwrap();
    for start in [5e3, 1e4, 4e4, 3e5, 5e6, -4e4] {
        for fixed in [false, true] {
            let text = single_angle_log(&sim, start, fixed);
            let rec = map.from_csv_reader(text.as_bytes(), "log.csv").unwrap();
            // the largest angle's binade and its last bit, in degrees and in counts
            // (the reader's counts are the logged angle's)
            let largest =
                rec.encoder.values().iter().map(|&c| (c as f64 * 360.0 / 1_048_576.0).abs());
            let largest = largest.fold(0.0, f64::max);
            let ulp = 2f64.powi(largest.log2().floor() as i32 - 23);
            let what = format!("start {start}, fixed {fixed}");
            assert_eq!(rec.metadata[LOG_SINGLE_KEY].parse::<f64>().unwrap(), ulp, "{what}");
            let grid: f64 = rec.metadata[LOG_GRID_KEY].parse().unwrap();
            assert!((grid - ulp / 360.0 * 1_048_576.0).abs() < 1e-6, "{what}: {grid}");
            assert_eq!(rec.metadata[LOG_STEPS_KEY], format!("{}", (360.0 / ulp) as u64), "{what}");
            let (on, _) = on_log_grid(&rec, &cal).unwrap().unwrap();
            assert_eq!(on.counts_per_revolution as f64, 360.0 / ulp, "{what}");
            let w = log_grid_warning(&rec).unwrap();
            let said = format!("estimated on the log's own {} steps", (360.0 / ulp) as u64);
            assert!(w.contains("single precision (float32)") && w.contains(&said), "{w}");
            // the numbers of an array of f32s (what numpy's float32 gives as float64) and of
            // its text, read back as float64 by pandas: the same marks
            if !fixed {
                let (mut t, mut g) = (Vec::new(), Vec::new());
                let (mut exact, mut shortest) = (Vec::new(), Vec::new());
                for line in text.lines().skip(1) {
                    let mut cells = line.split(',');
                    t.push(cells.next().unwrap().parse::<f64>().unwrap());
                    let e: f32 = cells.next().unwrap().parse().unwrap();
                    exact.push(f64::from(e));
                    shortest.push(e.to_string().parse::<f64>().unwrap());
                    g.push(cells.next().unwrap().parse::<f64>().unwrap());
                }
                for e in [&exact, &shortest] {
                    let cols = [
                        ("t", Column::Floats(&t)),
                        ("e", Column::Floats(e)),
                        ("g", Column::Floats(&g)),
                    ];
                    let from = map.from_columns(&cols, "data").unwrap();
                    assert_eq!(from.metadata.get(LOG_SINGLE_KEY), rec.metadata.get(LOG_SINGLE_KEY));
                    assert_eq!(from.metadata.get(LOG_GRID_KEY), rec.metadata.get(LOG_GRID_KEY));
                    // the counts of the float32s, not of their shortest text
                    assert_eq!(from.encoder.values(), rec.encoder.values(), "{what}");
                }
            }
        }
    }
    // double precision to 6 decimals; single precision finer than a count (1 000 deg)
    let rec = map.from_csv_reader(angle_log(&sim, 6).as_bytes(), "log.csv").unwrap();
    assert!(rec.metadata.is_empty(), "{:?}", rec.metadata);
    let rec = map.from_csv_reader(single_angle_log(&sim, 1e3, false).as_bytes(), "log").unwrap();
    assert!(rec.metadata.is_empty(), "{:?}", rec.metadata);
}

/// The encoder's and the fused 95 % intervals on 0.1 s windows of runs logged with the angle
/// in single precision from `start` deg, as `ratefuse estimate` runs them (on the float32's
/// steps): `(encoder, fused, windows)` covered.
fn coverage_of_single_logs(rate_deg_s: f64, start: f64) -> (u32, u32, u32) {
    use ratefuse_sim::experiment::study_calibration;
    use ratefuse_sim::pipeline::{check_stand, on_log_grid};
    let p = StandProfile::default();
    let cal = study_calibration(&p, Scenario::RandomOnly, 1).unwrap();
    let map = ColumnMap::from_toml_str(ANGLE_MAP, "map.toml").unwrap();
    let motion = Motion::Constant { rate: rate_deg_s / DEG, duration: 1.005 };
    let (mut enc, mut fused, mut n) = (0, 0, 0);
    for seed in 0..20 {
        let sim = simulate(&p, &motion, Scenario::RandomOnly, 1.005, seed).unwrap();
        let text = single_angle_log(&sim, start, false);
        let rec = map.from_csv_reader(text.as_bytes(), "log.csv").unwrap();
        check_stand(&rec, &cal).unwrap();
        let (rec, cal) = on_log_grid(&rec, &cal).unwrap().unwrap();
        let [e, _, f, k] = covered(&rec, &cal, rate_deg_s / DEG);
        (enc, fused, n) = (enc + e, fused + f, n + k);
    }
    (enc, fused, n)
}

/// A float32 angle from 5 000 to 300 000 deg (a grid of 1.4 to 91 counts of the default
/// encoder) is estimated on the float32's steps. Read as the counts of its shortest text (off
/// the float32 by up to half its last bit) and as counts, the fused interval covered 0.54-0.97
/// and the encoder's 0.195-1.0 (`examples/log_resolution.rs angle` before the reader took a
/// float32's numbers and its steps). Asserted at every point of the table (20 runs of ten
/// 0.1 s windows, random errors only): fused within [0.90, 0.99], the encoder's at least 0.75
/// (measured: fused 0.94-0.975, encoder 0.80-1.0). A binomial of 200 at 0.95 has a standard
/// error of 0.015.
#[test]
fn an_angle_logged_in_single_precision_is_estimated_on_its_grid() {
    for start in [5e3, 1e4, 4e4, 1.5e5, 3e5] {
        for rate in [0.37, 1.0, 10.7] {
            let (enc, fused, n) = coverage_of_single_logs(rate, start);
            assert_eq!(n, 200);
            let (e, f) = (f64::from(enc) / f64::from(n), f64::from(fused) / f64::from(n));
            assert!((0.90..=0.99).contains(&f) && e >= 0.75, "{start} deg, {rate} deg/s: {f}, {e}");
        }
    }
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

/// The simulated run's gyro as a logger writes it, in deg/s to `decimals` (the angle in counts).
fn gyro_log(rec: &ratefuse_sim::Recording, decimals: usize, less: f64) -> String {
    use std::fmt::Write;
    let mut s = String::from("t,e,g\n");
    for ((t, c), g) in rec.encoder.iter().zip(rec.gyro.values()) {
        let _ = writeln!(s, "{t:?},{c},{:.decimals$}", (g - less).to_degrees());
    }
    s
}

const GYRO_MAP: &str = "counts_per_revolution = 1048576\nradius_m = 0.25\n[columns]\ntime = \
                        \"t\"\nencoder = \"e\"\ngyro = \"g\"\n[units]\ngyro = \"deg/s\"\n";

/// A gyro logged in deg/s to 3 decimals (1.7e-5 rad/s, a seventh of the default gyro's step of
/// 1.2e-4 rad/s) is set back on its codes, exactly; to 2 decimals (1.7e-4 rad/s, coarser than
/// its step) the log's step is its step. Read as logged, the gyro's interval covered 0.855
/// (1 deg/s, 3 decimals) and 0.40 (1e-3 deg/s, 2 decimals), the fused 0.85 and 0.425; asserted
/// here within [0.90, 0.99] over 200 windows each (measured after: gyro 0.965-1.0, fused
/// 0.94-0.96, as with all the digits). A log of the gyro less a constant that is not a whole
/// number of steps is not on the codes and is left as it is.
#[test]
fn a_gyro_logged_to_a_few_decimals_is_estimated_on_its_codes() {
    use ratefuse_sim::experiment::study_calibration;
    use ratefuse_sim::pipeline::on_log_grid;
    let p = StandProfile::default();
    let cal = study_calibration(&p, Scenario::RandomOnly, 1).unwrap();
    let map = ColumnMap::from_toml_str(GYRO_MAP, "map.toml").unwrap();
    for (rate_deg_s, decimals) in [(1.0, 3), (1e-3, 2), (1.0, 2), (1e-3, 3)] {
        let motion = Motion::Constant { rate: rate_deg_s / DEG, duration: 1.005 };
        let (mut gyro, mut fused, mut n) = (0_u32, 0_u32, 0_u32);
        for seed in 0..20 {
            let sim = simulate(&p, &motion, Scenario::RandomOnly, 1.005, seed).unwrap();
            let text = gyro_log(&sim, decimals, 0.0);
            let rec = map.from_csv_reader(text.as_bytes(), "log.csv").unwrap();
            let grid = on_log_grid(&rec, &cal).unwrap();
            // at 1 deg/s every code rounds to 1.00 deg/s: a constant, whose grid the values
            // cannot say (estimated as read; the gyro's interval then covers every window)
            let constant = rec.gyro.values().iter().all(|&v| v == rec.gyro.values()[0]);
            assert_eq!(grid.is_some(), !constant, "{rate_deg_s} deg/s, {decimals}, {seed}");
            let (rec, cal) = grid.as_ref().map_or((&rec, &cal), |(r, c)| (r, c));
            if decimals == 3 {
                assert_eq!(rec.gyro.values(), sim.gyro.values(), "the codes, exactly");
                assert_eq!(cal.gyro, study_calibration(&p, Scenario::RandomOnly, 1).unwrap().gyro);
            } else if !constant {
                let step = 0.01_f64.to_radians();
                assert!((cal.gyro.half_width - 0.5 * step).abs() < 1e-18);
            }
            let [_, g, f, k] = covered(rec, cal, rate_deg_s / DEG);
            (gyro, fused, n) = (gyro + g, fused + f, n + k);
        }
        let share = |k: u32| f64::from(k) / f64::from(n);
        let (g, f) = (share(gyro), share(fused));
        assert_eq!(n, 200);
        assert!(
            (0.90..=0.99).contains(&f) && (0.90..=1.0).contains(&g),
            "{rate_deg_s} deg/s, {decimals} decimals: gyro {g}, fused {f}"
        );
    }
    // logged less a bias that is no whole number of steps: not the codes, left as it is
    let motion = Motion::Constant { rate: 1.0 / DEG, duration: 0.2 };
    let sim = simulate(&p, &motion, Scenario::RandomOnly, 0.2, 1).unwrap();
    let text = gyro_log(&sim, 6, 0.37 * 1.2e-4);
    let rec = map.from_csv_reader(text.as_bytes(), "log.csv").unwrap();
    assert!(on_log_grid(&rec, &cal).unwrap().is_none());
    // in codes: nothing to do
    let codes = GYRO_MAP.replace("gyro = \"deg/s\"", "gyro = \"code\"\n[steps]\ngyro = 1.2e-4");
    let map = ColumnMap::from_toml_str(&codes, "map.toml").unwrap();
    let mut text = String::from("t,e,g\n");
    for ((t, c), g) in sim.encoder.iter().zip(sim.gyro.values()) {
        text.extend([format!("{t:?},{c},{}\n", (g / 1.2e-4).round())]);
    }
    let rec = map.from_csv_reader(text.as_bytes(), "log.csv").unwrap();
    assert!(on_log_grid(&rec, &cal).unwrap().is_none());
    // the simulated codes in full: nothing to do
    assert!(on_log_grid(&sim, &cal).unwrap().is_none());
}

/// The simulated run with its centripetal accelerometer logged in `unit` (`g0` m/s^2 each) to
/// `decimals` (the encoder in counts, the gyro in rad/s with all their digits).
fn accel_log(rec: &ratefuse_sim::Recording, g0: f64, decimals: usize) -> String {
    use std::fmt::Write;
    let mut s = String::from("t,e,g,a\n");
    let (at, av) = (rec.centripetal.times(), rec.centripetal.values());
    let mut j = 0;
    for ((t, c), g) in rec.encoder.iter().zip(rec.gyro.values()) {
        let _ = write!(s, "{t:?},{c},{g:?},");
        if at.get(j).is_some_and(|&a| (a - t).abs() < 1e-9) {
            let _ = write!(s, "{:.decimals$}", av[j] / g0);
            j += 1;
        }
        s.push('\n');
    }
    s
}

/// A centripetal accelerometer logged in g to 5 decimals (9.8e-5 m/s^2, just finer than the
/// default accelerometer's step of 1e-4) is set back on its codes, exactly; to 4 decimals (ten
/// steps), or in mg to 1, the log's step is its step. Read as logged, its interval covered
/// 0.725-0.83 (5 decimals) and 0.135, 0.91, 0.46 (4 decimals) at 30, 100 and 300 deg/s, the
/// fused 0.88 at 300 deg/s (`on_log_grid` then had the gyro's rule only). Asserted over 200
/// windows each: fused within [0.90, 0.99]; the accelerometer's as with all its digits at 5
/// decimals (the same codes), at least 0.80 at 4 (measured 0.945, 0.85, 0.93: the
/// accelerometer's own coverage at one fixed rate, one phase of its grid, is 0.91-0.945 with
/// all the digits, docs/coverage.md; `examples/log_resolution.rs accel` prints the table). A
/// map's own gravity is used for the step the same way.
#[test]
fn an_accelerometer_logged_to_a_few_decimals_is_estimated_on_its_codes() {
    use ratefuse_sim::experiment::{Z95, study_calibration};
    use ratefuse_sim::pipeline::{Pipeline, on_log_grid};
    let p = StandProfile::default();
    let cal = study_calibration(&p, Scenario::RandomOnly, 1).unwrap();
    let head = "counts_per_revolution = 1048576\nradius_m = 0.25\n[columns]\ntime = \"t\"\nencoder \
                = \"e\"\ngyro = \"g\"\ncentripetal = \"a\"\n";
    let g0 = ratefuse_sim::wide::STANDARD_GRAVITY;
    for (unit, scale, decimals) in [("g", g0, 5), ("g", g0, 4), ("mg", g0 / 1e3, 1)] {
        let map = format!("{head}[units]\ncentripetal = \"{unit}\"\n");
        let map = ColumnMap::from_toml_str(&map, "map.toml").unwrap();
        for rate_deg_s in [30.0, 100.0, 300.0] {
            let motion = Motion::Constant { rate: rate_deg_s / DEG, duration: 1.005 };
            let (mut full, mut acc, mut fused, mut n) = (0_u32, 0_u32, 0_u32, 0_u32);
            for seed in 0..20 {
                let sim = simulate(&p, &motion, Scenario::RandomOnly, 1.005, seed).unwrap();
                let rec = map.from_csv_reader(accel_log(&sim, scale, decimals).as_bytes(), "log");
                let rec = rec.unwrap();
                let (rec, c) = on_log_grid(&rec, &cal).unwrap().unwrap();
                if decimals == 5 {
                    assert_eq!(rec.centripetal.values(), sim.centripetal.values(), "the codes");
                    assert_eq!(c.centripetal, cal.centripetal);
                } else {
                    let step = scale * 10f64.powi(-(decimals as i32));
                    assert!((c.centripetal.half_width - 0.5 * step).abs() < 1e-15 * step);
                }
                let truth = rate_deg_s / DEG;
                let within = |r: Option<ratefuse_sim::pipeline::RateVar>| {
                    let r = r.unwrap();
                    u32::from((r.rate - truth).abs() <= Z95 * r.variance.sqrt())
                };
                for (_, _, w) in Pipeline::new(&c).unwrap().run_windows(&rec, 0.1) {
                    (acc, fused, n) =
                        (acc + within(w.centripetal_ml), fused + within(w.ml_fusion), n + 1);
                }
                for (_, _, w) in Pipeline::new(&cal).unwrap().run_windows(&sim, 0.1) {
                    full += within(w.centripetal_ml);
                }
            }
            let share = |k: u32| f64::from(k) / f64::from(n);
            let what = format!("{unit} to {decimals}, {rate_deg_s} deg/s");
            assert_eq!(n, 200);
            assert!((0.90..=0.99).contains(&share(fused)), "{what}: fused {}", share(fused));
            if decimals == 5 {
                assert_eq!(acc, full, "{what}");
            } else {
                assert!(share(acc) >= 0.80, "{what}: accelerometer {}", share(acc));
            }
        }
    }
    // the map's own gravity: 4 decimals of its g are the step
    let map = format!("gravity_m_s2 = 9.81\n{head}[units]\ncentripetal = \"g\"\n");
    let map = ColumnMap::from_toml_str(&map, "map.toml").unwrap();
    let motion = Motion::Constant { rate: 100.0 / DEG, duration: 0.2 };
    let sim = simulate(&p, &motion, Scenario::RandomOnly, 0.2, 3).unwrap();
    let rec = map.from_csv_reader(accel_log(&sim, 9.81, 4).as_bytes(), "log").unwrap();
    let (_, c) = on_log_grid(&rec, &cal).unwrap().unwrap();
    assert!((c.centripetal.half_width - 0.5 * 9.81e-4).abs() < 1e-15);
    // the simulated codes in full: nothing to do
    assert!(on_log_grid(&sim, &cal).unwrap().is_none());
}
