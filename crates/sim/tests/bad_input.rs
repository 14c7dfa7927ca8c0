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
    assert_eq!(w.screen.non_finite, [10, 0, 0]);
    assert!(w.gyro_ml.is_some());
    assert_eq!(w.check.unwrap().excluded, [false; 3]);
    holds_the_truth(&w);
    // infinities in the centripetal stream
    let mut rec = window();
    rec.centripetal = set_values(&rec.centripetal, |i, x| match i {
        3 => f64::INFINITY,
        7 | 8 => f64::NEG_INFINITY,
        _ => x,
    });
    let w = pipeline().run(&rec, 0.1);
    assert_eq!(w.screen.non_finite, [0, 0, 3]);
    assert!(w.centripetal_ml.is_some());
    holds_the_truth(&w);
    // a gyro stream that is all NaN: no gyro estimate, the others fused
    let mut rec = window();
    rec.gyro = set_values(&rec.gyro, |_, _| f64::NAN);
    let w = pipeline().run(&rec, 0.1);
    assert_eq!(w.screen.non_finite, [100, 0, 0]);
    assert!(w.gyro_ml.is_none() && w.ml_fusion.is_some());
    assert_eq!(w.ml_weights[0], 0.0);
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
    assert_eq!(w.screen.stuck, [0, 0, 49]);
    assert!(w.check.unwrap().excluded[2]);
    holds_the_truth(&w);
}

