//! The 95 % intervals on logs written more coarsely than the sensors resolve, as `ratefuse
//! estimate` runs them (`pipeline::on_log_grid`: on the log's own steps, or back on the
//! sensor's codes) and as read:
//!
//! ```text
//! cargo run -p ratefuse-sim --release --example log_resolution -- angle [START_DEG ...]
//! DECIMALS=3 STAND=FILE cargo run -p ratefuse-sim --release --example log_resolution -- angle
//! cargo run -p ratefuse-sim --release --example log_resolution -- accel
//! ```
//!
//! Each point: 20 simulated runs of the stand (random errors only, the study calibration),
//! each written as a wide log, read through a column map and estimated over ten 0.1 s windows;
//! printed, how many of the 200 windows the sensor's and the fused intervals cover, on the
//! log's grid and as read.
//!
//! - `angle`: the encoder's angle in degrees from each start (default 1 000, 5 000, 10 000,
//!   20 000, 40 000, 80 000, 150 000, 300 000 deg: a table that has turned that far) rounded to
//!   an `f32` and printed in its shortest form; with `DECIMALS=d`, in `f64` to `d` decimals
//!   (from 0 deg). At 0.37, 1 and 10.7 deg/s; the grid the reader marks, in counts. With
//!   `STAND=FILE` the stand is that profile (its counts a revolution, `lines` x
//!   `interpolation`, against the log's grid).
//! - `accel`: the centripetal accelerometer in m/s^2 to 9 decimals (in full), in g to 5 (just
//!   finer than the default step of 1e-4 m/s^2), in g to 4 and mg to 1 (ten steps), in m/s^2
//!   to 3; at 30, 100 and 300 deg/s.
//!
//! What README "Wide logs" quotes.

use std::fmt::Write;

use ratefuse_sim::calibration::Calibration;
use ratefuse_sim::experiment::{DEG, Z95, study_calibration};
use ratefuse_sim::pipeline::{Pipeline, RateVar, WindowResult, check_stand, on_log_grid};
use ratefuse_sim::wide::{ColumnMap, LOG_GRID_KEY, STANDARD_GRAVITY};
use ratefuse_sim::{Motion, Recording, Scenario, StandProfile, simulate};

/// The sensor's and the fused windows covered, and the windows.
fn covered(
    rec: &Recording,
    cal: &Calibration,
    truth: f64,
    sensor: fn(&WindowResult) -> Option<RateVar>,
) -> Result<[u32; 3], String> {
    let pipe = Pipeline::new(cal).map_err(|e| e.to_string())?;
    let mut out = [0; 3];
    for (_, _, w) in pipe.run_windows(rec, 0.1) {
        for (k, r) in [sensor(&w), w.ml_fusion].into_iter().enumerate() {
            let r = r.ok_or("no estimate")?;
            out[k] += u32::from((r.rate - truth).abs() <= Z95 * r.variance.sqrt());
        }
        out[2] += 1;
    }
    Ok(out)
}

/// One point: 20 runs at `rate_deg_s`, each logged by `log` and read through `map`. The
/// coverage on the log's grid and as read, and the encoder grid the reader marked.
fn point(
    p: &StandProfile,
    cal: &Calibration,
    map: &ColumnMap,
    rate_deg_s: f64,
    sensor: fn(&WindowResult) -> Option<RateVar>,
    log: impl Fn(&Recording) -> String,
) -> Result<([u32; 3], [u32; 3], String), String> {
    let truth = rate_deg_s / DEG;
    let motion = Motion::Constant { rate: truth, duration: 1.005 };
    let (mut on, mut read, mut grid) = ([0; 3], [0; 3], String::from("-"));
    for seed in 0..20 {
        let sim =
            simulate(p, &motion, Scenario::RandomOnly, 1.005, seed).map_err(|e| e.to_string())?;
        let rec = map.from_csv_reader(log(&sim).as_bytes(), "log").map_err(|e| e.to_string())?;
        check_stand(&rec, cal)?;
        grid = rec.metadata.get(LOG_GRID_KEY).cloned().unwrap_or_else(|| "-".into());
        let estimated = on_log_grid(&rec, cal)?;
        let (r, c) = estimated.as_ref().map_or((&rec, cal), |(r, c)| (r, c));
        let a = covered(r, c, truth, sensor)?;
        let b = covered(&rec, cal, truth, sensor)?;
        for k in 0..3 {
            on[k] += a[k];
            read[k] += b[k];
        }
    }
    Ok((on, read, grid))
}

/// The point's row after its first `key,` cells: windows, then the sensor's and the fused
/// shares on the grid and as read.
fn shares((on, read, _): &([u32; 3], [u32; 3], String)) -> String {
    let f = |x: u32| f64::from(x) / f64::from(on[2]);
    format!("{},{:.3},{:.3},{:.3},{:.3}", on[2], f(on[0]), f(on[1]), f(read[0]), f(read[1]))
}

