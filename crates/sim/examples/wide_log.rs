//! Writes the example wide log `stands/wide/log.csv`: a simulated run written the way a stand
//! logger writes it, a row per millisecond and a column per sensor, in the logger's units (time
//! in ms, the encoder's angle in degrees, the gyro's output codes, the accelerometers in g;
//! the 500 Hz accelerometers leave every other row empty). Its column map is
//! `stands/wide/columns.toml`.
//!
//! ```text
//! cargo run -p ratefuse-sim --release --example wide_log [-- stands/wide/log.csv]
//! ```
//!
//! The data are those of `ratefuse simulate --rate 10 --duration 0.5 --seed 18` (the default
//! stand, `with_systematic`), so `ratefuse estimate` gives the same table from either file
//! (tests/cli.rs). Times, encoder counts and gyro readings are written so that the map's
//! conversion gives back the simulated `f64` bit for bit (the program checks it); the
//! accelerometers' `a / 9.80665` g come back within a rounding or two of the conversion.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use ratefuse_sim::experiment::DEG;
use ratefuse_sim::wide::STANDARD_GRAVITY;
use ratefuse_sim::{Motion, Scenario, StandProfile, simulate};

const RATE_DEG_S: f64 = 10.0;
const DURATION_S: f64 = 0.5;
const SEED: u64 = 18;
/// The gyro's output step (stands/default.toml, `gyro.quantum`), rad/s per code.
const GYRO_STEP: f64 = 1.2e-4;

fn main() {
    let out = std::env::args().nth(1).unwrap_or_else(|| "stands/wide/log.csv".to_owned());
    let profile = StandProfile::default();
    assert_eq!(profile.gyro.quantum, GYRO_STEP, "the gyro's step changed: update columns.toml");
    let motion = Motion::Constant { rate: RATE_DEG_S / DEG, duration: DURATION_S };
    let rec = simulate(&profile, &motion, Scenario::WithSystematic, DURATION_S, SEED).unwrap();
    let cpr = rec.counts_per_revolution as f64;

    // one row per millisecond that has a sample; cells by sensor
    let ms = |t: f64| {
        let k = (t * 1e3).round() as i64;
        assert_eq!((k as f64 / 1e3).to_bits(), t.to_bits(), "{t} s is not a whole ms");
        k
    };
    let mut rows: BTreeMap<i64, [String; 4]> = BTreeMap::new();
    for (t, c) in rec.encoder.iter() {
        let deg = c as f64 * 360.0 / cpr;
        assert_eq!((deg / 360.0 * cpr).round() as i64, c, "count {c}");
        rows.entry(ms(t)).or_default()[0] = format!("{deg:?}");
    }
    for (t, v) in rec.gyro.iter() {
        let code = (v / GYRO_STEP).round();
        assert_eq!((code * GYRO_STEP).to_bits(), v.to_bits(), "gyro {v:?}");
        rows.entry(ms(t)).or_default()[1] = format!("{}", code as i64);
    }
    for (k, samples) in [(2, &rec.centripetal), (3, &rec.tangential)] {
        for (t, a) in samples.iter() {
            rows.entry(ms(t)).or_default()[k] = format!("{:?}", a / STANDARD_GRAVITY);
        }
    }

    let mut text = String::new();
    let _ = writeln!(text, "# Example stand log (wide): columns.toml maps its columns and units.");
    let _ = writeln!(
        text,
        "# Made by `cargo run -p ratefuse-sim --release --example wide_log`: the run of \
         `ratefuse simulate --rate {RATE_DEG_S} --duration {DURATION_S} --seed {SEED}`"
    );
    let _ = writeln!(
        text,
        "# (default stand, with_systematic), time in ms, encoder angle in deg, gyro codes of \
         {GYRO_STEP} rad/s, accelerometers in g (500 Hz: every other row empty)."
    );
    let _ = writeln!(text, "t_ms,enc_deg,gyro_code,acc_c_g,acc_t_g,temp_c");
    for (k, cells) in &rows {
        // a logger's column the map does not name (the table's temperature)
        let temp = 23.5 + 0.001 * (*k as f64 / 100.0).floor();
        let _ = writeln!(text, "{k},{},{temp:.3}", cells.join(","));
    }
    std::fs::write(&out, text).unwrap();
    println!("wrote {out} ({} rows)", rows.len());
}
