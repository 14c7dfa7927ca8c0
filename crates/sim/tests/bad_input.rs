//! The simulator crate's answer to each bad input of the catalogue in `docs/bad-input.md`: the
//! pipeline's screening and consistency check on corrupted windows, and errors that name the
//! file, the line and the field for malformed recordings (CSV) and calibrations (TOML).
//!
//! Tests named `known_gap_*` pin behaviour that is weaker than it should be (the doc's "Known
//! gaps" section): they assert what the code does today, so that fixing the gap fails the test
//! and the doc's row is updated with it.

use std::io::Cursor;
use std::sync::OnceLock;

use ratefuse_core::GaussMixture;
use ratefuse_sim::calibration::Calibration;
use ratefuse_sim::config::ConfigErrorKind;
use ratefuse_sim::experiment::study_calibration;
use ratefuse_sim::fault::{Fault, FaultKind, inject};
use ratefuse_sim::pipeline::{Pipeline, WindowResult};
use ratefuse_sim::recording::RecordingError;
use ratefuse_sim::{Motion, Recording, Samples, Scenario, Sensor, Simulator, StandProfile};

/// The true rate of the test windows, rad/s (10 deg/s).
/// Per-sensor counts of the gyro, encoder and centripetal streams (the tangential one is not
/// screened).
fn three(gyro: usize, encoder: usize, centripetal: usize) -> ratefuse_core::PerSensor<usize> {
    ratefuse_core::PerSensor { gyro, encoder, centripetal, tangential: 0 }
}

fn truth() -> f64 {
    10f64.to_radians()
}

fn pipeline() -> &'static Pipeline {
    static PIPE: OnceLock<Pipeline> = OnceLock::new();
    PIPE.get_or_init(|| {
        let cal = study_calibration(&StandProfile::default(), Scenario::WithSystematic, 7).unwrap();
        Pipeline::new(&cal).unwrap()
    })
}

/// A clean 0.1 s window at 10 deg/s: 100 gyro, 100 encoder and 50 centripetal samples.
fn window() -> Recording {
    let profile = StandProfile::default();
    let motion = Motion::Constant { rate: truth(), duration: 1.0 };
    let sim = Simulator::new(&profile, &motion, Scenario::WithSystematic, 3).unwrap();
    let (mut inst, mut rec) = (sim.instance(0), sim.new_recording());
    sim.trial_into(0, 0.0, 0.1, &mut inst, &mut rec);
    assert_eq!((rec.gyro.len(), rec.encoder.len(), rec.centripetal.len()), (100, 100, 50));
    rec
}

fn with_fault(sensor: Sensor, kind: FaultKind) -> WindowResult {
    let mut rec = window();
    assert!(inject(&mut rec, &Fault { sensor, kind, start: 0.0 }, 1));
    pipeline().run(&rec, 0.1)
}

/// The checked fusion holds the true rate within 5 standard errors.
fn holds_the_truth(w: &WindowResult) {
    let c = w.checked.unwrap();
    assert!((c.rate - truth()).abs() < 5.0 * c.variance.sqrt(), "{w:?}");
}

fn set_values(s: &Samples<f64>, f: impl Fn(usize, f64) -> f64) -> Samples<f64> {
    let v = s.values().iter().enumerate().map(|(i, &x)| f(i, x)).collect();
    Samples::from_parts(s.times().to_vec(), v).unwrap()
}

