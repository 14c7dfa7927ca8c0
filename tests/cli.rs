//! The `ratefuse` command line end to end: outputs, determinism across thread counts, and
//! errors that name the file, the line and the field and leave no partial output.

use std::path::Path;
use std::process::Command;

fn ratefuse() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ratefuse"))
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned())).collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn reproduce_writes_five_outputs_identically_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let mut tables = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("t{threads}"));
        let st = ratefuse()
            .args(["reproduce", "--quick", "--trials", "12", "--seed", "5", "--quiet", "--out"])
            .arg(&out)
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
        assert_eq!(
            files(&out),
            ["fig2.png", "fig3.png", "methods.csv", "per_sensor.csv", "summary.md"]
        );
        let methods = std::fs::read_to_string(out.join("methods.csv")).unwrap();
        let sensors = std::fs::read_to_string(out.join("per_sensor.csv")).unwrap();
        assert!(methods.starts_with("scenario,window_s,rate_deg_s,method,rms_error_deg_s"));
        assert!(
            sensors.starts_with("scenario,window_s,rate_deg_s,sensor,estimator,rms_error_deg_s")
        );
        for m in ["ml_fusion", "switching", "mean", "ivw_classical", "kalman", "crlb"] {
            assert!(methods.contains(&format!(",{m},")), "{m} missing");
        }
        tables.push((methods, sensors));
    }
    assert_eq!(tables[0], tables[1], "tables differ between 1 and 2 threads");
}

#[test]
fn malformed_recording_names_the_line_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("r.csv");
    let out = dir.path().join("est.csv");
    let st =
        ratefuse().args(["simulate", "--duration", "0.3", "--out"]).arg(&rec).output().unwrap();
    assert!(st.status.success());
    let text = std::fs::read_to_string(&rec).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let bad_line = lines.len() - 3;
    let time = lines[bad_line].split(',').next().unwrap().to_owned();
    let broken = format!("{time},gyro,not-a-number");
    lines[bad_line] = &broken;
    std::fs::write(&rec, lines.join("\n")).unwrap();
    let st = ratefuse().arg("estimate").arg(&rec).arg("--out").arg(&out).output().unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains(&format!("r.csv:{}", bad_line + 1)), "{err}");
    assert!(err.contains("value"), "{err}");
    assert!(!out.exists());
}

#[test]
fn malformed_stand_profile_names_the_field_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let stand = dir.path().join("bad.toml");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/stands/default.toml"))
        .unwrap();
    std::fs::write(&stand, text.replace("sigma = 2.0e-5", "sigma = -2.0e-5")).unwrap();
    let out = dir.path().join("res");
    let st = ratefuse()
        .args(["reproduce", "--quick", "--stand"])
        .arg(&stand)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(err.contains("bad.toml:") && err.contains("gyro.sigma"), "{err}");
    assert!(!out.exists() || files(&out).is_empty());
}

#[test]
fn estimate_and_calibrate_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n);
    let sim = |name: &str, rate: &str, dur: &str, seed: &str| {
        let st = ratefuse()
            .args([
                "simulate",
                "--scenario",
                "random_only",
                "--rate",
                rate,
                "--duration",
                dur,
                "--seed",
                seed,
                "--out",
            ])
            .arg(p(name))
            .output()
            .unwrap();
        assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    };
    sim("rest.csv", "0", "5", "1");
    for (i, r) in ["-20", "-5", "5", "20"].iter().enumerate() {
        sim(&format!("r{i}.csv"), r, "2", &format!("{}", i + 2));
    }
    let mut cmd = ratefuse();
    cmd.arg("calibrate").arg("--static").arg(p("rest.csv"));
    for (i, r) in ["-20", "-5", "5", "20"].iter().enumerate() {
        cmd.arg("--rotation").arg(format!("{}={r}", p(&format!("r{i}.csv")).display()));
    }
    let st = cmd.arg("--out").arg(p("cal.toml")).output().unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    assert!(std::fs::read_to_string(p("cal.md")).unwrap().contains("scale factor"));
    sim("run.csv", "3", "1", "9");
    let st = ratefuse()
        .arg("estimate")
        .arg(p("run.csv"))
        .arg("--calibration")
        .arg(p("cal.toml"))
        .args(["--window", "0.1", "--out"])
        .arg(p("est.csv"))
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let table = std::fs::read_to_string(p("est.csv")).unwrap();
    let rows: Vec<&str> = table.lines().skip(1).collect();
    assert_eq!(rows.len(), 10);
    // the fused rate is within 5 standard errors of the true 3 deg/s in every window
    for r in rows {
        let c: Vec<&str> = r.split(',').collect();
        let (f, se): (f64, f64) = (c[8].parse().unwrap(), c[9].parse().unwrap());
        assert!((f - 3.0).abs() < 5.0 * se, "{r}");
    }
}

