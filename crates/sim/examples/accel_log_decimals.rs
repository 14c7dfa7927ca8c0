//! The centripetal accelerometer's and the fused 95 % intervals on logs whose acceleration was
//! written to a few decimals:
//!
//! ```text
//! cargo run -p ratefuse-sim --release --example accel_log_decimals
//! ```
//!
//! Per unit and decimals (m/s^2 to 9, the digits in full; g to 5, just finer than the default
//! accelerometer's step of 1e-4 m/s^2; g to 4 and mg to 1, ten steps; m/s^2 to 3) and rate
//! (30, 100 and 300 deg/s): 20 simulated runs of the default stand (random errors only, the
//! study calibration), each written as a wide log (the encoder in counts, the gyro in rad/s in
//! full), read through a column map and estimated over ten 0.1 s windows. Printed: how many
//! of the 200 windows the centripetal's and the fused intervals cover as `ratefuse estimate`
//! runs them (`on_log_grid`: back on the codes where the log is finer than the step, the log's
//! step where it is coarser) and as read. What README "Wide logs" quotes.

use std::fmt::Write;

use ratefuse_sim::calibration::Calibration;
use ratefuse_sim::experiment::{DEG, Z95, study_calibration};
use ratefuse_sim::pipeline::{Pipeline, check_stand, on_log_grid};
use ratefuse_sim::wide::{ColumnMap, STANDARD_GRAVITY};
use ratefuse_sim::{Motion, Recording, Scenario, StandProfile, simulate};

/// Centripetal and fused windows covered, and windows.
fn covered(rec: &Recording, cal: &Calibration, truth: f64) -> Result<[u32; 3], String> {
    let pipe = Pipeline::new(cal).map_err(|e| e.to_string())?;
    let mut out = [0; 3];
    for (_, _, w) in pipe.run_windows(rec, 0.1) {
        for (k, r) in [w.centripetal_ml, w.ml_fusion].into_iter().enumerate() {
            let r = r.ok_or("no estimate")?;
            out[k] += u32::from((r.rate - truth).abs() <= Z95 * r.variance.sqrt());
        }
        out[2] += 1;
    }
    Ok(out)
}

fn main() -> Result<(), String> {
    let p = StandProfile::default();
    let cal = study_calibration(&p, Scenario::RandomOnly, 1)?;
    let g0 = STANDARD_GRAVITY;
    let cases =
        [("m/s^2", 1.0, 9), ("g", g0, 5), ("g", g0, 4), ("mg", g0 / 1e3, 1), ("m/s^2", 1.0, 3)];
    println!(
        "unit,decimals,rate_deg_s,windows,centripetal_on_codes,fused_on_codes,\
         centripetal_as_read,fused_as_read"
    );
    for (unit, scale, decimals) in cases {
        let map = format!(
            "counts_per_revolution = 1048576\nradius_m = 0.25\n[columns]\ntime = \"t\"\n\
             encoder = \"e\"\ngyro = \"g\"\ncentripetal = \"a\"\n[units]\ncentripetal = \"{unit}\"\n"
        );
        let map = ColumnMap::from_toml_str(&map, "map.toml").map_err(|e| e.to_string())?;
        for rate in [30.0, 100.0, 300.0] {
            let motion = Motion::Constant { rate: rate / DEG, duration: 1.005 };
            let (mut on, mut read) = ([0; 3], [0; 3]);
            for seed in 0..20 {
                let sim = simulate(&p, &motion, Scenario::RandomOnly, 1.005, seed)
                    .map_err(|e| e.to_string())?;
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
                let rec = map.from_csv_reader(text.as_bytes(), "log").map_err(|e| e.to_string())?;
                check_stand(&rec, &cal)?;
                let grid = on_log_grid(&rec, &cal)?;
                let (r, c) = grid.as_ref().map_or((&rec, &cal), |(r, c)| (r, c));
                let a = covered(r, c, rate / DEG)?;
                let b = covered(&rec, &cal, rate / DEG)?;
                for k in 0..3 {
                    on[k] += a[k];
                    read[k] += b[k];
                }
            }
            let f = |x: u32| f64::from(x) / f64::from(on[2]);
            println!(
                "{unit},{decimals},{rate},{},{:.3},{:.3},{:.3},{:.3}",
                on[2],
                f(on[0]),
                f(on[1]),
                f(read[0]),
                f(read[1])
            );
        }
    }
    Ok(())
}
