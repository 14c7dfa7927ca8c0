//! Writing a study: `per_sensor.csv`, `methods.csv`, `fig2.png`, `fig3.png`, `summary.md`.
//!
//! Everything is written into a fresh temporary directory beside the target and moved into
//! place only when all five files exist, so an error leaves no partial output.

use std::fmt::Write as _;
use std::path::Path;

use crate::experiment::{MethodRow, SensorRow, Study};
use crate::plot::{Figure, Panel, Series, write_png};

/// The methods in the order of the tables and figures.
pub const METHODS: [&str; 7] =
    ["ml_fusion", "ml_fusion_random", "switching", "mean", "ivw_classical", "kalman", "crlb"];

/// Writes the per-sensor table.
pub fn per_sensor_csv(rows: &[SensorRow]) -> String {
    let mut s = String::from(
        "scenario,window_s,rate_deg_s,sensor,estimator,rms_error_deg_s,n,coverage95\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{:.6e},{},{},{:.6e},{},{:.4}",
            r.scenario,
            r.window_s,
            r.rate_deg_s,
            r.sensor,
            r.estimator,
            r.rms_error_deg_s,
            r.n,
            r.coverage95
        );
    }
    s
}

/// Writes the methods table.
pub fn methods_csv(rows: &[MethodRow]) -> String {
    let mut s = String::from("scenario,window_s,rate_deg_s,method,rms_error_deg_s,n,coverage95\n");
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{:.6e},{},{:.6e},{},{:.4}",
            r.scenario, r.window_s, r.rate_deg_s, r.method, r.rms_error_deg_s, r.n, r.coverage95
        );
    }
    s
}

fn color_of(name: &str) -> usize {
    match name {
        "gyro" | "ml_fusion" => 0,
        "encoder" | "switching" => 1,
        "centripetal" | "mean" => 2,
        "tangential" | "ivw_classical" => 3,
        "kalman" => 4,
        "ml_fusion_random" => 5,
        _ => 8,
    }
}

/// Fig. 2: per-sensor RMS rate error against rate, one panel per (scenario, window).
pub fn fig2(study: &Study) -> Figure {
    let mut panels = Vec::new();
    for &scenario in &study.config.scenarios {
        let name = crate::experiment::scenario_name(scenario);
        for &w in &study.config.windows_s {
            let mut series = Vec::new();
            for (sensor, est) in [
                ("gyro", "ml"),
                ("gyro", "mean"),
                ("encoder", "ml"),
                ("encoder", "two_point"),
                ("centripetal", "ml"),
                ("tangential", "ml_runup"),
            ] {
                let points = study
                    .sensors
                    .iter()
                    .filter(|r| {
                        r.scenario == name
                            && r.window_s == w
                            && r.sensor == sensor
                            && r.estimator == est
                    })
                    .map(|r| (r.rate_deg_s, r.rms_error_deg_s))
                    .collect();
                series.push(Series {
                    label: format!("{sensor} {est}"),
                    points,
                    color: color_of(sensor),
                    dashed: est != "ml" && est != "ml_runup",
                });
            }
            panels.push(Panel { title: format!("{name}, T = {w} s"), series });
        }
    }
    Figure {
        title: "Fig. 2: per-sensor RMS rate error".into(),
        x_label: "rate, deg/s".into(),
        y_label: "RMS error, deg/s".into(),
        rows: study.config.scenarios.len(),
        cols: study.config.windows_s.len(),
        panels,
    }
}

/// Fig. 3: methods' RMS rate error against rate, one panel per (scenario, window).
pub fn fig3(study: &Study) -> Figure {
    let mut panels = Vec::new();
    for &scenario in &study.config.scenarios {
        let name = crate::experiment::scenario_name(scenario);
        for &w in &study.config.windows_s {
            let series = METHODS
                .iter()
                .map(|&m| Series {
                    label: m.replace('_', " "),
                    points: study
                        .methods
                        .iter()
                        .filter(|r| r.scenario == name && r.window_s == w && r.method == m)
                        .map(|r| (r.rate_deg_s, r.rms_error_deg_s))
                        .collect(),
                    color: color_of(m),
                    dashed: m == "crlb" || m == "ml_fusion_random",
                })
                .collect();
            panels.push(Panel { title: format!("{name}, T = {w} s"), series });
        }
    }
    Figure {
        title: "Fig. 3: methods' RMS rate error".into(),
        x_label: "rate, deg/s".into(),
        y_label: "RMS error, deg/s".into(),
        rows: study.config.scenarios.len(),
        cols: study.config.windows_s.len(),
        panels,
    }
}

/// Writes the five outputs into `dir` (created if missing); nothing is left in `dir` if any
/// of them fails.
///
/// # Errors
/// A message naming the file that could not be written.
pub fn write_all(study: &Study, summary: &str, dir: &Path) -> Result<(), String> {
    let (w, h) =
        (560 * study.config.windows_s.len() as u32, 460 * study.config.scenarios.len() as u32 + 40);
    write_outputs(
        dir,
        &[
            ("per_sensor.csv", Output::Text(&per_sensor_csv(&study.sensors))),
            ("methods.csv", Output::Text(&methods_csv(&study.methods))),
            ("fig2.png", Output::Png(&fig2(study), w, h)),
            ("fig3.png", Output::Png(&fig3(study), w, h)),
            ("summary.md", Output::Text(summary)),
        ],
    )
}

/// One file of a set of outputs: text, or a figure drawn as a PNG of `width x height`.
#[derive(Debug)]
pub enum Output<'a> {
    /// Text written as it is.
    Text(&'a str),
    /// A figure, its width and height in pixels.
    Png(&'a Figure, u32, u32),
}

/// Writes `files` into `dir` (created if missing), all or none: each is written into a fresh
/// temporary directory beside them, and they are moved into place only when every one exists
/// (other files in `dir` are left alone).
///
/// # Errors
/// A message naming the file (or the directory) that could not be written.
pub fn write_outputs(dir: &Path, files: &[(&str, Output<'_>)]) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let tmp = tempfile::Builder::new()
        .prefix(".ratefuse-")
        .tempdir_in(dir)
        .map_err(|e| format!("{}: cannot create a temporary directory: {e}", dir.display()))?;
    for (name, out) in files {
        let path = tmp.path().join(name);
        match out {
            Output::Text(text) => {
                std::fs::write(&path, text).map_err(|e| format!("{name}: {e}"))?;
            }
            Output::Png(fig, w, h) => write_png(fig, &path, *w, *h)?,
        }
    }
    for (name, _) in files {
        std::fs::rename(tmp.path().join(name), dir.join(name))
            .map_err(|e| format!("{}: {e}", dir.join(name).display()))?;
    }
    Ok(())
}