/// Without `--calibration`, `estimate` uses the study calibration of the scenario the
/// recording's metadata names (with_systematic when it names none) and says so on stderr; the
/// table is the one that calibration, passed explicitly, gives.
#[test]
fn estimate_without_calibration_follows_the_recordings_scenario_and_says_so() {
    use ratefuse_sim::defaults::CALIBRATION_SEED;
    use ratefuse_sim::experiment::study_calibration;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("est.csv");
    let note = |scenario: &str, why: &str| {
        format!(
            "no --calibration: using the study calibration of stand \"default\", scenario \
             {scenario} ({why})"
        )
    };
    let stderr = |st: &std::process::Output| String::from_utf8_lossy(&st.stderr).into_owned();
    let profile = ratefuse_sim::StandProfile::default();
    for scenario in [ratefuse_sim::Scenario::RandomOnly, ratefuse_sim::Scenario::WithSystematic] {
        let name = scenario.name();
        let rec = simulated(dir.path(), &format!("{name}.csv"), &["--scenario", name]);
        let st = estimate(&rec, &out, &[]);
        assert!(st.status.success(), "{}", stderr(&st));
        assert!(
            stderr(&st).contains(&note(name, "from the recording's metadata")),
            "{}",
            stderr(&st)
        );
        let default_table = std::fs::read_to_string(&out).unwrap();
        // the same calibration, passed explicitly: the same table, and no note
        let cal = dir.path().join(format!("{name}.toml"));
        let text = study_calibration(&profile, scenario, CALIBRATION_SEED)
            .unwrap()
            .to_toml_string()
            .unwrap();
        std::fs::write(&cal, text).unwrap();
        let st = estimate(&rec, &out, &["--calibration", cal.to_str().unwrap()]);
        assert!(st.status.success(), "{}", stderr(&st));
        assert!(!stderr(&st).contains("no --calibration"), "{}", stderr(&st));
        assert_eq!(std::fs::read_to_string(&out).unwrap(), default_table, "{name}");
    }
    // a recording whose metadata names no scenario (a real stand's log), or one it does not know
    let rec = simulated(dir.path(), "unnamed.csv", &["--scenario", "random_only"]);
    rewrite(&rec, |_, l| (!l.starts_with("# scenario =")).then(|| l.to_owned()));
    let st = estimate(&rec, &out, &[]);
    assert!(st.status.success(), "{}", stderr(&st));
    let why = "the default: the recording's metadata names no scenario";
    assert!(stderr(&st).contains(&note("with_systematic", why)), "{}", stderr(&st));
    rewrite(&rec, |i, l| Some(if i == 1 { format!("{l}\n# scenario = both") } else { l.into() }));
    let st = estimate(&rec, &out, &[]);
    assert!(st.status.success(), "{}", stderr(&st));
    let why = "the default: the recording's metadata names an unknown scenario";
    assert!(stderr(&st).contains(&note("with_systematic", why)), "{}", stderr(&st));
}

// ---------------------------------------------------------------------------------------------
// The bad-input catalogue (docs/bad-input.md): what the CLI does with each malformed input.
// Tests named `known_gap_*` would pin behaviour that is weaker than it should be (the doc's
// "Known gaps"): fixing the gap fails the test, and the doc's row is updated with it. None is
// left here.

/// `ratefuse simulate` of `args` into `dir/name` (0.3 s at the default 10 deg/s unless `args`
/// say otherwise).
fn simulated(dir: &Path, name: &str, args: &[&str]) -> std::path::PathBuf {
    let path = dir.join(name);
    let st = ratefuse()
        .args(["simulate", "--duration", "0.3", "--seed", "4"])
        .args(args)
        .arg("--out")
        .arg(&path)
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    path
}

/// Rewrites a text file line by line: `f(1-based line number, line)` gives the new line, or
/// `None` to drop it.
fn rewrite(path: &Path, mut f: impl FnMut(usize, &str) -> Option<String>) {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<String> = text.lines().enumerate().filter_map(|(i, l)| f(i + 1, l)).collect();
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

/// The 1-based line of the first line of `path` that starts with `prefix`.
fn first_line(path: &Path, prefix: &str) -> usize {
    std::fs::read_to_string(path).unwrap().lines().position(|l| l.starts_with(prefix)).unwrap() + 1
}

/// `ratefuse estimate REC --out OUT` with `args`.
fn estimate(rec: &Path, out: &Path, args: &[&str]) -> std::process::Output {
    ratefuse().arg("estimate").arg(rec).arg("--out").arg(out).args(args).output().unwrap()
}

/// The cells of column `name` of an estimate table, one per window.
fn column(table: &str, name: &str) -> Vec<String> {
    let mut lines = table.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == name).unwrap();
    lines.map(|l| l.split(',').nth(k).unwrap().to_owned()).collect()
}

fn failed_with(st: &std::process::Output, fragments: &[&str]) {
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(!st.status.success(), "succeeded: {err}");
    for f in fragments {
        assert!(err.contains(f), "`{f}` not in: {err}");
    }
}

#[test]
fn malformed_csv_rows_name_the_line_and_write_nothing() {
    type Edit = fn(&str) -> Option<String>;
    let dir = tempfile::tempdir().unwrap();
    let good = simulated(dir.path(), "good.csv", &[]);
    let header = first_line(&good, "time_s,");
    // the second gyro row (the first has no predecessor to go back from)
    let gyro = first_line(&good, "0.001,gyro,");
    // (what the bad line becomes, the line it is on, what the error must say)
    let cases: [(Edit, usize, &str); 7] = [
        (|l| Some(l.replacen(",gyro,", ",gyro,x", 1)), gyro, "value: not a number"),
        (
            |l| Some(format!("{},gyro,NaN", l.split(',').next().unwrap())),
            gyro,
            "value: must be finite, got NaN",
        ),
        (
            |l| Some(format!("{},gyro", l.split(',').next().unwrap())),
            gyro,
            "expected 3 columns (time_s,sensor,value), got 2",
        ),
        (|_| Some("-1.0,gyro,0.1".to_owned()), gyro, "time_s: time goes back for gyro"),
        (
            |l| Some(l.replacen(",gyro,", ",magnetometer,", 1)),
            gyro,
            "sensor: unknown sensor `magnetometer`",
        ),
        (
            |_| Some("time,sensor,value".to_owned()),
            header,
            "expected the header `time_s,sensor,value`",
        ),
        (|_| None, 3, "counts_per_revolution: missing metadata line"),
    ];
    for (i, (edit, line, message)) in cases.into_iter().enumerate() {
        let rec = dir.path().join(format!("r{i}.csv"));
        std::fs::copy(&good, &rec).unwrap();
        rewrite(&rec, |n, l| if n == line { edit(l) } else { Some(l.to_owned()) });
        let out = dir.path().join(format!("est{i}.csv"));
        let st = estimate(&rec, &out, &[]);
        // a dropped metadata line moves the header up by one: the error is at the header
        let at = if line == 3 { header - 1 } else { line };
        failed_with(&st, &[&format!("r{i}.csv:{at}: "), message]);
        assert!(!out.exists(), "{message}: an output file was written");
    }
    // an existing output is left as it was
    let out = dir.path().join("kept.csv");
    std::fs::write(&out, "old\n").unwrap();
    let st = estimate(&dir.path().join("r0.csv"), &out, &[]);
    failed_with(&st, &["value: not a number"]);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old\n");
    assert_eq!(files(dir.path()).iter().filter(|f| f.contains(".tmp")).count(), 0);
}