#[test]
fn non_finite_samples_in_a_window_are_screened() {
    // a NaN burst of 10 % in the gyro: dropped and counted, the rest estimated
    let w = with_fault(Sensor::Gyro, FaultKind::NanBurst { fraction: 0.1 });
    assert_eq!(w.screen.non_finite, three(10, 0, 0));
    assert!(w.gyro_ml.is_some());
    assert_eq!(w.check.unwrap().excluded, [false; 4]);
    holds_the_truth(&w);
    // infinities in the centripetal stream
    let mut rec = window();
    rec.centripetal = set_values(&rec.centripetal, |i, x| match i {
        3 => f64::INFINITY,
        7 | 8 => f64::NEG_INFINITY,
        _ => x,
    });
    let w = pipeline().run(&rec, 0.1);
    assert_eq!(w.screen.non_finite, three(0, 0, 3));
    assert!(w.centripetal_ml.is_some());
    holds_the_truth(&w);
    // a gyro stream that is all NaN: no gyro estimate, the others fused
    let mut rec = window();
    rec.gyro = set_values(&rec.gyro, |_, _| f64::NAN);
    let w = pipeline().run(&rec, 0.1);
    assert_eq!(w.screen.non_finite, three(100, 0, 0));
    assert!(w.gyro_ml.is_none() && w.ml_fusion.is_some());
    assert_eq!(w.ml_weights.gyro, 0.0);
    holds_the_truth(&w);
}

#[test]
fn saturated_outputs_are_set_aside_by_the_check() {
    let range = StandProfile::default().gyro.range;
    // gyro pinned at its rail: a plausible-looking one-level window (not screened), which the
    // consistency check sets aside
    let w = with_fault(Sensor::Gyro, FaultKind::Saturated { level: range });
    assert!(!w.screen.any());
    assert!((w.gyro_ml.unwrap().rate - range).abs() < 1e-3);
    let c = w.check.unwrap();
    assert!(c.excluded[0] && c.failed[0] > 0.99 && !c.conflict, "{c:?}");
    holds_the_truth(&w);
    // the centripetal sensor at a rail: a run of equal readings its law cannot give, screened
    let w = with_fault(Sensor::Centripetal, FaultKind::Saturated { level: range });
    assert_eq!(w.screen.stuck, three(0, 0, 49));
    assert!(w.check.unwrap().excluded[2]);
    holds_the_truth(&w);
}

#[test]
fn stuck_outputs() {
    // centripetal (d / sigma = 0.25: a repeat has probability 0.2): the repeats are dropped
    let w = with_fault(Sensor::Centripetal, FaultKind::Stuck);
    assert_eq!(w.screen.stuck, three(0, 0, 49));
    holds_the_truth(&w);
    // the default gyro (d / sigma = 3: repeats are likely) is not screened; at a constant rate
    // its frozen reading is close to the truth, and the fusion stays right
    let w = with_fault(Sensor::Gyro, FaultKind::Stuck);
    assert_eq!(w.screen.stuck, three(0, 0, 0));
    assert!(w.gyro_ml.is_some());
    holds_the_truth(&w);
    // a dead gyro (reads 0): set aside by the check
    let w = with_fault(Sensor::Gyro, FaultKind::Dead);
    assert!(w.check.unwrap().excluded[0]);
    holds_the_truth(&w);
}

#[test]
fn empty_and_one_sample_recordings() {
    let pipe = pipeline();
    let empty = Recording::new("x", 1 << 20, 0.25);
    assert!(pipe.run_windows(&empty, 0.1).is_empty());
    let w = pipe.run(&empty, 0.1);
    assert_eq!(w, WindowResult::default());
    // one sample per sensor: the gyro answers, the encoder needs three
    let mut one = Recording::new("x", 1 << 20, 0.25);
    one.gyro.push(0.0, 0.1);
    one.encoder.push(0.0, 5);
    one.centripetal.push(0.0, 0.0);
    let w = pipe.run(&one, 0.1);
    assert!(w.gyro_ml.is_some() && w.gyro_mean.is_none());
    assert!(w.encoder_ml.is_none() && w.encoder_ls.is_none());
}

/// The `mean` method (the arithmetic mean of the ML rates) keeps only a finite rate with a
/// finite, positive variance, like every other method: a centripetal rate of exactly 0 makes
/// its systematic budget (`inv_rate / omega`) infinite, and the mean is then `None`.
#[test]
fn the_mean_method_has_a_finite_variance_or_none() {
    let mut one = Recording::new("x", 1 << 20, 0.25);
    one.gyro.push(0.0, 0.1);
    one.centripetal.push(0.0, 0.0);
    let w = pipeline().run(&one, 0.1);
    assert!(w.gyro_ml.is_some() && w.mean.is_none(), "{w:?}");
    // a clean window has one
    let m = pipeline().run(&window(), 0.1).mean.unwrap();
    assert!(m.rate.is_finite() && m.variance.is_finite() && m.variance > 0.0, "{m:?}");
}

