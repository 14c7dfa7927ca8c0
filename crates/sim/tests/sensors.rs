//! Statistics of the simulated sensors against their models, with fixed seeds.
//!
//! Tolerances are stated in standard errors of the estimate (5 SE unless said otherwise), with
//! enough samples for the claimed precision.

use std::f64::consts::TAU;

use ratefuse_sim::encoder::RAD_PER_ARCSEC;
use ratefuse_sim::motion::Step;
use ratefuse_sim::{Motion, Scenario, Simulator, StandProfile, simulate};

/// Standard normal CDF.
fn phi_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn variance(v: &[f64]) -> f64 {
    let m = mean(v);
    v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
}

/// Gyro error `y - (omega + b0)` over a ramp sweeping thousands of output steps: mean 0 and
/// variance `d^2/3 + sigma^2`, for d/sigma of 0.5, 3 (the default) and 10.
#[test]
fn gyro_quantised_error_is_uniform_plus_gaussian() {
    for h in [0.5, 3.0, 10.0] {
        let mut profile = StandProfile::default();
        let d = 0.5 * profile.gyro.quantum;
        profile.gyro.sigma = d / h;
        let sigma = profile.gyro.sigma;
        let motion = Motion::Ramp { from: 0.0, to: 2.0, duration: 200.0 };
        let recording = simulate(&profile, &motion, Scenario::RandomOnly, 200.0, 11).unwrap();
        let errors: Vec<f64> =
            recording.gyro.iter().map(|(t, y)| y - (motion.rate(t) + profile.gyro.bias)).collect();
        let n = errors.len() as f64;
        assert_eq!(errors.len(), 200_000);
        let model_var = d * d / 3.0 + sigma * sigma;
        // fourth central moment of u + n: d^4/5 + 6 (d^2/3) sigma^2 + 3 sigma^4
        let mu4 = d.powi(4) / 5.0 + 2.0 * d * d * sigma * sigma + 3.0 * sigma.powi(4);
        let se_mean = (model_var / n).sqrt();
        let se_var = ((mu4 - model_var * model_var) / n).sqrt();
        let (m, v) = (mean(&errors), variance(&errors));
        assert!(m.abs() < 5.0 * se_mean, "h = {h}: mean {m:e}, 5 SE = {:e}", 5.0 * se_mean);
        assert!(
            (v - model_var).abs() < 5.0 * se_var,
            "h = {h}: variance {v:e} vs d^2/3 + sigma^2 = {model_var:e} (5 SE = {:e})",
            5.0 * se_var
        );
        // every reading sits on the grid k * 2d
        for (_, y) in recording.gyro.iter().take(1000) {
            let k = y / profile.gyro.quantum;
            assert!((k - k.round()).abs() < 1e-6, "{y} is off the grid");
        }
    }
}

/// At one fixed rate the readings are a quantised Gaussian: P(k 2d) = Phi((k 2d + d - mu)/s) -
/// Phi((k 2d - d - mu)/s), i.e. 2d times the uniform+Gaussian density at the residual.
#[test]
fn gyro_readings_at_a_fixed_rate_follow_the_quantised_gaussian() {
    let mut profile = StandProfile::default();
    profile.gyro.sigma = profile.gyro.quantum; // d/sigma = 0.5: several grid values visited
    let (q, sigma) = (profile.gyro.quantum, profile.gyro.sigma);
    let rate = 0.123_456;
    let mu = rate + profile.gyro.bias;
    let motion = Motion::Constant { rate, duration: 100.0 };
    let recording = simulate(&profile, &motion, Scenario::RandomOnly, 100.0, 5).unwrap();
    let n = recording.gyro.len() as f64;
    let k_mu = (mu / q).round() as i64;
    for k in k_mu - 4..=k_mu + 4 {
        let level = k as f64 * q;
        let p = phi_cdf((level + 0.5 * q - mu) / sigma) - phi_cdf((level - 0.5 * q - mu) / sigma);
        let count =
            recording.gyro.values().iter().filter(|&&y| (y / q).round() as i64 == k).count();
        let se = (n * p * (1.0 - p)).sqrt().max(1.0);
        assert!(
            (count as f64 - n * p).abs() < 5.0 * se,
            "level {k}: {count} readings, expected {:.1}",
            n * p
        );
    }
}

