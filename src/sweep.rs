//! `ratefuse sweep GRID.toml`: which candidate stands meet a rate-accuracy specification
//! (`ratefuse_sim::sweep`), run locally with rayon.

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::path::Path;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use ratefuse_sim::sweep::{SweepPlan, run_local};

/// Runs the sweep of the grid file at `grid` and writes `sweep.csv`, `sweep.png` and
/// `summary.md` into `out`. `trials` and `seed` override the file's.
pub fn sweep(
    grid: &Path,
    out: &Path,
    trials: Option<usize>,
    seed: Option<u64>,
    quiet: bool,
) -> Result<(), String> {
    let mut plan = SweepPlan::load(grid).map_err(|e| e.to_string())?;
    if let Some(t) = trials {
        if t == 0 {
            return Err("--trials must be at least 1".into());
        }
        plan.settings.trials = t;
    }
    if let Some(s) = seed {
        plan.settings.seed = s;
    }
    let points = plan.points().len();
    let show = !quiet && std::io::stderr().is_terminal();
    let bar = if show { ProgressBar::new(points as u64) } else { ProgressBar::hidden() };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} points {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let t0 = Instant::now();
    let result = run_local(&plan, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let elapsed = t0.elapsed().as_secs_f64();
    let mut command = format!("ratefuse sweep {}", grid.display());
    if let Some(t) = trials {
        let _ = write!(command, " --trials {t}");
    }
    if let Some(s) = seed {
        let _ = write!(command, " --seed {s}");
    }
    let summary = result.summary_md(&command, elapsed);
    result.write_all(&summary, out)?;
    println!(
        "ratefuse sweep: {} candidates, {points} points x {} windows in {elapsed:.1} s",
        plan.candidates.len(),
        plan.settings.trials
    );
    println!("wrote {}/{{sweep.csv, sweep.png, summary.md}}", out.display());
    if plan.spec.is_some() {
        let passing = result.passing();
        if passing.is_empty() {
            println!("no candidate meets the specification everywhere");
        } else {
            for c in passing {
                println!("meets the specification: c{c} {}", plan.label(c));
            }
        }
    }
    Ok(())
}