/// Two encoder samples with the same timestamp pass the CSV reader (equal times are allowed in
/// a recording) but not the encoder's ML, which needs increasing times: the screen drops the
/// second and counts it (`bad_time`), and the encoder ML answers from the rest. Times that go
/// back (possible only through the Rust API: the reader and Python refuse them) are dropped the
/// same way, from every stream.
#[test]
fn duplicated_or_decreasing_timestamps_are_screened_and_counted() {
    let head = "# counts_per_revolution = 1000\n# radius_m = 0.25\ntime_s,sensor,value\n";
    let r = read(&format!("{head}0.0,encoder,1\n0.0,encoder,2\n0.001,encoder,3\n")).unwrap();
    assert_eq!(r.encoder.times(), &[0.0, 0.0, 0.001]);
    let clean = pipeline().run(&window(), 0.1);
    let mut rec = window();
    let mut t = rec.encoder.times().to_vec();
    t[5] = t[4];
    rec.encoder = Samples::from_parts(t, rec.encoder.values().to_vec()).unwrap();
    let w = pipeline().run(&rec, 0.1);
    assert_eq!(w.screen.bad_time, three(0, 1, 0));
    assert_eq!(w.screen.dropped(), 1);
    let (enc, clean_enc) = (w.encoder_ml.unwrap(), clean.encoder_ml.unwrap());
    assert!((enc.rate - clean_enc.rate).abs() < 3.0 * clean_enc.variance.sqrt(), "{w:?}");
    holds_the_truth(&w);
    // three equal encoder times: the first kept
    let mut rec = window();
    let mut t = rec.encoder.times().to_vec();
    t[11] = t[10];
    t[12] = t[10];
    rec.encoder = Samples::from_parts(t, rec.encoder.values().to_vec()).unwrap();
    assert_eq!(pipeline().run(&rec, 0.1).screen.bad_time, three(0, 2, 0));
    // times that go back in the gyro and centripetal streams, and a NaN time in the encoder's
    let mut rec = window();
    let mut t = rec.gyro.times().to_vec();
    t[20] = t[18];
    rec.gyro = Samples::from_parts(t, rec.gyro.values().to_vec()).unwrap();
    let mut t = rec.centripetal.times().to_vec();
    t[3] = -1.0;
    rec.centripetal = Samples::from_parts(t, rec.centripetal.values().to_vec()).unwrap();
    let mut t = rec.encoder.times().to_vec();
    t[7] = f64::NAN;
    rec.encoder = Samples::from_parts(t, rec.encoder.values().to_vec()).unwrap();
    let w = pipeline().run(&rec, 0.1);
    assert_eq!(w.screen.bad_time, three(1, 1, 1));
    assert!(w.gyro_ml.is_some() && w.encoder_ml.is_some() && w.kalman.is_some(), "{w:?}");
    holds_the_truth(&w);
    // equal gyro times are kept (the gyro's ML does not use them)
    let mut rec = window();
    let mut t = rec.gyro.times().to_vec();
    t[20] = t[19];
    rec.gyro = Samples::from_parts(t, rec.gyro.values().to_vec()).unwrap();
    assert!(!pipeline().run(&rec, 0.1).screen.any());
}