#[test]
fn gyro_saturates_at_its_range() {
    let profile = StandProfile::default();
    let motion = Motion::Constant { rate: 30.0, duration: 1.0 };
    let recording = simulate(&profile, &motion, Scenario::RandomOnly, 0.1, 1).unwrap();
    let top = (profile.gyro.range / profile.gyro.quantum).floor() * profile.gyro.quantum;
    assert!(recording.gyro.values().iter().all(|&y| y == top));
    let motion = Motion::Constant { rate: -30.0, duration: 1.0 };
    let recording = simulate(&profile, &motion, Scenario::RandomOnly, 0.1, 1).unwrap();
    assert!(recording.gyro.values().iter().all(|&y| y == -top));
}

/// The gyro's nonlinearity: with noise tiny and a fine grid, the reading at rate omega is
/// M omega + k2 omega^2 + b with k2 = ppm * 1e-6 / range.
#[test]
fn gyro_nonlinearity_is_quadratic_in_ppm_of_full_scale() {
    let mut profile = StandProfile::default();
    profile.gyro.sigma = 1e-12;
    profile.gyro.quantum = 1e-12;
    profile.gyro.bias_instability = ratefuse_sim::digital::BiasInstability::None;
    let rate = 15.0;
    let motion = Motion::Constant { rate, duration: 1.0 };
    let sim = Simulator::new(&profile, &motion, Scenario::WithSystematic, 3).unwrap();
    let instance = sim.instance(0);
    let channel = instance.gyro.channel();
    let mut window = sim.new_recording();
    sim.window_into(&instance, 0, 0.0, 0.01, &mut window);
    let expected = channel.scale_factor * rate
        + profile.gyro.nonlinearity_ppm * 1e-6 / profile.gyro.range * rate * rate
        + channel.bias;
    for &y in window.gyro.values() {
        assert!((y - expected).abs() < 1e-10, "{y} vs {expected}");
    }
    // at full scale the quadratic term is nonlinearity_ppm of full scale
    let at_full = channel.quadratic * profile.gyro.range * profile.gyro.range;
    assert!((at_full - 10e-6 * profile.gyro.range).abs() < 1e-15);
}

/// With noise, jitter and systematic errors off, the count is round(theta C / 2 pi) + c0 for
/// the true scale angle theta = start angle + motion angle, at large counts too.
#[test]
fn encoder_count_is_the_rounded_angle() {
    let mut profile = StandProfile::default();
    profile.encoder.noise_arcsec = 0.0;
    profile.encoder.jitter_s = 0.0;
    let motion = Motion::Ramp { from: 0.0, to: 17.0, duration: 10.0 };
    let sim = Simulator::new(&profile, &motion, Scenario::RandomOnly, 8).unwrap();
    let instance = sim.instance(0);
    let mut window = sim.new_recording();
    sim.window_into(&instance, 0, 0.0, 10.0, &mut window);
    let cpr = profile.encoder.counts_per_revolution() as f64;
    let start = instance.encoder.start_angle();
    assert!((0.0..TAU).contains(&start));
    for (t, count) in window.encoder.iter() {
        let theta = start + motion.angle(t);
        let expected = (theta * cpr / TAU).round() as i64 + profile.encoder.count_offset;
        assert_eq!(count, expected, "t = {t}");
    }
    // 85 rad is 13.5 revolutions: counts well beyond 2^31 + 13 revolutions
    let last = *window.encoder.values().last().unwrap();
    let cpr_i = profile.encoder.counts_per_revolution() as i64;
    assert!(last > profile.encoder.count_offset + 13 * cpr_i);
}

