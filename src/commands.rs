//! `simulate`, `estimate` and `calibrate`.

use std::path::PathBuf;

use clap::Subcommand;

/// The subcommands other than `reproduce`.
#[derive(Subcommand, Debug)]
pub enum Other {
    /// Simulate a recording of the stand (CSV, see crates/sim/RECORDING.md).
    Simulate {
        /// Output recording.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Runs one of them.
pub fn run(o: &Other) -> Result<(), String> {
    match o {
        Other::Simulate { out } => Err(format!("simulate {}: not built yet", out.display())),
    }
}