/// A gyro stream of 1e300 (finite, so the CSV reader and the screen accept it; all equal, so
/// no sample is an outlier of the window) gives a gyro ML of 1e300 rad/s. The fusion no longer
/// overflows: the ML and the checked fusion hold the encoder's rate, the gyro with weight 0 (its
/// scale-factor budget at a rate of that order is infinite, so it is not usable there); the
/// fusion without budgets, where the gyro and the others cannot all be right, is refused
/// (`chi2` is not representable) rather than infinite.
///
/// Known gap (the doc's first): the check should flag the gyro (`excluded[0]`, `failed[0]`
/// near 1) and keep the centripetal sensor; the budgets' pilot drops both before the check
/// sees them, and `excluded` is all false.
#[test]
fn known_gap_a_huge_reading_gets_no_weight_but_is_not_flagged() {
    let mut rec = window();
    rec.gyro = set_values(&rec.gyro, |_, _| 1e300);
    let w = pipeline().run(&rec, 0.1);
    assert!(!w.screen.any());
    assert_eq!(w.gyro_ml.unwrap().rate, 1e300);
    let (fused, enc) = (w.ml_fusion.unwrap(), w.encoder_ml.unwrap());
    assert_eq!(w.ml_weights.gyro, 0.0);
    assert!((fused.rate - enc.rate).abs() < 1e-3 * enc.variance.sqrt(), "{w:?}");
    holds_the_truth(&w);
    let c = w.check.unwrap();
    assert_eq!((c.weights[0], c.excluded, c.offered), (0.0, [false; 4], 1), "{c:?}");
    assert!(w.ml_fusion_random.is_none() && w.mean.is_none());
}

fn read(text: &str) -> Result<Recording, RecordingError> {
    Recording::from_csv_reader(Cursor::new(text.as_bytes()), "log.csv")
}

const HEAD: &str = "# counts_per_revolution = 1000\n# radius_m = 0.25\ntime_s,sensor,value\n";

/// Malformed rows beyond those of tests/recording.rs: empty cells, an overflowing number,
/// a header with a column missing or reordered, a missing metadata line.
#[test]
fn malformed_csv_names_the_line_and_field() {
    let rows: &[(&str, &str)] = &[
        ("0.0,gyro,", "log.csv:5: value: not a number: ``"),
        (",gyro,1.0", "log.csv:5: time_s: not a number: ``"),
        (
            "0.0,,1.0",
            "log.csv:5: sensor: unknown sensor `` (expected encoder, gyro, acc_centripetal or \
             acc_tangential)",
        ),
        ("0.0,gyro,1e999", "log.csv:5: value: must be finite, got inf"),
        ("0.0,gyro,-inf", "log.csv:5: value: must be finite, got -inf"),
        ("0.0,acc_centripetal,nan", "log.csv:5: value: must be finite, got NaN"),
        ("0.0", "log.csv:5: expected 3 columns (time_s,sensor,value), got 1"),
    ];
    for (row, expected) in rows {
        let error = read(&format!("{HEAD}0.0,gyro,0.5\n{row}\n")).unwrap_err();
        assert_eq!(error.to_string(), *expected, "row `{row}`");
        assert_eq!(error.line, Some(5));
    }
    let meta = "# counts_per_revolution = 1000\n# radius_m = 0.25\n";
    for (header, expected) in [
        (
            "time_s,sensor",
            "log.csv:3: expected the header `time_s,sensor,value`, got `time_s,sensor`",
        ),
        (
            "sensor,time_s,value",
            "log.csv:3: expected the header `time_s,sensor,value`, got `sensor,time_s,value`",
        ),
    ] {
        assert_eq!(read(&format!("{meta}{header}\n")).unwrap_err().to_string(), expected);
    }
    let error = read("# counts_per_revolution = 1000\ntime_s,sensor,value\n").unwrap_err();
    assert_eq!(
        error.to_string(),
        "log.csv:2: radius_m: missing metadata line `# radius_m = R` before the header"
    );
    assert_eq!(read("").unwrap_err().to_string(), "log.csv: no header line `time_s,sensor,value`");
    // decreasing time: per sensor, named with both lines
    let error = read(&format!("{HEAD}0.5,encoder,3\n0.4,encoder,4\n")).unwrap_err();
    assert_eq!(
        error.to_string(),
        "log.csv:5: time_s: time goes back for encoder: 0.4 after 0.5 (line 4)"
    );
    // huge and subnormal values are finite: accepted
    let r = read(&format!("{HEAD}0.0,gyro,1e300\n0.0,gyro,5e-324\n")).unwrap();
    assert_eq!(r.gyro.values(), &[1e300, 5e-324]);
    // a header with no rows is an empty recording, not an error
    let r = read(HEAD).unwrap();
    assert!(r.gyro.is_empty() && r.encoder.is_empty());
}