#[test]
fn bad_window_is_an_error_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let rec = simulated(dir.path(), "r.csv", &[]);
    let out = dir.path().join("est.csv");
    for (w, shown) in [("0", "0"), ("-1", "-1"), ("nan", "NaN"), ("inf", "inf")] {
        let st = estimate(&rec, &out, &[&format!("--window={w}")]);
        failed_with(&st, &[&format!("--window must be a positive number of seconds, got {shown}")]);
        assert!(!out.exists());
    }
    let st = estimate(&rec, &out, &["--window", "abc"]);
    failed_with(&st, &["invalid value 'abc' for '--window <WINDOW>'"]);
    assert!(!out.exists());
}

#[test]
fn malformed_calibration_names_the_line_and_field_and_writes_nothing() {
    use ratefuse_sim::calibration::Calibration;
    let dir = tempfile::tempdir().unwrap();
    let rec = simulated(dir.path(), "r.csv", &[]);
    let m = ratefuse_core::GaussMixture::<f64, 5>::new(&[0.5, 0.5], &[-0.25, 0.25], &[0.2, 0.2])
        .unwrap();
    let good = Calibration::from_profile(
        &ratefuse_sim::StandProfile::default(),
        ratefuse_sim::Scenario::WithSystematic,
        &m,
    )
    .to_toml_string()
    .unwrap();
    let cal = dir.path().join("cal.toml");
    std::fs::write(&cal, &good).unwrap();
    let out = dir.path().join("est.csv");
    let st = estimate(&rec, &out, &["--calibration", cal.to_str().unwrap()]);
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    std::fs::remove_file(&out).unwrap();
    let line_of =
        |text: &str, needle: &str| text[..text.find(needle).unwrap()].matches('\n').count() + 1;
    for (old, new, message) in [
        ("sigma = 0.00002", "sigma = -0.00002", "gyro.sigma: must be positive, got -0.00002"),
        ("scale_factor = 1.0", "scale_factor = \"one\"", "gyro.scale_factor: invalid type: string"),
        ("radius = 0.25", "radius = 0.25\nradiuss = 1", "radiuss: unknown field `radiuss`"),
    ] {
        let bad = good.replacen(old, new, 1);
        std::fs::write(&cal, &bad).unwrap();
        let st = estimate(&rec, &out, &["--calibration", cal.to_str().unwrap()]);
        let at = line_of(&bad, new.lines().last().unwrap());
        failed_with(&st, &[&format!("cal.toml:{at}: {message}")]);
        assert!(!out.exists());
    }
    let w = good.find("weights = [").unwrap();
    let bad = format!("{}{}", &good[..w], good[w..].replacen("0.5,", "0.6,", 1));
    std::fs::write(&cal, &bad).unwrap();
    let st = estimate(&rec, &out, &["--calibration", cal.to_str().unwrap()]);
    let at = line_of(&bad, "[encoder]");
    failed_with(
        &st,
        &[&format!("cal.toml:{at}: encoder.weights/means/sigmas: weights must sum to 1")],
    );
    assert!(!out.exists());
}

#[test]
fn simulate_and_calibrate_reject_bad_arguments_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.csv");
    for (args, message) in [
        (&["--rate", "nan"][..], "--rate NaN (deg/s): motion.rate: must be finite, got NaN"),
        (
            &["--duration", "0"],
            "--duration 0: motion.duration: must be a positive number of seconds, got 0",
        ),
        (&["--duration", "nan"], "motion.duration: must be a positive number of seconds, got NaN"),
        (&["--scenario", "both"], "--scenario: unknown scenario `both`"),
    ] {
        let st = ratefuse().arg("simulate").args(args).arg("--out").arg(&out).output().unwrap();
        failed_with(&st, &[message]);
        assert!(!out.exists());
    }
    let rest = simulated(dir.path(), "rest.csv", &["--rate", "0"]);
    let rest = rest.to_str().unwrap();
    let cal = dir.path().join("cal.toml");
    for (rotations, message) in [
        (
            vec![format!("{rest}=fast")],
            format!("--rotation {rest}=fast: rate \"fast\" is not a number"),
        ),
        (vec!["nopath".to_owned()], "--rotation nopath: expected PATH=RATE_DEG_S".to_owned()),
        (vec![format!("{rest}=1")], "need at least 3 rotations".to_owned()),
    ] {
        let mut cmd = ratefuse();
        cmd.args(["calibrate", "--static", rest]);
        for r in &rotations {
            cmd.arg("--rotation").arg(r);
        }
        let st = cmd.arg("--out").arg(&cal).output().unwrap();
        failed_with(&st, &[&message]);
        assert!(!cal.exists() && !cal.with_extension("md").exists());
    }
}

