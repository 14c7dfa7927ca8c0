//! Fusion with one failed sensor: coverage of the checked fusion's 95 % interval, against the
//! plain fusion, for each fault of `fault::standard_faults` at three rates; writes
//! `docs/faults.md`.
//!
//! ```text
//! cargo run -p ratefuse-sim --release --example fault_table [-- --windows 1000 --out docs/faults.md]
//! ```

use std::fmt::Write as _;
use std::time::Instant;

use ratefuse_sim::StandProfile;
use ratefuse_sim::fault::{fault_study, fault_table, standard_faults};

const RATES: [f64; 3] = [0.1, 10.0, 1000.0];
const WINDOW_S: f64 = 1.0;
const SEED: u64 = 20_261_212;

const READING: &str = "## How the check works

- **Screening** (`Pipeline::run`, before any estimator): non-finite samples are dropped; so are \
gross outliers, readings farther from a local robust reference (the running median of 9 of the \
series detrended by its Theil-Sen slope) than `6 d + 15 sigma + 10 MAD + 8 speed` (the uniform \
+ Gaussian law has no mass beyond `d + 8 sigma`; `speed`, the local lower quartile of the \
absolute differences, keeps ramps and kinks; the encoder's gate has the mixture's extent in \
place of `d` and `sigma`); and a stuck output, a run of equal readings whose probability under \
the calibrated law is below 1e-9 (a reading repeats its predecessor with probability at most \
`erf(d / (sigma sqrt 2))`). On clean data nothing is dropped (`tests/faults.rs`: 2000 clean \
windows at constant rates in both scenarios, and windows across a rest-ramp-hold profile).
- **Consistency** (`ratefuse_core::fusion::fuse_checked`): the hypotheses \"every sensor \
consistent\" and \"sensor k failed\" are weighted by their prior (a failure probability of 1e-3 \
per sensor and window) and their evidence, the Gaussian marginal likelihood of the sensors they \
keep with the rate integrated out over the stand's range (+-50 rad/s), a failed sensor's \
reading counting as uniform over that range. The fused rate and variance are the posterior \
mixture's. A sensor whose posterior failure probability passes 1/2 is set aside (`excluded`); \
when no hypothesis passes 0.9 the window is flagged as a conflict.

## Reading the table

- **Dropout, NaN bursts, outliers** cost nothing but the lost samples: screening removes them \
and the sensor's estimate from the rest is honest (coverage as without a fault, with and \
without the check).
- **Dead, saturated, bias jumps** put a sensor far from the others. With three informative \
sensors (1000 deg/s, and 10 deg/s for the gyro's and encoder's faults) it is set aside in every \
window and the coverage is that of the remaining sensors. At 0.1 deg/s the centripetal sensor \
carries no information, so a gyro or encoder fault leaves two sensors that disagree with \
nothing to arbitrate: the window is flagged as a conflict and the interval spans both readings \
(coverage 1.0, but the standard error is the size of the disagreement, 0.02-0.1 deg/s instead \
of 1e-5; for a gyro saturated at its 20 rad/s rail, about 400 deg/s). An encoder reset to 0 is \
the exception: its rate is outside the stand's range, so it is set aside even then. Without the \
check (plain) these faults are covered only where the faulty window's own variance is large \
(a window holding readings from both sides of the fault): 0.94 for a gyro saturated at 0.1 \
deg/s, 0.58 for a dead one, 0.68-0.91 for an encoder's bias jump, 0.14-0.15 for a gyro's at \
every rate. In the table of `1253824` these were about 0.88; which change since lowered them \
was not examined. A check of \
each sensor against its own calibrated noise (the fitted `sigma` far above the calibrated one) \
would let the gyro be set aside at 0.1 deg/s too: not done.
- **A stuck gyro** is the hardest case: frozen at a reading that was right when it stuck, it is \
wrong only by the quantisation (up to `d`, about 60 of its own standard errors), its run of \
equal readings is not improbable for a gyro with `d / sigma = 3`. It is set aside in about \
half of the windows at 1000 deg/s and a quarter at 10 deg/s; about half of the windows at 0.1 \
and 10 deg/s are flagged as conflicts, where the interval widens and the coverage holds; but at \
10 deg/s a healthy sensor is set aside in about 20 % of the windows (the stuck gyro and the \
encoder are both precise, the centripetal sensor too weak to tell them apart).
- The centripetal sensor's faults at 0.1 deg/s change nothing: it is not used there (its \
acceleration `omega^2 R` is below its noise).
";

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut windows = 1000;
    let mut out = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/faults.md").to_string();
    let mut i = 1;
    while i < args.len() {
        match args[i].as_str() {
            "--windows" => {
                windows = args.get(i + 1).and_then(|s| s.parse().ok()).expect("--windows N");
                i += 1;
            }
            "--out" => {
                out.clone_from(args.get(i + 1).expect("--out PATH"));
                i += 1;
            }
            other => panic!("unknown argument {other}"),
        }
        i += 1;
    }
    let profile = StandProfile::default();
    let faults = standard_faults(&profile);
    let start = Instant::now();
    let rows = fault_study(&profile, &RATES, &faults, WINDOW_S, windows, SEED).expect("study");
    let secs = start.elapsed().as_secs_f64();
    let mut md = String::new();
    writeln!(md, "# Fusion with a failed sensor\n").unwrap();
    writeln!(
        md,
        "Seeded windows of {WINDOW_S} s at constant rate (default stand profile, random errors \
         only, the grids at a random phase per window), {windows} per row, each with one fault \
         injected from 30 % of the window on (`crates/sim/src/fault.rs`). Made by\n\n\
         ```\ncargo run -p ratefuse-sim --release --example fault_table\n```\n\n\
         ({secs:.0} s on the build machine, 2 threads). Seed {SEED}.\n"
    )
    .unwrap();
    md.push_str(&fault_table(&rows));
    let faulted: Vec<_> = rows.iter().filter(|r| r.fault.is_some()).collect();
    let total: f64 = faulted.iter().map(|r| r.windows as f64).sum();
    let agg = faulted.iter().map(|r| r.coverage_checked * r.windows as f64).sum::<f64>() / total;
    let agg_plain =
        faulted.iter().map(|r| r.coverage_plain * r.windows as f64).sum::<f64>() / total;
    let worst = faulted.iter().map(|r| r.coverage_checked).fold(1.0, f64::min);
    let worst_plain = faulted.iter().map(|r| r.coverage_plain).fold(1.0, f64::min);
    writeln!(
        md,
        "\nOver all {total} faulted windows the checked fusion's 95 % interval holds the true rate \
         in {:.1} % of them (worst cell {:.1} %); the plain fusion's in {:.1} % (worst cell \
         {:.1} %).\n",
        100.0 * agg,
        100.0 * worst,
        100.0 * agg_plain,
        100.0 * worst_plain
    )
    .unwrap();
    md.push_str(READING);
    print!("{md}");
    std::fs::write(&out, md).unwrap();
    eprintln!("wrote {out}");
}
