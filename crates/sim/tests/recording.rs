//! The CSV recording format: bit-exact round trips, errors that name file, line and field for
//! every malformed row, and no partial file on error.

use std::fs;
use std::io::Cursor;

use ratefuse_sim::{Motion, Recording, Scenario, StandProfile, simulate};

fn read_str(text: &str) -> Result<Recording, ratefuse_sim::recording::RecordingError> {
    Recording::from_csv_reader(Cursor::new(text.as_bytes()), "log.csv")
}

fn assert_bit_exact(a: &Recording, b: &Recording) {
    assert!(a.same_bits(b), "not bit-exact:\n{a:?}\nvs\n{b:?}");
}

#[test]
fn simulated_recording_round_trips_bit_exact() {
    let profile = StandProfile::default();
    let motion =
        Motion::Sine { mean: 1.0, amplitude: 3.0, frequency: 0.7, phase: 0.2, duration: 2.0 };
    let recording = simulate(&profile, &motion, Scenario::WithSystematic, 2.0, 17).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.csv");
    recording.write_csv(&path).unwrap();
    let back = Recording::read_csv(&path).unwrap();
    assert_bit_exact(&recording, &back);
    assert_eq!(back.metadata["source"], "simulated");
    // only the file itself is left in the directory (the temporary was renamed)
    let names: Vec<_> = fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("run.csv")]);
}

#[test]
fn awkward_values_round_trip_bit_exact() {
    let mut recording = Recording::new("bench 3", 1 << 23, 0.2512345678901234);
    recording.metadata.insert("operator".into(), "A. N. Other".into());
    recording.metadata.insert("date".into(), "2024-05-01".into());
    for (i, c) in [i64::MIN, -1, 0, 1 << 31, i64::MAX].into_iter().enumerate() {
        recording.encoder.push(i as f64 * 0.1, c);
    }
    let values =
        [0.1, -0.0, 5e-324, f64::MAX, -f64::MIN_POSITIVE, 1.0 / 3.0, 1e-300, 123456789.125];
    for (i, v) in values.into_iter().enumerate() {
        recording.gyro.push(1e-3 * i as f64, v);
        recording.centripetal.push(0.5, v); // equal times are allowed
        recording.tangential.push(1e20 + i as f64 * 1e5, -v);
    }
    let mut bytes = Vec::new();
    recording.to_csv_writer(&mut bytes, "mem").unwrap();
    let back = Recording::from_csv_reader(Cursor::new(&bytes), "mem").unwrap();
    assert_bit_exact(&recording, &back);
    // and the comparison sees one bit: -0.0 against 0.0, a count, the radius
    let mut zero = recording.clone();
    zero.gyro = ratefuse_sim::Samples::from_parts(
        zero.gyro.iter().map(|(t, _)| t).collect(),
        zero.gyro.iter().map(|(_, v)| if v == 0.0 { 0.0 } else { v }).collect(),
    )
    .unwrap();
    assert!(!recording.same_bits(&zero));
    let mut count = recording.clone();
    count.encoder.push(1.0, 7);
    assert!(!recording.same_bits(&count));
    let mut radius = recording.clone();
    radius.radius = f64::from_bits(radius.radius.to_bits() ^ 1);
    assert!(!recording.same_bits(&radius));
}

#[test]
fn reads_the_documented_example() {
    let text = "\
# format = ratefuse-recording 1
# profile = default
# counts_per_revolution = 8388608
# radius_m = 0.25
# a free comment, no key
# date = 2024-05-01

time_s,sensor,value
0.0,encoder,2147483648
0.0,gyro,0.00012
0.002,acc_centripetal,0.0005
# a comment between rows
0.001,encoder,2147483650
0.002,acc_tangential,-0.0003
";
    let r = read_str(text).unwrap();
    assert_eq!(r.profile, "default");
    assert_eq!(r.counts_per_revolution, 8_388_608);
    assert_eq!(r.radius, 0.25);
    assert_eq!(r.metadata.get("date").map(String::as_str), Some("2024-05-01"));
    assert_eq!(r.encoder.values(), &[2_147_483_648, 2_147_483_650]);
    assert_eq!(r.encoder.times(), &[0.0, 0.001]);
    assert_eq!(r.gyro.values(), &[0.00012]);
    assert_eq!(r.centripetal.values(), &[0.0005]);
    assert_eq!(r.tangential.values(), &[-0.0003]);
    // encoder angles relative to the first count
    let angles = r.encoder_angles();
    assert_eq!(angles[0], 0.0);
    assert!((angles[1] - 2.0 * std::f64::consts::TAU / 8_388_608.0).abs() < 1e-18);
}

