//! Where a window's time goes: `cargo run -p ratefuse-sim --release --example window_cost`.
use std::time::Instant;

use ratefuse_sim::experiment::study_calibration;
use ratefuse_sim::pipeline::Pipeline;
use ratefuse_sim::{Motion, Scenario, Simulator, StandProfile};

fn main() {
    let p = StandProfile::default();
    let cal = study_calibration(&p, Scenario::WithSystematic, 1).unwrap();
    let pipe = Pipeline::new(&cal).unwrap();
    for &w in &[1.0, 0.1, 0.01] {
        let sim = Simulator::new(
            &p,
            &Motion::Constant { rate: 0.1, duration: w },
            Scenario::WithSystematic,
            7,
        )
        .unwrap();
        let mut inst = sim.instance(0);
        let mut rec = sim.new_recording();
        let n = (200.0 / w.sqrt()) as u64;
        let t0 = Instant::now();
        for t in 0..n {
            sim.trial_into(t, 0.0, w, &mut inst, &mut rec);
        }
        let sim_t = t0.elapsed().as_secs_f64() / n as f64;
        let t0 = Instant::now();
        for _ in 0..n {
            std::hint::black_box(pipe.run(&rec, w));
        }
        let run_t = t0.elapsed().as_secs_f64() / n as f64;
        println!("T={w}: simulate {:.1} us, pipeline {:.1} us", sim_t * 1e6, run_t * 1e6);
    }
}
