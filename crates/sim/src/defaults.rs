//! The defaults of `reproduce`, one definition for the command line (`ratefuse reproduce`)
//! and Python (`ratefuse.reproduce`).

use crate::experiment::StudyConfig;

/// Windows per point of the full study.
pub const TRIALS: usize = 1000;
/// Windows per point of the quick look.
pub const QUICK_TRIALS: usize = 200;
/// The run seed.
pub const SEED: u64 = 20190301;
/// The command line's output directory.
pub const OUT_DIR: &str = "results";

/// The study to run: the quick look or the full study, with `trials` windows per point or the
/// default for that choice ([`QUICK_TRIALS`] or [`TRIALS`]).
pub fn study_config(trials: Option<usize>, seed: u64, quick: bool) -> StudyConfig {
    if quick {
        StudyConfig::quick(trials.unwrap_or(QUICK_TRIALS), seed)
    } else {
        StudyConfig::full(trials.unwrap_or(TRIALS), seed)
    }
}