/// `simulate --rate 1e300` (deg/s) is refused by the motion's check (at most 1e4 rad/s, where
/// every simulated output is finite), naming `--rate` in its own units and the bound; no file.
#[test]
fn simulating_an_absurd_rate_is_refused_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.csv");
    for (rate, shown) in [("1e300", "1e300"), ("-6e5", "-600000")] {
        let st = ratefuse()
            .args(["simulate", "--rate", rate, "--duration", "0.1", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        failed_with(
            &st,
            &[&format!(
                "--rate {shown} (deg/s): motion.rate: must be at most 1e4 rad/s in magnitude"
            )],
        );
        assert!(!out.exists());
    }
    // 5e5 deg/s (8727 rad/s) is inside the bound
    simulated(dir.path(), "fast.csv", &["--rate", "5e5"]);
}

/// A recording with a header and no rows is an error naming the file, and no table is written.
#[test]
fn a_recording_with_no_samples_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let rec = simulated(dir.path(), "r.csv", &[]);
    let header = first_line(&rec, "time_s,");
    rewrite(&rec, |n, l| (n <= header).then(|| l.to_owned()));
    let out = dir.path().join("est.csv");
    let st = estimate(&rec, &out, &[]);
    failed_with(&st, &["r.csv: the recording has no samples"]);
    assert!(!out.exists());
    // tangential samples alone: none of the streams the estimate uses
    let only = simulated(dir.path(), "t.csv", &[]);
    rewrite(&only, |_, l| {
        (!l.contains(",gyro,") && !l.contains(",encoder,") && !l.contains(",acc_centripetal,"))
            .then(|| l.to_owned())
    });
    let st = estimate(&only, &out, &[]);
    failed_with(&st, &["t.csv: the recording has no gyro, encoder or centripetal samples"]);
    assert!(!out.exists());
}

/// A recording of another stand than the calibration's (another encoder resolution, another
/// radius) is refused, naming both values, rather than read at the wrong scale: its encoder's
/// rate would be off by the ratio of the resolutions (here 2, fused against a gyro that says
/// the truth: 1.27 deg/s for 1 deg/s before the check). The same recording with a stand profile
/// of its resolution is estimated, and its encoder's rate is the truth's.
#[test]
fn a_recording_of_another_stand_is_refused_naming_both() {
    let dir = tempfile::tempdir().unwrap();
    let rec = simulated(dir.path(), "r.csv", &["--rate", "1", "--scenario", "random_only"]);
    // the same motion on an encoder of twice the resolution: counts doubled
    let header = first_line(&rec, "time_s,");
    rewrite(&rec, |n, l| {
        Some(if l.starts_with("# counts_per_revolution") {
            "# counts_per_revolution = 2097152".to_owned()
        } else if n > header && l.contains(",encoder,") {
            let (head, c) = l.rsplit_once(',').unwrap();
            format!("{head},{}", c.parse::<i64>().unwrap() * 2)
        } else {
            l.to_owned()
        })
    });
    let out = dir.path().join("est.csv");
    let st = estimate(&rec, &out, &[]);
    failed_with(
        &st,
        &["r.csv: the recording has an encoder of 2097152 counts per revolution", "1048576"],
    );
    assert!(!out.exists());
    // a stand profile of that encoder (64 counts a line) reads it at its scale
    let stand = dir.path().join("fine.toml");
    let default =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/stands/default.toml"));
    let text = default.unwrap().replace("interpolation = 32", "interpolation = 64");
    std::fs::write(&stand, text).unwrap();
    let st = estimate(&rec, &out, &["--stand", stand.to_str().unwrap()]);
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let table = std::fs::read_to_string(&out).unwrap();
    for cell in column(&table, "encoder_ml_deg_s") {
        let r: f64 = cell.parse().unwrap();
        // 0.1 s windows: the encoder's standard error is about 3e-4 deg/s
        assert!((r - 1.0).abs() < 5e-3, "{r}");
    }
    // another radius in the metadata
    rewrite(&rec, |_, l| {
        Some(if l.starts_with("# radius_m") { "# radius_m = 0.3".to_owned() } else { l.to_owned() })
    });
    let st = estimate(&rec, &out, &["--stand", stand.to_str().unwrap()]);
    failed_with(&st, &["the recording has its accelerometers at a radius of 0.3 m", "0.25 m"]);
    // calibrating a stand profile from another stand's recordings: refused the same way
    let plain = simulated(dir.path(), "p.csv", &["--rate", "0"]);
    let mut cmd = ratefuse();
    cmd.arg("calibrate").arg("--static").arg(&plain);
    for r in ["-5", "5", "20"] {
        cmd.arg("--rotation").arg(format!("{}={r}", plain.display()));
    }
    let cal = dir.path().join("cal.toml");
    let st = cmd.args(["--stand", stand.to_str().unwrap()]).arg("--out").arg(&cal).output();
    failed_with(
        &st.unwrap(),
        &["static recording has an encoder of 1048576 counts per revolution", "2097152"],
    );
    assert!(!cal.exists());
}

/// Two encoder rows with the same time are a valid recording (equal times are allowed), but the
/// encoder's line needs increasing times: the screen drops the second, the window's
/// `encoder_ml` cell holds the estimate from the rest, and `dropped_samples` counts it.
#[test]
fn duplicated_encoder_timestamps_are_dropped_and_counted() {
    let dir = tempfile::tempdir().unwrap();
    let rec = simulated(dir.path(), "r.csv", &[]);
    let first = first_line(&rec, "0.0,encoder,");
    let second = first_line(&rec, "0.001,encoder,");
    rewrite(&rec, |n, l| {
        Some(if n == second { l.replacen("0.001,", "0.0,", 1) } else { l.to_owned() })
    });
    assert!(first < second);
    let out = dir.path().join("est.csv");
    let st = estimate(&rec, &out, &[]);
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let table = std::fs::read_to_string(&out).unwrap();
    let enc = column(&table, "encoder_ml_deg_s");
    assert_eq!(enc.len(), 3);
    assert!(enc.iter().all(|c| (c.parse::<f64>().unwrap() - 10.0).abs() < 0.01), "{enc:?}");
    assert_eq!(column(&table, "dropped_samples"), ["1", "0", "0"]);
}