const HEAD: &str = "# counts_per_revolution = 1000\n# radius_m = 0.25\ntime_s,sensor,value\n";

/// Each malformed row gives an error naming the file, the line and the field.
#[test]
fn malformed_rows_name_line_and_field() {
    let cases: &[(&str, &str)] = &[
        ("0.0,gyro,abc", "log.csv:5: value: not a number: `abc`"),
        ("zero,gyro,1.0", "log.csv:5: time_s: not a number: `zero`"),
        ("0.0,gyro,NaN", "log.csv:5: value: must be finite, got NaN"),
        ("0.0,gyro,inf", "log.csv:5: value: must be finite, got inf"),
        ("inf,gyro,1.0", "log.csv:5: time_s: must be finite, got inf"),
        (
            "0.0,magnetometer,1.0",
            "log.csv:5: sensor: unknown sensor `magnetometer` (expected encoder, gyro, \
             acc_centripetal or acc_tangential)",
        ),
        ("0.0,gyro", "log.csv:5: expected 3 columns (time_s,sensor,value), got 2"),
        ("0.0,gyro,1.0,2.0", "log.csv:5: expected 3 columns (time_s,sensor,value), got 4"),
        ("0.0,encoder,12.5", "log.csv:5: value: encoder count must be an integer, got `12.5`"),
        ("0.0,encoder,12e3", "log.csv:5: value: encoder count must be an integer, got `12e3`"),
        ("0.0,encoder,twelve", "log.csv:5: value: not an integer count: `twelve`"),
        (
            "0.0,encoder,99999999999999999999",
            "log.csv:5: value: encoder count must be an integer, got `99999999999999999999`",
        ),
    ];
    for (row, expected) in cases {
        let text = format!("{HEAD}0.0,acc_tangential,0.0\n{row}\n1.0,gyro,0.0\n");
        let error = read_str(&text).unwrap_err();
        assert_eq!(error.to_string(), *expected, "row `{row}`");
        assert_eq!(error.line, Some(5));
    }
}

#[test]
fn decreasing_time_names_both_lines() {
    let text = format!("{HEAD}0.5,gyro,1.0\n0.4,encoder,3\n0.6,gyro,1.0\n0.55,gyro,1.0\n");
    let error = read_str(&text).unwrap_err();
    assert_eq!(
        error.to_string(),
        "log.csv:7: time_s: time goes back for gyro: 0.55 after 0.6 (line 6)"
    );
    assert_eq!(error.field.as_deref(), Some("time_s"));
}

#[test]
fn line_numbers_count_comments_and_blank_lines() {
    let text = format!("{HEAD}0.0,gyro,1.0\n\n# note\n0.1,gyro,x\n");
    let error = read_str(&text).unwrap_err();
    assert_eq!(error.line, Some(7), "{error}");
}

#[test]
fn line_numbers_are_right_with_crlf_line_ends() {
    let text =
        format!("{HEAD}0.0,gyro,1.0\n\n# note\n0.1,gyro,2.0\n0.2,gyro,x\n").replace('\n', "\r\n");
    let error = read_str(&text).unwrap_err();
    assert_eq!(error.line, Some(8), "{error}");
    let good = format!("{HEAD}0.0,gyro,1.0\n0.1,encoder,7\n").replace('\n', "\r\n");
    let r = read_str(&good).unwrap();
    assert_eq!(r.gyro.values(), &[1.0]);
    assert_eq!(r.encoder.values(), &[7]);
    assert_eq!(r.counts_per_revolution, 1000);
}

