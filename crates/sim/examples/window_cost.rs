//! Where a window's time goes: `cargo run -p ratefuse-sim --release --example window_cost`.
use std::hint::black_box;
use std::time::Instant;

use ratefuse_core::centripetal::Centripetal;
use ratefuse_core::encoder::Encoder;
use ratefuse_core::estimate::{FitOptions, NoiseScale};
use ratefuse_core::gyro::Gyro;
use ratefuse_sim::experiment::study_calibration;
use ratefuse_sim::pipeline::Pipeline;
use ratefuse_sim::{Motion, Scenario, Simulator, StandProfile};

fn time<R>(n: u64, mut f: impl FnMut() -> R) -> f64 {
    let t0 = Instant::now();
    for _ in 0..n {
        black_box(f());
    }
    t0.elapsed().as_secs_f64() / n as f64 * 1e6
}

fn main() {
    let p = StandProfile::default();
    let t0 = Instant::now();
    let cal = study_calibration(&p, Scenario::WithSystematic, 1).unwrap();
    println!("calibration (EM identification): {:.2} s", t0.elapsed().as_secs_f64());
    println!("mixture components: {}", cal.encoder.weights.len());
    let pipe = Pipeline::new(&cal).unwrap();
    let opts = FitOptions::new();
    let g = &cal.gyro;
    let gyro = Gyro::new(g.half_width, g.scale_factor, g.bias)
        .unwrap()
        .with_noise(NoiseScale::Calibrated(g.sigma))
        .unwrap()
        .with_options(opts);
    let enc = Encoder::new(cal.encoder_mixture().unwrap(), cal.counts_per_rad())
        .unwrap()
        .with_noise(NoiseScale::Calibrated(1.0))
        .unwrap()
        .with_options(opts);
    let c = &cal.centripetal;
    let cen = Centripetal::new(c.half_width, c.scale_factor, c.bias, cal.radius)
        .unwrap()
        .with_noise(NoiseScale::Calibrated(c.sigma))
        .unwrap()
        .with_options(opts);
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
        let sim_t = time(n, || sim.trial_into(3, 0.0, w, &mut inst, &mut rec));
        let run_t = time(n, || pipe.run(&rec, w));
        let g_t = time(n, || gyro.estimate(rec.gyro.values(), None));
        let e_t = time(n, || enc.estimate(rec.encoder.times(), rec.encoder.values(), None));
        let c_t = time(n, || cen.estimate(rec.centripetal.values(), Some(0.1), None));
        let k_t = time(n, || pipe.kalman_only(&rec));
        println!("   kalman {k_t:.1} us");
        let it = gyro.estimate(rec.gyro.values(), None).unwrap().report.evaluations;
        let ie = enc
            .estimate(rec.encoder.times(), rec.encoder.values(), None)
            .unwrap()
            .rate
            .report
            .evaluations;
        println!(
            "T={w}: simulate {sim_t:.1} us, pipeline {run_t:.1} us (gyro {g_t:.1} [{it} passes], encoder {e_t:.1} [{ie} passes], centripetal {c_t:.1})"
        );
    }
}