#[test]
fn saturated_gyro_is_set_aside_and_stuck_accelerometer_dropped() {
    let dir = tempfile::tempdir().unwrap();
    let rec = simulated(dir.path(), "r.csv", &[]);
    // the gyro pinned at its rail (20 rad/s) and the centripetal sensor stuck at one reading
    rewrite(&rec, |_, l| {
        Some(if l.contains(",gyro,") {
            format!("{},gyro,20.0", l.split(',').next().unwrap())
        } else if l.contains(",acc_centripetal,") {
            format!("{},acc_centripetal,0.0082", l.split(',').next().unwrap())
        } else {
            l.to_owned()
        })
    });
    let out = dir.path().join("est.csv");
    let st = estimate(&rec, &out, &[]);
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let table = std::fs::read_to_string(&out).unwrap();
    let num = |name: &str| -> Vec<f64> {
        column(&table, name).iter().map(|c| c.parse().unwrap()).collect()
    };
    let (checked, se) = (num("checked_deg_s"), num("checked_se"));
    for (k, p) in num("p_fail_gyro").into_iter().enumerate() {
        assert!(p > 0.99, "window {k}: p_fail_gyro {p}");
        assert!((checked[k] - 10.0).abs() < 5.0 * se[k], "window {k}: {} +- {}", checked[k], se[k]);
    }
    assert!(num("dropped_samples").iter().all(|&n| n >= 40.0), "{table}");
}

/// A gyro stream of 1e300 (finite, so the reader and the screen accept it) no longer
/// overflows the fusion: the `ml_fusion` and `checked` cells hold the other sensors' rate
/// (about 10 deg/s), with the gyro's weight 0 (its scale-factor budget at a rate of that order
/// is infinite).
#[test]
fn a_huge_gyro_reading_gets_no_weight() {
    let dir = tempfile::tempdir().unwrap();
    let rec = simulated(dir.path(), "r.csv", &[]);
    rewrite(&rec, |_, l| {
        Some(if l.contains(",gyro,") {
            format!("{},gyro,1e300", l.split(',').next().unwrap())
        } else {
            l.to_owned()
        })
    });
    let out = dir.path().join("est.csv");
    let st = estimate(&rec, &out, &[]);
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let table = std::fs::read_to_string(&out).unwrap();
    let num = |name: &str| -> Vec<f64> {
        column(&table, name).iter().map(|c| c.parse().unwrap()).collect()
    };
    for name in ["ml_fusion", "checked"] {
        let (rate, se) = (num(&format!("{name}_deg_s")), num(&format!("{name}_se")));
        for (k, (r, s)) in rate.iter().zip(&se).enumerate() {
            assert!((r - 10.0).abs() < 5.0 * s, "{name}, window {k}: {r} +- {s}");
        }
    }
    assert!(num("w_gyro").iter().all(|&w| w == 0.0), "{table}");
}

/// The README's wide-log command, run as written on the committed example (`stands/wide/`),
/// gives the same table as the run it was logged from in ratefuse's own format (the
/// `ratefuse simulate` command named in the log's header).
#[test]
fn the_readme_wide_log_command_gives_the_long_formats_estimates() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let command = readme
        .lines()
        .find(|l| l.starts_with("ratefuse estimate stands/wide/"))
        .expect("README: the wide-log command");
    let args: Vec<&str> = command.split_whitespace().collect();
    let out = args[args.iter().position(|a| *a == "--out").unwrap() + 1];
    // the repository's files, in a scratch directory that the command writes into
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("stands/wide")).unwrap();
    for name in ["log.csv", "columns.toml"] {
        std::fs::copy(
            root.join("stands/wide").join(name),
            dir.path().join("stands/wide").join(name),
        )
        .unwrap();
    }
    let st = ratefuse().args(&args[1..]).current_dir(dir.path()).output().unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let wide = std::fs::read_to_string(dir.path().join(out)).unwrap();

    let log = std::fs::read_to_string(root.join("stands/wide/log.csv")).unwrap();
    let simulate = log
        .lines()
        .take_while(|l| l.starts_with('#'))
        .find_map(|l| l.split('`').find(|part| part.starts_with("ratefuse simulate ")))
        .expect("the log's header names its run");
    let long = dir.path().join("long.csv");
    let st = ratefuse()
        .args(simulate.split_whitespace().skip(1))
        .arg("--out")
        .arg(&long)
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let long_table = dir.path().join("long-windows.csv");
    let st = estimate(&long, &long_table, &[]);
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let long = std::fs::read_to_string(long_table).unwrap();
    assert_eq!(wide, long, "the wide log's estimates differ from the long format's");
    let fused = column(&wide, "ml_fusion_deg_s");
    let se = column(&wide, "ml_fusion_se");
    assert_eq!(fused.len(), 5);
    for (f, s) in fused.iter().zip(&se) {
        let (f, s): (f64, f64) = (f.parse().unwrap(), s.parse().unwrap());
        assert!((f - 10.0).abs() < 5.0 * s, "{f} +- {s}");
    }
}