#[test]
fn stuck_outputs() {
    // centripetal (d / sigma = 0.25: a repeat has probability 0.2): the repeats are dropped
    let w = with_fault(Sensor::Centripetal, FaultKind::Stuck);
    assert_eq!(w.screen.stuck, [0, 0, 49]);
    holds_the_truth(&w);
    // the default gyro (d / sigma = 3: repeats are likely) is not screened; at a constant rate
    // its frozen reading is close to the truth, and the fusion stays right
    let w = with_fault(Sensor::Gyro, FaultKind::Stuck);
    assert_eq!(w.screen.stuck, [0, 0, 0]);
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

/// The `mean` method (the arithmetic mean of the ML rates) filters a non-finite rate but not a
/// non-finite variance: a centripetal rate of exactly 0 makes its systematic budget
/// (`inv_rate / omega`) infinite, and `WindowResult::mean` is `Some` with an infinite variance
/// (the other methods go through a check that refuses it). The CLI and Python tables print
/// only the mean's rate.
#[test]
fn known_gap_the_mean_method_can_carry_an_infinite_variance() {
    let mut one = Recording::new("x", 1 << 20, 0.25);
    one.gyro.push(0.0, 0.1);
    one.centripetal.push(0.0, 0.0);
    let m = pipeline().run(&one, 0.1).mean.unwrap();
    assert!(m.rate.is_finite() && m.variance.is_infinite(), "{m:?}");
}

/// Two encoder samples with the same timestamp pass the CSV reader (equal times are allowed in
/// a recording) but not the encoder's ML, which refuses them (`NonIncreasingTime`): the
/// pipeline then has no encoder ML for the window, and nothing says why (the screen counts
/// nothing, no error). The least-squares baseline still answers.
#[test]
fn known_gap_duplicated_encoder_timestamps_drop_the_encoder_silently() {
    let head = "# counts_per_revolution = 1000\n# radius_m = 0.25\ntime_s,sensor,value\n";
    let r = read(&format!("{head}0.0,encoder,1\n0.0,encoder,2\n0.001,encoder,3\n")).unwrap();
    assert_eq!(r.encoder.times(), &[0.0, 0.0, 0.001]);
    let mut rec = window();
    let mut t = rec.encoder.times().to_vec();
    t[5] = t[4];
    rec.encoder = Samples::from_parts(t, rec.encoder.values().to_vec()).unwrap();
    let w = pipeline().run(&rec, 0.1);
    assert!(w.encoder_ml.is_none() && w.encoder_ls.is_some());
    assert!(!w.screen.any());
}

/// A gyro stream of 1e300 (finite, so the CSV reader and the screen accept it; all equal, so
/// no sample is an outlier of the window) gives a gyro ML of 1e300 rad/s, and the fusion of it
/// overflows (the core's `fuse` returns an infinite rate, see
/// crates/core/tests/bad_input.rs): the ML fusion and the checked fusion are both `None` for
/// the window, instead of the gyro being set aside.
#[test]
fn known_gap_a_huge_reading_stops_the_fusion() {
    let mut rec = window();
    rec.gyro = set_values(&rec.gyro, |_, _| 1e300);
    let w = pipeline().run(&rec, 0.1);
    assert!(!w.screen.any());
    assert_eq!(w.gyro_ml.unwrap().rate, 1e300);
    assert!(w.ml_fusion.is_none() && w.checked.is_none());
    let c = w.check.unwrap();
    assert!(c.rate.is_infinite() && c.excluded == [false; 3], "{c:?}");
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

/// Invalid UTF-8 in a row: the error has the right line (5), but carries the csv crate's own
/// position too, counted from the first row ("line 2"), so the message names two lines.
#[test]
fn known_gap_invalid_utf8_names_two_different_lines() {
    let mut bytes = format!("{HEAD}0.0,gyro,1.0\n0.1,gyro,").into_bytes();
    bytes.extend_from_slice(&[0xff, 0xfe, b'\n']);
    let error = Recording::from_csv_reader(Cursor::new(bytes), "log.csv").unwrap_err();
    let text = error.to_string();
    assert_eq!(error.line, Some(5));
    assert!(text.starts_with("log.csv:5: CSV parse error"), "{text}");
    assert!(text.contains("line 2") && text.contains("invalid utf-8"), "{text}");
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

/// A missing top-level field: serde reports it at the start of the document, and the error is
/// attributed to whatever key is there. In a calibration (which starts with `format = ...`) a
/// missing `radius` reads "cal.toml:1: format: missing field `radius`", naming the wrong
/// field; a stand profile (which starts with comments) gets line 1 and no field. A missing
/// field inside a table is right: the table's line and name.
#[test]
fn known_gap_a_missing_top_level_field_is_attributed_to_the_first_key() {
    let bad = calibration_text().replacen("radius = 0.25\n", "", 1);
    let error = Calibration::from_toml_str(&bad, "cal.toml").unwrap_err();
    assert_eq!(error.to_string(), "cal.toml:1: format: missing field `radius`");
    let stand =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../stands/default.toml"))
            .unwrap();
    let error =
        StandProfile::from_toml_str(&stand.replacen("radius = 0.25", "", 1), "s.toml").unwrap_err();
    assert_eq!(error.to_string(), "s.toml:1: missing field `radius`");
    let bad = stand.replacen("nonlinearity_ppm = 10.0", "", 1);
    let error = StandProfile::from_toml_str(&bad, "s.toml").unwrap_err();
    assert_eq!(
        error.to_string(),
        format!("s.toml:{}: gyro: missing field `nonlinearity_ppm`", line_of(&bad, "[gyro]"))
    );
}

/// A constant rate of 1e300 rad/s passes the motion's check (finite) and the simulated
/// centripetal output (`omega^2 R`) overflows: `simulate` returns `Ok` with NaN samples. Only
/// the CSV writer refuses them (naming the output, not the rate).
#[test]
fn known_gap_simulating_an_absurd_rate_gives_nan_samples() {
    let motion = Motion::Constant { rate: 1e300, duration: 0.1 };
    let rec =
        ratefuse_sim::simulate(&StandProfile::default(), &motion, Scenario::RandomOnly, 0.1, 1)
            .unwrap();
    assert!(rec.centripetal.values().iter().all(|v| v.is_nan()));
    assert!(rec.gyro.values().iter().all(|v| v.is_finite()));
    let error = rec.to_csv_writer(Vec::new(), "out.csv").unwrap_err();
    assert_eq!(
        error.to_string(),
        "out.csv: value: acc_centripetal sample 0: value must be finite, got NaN"
    );
}
