//! The encoder's stated 95 % interval on windows of a constant rate, split by how many times the
//! count changes in the window (none: a plateau; otherwise the count toggles or advances):
//!
//! ```text
//! cargo run -p ratefuse-sim --release --example plateau_windows -- \
//!     STAND.toml RATE_DEG_S WINDOW_S SCENARIO TRIALS CAL_SEED [SIGMA_COUNTS]
//! ```
//!
//! `simulate` (seed = trial) + the study calibration of `STAND` in `SCENARIO` (`random_only` or
//! `with_systematic`, mixture identification seeded by `CAL_SEED`, no harmonic compensation) +
//! the pipeline's window, as a user's path runs them. Prints the calibrated mixture, then per
//! class the windows, how many the encoder's and the fused 95 % intervals cover (the study's
//! rule, `experiment::Z95`), the encoder's
//! mean `z^2` (1 for a correct variance) and its median stated standard error. With
//! `SIGMA_COUNTS` the identified mixture is replaced by one Gaussian of that standard deviation
//! (counts) about 0: the stand's own noise law, to tell the calibration's part from the
//! estimator's. Then, over every window, how many of the gyro's and the accelerometers' ML
//! intervals cover and their mean `z^2`: at one fixed rate, one phase of their output grids (the
//! study draws a phase a trial). What docs/coverage.md ("A coarse encoder at sub-count motion",
//! "At a fixed rate, the output grid's phase") quotes.

use ratefuse_sim::experiment::Z95;
use ratefuse_sim::pipeline::Pipeline;
use ratefuse_sim::{Motion, Scenario, StandProfile};

#[derive(Default)]
struct Class {
    n: usize,
    enc_covered: usize,
    fused_covered: usize,
    z2: f64,
    sds: Vec<f64>,
}

fn main() -> Result<(), String> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let (args, sigma) = match a.as_slice() {
        [rest @ .., s] if a.len() == 7 => (rest, Some(s.as_str())),
        rest => (rest, None),
    };
    let [stand, rate, window, scenario, trials, cal_seed] = args else {
        return Err(
            "usage: STAND.toml RATE_DEG_S WINDOW_S SCENARIO TRIALS CAL_SEED [SIGMA_COUNTS]"
                .to_owned(),
        );
    };
    let num = |s: &str| s.parse::<f64>().map_err(|e| format!("{s}: {e}"));
    let text = std::fs::read_to_string(stand).map_err(|e| format!("{stand}: {e}"))?;
    let p = StandProfile::from_toml_str(&text, stand).map_err(|e| e.to_string())?;
    let scenario = match scenario.as_str() {
        "random_only" => Scenario::RandomOnly,
        "with_systematic" => Scenario::WithSystematic,
        s => return Err(format!("scenario {s}: random_only or with_systematic")),
    };
    let (rate, window) = (num(rate)?.to_radians(), num(window)?);
    let trials: u64 = trials.parse().map_err(|e| format!("{trials}: {e}"))?;
    let cal_seed: u64 = cal_seed.parse().map_err(|e| format!("{cal_seed}: {e}"))?;
    let mut cal = ratefuse_sim::experiment::study_calibration(&p, scenario, cal_seed)?;
    if let Some(sigma) = sigma {
        cal.encoder.weights = vec![1.0];
        cal.encoder.means = vec![0.0];
        cal.encoder.sigmas = vec![num(sigma)?];
    }
    println!(
        "encoder mixture: weights {:?}, means {:?} counts, sigmas {:?} counts",
        cal.encoder.weights, cal.encoder.means, cal.encoder.sigmas
    );
    let pipe = Pipeline::new(&cal).map_err(|e| e.to_string())?;
    let motion = Motion::Constant { rate, duration: window };
    let (mut plateau, mut moving) = (Class::default(), Class::default());
    let mut others =
        [("gyro", 0usize, 0usize, 0.0f64), ("centripetal", 0, 0, 0.0), ("tangential", 0, 0, 0.0)];
    for seed in 0..trials {
        let rec = ratefuse_sim::simulate(&p, &motion, scenario, window, seed)
            .map_err(|e| e.to_string())?;
        let w = pipe.run(&rec, window);
        let v = rec.encoder.values();
        let class = if v.windows(2).all(|c| c[0] == c[1]) { &mut plateau } else { &mut moving };
        class.n += 1;
        let covers = |r: Option<ratefuse_sim::pipeline::RateVar>| {
            r.is_some_and(|r| (r.rate - rate).abs() <= Z95 * r.variance.sqrt())
        };
        class.fused_covered += usize::from(covers(w.ml_fusion));
        let st = &w.ml_stated;
        for (o, r) in others.iter_mut().zip([st.gyro, st.centripetal, st.tangential]) {
            if let Some(r) = r {
                o.1 += 1;
                o.2 += usize::from(covers(Some(r)));
                o.3 += (r.rate - rate).powi(2) / r.variance;
            }
        }
        if let Some(e) = w.ml_stated.encoder {
            class.enc_covered += usize::from(covers(Some(e)));
            class.z2 += (e.rate - rate).powi(2) / e.variance;
            class.sds.push(e.variance.sqrt());
        }
    }
    for (name, c) in [("plateau (no count change)", &mut plateau), ("count changes", &mut moving)] {
        c.sds.sort_by(f64::total_cmp);
        let median = c.sds.get(c.sds.len() / 2).copied().unwrap_or(f64::NAN);
        println!(
            "{name}: {} windows, encoder covers {}, fused covers {}, encoder mean z^2 {:.3e}, \
             median stated se {:.3e} rad/s",
            c.n,
            c.enc_covered,
            c.fused_covered,
            c.z2 / c.sds.len().max(1) as f64,
            median
        );
    }
    for (name, n, covered, z2) in others {
        println!(
            "{name} (every window): {n} estimates, covers {covered}, mean z^2 {:.3e}",
            z2 / n.max(1) as f64
        );
    }
    println!("(the rate: {rate:.6e} rad/s)");
    Ok(())
}