/// An encoder angle logged to fewer decimals than a count needs is read, with a warning that
/// names its grid and the decimals that would do; the example log (full digits) has none; an
/// angle logged as a float32, with one that names its last bit's grid and the steps it is
/// estimated on.
#[test]
fn an_angle_logged_coarser_than_a_count_is_read_with_a_warning() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("stands/wide");
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root.join("log.csv")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let mut out = format!("{}\n", lines.next().unwrap());
    for l in lines {
        let mut cells: Vec<String> = l.split(',').map(str::to_owned).collect();
        // the angle to 3 decimals of a degree (3.6", 2.913 counts of 2^20 a revolution)
        cells[1] = format!("{:.3}", cells[1].parse::<f64>().unwrap());
        out += &cells.join(",");
        out.push('\n');
    }
    let log = dir.path().join("coarse.csv");
    std::fs::write(&log, out).unwrap();
    let map = root.join("columns.toml");
    let run = |log: &Path, out: &Path| {
        let mut cmd = ratefuse();
        cmd.arg("estimate").arg(log).arg("--columns").arg(&map).arg("--out").arg(out);
        cmd.output().unwrap()
    };
    let got = dir.path().join("got.csv");
    let st = run(&log, &got);
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(st.status.success(), "{err}");
    for f in [
        "warning: ",
        "coarse.csv: the encoder's angle is logged to 3 decimals, a grid of 2.913 counts of its \
         1048576 per revolution",
        "or the angle to 4 or more decimals",
    ] {
        assert!(err.contains(f), "`{f}` not in: {err}");
    }
    assert!(got.exists());
    let st = run(&root.join("log.csv"), &dir.path().join("full.csv"));
    assert!(st.status.success());
    assert!(!String::from_utf8_lossy(&st.stderr).contains("warning"));
    // the angle from 36 000 deg as a float32 in its shortest text: its last bit's grid named
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let mut out = format!("{}\n", lines.next().unwrap());
    let mut first = None;
    for l in lines {
        let mut cells: Vec<String> = l.split(',').map(str::to_owned).collect();
        if let Ok(x) = cells[1].parse::<f64>() {
            let x0 = *first.get_or_insert(x);
            cells[1] = format!("{}", (x - x0 + 36_000.0) as f32);
        }
        out += &cells.join(",");
        out.push('\n');
    }
    let log = dir.path().join("single.csv");
    std::fs::write(&log, out).unwrap();
    let st = run(&log, &dir.path().join("single_out.csv"));
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(st.status.success(), "{err}");
    for f in [
        "single.csv: the encoder's angle is logged in single precision (float32), at its largest \
         on a grid of 3.90625e-3 of its unit, 11.378 counts",
        "the encoder is estimated on the log's own 92160 steps a revolution",
        "or the angle in double precision (float64)",
    ] {
        assert!(err.contains(f), "`{f}` not in: {err}");
    }
}

/// The example log as another logger writes it (a preamble of free lines, `;` between fields,
/// decimal commas, a row of units under the header, CRLF line ends), read through the same map
/// with its dialect keys, gives the same table, byte for byte; read without them, it fails
/// with a hint naming the key to set, and writes nothing.
#[test]
fn a_log_in_a_loggers_own_dialect_gives_the_same_table() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("stands/wide");
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root.join("log.csv")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().unwrap().replace(',', ";");
    let mut out = String::from("DAQ export 2.1\r\nStand T-45; operator A. N. Other\r\n\r\n");
    out.extend([header.as_str(), "\r\nms;deg;code;g;g;C\r\n"]);
    for l in lines {
        out += &l.replace(',', ";").replace('.', ",");
        out += "\r\n";
    }
    let log = dir.path().join("export.csv");
    std::fs::write(&log, out).unwrap();
    let map_text = std::fs::read_to_string(root.join("columns.toml")).unwrap();
    let dialect = "delimiter = \";\"\ndecimal = \",\"\nheader_line = 4\nskip_after_header = 1\n";
    let map = dir.path().join("map.toml");
    std::fs::write(&map, format!("{dialect}{map_text}")).unwrap();
    let run = |map: &Path, out: &Path| {
        ratefuse()
            .arg("estimate")
            .arg(&log)
            .arg("--columns")
            .arg(map)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap()
    };
    let (got, want) = (dir.path().join("got.csv"), dir.path().join("want.csv"));
    let st = run(&map, &got);
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let st = ratefuse()
        .arg("estimate")
        .arg(root.join("log.csv"))
        .arg("--columns")
        .arg(root.join("columns.toml"))
        .arg("--out")
        .arg(&want)
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    assert_eq!(std::fs::read(&got).unwrap(), std::fs::read(&want).unwrap());
    // the map without its dialect keys, one key at a time: each error names the key to set
    let none = dir.path().join("none.csv");
    for (drop, hint) in [
        ("header_line = 4\n", "export.csv:1: t_ms: no such column in the header"),
        ("header_line = 4\n", "set `header_line = 4` in the column map"),
        (
            "delimiter = \";\"\ndecimal = \",\"\n",
            "(one field: is it separated by `;`? set `delimiter = \";\"` in the column map)",
        ),
        (
            "skip_after_header = 1\n",
            "export.csv:5: t_ms: not a number: `ms` (is this row the header's units",
        ),
        (
            "decimal = \",\"\n",
            "export.csv:6: enc_deg: not a number: `737403,1539916992` (a decimal comma?",
        ),
    ] {
        let partial = dialect.replace(drop, "");
        std::fs::write(&map, format!("{partial}{map_text}")).unwrap();
        failed_with(&run(&map, &none), &[hint]);
        assert!(!none.exists());
    }
}