/// With systematic errors on (noise and jitter off), count * q - theta follows the drawn error
/// function within half a count, and its rms over a revolution is sqrt(sum A^2 / 2).
#[test]
fn encoder_systematic_error_follows_its_harmonics() {
    let mut profile = StandProfile::default();
    profile.encoder.noise_arcsec = 0.0;
    profile.encoder.jitter_s = 0.0;
    let motion = Motion::Constant { rate: TAU / 10.0, duration: 10.0 }; // one revolution
    let sim = Simulator::new(&profile, &motion, Scenario::WithSystematic, 21).unwrap();
    let instance = sim.instance(0);
    let mut window = sim.new_recording();
    sim.window_into(&instance, 0, 0.0, 10.0, &mut window);
    let q = TAU / profile.encoder.counts_per_revolution() as f64;
    let start = instance.encoder.start_angle();
    let mut squares = 0.0;
    for (t, count) in window.encoder.iter() {
        let theta = start + motion.angle(t);
        let read = (count - profile.encoder.count_offset) as f64 * q;
        let model = instance.encoder.systematic_error(theta);
        assert!((read - theta - model).abs() <= 0.5 * q * (1.0 + 1e-6), "t = {t}");
        squares += model * model;
    }
    let rms = (squares / window.encoder.len() as f64).sqrt() / RAD_PER_ARCSEC;
    let a2: f64 = profile.encoder.harmonics.iter().map(|h| h.amplitude_arcsec.powi(2)).sum::<f64>()
        + profile.encoder.interpolation_error_arcsec.powi(2);
    let expected = (a2 / 2.0).sqrt();
    // 10 000 samples over exactly one revolution: the harmonics average exactly; the
    // interpolation term is sampled pseudo-randomly (aliased), hence the 2 % tolerance
    assert!((rms - expected).abs() < 0.02 * expected, "rms {rms} arcsec vs {expected}");
    // off under RandomOnly
    let plain = Simulator::new(&profile, &motion, Scenario::RandomOnly, 21).unwrap().instance(0);
    assert_eq!(plain.encoder.systematic_error(1.234), 0.0);
    assert_eq!(plain.encoder.start_angle(), start, "instances pair across scenarios");
}

/// Jitter at a high constant rate and white angle noise: the angle error count * q - theta(t)
/// has variance (omega sigma_j)^2 + sigma_n^2 + q^2/12.
#[test]
fn encoder_jitter_and_noise_have_their_variance() {
    let mut profile = StandProfile::default();
    profile.encoder.jitter_s = 1e-7;
    profile.encoder.noise_arcsec = 0.3;
    let omega = 10.0;
    let motion = Motion::Constant { rate: omega, duration: 100.0 };
    let sim = Simulator::new(&profile, &motion, Scenario::RandomOnly, 77).unwrap();
    let instance = sim.instance(0);
    let mut window = sim.new_recording();
    sim.window_into(&instance, 0, 0.0, 100.0, &mut window);
    let q = TAU / profile.encoder.counts_per_revolution() as f64;
    let start = instance.encoder.start_angle();
    let errors: Vec<f64> = window
        .encoder
        .iter()
        .map(|(t, c)| (c - profile.encoder.count_offset) as f64 * q - (start + motion.angle(t)))
        .collect();
    let noise = profile.encoder.noise_arcsec * RAD_PER_ARCSEC;
    let gauss = (omega * profile.encoder.jitter_s).powi(2) + noise * noise;
    let model = gauss + q * q / 12.0;
    let n = errors.len() as f64;
    // the Gaussian part dominates: var of the variance estimate ~ 2 model^2 / n
    let se_var = model * (2.0 / n).sqrt();
    let v = variance(&errors);
    assert!((v - model).abs() < 5.0 * se_var, "variance {v:e} vs {model:e}");
    assert!(mean(&errors).abs() < 5.0 * (model / n).sqrt());
}

#[test]
fn centripetal_reads_omega_squared_r_and_tangential_reads_r_alpha() {
    let profile = StandProfile::default();
    let omega = 3.0;
    let motion = Motion::Constant { rate: -omega, duration: 100.0 };
    let recording = simulate(&profile, &motion, Scenario::RandomOnly, 100.0, 4).unwrap();
    let n = recording.centripetal.len() as f64;
    let a = &profile.centripetal;
    let se = (a.sigma * a.sigma + a.quantum * a.quantum / 12.0).sqrt() / n.sqrt();
    let m = mean(recording.centripetal.values());
    assert!((m - (omega * omega * profile.radius + a.bias)).abs() < 5.0 * se, "{m}");
    let mt = mean(recording.tangential.values());
    assert!((mt - profile.tangential.bias).abs() < 5.0 * se, "{mt}");

    // a step profile: R alpha during the ramps
    let alpha = 2.0;
    let motion = Motion::Steps {
        initial_rate: 0.0,
        max_accel: alpha,
        steps: vec![Step { rate: 20.0, duration: 12.0 }],
    };
    let recording = simulate(&profile, &motion, Scenario::RandomOnly, 12.0, 4).unwrap();
    let during: Vec<f64> =
        recording.tangential.iter().filter(|&(t, _)| t < 10.0).map(|(_, y)| y).collect();
    let after: Vec<f64> =
        recording.tangential.iter().filter(|&(t, _)| t > 10.0).map(|(_, y)| y).collect();
    let sd = (a.sigma * a.sigma + a.quantum * a.quantum / 12.0).sqrt();
    let expected = profile.radius * alpha + profile.tangential.bias;
    assert!((mean(&during) - expected).abs() < 5.0 * sd / (during.len() as f64).sqrt());
    assert!(
        (mean(&after) - profile.tangential.bias).abs() < 5.0 * sd / (after.len() as f64).sqrt()
    );
}

