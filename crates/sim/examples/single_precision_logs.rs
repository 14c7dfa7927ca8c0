//! The encoder's and the fused 95 % intervals on logs whose angle was written in single
//! precision (a logger's `float`, numpy's `float32`) or to a few decimals:
//!
//! ```text
//! cargo run -p ratefuse-sim --release --example single_precision_logs -- [START_DEG ...]
//! DECIMALS=3 STAND=stands/default.toml cargo run -p ratefuse-sim --release \
//!     --example single_precision_logs
//! ```
//!
//! Per start angle (default 1 000, 5 000, 10 000, 20 000, 40 000, 80 000, 150 000, 300 000 deg:
//! a table that has turned that far) and rate (0.37, 1 and 10.7 deg/s): 20 simulated runs of
//! the stand (random errors only, the study calibration), each written as a wide log with the
//! angle in degrees from the start rounded to an `f32` and printed in its shortest form (with
//! `DECIMALS=d`, in `f64` to `d` decimals, from 0 deg), read through a column map and
//! estimated over ten 0.1 s windows. Printed: the grid the reader marks (counts), how many of
//! the 200 windows the encoder's and the fused intervals cover as `ratefuse estimate` runs
//! them (on the log's own steps, `on_log_grid`) and as read (the counts of the log's numbers
//! under the count law of whole counts). `STAND=FILE` simulates that profile (its counts a
//! revolution, `lines` x `interpolation`, against the log's grid). What README "Wide logs"
//! quotes.

use std::fmt::Write;

use ratefuse_sim::calibration::Calibration;
use ratefuse_sim::experiment::{DEG, Z95, study_calibration};
use ratefuse_sim::pipeline::{Pipeline, check_stand, on_log_grid};
use ratefuse_sim::wide::{ColumnMap, LOG_GRID_KEY};
use ratefuse_sim::{Motion, Recording, Scenario, StandProfile, simulate};

const MAP: &str = "counts_per_revolution = 1048576\nradius_m = 0.25\n[columns]\ntime = \"t\"\n\
                   encoder = \"e\"\ngyro = \"g\"\n[units]\nencoder = \"deg\"\n";

/// Encoder and fused windows covered, and windows.
fn covered(rec: &Recording, cal: &Calibration, truth: f64) -> Result<[u32; 3], String> {
    let pipe = Pipeline::new(cal).map_err(|e| e.to_string())?;
    let mut out = [0; 3];
    for (_, _, w) in pipe.run_windows(rec, 0.1) {
        for (k, r) in [w.encoder_ml, w.ml_fusion].into_iter().enumerate() {
            let r = r.ok_or("no estimate")?;
            out[k] += u32::from((r.rate - truth).abs() <= Z95 * r.variance.sqrt());
        }
        out[2] += 1;
    }
    Ok(out)
}

fn main() -> Result<(), String> {
    let args: Vec<f64> =
        std::env::args().skip(1).map(|a| a.parse().map_err(|_| a)).collect::<Result<_, _>>()?;
    let decimals: Option<usize> = match std::env::var("DECIMALS") {
        Ok(d) => Some(d.parse().map_err(|_| format!("DECIMALS={d}"))?),
        Err(_) => None,
    };
    let starts = match (args.is_empty(), decimals) {
        (false, _) => args,
        (true, None) => vec![1e3, 5e3, 1e4, 2e4, 4e4, 8e4, 1.5e5, 3e5],
        (true, Some(_)) => vec![0.0],
    };
    let p = match std::env::var("STAND") {
        Ok(path) => StandProfile::load(&path).map_err(|e| e.to_string())?,
        Err(_) => StandProfile::default(),
    };
    let cal = study_calibration(&p, Scenario::RandomOnly, 1)?;
    let map = MAP.replace("1048576", &p.encoder.counts_per_revolution().to_string());
    let map = ColumnMap::from_toml_str(&map, "map.toml").map_err(|e| e.to_string())?;
    let offset = p.encoder.count_offset;
    println!(
        "start_deg,rate_deg_s,grid_counts,windows,encoder_on_steps,fused_on_steps,encoder_as_read,\
         fused_as_read"
    );
    for start in starts {
        for rate in [0.37, 1.0, 10.7] {
            let motion = Motion::Constant { rate: rate / DEG, duration: 1.005 };
            let (mut runs, mut other, mut grid) = ([0; 3], [0; 3], String::from("-"));
            for seed in 0..20 {
                let sim = simulate(&p, &motion, Scenario::RandomOnly, 1.005, seed)
                    .map_err(|e| e.to_string())?;
                let deg_per_count = 360.0 / sim.counts_per_revolution as f64;
                let mut text = String::from("t,e,g\n");
                for ((t, c), g) in sim.encoder.iter().zip(sim.gyro.values()) {
                    let x = start + (c - offset) as f64 * deg_per_count;
                    let _ = match decimals {
                        Some(d) => writeln!(text, "{t:?},{x:.d$},{g:?}"),
                        None => writeln!(text, "{t:?},{},{g:?}", x as f32),
                    };
                }
                let rec = map.from_csv_reader(text.as_bytes(), "log").map_err(|e| e.to_string())?;
                check_stand(&rec, &cal)?;
                grid = rec.metadata.get(LOG_GRID_KEY).cloned().unwrap_or_else(|| "-".into());
                // as `ratefuse estimate` runs it
                let on = on_log_grid(&rec, &cal)?;
                let (r, c) = on.as_ref().map_or((&rec, &cal), |(r, c)| (r, c));
                let a = covered(r, c, rate / DEG)?;
                // as read: the counts of the log's numbers, on the count law of whole counts
                let b = covered(&rec, &cal, rate / DEG)?;
                for k in 0..3 {
                    runs[k] += a[k];
                    other[k] += b[k];
                }
            }
            let f = |x: u32| f64::from(x) / f64::from(runs[2]);
            println!(
                "{start},{rate},{grid},{},{:.3},{:.3},{:.3},{:.3}",
                runs[2],
                f(runs[0]),
                f(runs[1]),
                f(other[0]),
                f(other[1])
            );
        }
    }
    Ok(())
}