/// An encoder that rolls over (`encoder_wrap`): the example log's angle logged modulo
/// 1.40625 deg (4096 counts: it rolls over 4 times in the log), read with the key, gives the
/// table of the same path logged cumulatively, byte for byte; without it, the windows that
/// hold a roll-over lose their encoder estimate.
#[test]
fn a_wrapped_encoder_gives_the_cumulative_logs_table() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("stands/wide");
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root.join("log.csv")).unwrap();
    let m = 1.40625_f64;
    let (mut wrapped, mut cumulative) = (String::new(), String::new());
    let mut first_turn = None;
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let mut cells: Vec<String> = line.split(',').map(str::to_owned).collect();
        if let Ok(x) = cells[1].parse::<f64>() {
            // both exact: x and the multiples of m within a factor 2 of it (Sterbenz)
            let k = (x / m).floor();
            let k0 = *first_turn.get_or_insert(k);
            cells[1] = format!("{:?}", x - m * k);
            wrapped.extend([cells.join(","), "\n".into()]);
            cells[1] = format!("{:?}", x - m * k0);
            cumulative.extend([cells.join(","), "\n".into()]);
        } else {
            wrapped.extend([line, "\n"]);
            cumulative.extend([line, "\n"]);
        }
    }
    let map_text = std::fs::read_to_string(root.join("columns.toml")).unwrap();
    let run = |log: &str, map: &str, name: &str| {
        let (l, mp, out) = (
            dir.path().join(format!("{name}.csv")),
            dir.path().join(format!("{name}.toml")),
            dir.path().join(format!("{name}-out.csv")),
        );
        std::fs::write(&l, log).unwrap();
        std::fs::write(&mp, map).unwrap();
        let st = ratefuse()
            .arg("estimate")
            .arg(&l)
            .arg("--columns")
            .arg(&mp)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
        std::fs::read_to_string(out).unwrap()
    };
    let want = run(&cumulative, &map_text, "cumulative");
    let got = run(&wrapped, &format!("encoder_wrap = {m}\n{map_text}"), "wrapped");
    assert_eq!(got, want);
    let rates = column(&want, "encoder_ml_deg_s");
    assert_eq!(rates.len(), 5);
    for r in &rates {
        assert!((r.parse::<f64>().unwrap() - 10.0).abs() < 1e-2, "{r}");
    }
    // without the key, the windows with a roll-over have an encoder rate far from 10 deg/s
    let raw = run(&wrapped, &map_text, "raw");
    let off = column(&raw, "encoder_ml_deg_s")
        .iter()
        .filter(|r| r.parse::<f64>().map_or(true, |r| (r - 10.0).abs() > 1.0))
        .count();
    assert!(off >= 1, "{raw}");
}

/// A window so short that it would cut the recording into more than 1e7 windows is an error
/// naming the recording's span, and writes nothing (it ran them all before); a window longer
/// than the recording gives the empty table, with a note on stderr saying why.
#[test]
fn a_window_the_recording_cannot_fill() {
    let dir = tempfile::tempdir().unwrap();
    let rec = simulated(dir.path(), "rec.csv", &[]);
    let out = dir.path().join("est.csv");
    let st = estimate(&rec, &out, &["--window", "1e-9"]);
    failed_with(
        &st,
        &["rec.csv: the recording spans 0.299 s: windows of 1e-9 s would cut it into"],
    );
    assert!(!out.exists());
    for window in ["10", "0.31"] {
        let st = estimate(&rec, &out, &["--window", window]);
        assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
        let note = format!(
            "rec.csv: no full window: the recording spans 0.299000 s, shorter than one window \
             of {window} s"
        );
        assert!(String::from_utf8_lossy(&st.stderr).contains(&note), "{st:?}");
        let table = std::fs::read_to_string(&out).unwrap();
        assert_eq!(table.lines().count(), 1, "the header alone");
        std::fs::remove_file(&out).unwrap();
    }
    // the longest window it fills: one, no note, and the message's grammar
    let st = estimate(&rec, &out, &["--window", "0.3"]);
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    assert!(String::from_utf8_lossy(&st.stdout).contains("(1 window of 0.3 s)"));
    assert!(!String::from_utf8_lossy(&st.stderr).contains("no full window"));
}

/// A wide log's errors name the file, the line and the column (or the map's key), and no
/// table is written.
#[test]
fn malformed_wide_logs_and_maps_name_the_line_and_write_nothing() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("stands/wide");
    let dir = tempfile::tempdir().unwrap();
    let (log, map) = (dir.path().join("log.csv"), dir.path().join("map.toml"));
    let good_map = std::fs::read_to_string(root.join("columns.toml")).unwrap();
    let out = dir.path().join("est.csv");
    let run = || {
        ratefuse()
            .arg("estimate")
            .arg(&log)
            .arg("--columns")
            .arg(&map)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    std::fs::copy(root.join("log.csv"), &log).unwrap();
    let header = first_line(&log, "t_ms,");
    // a cell that is not a number, a row short of cells
    for (line, edit, message) in [
        (
            header + 3,
            "2,737403.173904419,1455,0.00084636,oops,23.500",
            "acc_t_g: not a number: `oops`",
        ),
        (header + 5, "4,737403.19,1456", "expected 6 columns (as the header on line 4), got 3"),
    ] {
        std::fs::copy(root.join("log.csv"), &log).unwrap();
        rewrite(&log, |n, l| Some(if n == line { edit.to_owned() } else { l.to_owned() }));
        std::fs::write(&map, &good_map).unwrap();
        failed_with(&run(), &[&format!("log.csv:{line}: {message}")]);
        assert!(!out.exists());
    }
    // the map: an unknown unit, an unknown key, a column the header lacks
    std::fs::copy(root.join("log.csv"), &log).unwrap();
    let line_of =
        |text: &str, needle: &str| text[..text.find(needle).unwrap()].matches('\n').count() + 1;
    for (old, new, message) in [
        ("gyro = \"code\"", "gyro = \"dps\"", "units.gyro: unknown unit `dps`"),
        (
            "time = \"t_ms\"",
            "time = \"t_ms\"\ngyroo = \"x\"",
            "columns.gyroo: unknown field `gyroo`",
        ),
    ] {
        let bad = good_map.replacen(old, new, 1);
        std::fs::write(&map, &bad).unwrap();
        let at = line_of(&bad, new.lines().last().unwrap());
        failed_with(&run(), &[&format!("map.toml:{at}: {message}")]);
        assert!(!out.exists());
    }
    let bad = good_map.replacen("\"acc_t_g\"", "\"acc_tan\"", 1);
    std::fs::write(&map, &bad).unwrap();
    let at = line_of(&bad, "tangential = \"acc_tan\"");
    failed_with(
        &run(),
        &[&format!(
            "log.csv:{header}: acc_tan: no such column in the header (named by columns.tangential \
             of {}:{at})",
            map.display()
        )],
    );
    assert!(!out.exists());
}

