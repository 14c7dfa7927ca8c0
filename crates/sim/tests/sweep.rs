//! Stand design sweeps: bad grid files are refused before anything runs, naming the file, the
//! line and the field; a seed gives the same table whatever runs the points and in whatever
//! order they finish; a candidate keeps its numbers in a larger grid.

use std::path::Path;

use ratefuse_sim::config::ConfigErrorKind;
use ratefuse_sim::sweep::{
    Axis, PointResult, SweepPlan, SweepResult, SweepSettings, candidate_calibration, run_local,
    run_points,
};
use ratefuse_sim::{Scenario, StandProfile};

const GOOD: &str = "trials = 20\nseed = 7\nscenarios = [\"with_systematic\"]\nwindows_s = [0.1]\n\
rates_deg_s = [0.01, 10.0]\n\n[grid]\ngyro.sigma = [1.0e-5, 4.0e-5]\n\n[[spec]]\nabsolute_deg_s = 2.0e-3\n";

fn parse(text: &str) -> Result<SweepPlan, ratefuse_sim::ConfigError> {
    SweepPlan::from_toml_str(text, "grid.toml", Path::new("."))
}

fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).unwrap()].matches('\n').count() + 1
}

#[test]
fn a_good_grid_makes_its_candidates() {
    let plan = parse(GOOD).unwrap();
    assert_eq!(plan.candidates.len(), 2);
    assert_eq!(plan.candidates[1].gyro.sigma, 4.0e-5);
    assert_eq!(plan.candidates[1].encoder, StandProfile::default().encoder);
    assert_eq!(plan.settings.trials, 20);
    assert_eq!(plan.points().len(), 4);
    assert_eq!(plan.label(0), "gyro.sigma = 0.00001");
    assert_eq!(plan.spec.as_ref().unwrap(), &vec![vec![2.0e-3, 2.0e-3]]);
    // the plan written as a grid file reads back equal (the stand inline)
    let text = plan.to_toml_string().unwrap();
    assert_eq!(parse(&text).unwrap(), plan, "{text}");
    // a specification with no limit somewhere (NaN) too: plans compare NaN equal to NaN
    let nan = GOOD.replace("absolute_deg_s = 2.0e-3", "max_rms_deg_s = [2.0e-3, nan]");
    let plan = parse(&nan).unwrap();
    assert!(plan.spec.as_ref().unwrap()[0][1].is_nan());
    assert_eq!(parse(&plan.to_toml_string().unwrap()).unwrap(), plan);
}

#[test]
fn the_committed_example_parses() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../stands/sweep_example.toml");
    let plan = SweepPlan::load(Path::new(path)).unwrap();
    assert_eq!(plan.candidates.len(), 6);
    assert_eq!(
        plan.axes.iter().map(|a| a.path.as_str()).collect::<Vec<_>>(),
        ["encoder.interpolation", "gyro.sigma"]
    );
    let spec = plan.spec.as_ref().unwrap();
    assert_eq!(spec.len(), 2);
    assert!((spec[1][6] - (1.2e-3 + 0.1)).abs() < 1e-15, "{spec:?}");
    assert!((spec[0][0] - (1.0e-3 + 1.0e-7)).abs() < 1e-15, "{spec:?}");
}

/// Each bad grid and the `file:line: field: message` it must give (the message's start).
#[test]
fn bad_grids_are_refused_naming_the_field() {
    let cases: [(&str, &str, &str); 9] = [
        // an unknown field path
        (
            "gyro.sigma = [1.0e-5, 4.0e-5]",
            "gyro.sigmaa = [1.0e-5]",
            "grid.gyro.sigmaa: unknown field `gyro.sigmaa` of the stand profile",
        ),
        (
            "gyro.sigma = [1.0e-5, 4.0e-5]",
            "magnetometer.sigma = [1.0]",
            "grid.magnetometer.sigma: unknown field `magnetometer`",
        ),
        // a value the profile refuses (StandProfile::validate)
        (
            "gyro.sigma = [1.0e-5, 4.0e-5]",
            "gyro.sigma = [1.0e-5, -1.0]",
            "grid.gyro.sigma: gyro.sigma = -1: the profile refuses it: gyro.sigma: must be positive, got -1",
        ),
        (
            "gyro.sigma = [1.0e-5, 4.0e-5]",
            "encoder.interpolation = [0]",
            "grid.encoder.interpolation: encoder.interpolation = 0: the profile refuses it",
        ),
        // a value of the wrong type
        (
            "gyro.sigma = [1.0e-5, 4.0e-5]",
            "gyro.sigma = [\"low\"]",
            "grid.gyro.sigma: gyro.sigma = \"low\": invalid type",
        ),
        // not a list, and an empty list
        (
            "gyro.sigma = [1.0e-5, 4.0e-5]",
            "gyro.sigma = 1.0e-5",
            "grid.gyro.sigma: must be a list of values",
        ),
        (
            "gyro.sigma = [1.0e-5, 4.0e-5]",
            "gyro.sigma = []",
            "grid.gyro.sigma: must list at least one value",
        ),
        // a specification for a window the sweep does not run
        (
            "absolute_deg_s = 2.0e-3",
            "absolute_deg_s = 2.0e-3\nwindow_s = 0.5",
            "spec[0].window_s: 0.5 is not one of windows_s",
        ),
        // a setting
        ("trials = 20", "trials = 0", "trials: must be at least 1, got 0"),
    ];
    for (from, to, want) in cases {
        let text = GOOD.replacen(from, to, 1);
        let e = parse(&text).expect_err(to);
        let field_line = line_of(&text, to.lines().last().unwrap());
        let s = e.to_string();
        assert!(s.starts_with(&format!("grid.toml:{field_line}: {want}")), "{to}: {s}");
        assert_ne!(e.kind, ConfigErrorKind::Io);
    }
    // a combination the profile refuses names the axis and the field it refused
    let text = GOOD.replacen(
        "gyro.sigma = [1.0e-5, 4.0e-5]",
        "gyro.quantum = [1.0e-4]\ngyro.range = [1.0e-5, 20.0]",
        1,
    );
    let e = parse(&text).unwrap_err().to_string();
    assert!(e.contains("gyro.range: must be at least the quantum"), "{e}");
    // an unknown key of the file itself
    let e = parse(&format!("trails = 3\n{GOOD}")).unwrap_err().to_string();
    assert!(e.starts_with("grid.toml:1:") && e.contains("unknown field `trails`"), "{e}");
    // the stand file's own errors name that file
    let e = parse(&format!("stand = \"/nonexistent/stand.toml\"\n{GOOD}")).unwrap_err();
    assert_eq!(e.kind, ConfigErrorKind::Io);
    assert!(e.to_string().starts_with("/nonexistent/stand.toml: "), "{e}");
}

