//! The `ratefuse` command line: thin over `ratefuse-sim` and `ratefuse-core`.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use ratefuse_sim::StandProfile;
use ratefuse_sim::defaults::{self, study_config};
use ratefuse_sim::experiment::run_study;
use ratefuse_sim::report::write_all;
use ratefuse_sim::summary::{summary_md, verdicts, verdicts_md};

mod commands;
mod sweep;

#[derive(Parser, Debug)]
#[command(
    name = "ratefuse",
    version,
    about = "Maximum-likelihood angular rate of a rotary table, fused from its sensors"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Redo the paper's study (Fig. 2 and Fig. 3): tables, figures and a summary in DIR.
    Reproduce {
        /// Output directory.
        #[arg(long, default_value = defaults::OUT_DIR)]
        out: PathBuf,
        /// Stand profile (TOML); the built-in default (stands/default.toml) if absent.
        #[arg(long)]
        stand: Option<PathBuf>,
        #[arg(long, help = format!(
            "Windows per point (default {}, or {} with --quick)",
            defaults::TRIALS,
            defaults::QUICK_TRIALS
        ))]
        trials: Option<usize>,
        /// Run seed.
        #[arg(long, default_value_t = defaults::SEED)]
        seed: u64,
        /// A quick look: one rate per decade, 200 windows per point.
        #[arg(long)]
        quick: bool,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Sweep candidate stands (a grid of stand-profile fields, GRID.toml) through the study:
    /// which meet a rate-accuracy specification. Writes sweep.csv, sweep.png, summary.md.
    Sweep {
        /// The grid file (TOML: `[grid]` of field paths and their values, `[[spec]]`, the
        /// windows, rates, scenarios, trials and seed; see crates/sim/src/sweep.rs).
        grid: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "results/sweep")]
        out: PathBuf,
        /// Windows per point (overrides the grid file's).
        #[arg(long)]
        trials: Option<usize>,
        /// Run seed (overrides the grid file's).
        #[arg(long)]
        seed: Option<u64>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    #[command(flatten)]
    Other(commands::Other),
}

pub(crate) fn load_profile(path: Option<&PathBuf>) -> Result<StandProfile, String> {
    match path {
        Some(p) => StandProfile::load(p).map_err(|e| e.to_string()),
        None => Ok(StandProfile::default()),
    }
}

fn reproduce(
    out: &Path,
    stand: Option<&PathBuf>,
    trials: Option<usize>,
    seed: u64,
    quick: bool,
    quiet: bool,
) -> Result<(), String> {
    let profile = load_profile(stand)?;
    let cfg = study_config(trials, seed, quick);
    if cfg.trials == 0 {
        return Err("--trials must be at least 1".into());
    }
    let show = !quiet && std::io::stderr().is_terminal();
    let bar = if show { ProgressBar::new(cfg.points() as u64) } else { ProgressBar::hidden() };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} points {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let t0 = Instant::now();
    let study = run_study(&profile, &cfg, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let elapsed = t0.elapsed().as_secs_f64();
    let mut command = String::from("ratefuse reproduce");
    if quick {
        command.push_str(" --quick");
    }
    if let Some(t) = trials {
        let _ = write!(command, " --trials {t}");
    }
    let _ = write!(command, " --seed {seed}");
    if let Some(s) = stand {
        let _ = write!(command, " --stand {}", s.display());
    }
    let summary = summary_md(&study, &command, elapsed);
    write_all(&study, &summary, out)?;
    println!(
        "ratefuse reproduce: {} points x {} windows in {elapsed:.1} s",
        cfg.points(),
        cfg.trials
    );
    println!(
        "wrote {}/{{per_sensor.csv, methods.csv, fig2.png, fig3.png, summary.md}}",
        out.display()
    );
    println!("{}", verdicts_md(&verdicts(&study)).trim_end());
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Reproduce { out, stand, trials, seed, quick, quiet } => {
            reproduce(out, stand.as_ref(), *trials, *seed, *quick, *quiet)
        }
        Command::Sweep { grid, out, trials, seed, quiet } => {
            sweep::sweep(grid, out, *trials, *seed, *quiet)
        }
        Command::Other(o) => commands::run(o),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ratefuse: error: {e}");
            ExitCode::FAILURE
        }
    }
}