/// WithSystematic draws residual errors with the budgets' standard deviations; RandomOnly
/// keeps the nominal values exactly.
#[test]
fn systematic_draws_have_their_budgets() {
    let profile = StandProfile::default();
    let motion = Motion::Rest { duration: 1.0 };
    let with = Simulator::new(&profile, &motion, Scenario::WithSystematic, 99).unwrap();
    let without = Simulator::new(&profile, &motion, Scenario::RandomOnly, 99).unwrap();
    let trials = 4000;
    let mut bias = Vec::new();
    let mut scale = Vec::new();
    let mut acc_bias = Vec::new();
    for trial in 0..trials {
        let i = with.instance(trial);
        bias.push(i.gyro.channel().bias - profile.gyro.bias);
        scale.push(i.gyro.channel().scale_factor / profile.gyro.scale_factor - 1.0);
        acc_bias.push(i.centripetal.channel().bias - profile.centripetal.bias);
        let plain = without.instance(trial);
        assert_eq!(plain.gyro.channel().bias, profile.gyro.bias);
        assert_eq!(plain.gyro.channel().scale_factor, profile.gyro.scale_factor);
        assert_eq!(plain.gyro.channel().quadratic, 0.0);
        assert_eq!(plain.tangential.channel().bias, profile.tangential.bias);
    }
    // standard error of a standard deviation from n draws: sd / sqrt(2 n)
    let tol = 5.0 / (2.0 * trials as f64).sqrt();
    for (name, values, budget) in [
        ("gyro bias", &bias, profile.gyro.bias_budget),
        ("gyro scale", &scale, profile.gyro.scale_factor_budget_ppm * 1e-6),
        ("centripetal bias", &acc_bias, profile.centripetal.bias_budget),
    ] {
        let sd = variance(values).sqrt();
        assert!((sd / budget - 1.0).abs() < tol, "{name}: sd {sd:e} vs budget {budget:e}");
        assert!(mean(values).abs() < 5.0 * budget / (trials as f64).sqrt(), "{name}: mean");
    }
}

/// The white noise of a trial is the same under both scenarios (own streams for drift and
/// systematic draws), so the two differ by the systematic part only.
#[test]
fn scenarios_share_the_noise_of_a_trial() {
    let mut profile = StandProfile::default();
    profile.gyro.quantum = 1e-12; // fine grid: differences are not hidden by quantisation
    profile.gyro.nonlinearity_ppm = 0.0;
    let motion = Motion::Constant { rate: 1.0, duration: 1.0 };
    let with = Simulator::new(&profile, &motion, Scenario::WithSystematic, 5).unwrap();
    let without = Simulator::new(&profile, &motion, Scenario::RandomOnly, 5).unwrap();
    let (mut a, mut b) = (with.new_recording(), without.new_recording());
    let instance = with.instance(3);
    with.window_into(&instance, 3, 0.0, 0.2, &mut a);
    without.window_into(&without.instance(3), 3, 0.0, 0.2, &mut b);
    let c = instance.gyro.channel();
    let drift_bound = 6.0 * 1e-7; // 6 sigma of the Gauss-Markov bias
    for ((_, ya), (_, yb)) in a.gyro.iter().zip(b.gyro.iter()) {
        // ya - yb = (M - M0) omega + (b - b0) + beta(t)  (noise cancels)
        let systematic = (c.scale_factor - 1.0) * 1.0 + (c.bias - profile.gyro.bias);
        assert!((ya - yb - systematic).abs() < drift_bound, "{ya} {yb}");
    }
}
