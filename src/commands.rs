//! `simulate`, `estimate` and `calibrate`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Subcommand;
use ratefuse_sim::calibrate::{Rotation, calibrate};
use ratefuse_sim::calibration::Calibration;
use ratefuse_sim::defaults::default_calibration;
use ratefuse_sim::experiment::DEG;
use ratefuse_sim::pipeline::{Pipeline, check_samples, check_stand, check_window};
use ratefuse_sim::table::{ESTIMATE_COLUMNS, estimate_row};
use ratefuse_sim::wide::ColumnMap;
use ratefuse_sim::{Motion, Recording, Scenario, simulate};

use crate::load_profile;

/// The subcommands other than `reproduce`.
#[derive(Subcommand, Debug)]
pub enum Other {
    /// Simulate a recording of the stand (CSV, see crates/sim/RECORDING.md).
    Simulate {
        /// Output recording (CSV).
        #[arg(long)]
        out: PathBuf,
        /// Stand profile (TOML); the built-in default if absent.
        #[arg(long)]
        stand: Option<PathBuf>,
        /// Motion profile (TOML, e.g. `kind = "constant"`, `rate = 0.1`, `duration = 2.0`);
        /// without it, a constant --rate for --duration. Also `--profile`.
        #[arg(long, visible_alias = "profile")]
        motion: Option<PathBuf>,
        /// Constant rate, deg/s (without --motion).
        #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
        rate: f64,
        /// Duration, s (without --motion; the recording's length either way).
        #[arg(long, default_value_t = 2.0)]
        duration: f64,
        /// `random_only` or `with_systematic`.
        #[arg(long, default_value = "with_systematic")]
        scenario: String,
        /// Seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Run the windowed estimators and fusion over a recording; one CSV row per window.
    Estimate {
        /// The recording (CSV): ratefuse's own format, or with --columns a wide log (a row per
        /// tick, a column per sensor).
        recording: PathBuf,
        /// Column map of a wide log (TOML: `[columns]`, `[units]`, `[steps]`, the counts per
        /// revolution and the radius; see crates/sim/RECORDING.md, "Wide logs").
        #[arg(long, value_name = "MAP.toml")]
        columns: Option<PathBuf>,
        /// Output table (CSV).
        #[arg(long)]
        out: PathBuf,
        /// Calibration (TOML, from `ratefuse calibrate`); without it, the study calibration
        /// of --stand (its own values with an encoder mixture identified on a simulated
        /// rotation) in the scenario the recording's metadata names (`scenario =
        /// random_only` or `with_systematic`, as `simulate` writes it), else with_systematic;
        /// the choice is printed to stderr.
        #[arg(long)]
        calibration: Option<PathBuf>,
        /// Stand profile used when no calibration is given.
        #[arg(long)]
        stand: Option<PathBuf>,
        /// Window length, s.
        #[arg(long, default_value_t = 0.1)]
        window: f64,
    },
    /// Calibrate from a static recording and rotations at known rates; writes a calibration
    /// (TOML) and a report (Markdown).
    Calibrate {
        /// Recording at rest.
        #[arg(long = "static")]
        rest: PathBuf,
        /// A rotation recording at a known constant rate: PATH=RATE_DEG_S (repeat; both
        /// directions, at least 3).
        #[arg(long = "rotation", value_name = "PATH=RATE_DEG_S")]
        rotations: Vec<String>,
        /// Output calibration (TOML).
        #[arg(long)]
        out: PathBuf,
        /// Output report (Markdown); default: the calibration's path with `.md`.
        #[arg(long)]
        report: Option<PathBuf>,
        /// Stand profile (the budgets, and output steps where the data show none).
        #[arg(long)]
        stand: Option<PathBuf>,
        /// Column map of wide logs (TOML, as for `estimate`): the static and rotation
        /// recordings are then all wide logs of that layout.
        #[arg(long, value_name = "MAP.toml")]
        columns: Option<PathBuf>,
    },
}

/// Writes `text` to `path` through a temporary file in the same directory.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), String> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let mut tmp = tempfile::NamedTempFile::new_in(dir)
        .map_err(|e| format!("{}: cannot create a temporary file: {e}", path.display()))?;
    std::io::Write::write_all(&mut tmp, text.as_bytes())
        .map_err(|e| format!("{}: {e}", path.display()))?;
    tmp.persist(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

/// Runs one of them.
pub fn run(o: &Other) -> Result<(), String> {
    match o {
        Other::Simulate { out, stand, motion, rate, duration, scenario, seed } => {
            let profile = load_profile(stand.as_ref())?;
            let scenario: Scenario = scenario.parse().map_err(|e| format!("--scenario: {e}"))?;
            let motion = if let Some(p) = motion {
                let text =
                    std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
                Motion::from_toml_str(&text, &p.display().to_string()).map_err(|e| e.to_string())?
            } else {
                // the motion's checks, naming the options they came from (--rate in deg/s)
                let m = Motion::Constant { rate: rate / DEG, duration: *duration };
                m.validate().map_err(|e| match e.field.as_str() {
                    "rate" => format!("--rate {} (deg/s): {e}", short(*rate)),
                    "duration" => format!("--duration {}: {e}", short(*duration)),
                    _ => e.to_string(),
                })?;
                m
            };
            let rec = simulate(&profile, &motion, scenario, *duration, *seed)
                .map_err(|e| e.to_string())?;
            rec.write_csv(out).map_err(|e| e.to_string())?;
            println!(
                "wrote {} ({} encoder, {} gyro samples)",
                out.display(),
                rec.encoder.len(),
                rec.gyro.len()
            );
            Ok(())
        }
        Other::Estimate { recording, columns, out, calibration, stand, window } => {
            if !(window.is_finite() && *window > 0.0) {
                return Err(format!("--window must be a positive number of seconds, got {window}"));
            }
            let rec = read_recording(recording, columns.as_deref())?;
            check_samples(&rec)
                .map_err(|why| format!("{}: the recording {why}", recording.display()))?;
            let note = check_window(&rec, *window)
                .map_err(|why| format!("{}: the recording {why}", recording.display()))?;
            if let Some(why) = note {
                eprintln!("{}: no full window: {why}", recording.display());
            }
            let cal = if let Some(p) = calibration {
                Calibration::load(p).map_err(|e| e.to_string())?
            } else {
                let d = default_calibration(&load_profile(stand.as_ref())?, Some(&rec))?;
                eprintln!("no --calibration: using {}", d.describe());
                d.calibration
            };
            check_stand(&rec, &cal)
                .map_err(|why| format!("{}: the recording {why}", recording.display()))?;
            // an angle logged coarser than a count: the encoder on the log's own steps
            let grid = ratefuse_sim::pipeline::on_log_grid(&rec, &cal)
                .map_err(|why| format!("{}: {why}", recording.display()))?;
            let (rec, cal) = grid.as_ref().map_or((&rec, &cal), |(r, c)| (r, c));
            let pipe = Pipeline::new(cal).map_err(|e| format!("calibration: {e}"))?;
            let table = estimate_table(rec, &pipe, *window);
            write_atomic(out, &table)?;
            let n = table.lines().count().saturating_sub(1);
            let plural = if n == 1 { "" } else { "s" };
            println!("wrote {} ({n} window{plural} of {window} s)", out.display());
            Ok(())
        }
        Other::Calibrate { rest, rotations, out, report, stand, columns } => {
            let profile = load_profile(stand.as_ref())?;
            let rest_rec = read_recording(rest, columns.as_deref())?;
            let mut rots = Vec::new();
            for r in rotations {
                let (path, rate) = r
                    .rsplit_once('=')
                    .ok_or_else(|| format!("--rotation {r}: expected PATH=RATE_DEG_S"))?;
                let rate: f64 = rate
                    .parse()
                    .ok()
                    .filter(|x: &f64| x.is_finite())
                    .ok_or_else(|| format!("--rotation {r}: rate {rate:?} is not a number"))?;
                let recording = read_recording(Path::new(path), columns.as_deref())?;
                rots.push(Rotation { recording, rate: rate / DEG, name: path.to_owned() });
            }
            let result = calibrate(&profile, &rest_rec, &rots)?;
            let text = result.calibration.to_toml_string()?;
            let report_path = report.clone().unwrap_or_else(|| out.with_extension("md"));
            write_atomic(out, &text)?;
            write_atomic(&report_path, &result.markdown)?;
            println!("wrote {} and {}", out.display(), report_path.display());
            Ok(())
        }
    }
}

/// A recording: the long format, or a wide log through the column map at `columns`.
fn read_recording(path: &Path, columns: Option<&Path>) -> Result<Recording, String> {
    let rec = match columns {
        None => Recording::read_csv(path).map_err(|e| e.to_string())?,
        Some(map) => {
            let map = ColumnMap::load(map).map_err(|e| e.to_string())?;
            map.read_csv(path).map_err(|e| e.to_string())?
        }
    };
    if let Some(warning) = ratefuse_sim::pipeline::log_grid_warning(&rec) {
        eprintln!("warning: {}: {warning}", path.display());
    }
    Ok(rec)
}

/// `x` as typed: plain, or in exponent form when that is much shorter (1e300).
fn short(x: f64) -> String {
    let (plain, exp) = (x.to_string(), format!("{x:e}"));
    if exp.len() + 3 < plain.len() { exp } else { plain }
}

/// The per-window table of `estimate` (columns and cells from `ratefuse_sim::table`).
pub fn estimate_table(rec: &Recording, pipe: &Pipeline, window: f64) -> String {
    let mut s = ESTIMATE_COLUMNS.join(",");
    s.push('\n');
    for (t0, t1, r) in pipe.run_windows(rec, window) {
        for (i, cell) in estimate_row(t0, t1, &r).iter().enumerate() {
            let sep = if i == 0 { "" } else { "," };
            let _ = write!(s, "{sep}{cell}");
        }
        s.push('\n');
    }
    s
}