/// Invalid UTF-8 in a row: the error names the file's line (5) and the column, and not the
/// csv crate's own position (counted from the first row, it said "line 2").
#[test]
fn invalid_utf8_names_the_line_and_the_column() {
    let mut bytes = format!("{HEAD}0.0,gyro,1.0\n0.1,gyro,").into_bytes();
    bytes.extend_from_slice(&[0xff, 0xfe, b'\n']);
    let error = Recording::from_csv_reader(Cursor::new(bytes), "log.csv").unwrap_err();
    assert_eq!((error.line, error.field.as_deref()), (Some(5), Some("value")));
    assert_eq!(
        error.to_string(),
        "log.csv:5: value: not valid UTF-8 (after 0 valid bytes of the cell)"
    );
    // in the sensor column, after two valid bytes
    let mut bytes = format!("{HEAD}0.0,gy").into_bytes();
    bytes.extend_from_slice(&[0xc3, b',', b'1', b'\n']);
    let error = Recording::from_csv_reader(Cursor::new(bytes), "log.csv").unwrap_err();
    assert_eq!(
        error.to_string(),
        "log.csv:4: sensor: not valid UTF-8 (after 2 valid bytes of the cell)"
    );
}

fn calibration_text() -> String {
    let m = GaussMixture::<f64, 5>::new(&[0.5, 0.5], &[-0.25, 0.25], &[0.2, 0.2]).unwrap();
    Calibration::from_profile(&StandProfile::default(), Scenario::WithSystematic, &m)
        .to_toml_string()
        .unwrap()
}

/// The 1-based line of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).unwrap()].matches('\n').count() + 1
}

#[test]
fn malformed_calibration_names_file_line_and_field() {
    let good = calibration_text();
    assert!(Calibration::from_toml_str(&good, "cal.toml").is_ok());
    let cases: &[(&str, &str, &str, ConfigErrorKind)] = &[
        // (replace, by, the message after `cal.toml:LINE: `, kind)
        (
            "sigma = 0.00002",
            "sigma = -0.00002",
            "gyro.sigma: must be positive, got -0.00002",
            ConfigErrorKind::Invalid,
        ),
        (
            "half_width = 0.00006",
            "half_width = 0.0",
            "gyro.half_width: must be positive, got 0",
            ConfigErrorKind::Invalid,
        ),
        (
            "scale_factor = 1.0",
            "scale_factor = 0.0",
            "gyro.scale_factor: must not be 0",
            ConfigErrorKind::Invalid,
        ),
        (
            "radius = 0.25",
            "radius = nan",
            "radius: must be positive, got NaN",
            ConfigErrorKind::Invalid,
        ),
        (
            "scale_factor = 1.0",
            "scale_factor = \"one\"",
            "gyro.scale_factor: invalid type: string \"one\", expected f64",
            ConfigErrorKind::Parse,
        ),
        (
            "lines = 32768",
            "lines = -1",
            "encoder.lines: invalid value: integer `-1`, expected u64",
            ConfigErrorKind::Parse,
        ),
        (
            "version = 1",
            "version = 9",
            "version: version 9 is not supported (this build reads 1)",
            ConfigErrorKind::Invalid,
        ),
    ];
    for (old, new, message, kind) in cases {
        assert!(good.contains(old), "{old}");
        let bad = good.replacen(old, new, 1);
        let error = Calibration::from_toml_str(&bad, "cal.toml").unwrap_err();
        let line = line_of(&bad, new);
        assert_eq!(error.to_string(), format!("cal.toml:{line}: {message}"), "{old} -> {new}");
        assert_eq!(error.kind, *kind);
    }
    // an unknown field and a syntax error: the line (and the field) of the mistake
    let bad = good.replacen("radius = 0.25", "radius = 0.25\nradiuss = 1.0", 1);
    let error = Calibration::from_toml_str(&bad, "cal.toml").unwrap_err();
    assert_eq!(
        (error.line, error.field.as_deref()),
        (Some(line_of(&bad, "radiuss")), Some("radiuss"))
    );
    assert!(error.message.starts_with("unknown field `radiuss`"), "{error}");
    let bad = good.replacen("radius = 0.25", "radius = = 0.25", 1);
    let error = Calibration::from_toml_str(&bad, "cal.toml").unwrap_err();
    assert_eq!(error.line, Some(line_of(&bad, "radius = = 0.25")), "{error}");
    assert_eq!(error.kind, ConfigErrorKind::Parse);
    // mixture weights that do not sum to 1, a negative weight, a zero component sigma: the
    // core's message under the encoder's table
    let encoder = line_of(&good, "[encoder]");
    let w = good.find("weights = [").unwrap();
    let (head, tail) = good.split_at(w);
    for (old, new, message) in [
        ("0.5,", "0.6,", "weights must sum to 1"),
        ("0.5,", "-0.5,", "weights must be positive"),
        ("0.2,", "0.0,", "sigmas must be positive"),
    ] {
        let bad = format!("{head}{}", tail.replacen(old, new, 1));
        let error = Calibration::from_toml_str(&bad, "cal.toml").unwrap_err();
        assert_eq!(
            error.to_string(),
            format!("cal.toml:{encoder}: encoder.weights/means/sigmas: {message}"),
            "{old} -> {new}"
        );
    }
}

