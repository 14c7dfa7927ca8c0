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