fn angle(p: &StandProfile, cal: &Calibration, args: &[String]) -> Result<(), String> {
    let args: Vec<f64> =
        args.iter().map(|a| a.parse().map_err(|_| a.clone())).collect::<Result<_, _>>()?;
    let decimals: Option<usize> = match std::env::var("DECIMALS") {
        Ok(d) => Some(d.parse().map_err(|_| format!("DECIMALS={d}"))?),
        Err(_) => None,
    };
    let starts = match (args.is_empty(), decimals) {
        (false, _) => args,
        (true, None) => vec![1e3, 5e3, 1e4, 2e4, 4e4, 8e4, 1.5e5, 3e5],
        (true, Some(_)) => vec![0.0],
    };
    let map = format!(
        "counts_per_revolution = {}\nradius_m = 0.25\n[columns]\ntime = \"t\"\nencoder = \"e\"\n\
         gyro = \"g\"\n[units]\nencoder = \"deg\"\n",
        p.encoder.counts_per_revolution()
    );
    let map = ColumnMap::from_toml_str(&map, "map.toml").map_err(|e| e.to_string())?;
    let offset = p.encoder.count_offset;
    println!(
        "start_deg,rate_deg_s,grid_counts,windows,encoder_on_steps,fused_on_steps,\
         encoder_as_read,fused_as_read"
    );
    for start in starts {
        for rate in [0.37, 1.0, 10.7] {
            let log = |sim: &Recording| {
                let deg_per_count = 360.0 / sim.counts_per_revolution as f64;
                let mut text = String::from("t,e,g\n");
                for ((t, c), g) in sim.encoder.iter().zip(sim.gyro.values()) {
                    let x = start + (c - offset) as f64 * deg_per_count;
                    let _ = match decimals {
                        Some(d) => writeln!(text, "{t:?},{x:.d$},{g:?}"),
                        None => writeln!(text, "{t:?},{},{g:?}", x as f32),
                    };
                }
                text
            };
            let row = point(p, cal, &map, rate, |w| w.encoder_ml, log)?;
            println!("{start},{rate},{},{}", row.2, shares(&row));
        }
    }
    Ok(())
}

fn accel(p: &StandProfile, cal: &Calibration) -> Result<(), String> {
    let g0 = STANDARD_GRAVITY;
    let cases =
        [("m/s^2", 1.0, 9), ("g", g0, 5), ("g", g0, 4), ("mg", g0 / 1e3, 1), ("m/s^2", 1.0, 3)];
    println!(
        "unit,decimals,rate_deg_s,windows,centripetal_on_codes,fused_on_codes,\
         centripetal_as_read,fused_as_read"
    );
    for (unit, scale, decimals) in cases {
        let map = format!(
            "counts_per_revolution = {}\nradius_m = 0.25\n[columns]\ntime = \"t\"\n\
             encoder = \"e\"\ngyro = \"g\"\ncentripetal = \"a\"\n[units]\ncentripetal = \"{unit}\"\n",
            p.encoder.counts_per_revolution()
        );
        let map = ColumnMap::from_toml_str(&map, "map.toml").map_err(|e| e.to_string())?;
        for rate in [30.0, 100.0, 300.0] {
            let log = |sim: &Recording| {
                let (at, av) = (sim.centripetal.times(), sim.centripetal.values());
                let mut text = String::from("t,e,g,a\n");
                let mut j = 0;
                for ((t, c), g) in sim.encoder.iter().zip(sim.gyro.values()) {
                    let _ = write!(text, "{t:?},{c},{g:?},");
                    if at.get(j).is_some_and(|&a| (a - t).abs() < 1e-9) {
                        let _ = write!(text, "{:.decimals$}", av[j] / scale);
                        j += 1;
                    }
                    text.push('\n');
                }
                text
            };
            let row = point(p, cal, &map, rate, |w| w.centripetal_ml, log)?;
            println!("{unit},{decimals},{rate},{}", shares(&row));
        }
    }
    Ok(())
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let p = match std::env::var("STAND") {
        Ok(path) => StandProfile::load(&path).map_err(|e| e.to_string())?,
        Err(_) => StandProfile::default(),
    };
    let cal = study_calibration(&p, Scenario::RandomOnly, 1)?;
    match args.first().map(String::as_str) {
        Some("angle") => angle(&p, &cal, &args[1..]),
        Some("accel") => accel(&p, &cal),
        _ => Err("usage: log_resolution angle [START_DEG ...] | log_resolution accel".to_owned()),
    }
}