/// A missing top-level field names no line and no field (serde reports it with an empty span
/// at the start of the document, which used to be attributed to whatever key was there) and
/// says it is missing at the top level. A missing field inside a table: the table's line and
/// name.
#[test]
fn a_missing_field_names_its_table_or_the_top_level() {
    let bad = calibration_text().replacen("radius = 0.25\n", "", 1);
    let error = Calibration::from_toml_str(&bad, "cal.toml").unwrap_err();
    assert_eq!(error.to_string(), "cal.toml: missing field `radius` at the top level");
    assert_eq!(
        (error.line, error.field.as_deref(), error.kind),
        (None, None, ConfigErrorKind::Parse)
    );
    let stand =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../stands/default.toml"))
            .unwrap();
    let error =
        StandProfile::from_toml_str(&stand.replacen("radius = 0.25", "", 1), "s.toml").unwrap_err();
    assert_eq!(error.to_string(), "s.toml: missing field `radius` at the top level");
    let bad = stand.replacen("nonlinearity_ppm = 10.0", "", 1);
    let error = StandProfile::from_toml_str(&bad, "s.toml").unwrap_err();
    assert_eq!(
        error.to_string(),
        format!("s.toml:{}: gyro: missing field `nonlinearity_ppm`", line_of(&bad, "[gyro]"))
    );
}

/// A constant rate of 1e300 rad/s is refused by the motion's check (at most
/// `motion::MAX_RATE` = 1e4 rad/s, where every simulated output is still finite), naming the
/// field, instead of simulating NaN centripetal samples.
#[test]
fn simulating_an_absurd_rate_is_refused() {
    let profile = StandProfile::default();
    for rate in [1e300, -1e300, 2e4, f64::MAX] {
        let motion = Motion::Constant { rate, duration: 0.1 };
        let error =
            ratefuse_sim::simulate(&profile, &motion, Scenario::RandomOnly, 0.1, 1).unwrap_err();
        assert!(
            error.to_string().starts_with("motion.rate: must be at most 1e4 rad/s in magnitude"),
            "{error}"
        );
    }
    let motion = Motion::Constant { rate: ratefuse_sim::motion::MAX_RATE, duration: 0.1 };
    let rec = ratefuse_sim::simulate(&profile, &motion, Scenario::RandomOnly, 0.1, 1).unwrap();
    assert!(rec.centripetal.values().iter().all(|v| v.is_finite()));
    assert!(rec.to_csv_writer(Vec::new(), "out.csv").is_ok());
}