/// `calibrate --columns`: the same recordings as wide logs (SI units, the map's defaults) give
/// the same calibration as in the long format.
#[test]
fn calibrate_reads_wide_logs_through_the_map() {
    let dir = tempfile::tempdir().unwrap();
    // a long recording pivoted to a row per time stamp and a column per sensor
    let widen = |long: &Path| {
        let text = std::fs::read_to_string(long).unwrap();
        let mut rows: Vec<(String, [String; 4])> = Vec::new();
        for line in text.lines().filter(|l| !l.starts_with('#') && !l.starts_with("time_s")) {
            let c: Vec<&str> = line.split(',').collect();
            let k = ["encoder", "gyro", "acc_centripetal", "acc_tangential"]
                .iter()
                .position(|s| *s == c[1])
                .unwrap();
            if rows.last().is_none_or(|(t, _)| t != c[0]) {
                rows.push((c[0].to_owned(), Default::default()));
            }
            rows.last_mut().unwrap().1[k] = c[2].to_owned();
        }
        let mut wide = String::from("time,enc,rate,acc_c,acc_t\n");
        for (t, cells) in rows {
            wide.extend([t.as_str(), ",", &cells.join(","), "\n"]);
        }
        let path = long.with_extension("wide.csv");
        std::fs::write(&path, wide).unwrap();
        path
    };
    let map = dir.path().join("si.toml");
    std::fs::write(
        &map,
        "counts_per_revolution = 1048576\nradius_m = 0.25\n[columns]\ntime = \"time\"\n\
         encoder = \"enc\"\ngyro = \"rate\"\ncentripetal = \"acc_c\"\ntangential = \"acc_t\"\n",
    )
    .unwrap();
    let rest = simulated(dir.path(), "rest.csv", &["--rate", "0", "--scenario", "random_only"]);
    let rates = ["-20", "5", "20"];
    let rotations: Vec<_> = rates
        .iter()
        .enumerate()
        .map(|(i, r)| simulated(dir.path(), &format!("r{i}.csv"), &["--rate", r]))
        .collect();
    let calibrate = |rest: &Path, rotations: &[std::path::PathBuf], out: &str, extra: &[&Path]| {
        let mut cmd = ratefuse();
        cmd.arg("calibrate").arg("--static").arg(rest);
        for (p, r) in rotations.iter().zip(rates) {
            cmd.arg("--rotation").arg(format!("{}={r}", p.display()));
        }
        if let Some(m) = extra.first() {
            cmd.arg("--columns").arg(m);
        }
        let st = cmd.arg("--out").arg(dir.path().join(out)).output().unwrap();
        assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
        std::fs::read_to_string(dir.path().join(out)).unwrap()
    };
    let long = calibrate(&rest, &rotations, "long.toml", &[]);
    let wide_rotations: Vec<_> = rotations.iter().map(|p| widen(p)).collect();
    let wide = calibrate(&widen(&rest), &wide_rotations, "wide.toml", &[&map]);
    assert_eq!(wide, long);
}

/// The README's sweep command, run as written on the committed grid (`stands/sweep_example.toml`):
/// the candidates it names as meeting the specification are the README's, and its table is the
/// committed one (`docs/sweep/sweep.csv`) byte for byte.
#[test]
fn the_readme_sweep_command_gives_the_committed_table() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let command = readme
        .lines()
        .find(|l| l.starts_with("ratefuse sweep stands/sweep_example.toml"))
        .expect("README: the sweep command");
    let args: Vec<&str> = command.split_whitespace().collect();
    let out = args[args.iter().position(|a| *a == "--out").unwrap() + 1];
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("stands")).unwrap();
    std::fs::copy(
        root.join("stands/sweep_example.toml"),
        dir.path().join("stands/sweep_example.toml"),
    )
    .unwrap();
    let st = ratefuse().args(&args[1..]).current_dir(dir.path()).output().unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let stdout = String::from_utf8_lossy(&st.stdout);
    let meets = |text: &str| -> Vec<String> {
        text.lines()
            .filter(|l| l.starts_with("meets the specification: "))
            .map(str::to_owned)
            .collect()
    };
    assert!(!meets(&stdout).is_empty(), "{stdout}");
    assert_eq!(meets(&stdout), meets(&readme), "the README's passing candidates differ");
    let out = dir.path().join(out);
    assert_eq!(files(&out), ["summary.md", "sweep.csv", "sweep.png"]);
    let table = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let committed = std::fs::read_to_string(root.join("docs/sweep/sweep.csv")).unwrap();
    assert!(table == committed, "the sweep's table differs from docs/sweep/sweep.csv");
}

/// A bad grid file is refused before anything runs: the error names the file, the line and
/// the field, and no output directory is made.
#[test]
fn a_bad_sweep_grid_names_the_field_and_writes_nothing() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("stands/sweep_example.toml")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let line = |t: &str, needle: &str| t[..t.find(needle).unwrap()].matches('\n').count() + 1;
    for (from, to, want) in [
        ("gyro.sigma = [", "gyro.sigmaa = [", "grid.gyro.sigmaa: unknown field `gyro.sigmaa`"),
        (
            "encoder.interpolation = [4, 32]",
            "encoder.interpolation = [4, 0]",
            "grid.encoder.interpolation: encoder.interpolation = 0: the profile refuses it",
        ),
    ] {
        let grid = dir.path().join("grid.toml");
        let bad = text.replacen(from, to, 1);
        std::fs::write(&grid, &bad).unwrap();
        let out = dir.path().join("out");
        let st = ratefuse().arg("sweep").arg(&grid).arg("--out").arg(&out).output().unwrap();
        assert!(!st.status.success());
        let err = String::from_utf8_lossy(&st.stderr);
        let want = format!("{}:{}: {want}", grid.display(), line(&bad, to));
        assert!(err.contains(&want), "{err}\nwanted {want}");
        assert!(!out.exists(), "{}", out.display());
    }
}