fn plan_of(sigmas: &[f64], rates: &[f64]) -> SweepPlan {
    let settings = SweepSettings {
        scenarios: vec![Scenario::WithSystematic],
        windows_s: vec![0.1],
        rates_deg_s: rates.to_vec(),
        trials: 20,
        seed: 11,
        ..SweepSettings::default()
    };
    let axes = vec![Axis {
        path: "gyro.sigma".into(),
        values: sigmas.iter().map(|&s| toml::Value::Float(s)).collect(),
    }];
    SweepPlan::new(StandProfile::default(), axes, settings, Some(vec![vec![2e-3; rates.len()]]))
        .unwrap()
}

#[test]
fn the_table_does_not_depend_on_how_the_points_are_run() {
    let plan = plan_of(&[1.0e-5, 4.0e-5], &[0.01, 10.0]);
    let local = run_local(&plan, &|| {}).unwrap();
    assert_eq!(local.points.len(), 4);
    // one task per point, run in reverse order on a one-thread pool, each calibrating itself
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut points: Vec<PointResult> = Vec::new();
    for at in plan.points().into_iter().rev() {
        let r = pool
            .install(|| run_points(&plan, at[0], at[1], &[(at[2], at[3])], None, &|| {}))
            .unwrap();
        points.extend(r);
    }
    let split = SweepResult::from_points(plan.clone(), points.clone()).unwrap();
    assert_eq!(split, local);
    assert_eq!(split.csv(), local.csv());
    // a calibration handed in is the one the task would have made
    let cal = candidate_calibration(&plan, 1, 0).unwrap();
    let given = run_points(&plan, 1, 0, &[(0, 1)], Some(&cal), &|| {}).unwrap();
    assert_eq!(given[0], local.points[3]);
    // incomplete or doubled tables are refused
    let e = SweepResult::from_points(plan.clone(), points[1..].to_vec()).unwrap_err();
    assert!(e.contains("missing"), "{e}");
    let mut twice = points.clone();
    twice.push(points[0]);
    let e = SweepResult::from_points(plan.clone(), twice).unwrap_err();
    assert!(e.contains("given twice"), "{e}");
    for p in &local.points {
        assert!(p.fused_rms_deg_s.is_finite() && p.fused_rms_deg_s > 0.0, "{p:?}");
        assert!(p.crlb_deg_s > 0.0 && p.crlb_deg_s <= p.fused_rms_deg_s * 3.0, "{p:?}");
        assert_eq!(p.n, 20);
    }
}

#[test]
fn a_candidate_keeps_its_numbers_in_a_larger_grid() {
    let small = run_local(&plan_of(&[4.0e-5], &[10.0]), &|| {}).unwrap();
    let large = run_local(&plan_of(&[1.0e-5, 4.0e-5], &[0.01, 10.0]), &|| {}).unwrap();
    let mut p = small.points[0];
    p.candidate = 1;
    p.rate = 1;
    assert_eq!(p, large.points[3]);
}

#[test]
fn passing_and_the_outputs() {
    let plan = plan_of(&[1.0e-5, 4.0e-5], &[0.01, 10.0]);
    let r = run_local(&plan, &|| {}).unwrap();
    let passing = r.passing();
    for c in 0..2 {
        let ok = r.points.iter().filter(|p| p.candidate == c).all(|p| p.fused_rms_deg_s <= 2e-3);
        assert_eq!(passing.contains(&c), ok);
        assert_eq!(r.worst_margin(c) <= 1.0, ok);
    }
    let csv = r.csv();
    assert!(csv.starts_with("candidate,gyro.sigma,scenario,window_s,rate_deg_s,fused_rms_deg_s"));
    assert_eq!(csv.lines().count(), 5);
    let dir = tempfile::tempdir().unwrap();
    let summary = r.summary_md("test", 1.0);
    assert!(summary.contains("| c1 | gyro.sigma = 0.00004 |"), "{summary}");
    r.write_all(&summary, dir.path()).unwrap();
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["summary.md", "sweep.csv", "sweep.png"]);
}