#[test]
fn bad_header_and_metadata_are_errors() {
    let error = read_str("# counts_per_revolution = 1000\n# radius_m = 0.25\ntime,sensor,value\n")
        .unwrap_err();
    assert_eq!(
        error.to_string(),
        "log.csv:3: expected the header `time_s,sensor,value`, got `time,sensor,value`"
    );
    // a header of another format: the hint that names the column map
    let error =
        read_str("# counts_per_revolution = 1000\n# radius_m = 0.25\nt_ms,enc,gyro\n").unwrap_err();
    assert_eq!(
        error.to_string(),
        "log.csv:3: expected the header `time_s,sensor,value`, got `t_ms,enc,gyro` (a wide log, \
         a column per sensor? it is read through a column map: `--columns MAP.toml` on the \
         command line, `columns=` in Python; crates/sim/RECORDING.md, \"Wide logs\")"
    );
    let error = read_str("# radius_m = 0.25\ntime_s,sensor,value\n").unwrap_err();
    assert_eq!(
        error.to_string(),
        "log.csv:2: counts_per_revolution: missing metadata line `# counts_per_revolution = N` \
         before the header"
    );
    let error = read_str("# counts_per_revolution = -5\n# radius_m = 0.25\ntime_s,sensor,value\n")
        .unwrap_err();
    assert_eq!(
        error.to_string(),
        "log.csv:1: counts_per_revolution: must be a positive integer, got `-5`"
    );
    let error =
        read_str("# counts_per_revolution = 5\n# radius_m = 0\ntime_s,sensor,value\n").unwrap_err();
    assert_eq!(error.to_string(), "log.csv:2: radius_m: must be positive, got 0");
    let error = read_str(
        "# counts_per_revolution = 5\n# radius_m = 1\n# radius_m = 2\ntime_s,sensor,value\n",
    )
    .unwrap_err();
    assert_eq!(error.to_string(), "log.csv:3: radius_m: duplicate metadata key (first on line 2)");
    let error =
        read_str("# format = ratefuse-recording 2\n# counts_per_revolution = 5\n# radius_m = 1\ntime_s,sensor,value\n")
            .unwrap_err();
    assert_eq!(error.field.as_deref(), Some("format"));
    assert_eq!(error.line, Some(1));
    let error = read_str("# counts_per_revolution = 5\n").unwrap_err();
    assert_eq!(error.to_string(), "log.csv: no header line `time_s,sensor,value`");
}

#[test]
fn reading_a_missing_file_names_it() {
    let error = Recording::read_csv("/nonexistent/dir/log.csv").unwrap_err();
    assert!(error.to_string().starts_with("/nonexistent/dir/log.csv: "), "{error}");
    assert!(std::error::Error::source(&error).is_some());
}

#[test]
fn no_partial_file_on_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.csv");

    // a value that cannot be written: nothing appears
    let mut bad = Recording::new("x", 100, 0.25);
    bad.gyro.push(0.0, 1.0);
    bad.gyro.push(0.001, f64::NAN);
    let error = bad.write_csv(&path).unwrap_err();
    assert_eq!(error.field.as_deref(), Some("value"), "{error}");
    assert!(fs::read_dir(dir.path()).unwrap().next().is_none(), "a file was left behind");

    // times out of order: nothing appears
    let mut bad = Recording::new("x", 100, 0.25);
    bad.encoder.push(1.0, 1);
    bad.encoder.push(0.5, 2);
    assert!(bad.write_csv(&path).is_err());
    assert!(fs::read_dir(dir.path()).unwrap().next().is_none());

    // an existing file is kept as it was when a later write fails
    let mut good = Recording::new("x", 100, 0.25);
    good.gyro.push(0.0, 1.0);
    good.write_csv(&path).unwrap();
    let before = fs::read(&path).unwrap();
    let mut bad_meta = good.clone();
    bad_meta.metadata.insert("radius_m".into(), "3".into()); // reserved key
    assert!(bad_meta.write_csv(&path).is_err());
    let mut bad_meta = good.clone();
    bad_meta.metadata.insert("note".into(), "two\nlines".into());
    assert!(bad_meta.write_csv(&path).is_err());
    assert_eq!(fs::read(&path).unwrap(), before);
    assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);

    // a directory that does not exist: an error, no file
    let missing = dir.path().join("no/such/dir/out.csv");
    let error = good.write_csv(&missing).unwrap_err();
    assert!(error.to_string().starts_with(&missing.display().to_string()), "{error}");
    assert!(!missing.exists());
}
