//! Coverage of the reported 95 % intervals when the error models are right.
//!
//! - Scale factors: 1000 seeded calibrations of the gyro (random-only stand, each with its own
//!   grid phase, i.e. a bias offset within one output step, and its own noise), each from 6
//!   rotations at known rates in both directions (ML location of 2000 samples per rate with
//!   the noise sigma known from the rest measurement, then the weighted least-squares line).
//!   With sigma re-estimated in every rotation the intervals were conservative (97.6 %): on
//!   quantised data at one grid phase the observed information of the joint fit overstates
//!   the variance a little. The true scale factor (1, exactly, in this scenario)
//!   must lie inside `M +- 1.96 se` in 93-97 % of them; with 1000 trials the binomial standard
//!   error of a true 95 % is 0.7 %, so the band is about 3 of them.
//! - The fused rate: 1000 seeded 1 s windows at three rates (random errors only): the true rate
//!   inside `rate +- 1.96 se` 93-97 % of the time at each.

use ratefuse_core::calibration::fit_scale_and_bias;
use ratefuse_core::estimate::NoiseScale;
use ratefuse_core::location::UniformGaussLocation;
use ratefuse_sim::experiment::{StudyConfig, run_study};
use ratefuse_sim::rng::splitmix64;
use ratefuse_sim::{Motion, Scenario, Simulator, StandProfile};

#[test]
fn calibrated_scale_factor_intervals_cover() {
    let p = StandProfile::default();
    let rates = [-40.0_f64, -10.0, -2.5, 2.5, 10.0, 40.0].map(f64::to_radians);
    let d = p.gyro.d();
    let loc =
        UniformGaussLocation::new(d).unwrap().with_noise(NoiseScale::Known(p.gyro.sigma)).unwrap();
    let sims: Vec<Simulator> = rates
        .iter()
        .enumerate()
        .map(|(i, &w)| {
            Simulator::new(
                &p,
                &Motion::Constant { rate: w, duration: 2.0 },
                Scenario::RandomOnly,
                900 + i as u64,
            )
            .unwrap()
        })
        .collect();
    let mut inside = 0;
    let trials = 1000_u64;
    let mut inst = sims[0].instance(0);
    let mut rec = sims[0].new_recording();
    for trial in 0..trials {
        // this calibration's grid phase: a bias offset within one output step, the same at
        // every rate (one gyro)
        let u = (splitmix64(trial ^ 0xB1A5) as f64 / u64::MAX as f64 - 0.5) * p.gyro.quantum;
        let (mut g, mut y, mut v) = (Vec::new(), Vec::new(), Vec::new());
        for (sim, &w) in sims.iter().zip(&rates) {
            inst.redraw(sim.profile(), sim.scenario(), sim.seed(), trial);
            inst.gyro.channel_mut().bias += u;
            sim.window_into(&inst, trial, 0.0, 2.0, &mut rec);
            let e = loc.fit(rec.gyro.values(), None).unwrap();
            g.push(w);
            y.push(e.value);
            v.push(e.variance);
        }
        let fit = fit_scale_and_bias(&g, &y, &v).unwrap();
        if (fit.scale - 1.0).abs() <= 1.959964 * fit.scale_se {
            inside += 1;
        }
    }
    let cov = f64::from(inside) / trials as f64;
    eprintln!("scale-factor coverage {cov}");
    assert!((0.93..=0.97).contains(&cov), "scale-factor coverage {cov}");
}

#[test]
fn fused_rate_intervals_cover_when_models_are_right() {
    let cfg = StudyConfig {
        rates_deg_s: vec![0.1, 10.0, 1000.0],
        windows_s: vec![1.0],
        scenarios: vec![Scenario::RandomOnly],
        ..StudyConfig::full(1000, 2024)
    };
    let study = run_study(&StandProfile::default(), &cfg, &|| ()).unwrap();
    let rows: Vec<_> = study.methods.iter().filter(|m| m.method == "ml_fusion").collect();
    assert_eq!(rows.len(), 3);
    for m in rows {
        eprintln!("fused coverage at {} deg/s: {}", m.rate_deg_s, m.coverage95);
        assert_eq!(m.n, 1000);
        assert!((0.93..=0.97).contains(&m.coverage95), "{m:?}");
    }
}
