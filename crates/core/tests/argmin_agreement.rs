//! Agreement with an independent solver: argmin's BFGS (More-Thuente line search) on the same
//! likelihoods, written here from the kernel densities with their own centring and scaling
//! (mean / standard deviation, not the core's midrange / half-range or least-squares frame).
//!
//! For each estimator, at least 100 seeded datasets; the rates must agree to within 1e-6 of the
//! core's reported standard error. Only windows where the joint ML exists are compared (the
//! core's fallbacks are not maximum-likelihood answers); the test requires at least 100 of them.
//! The encoder's mixture likelihood can have two maxima: a window where the core's answer is
//! another maximum with a higher likelihood than argmin's (one of 110, measured) is counted
//! apart, at most 2 of them.
//!
//! argmin is asked for `||g|| <= 1e-7 sqrt(N)` (the parameters here are scaled so that the
//! Hessian is about `N`: within `1e-7` standard errors of the optimum). It often cannot get
//! there: once the cost changes by less than its own rounding (a sum of N terms), the
//! More-Thuente line search returns a zero step, the BFGS update divides by `y^T s = 0`, and the
//! parameters become NaN, after which the line search never ends (METHOD.md section 6). So each
//! problem here records the iterate with the smallest gradient norm (the gradient, unlike the
//! cost, has no cancellation), the cost errors out on non-finite parameters or past a call
//! limit, and argmin's answer is its best iterate by gradient. The check then needs that
//! iterate to be within 1e-6 standard errors, which it is.

use crate::estimation;

use std::cell::RefCell;
use std::rc::Rc;

use argmin::core::{CostFunction, Error as ArgminError, Executor, Gradient};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::BFGS;
use estimation::{encoder, encoder_mixture, mean, rng, uniform_gauss};
use ratefuse_core::{
    Centripetal, Encoder, GaussMixture, Gyro, Method, NoiseScale, Tangential, UniformGauss,
    VarianceSource,
};

/// Relative agreement required: |rate_core - rate_argmin| <= TOL * standard error.
const TOL: f64 = 1e-6;

/// Minus the uniform + Gaussian log-likelihood in `p = ((mu - ybar)/s, ln(sigma/s))`, or in
/// `p = ((mu - ybar)/s)` with `sigma` fixed.
struct UgNll<'a> {
    y: &'a [f64],
    law: UniformGauss<f64>,
    ybar: f64,
    s: f64,
    sigma: Option<f64>,
    track: Track,
}

/// Cost evaluations allowed per argmin run.
const MAX_CALLS: usize = 5000;

/// Call count and the best iterate by gradient norm, shared with the driver.
#[derive(Clone, Default)]
struct Track(Rc<RefCell<(usize, f64, Vec<f64>)>>);

impl Track {
    fn count(&self, p: &[f64]) -> Result<(), ArgminError> {
        let mut t = self.0.borrow_mut();
        t.0 += 1;
        if t.0 > MAX_CALLS {
            return Err(ArgminError::msg("argmin exceeded the call limit"));
        }
        if p.iter().any(|x| !x.is_finite()) {
            return Err(ArgminError::msg("argmin produced non-finite parameters"));
        }
        Ok(())
    }

    fn gradient(&self, p: &[f64], g: &[f64]) {
        let norm = g.iter().map(|x| x * x).sum::<f64>().sqrt();
        let mut t = self.0.borrow_mut();
        if t.2.is_empty() || norm < t.1 {
            t.1 = norm;
            t.2 = p.to_vec();
        }
    }

    fn best(&self) -> Vec<f64> {
        self.0.borrow().2.clone()
    }
}

impl UgNll<'_> {
    fn unpack(&self, p: &[f64]) -> (f64, f64) {
        let mu = self.ybar + self.s * p[0];
        let sigma = self.sigma.unwrap_or_else(|| self.s * p[1].exp());
        (mu, sigma)
    }
}

impl CostFunction for UgNll<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, ArgminError> {
        self.track.count(p)?;
        let (mu, sigma) = self.unpack(p);
        Ok(-self.y.iter().map(|&y| self.law.ln_pdf(y - mu, sigma)).sum::<f64>())
    }
}

impl Gradient for UgNll<'_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, p: &Vec<f64>) -> Result<Vec<f64>, ArgminError> {
        let (mu, sigma) = self.unpack(p);
        let (mut gm, mut gl) = (0.0, 0.0);
        for &y in self.y {
            let d = self.law.derivs(y - mu, sigma);
            gm += self.s * d.d_e;
            gl -= d.d_s;
        }
        let g = if self.sigma.is_some() { vec![gm] } else { vec![gm, gl] };
        self.track.gradient(p, &g);
        Ok(g)
    }
}

/// Runs argmin's BFGS from `p0` with the initial inverse Hessian `scale * I`; returns its best
/// iterate by gradient norm (see the module doc).
fn argmin_bfgs<O>(problem: O, track: &Track, p0: Vec<f64>, scale: f64, tol_grad: f64) -> Vec<f64>
where
    O: CostFunction<Param = Vec<f64>, Output = f64>
        + Gradient<Param = Vec<f64>, Gradient = Vec<f64>>,
{
    let n = p0.len();
    let inv_h: Vec<Vec<f64>> =
        (0..n).map(|i| (0..n).map(|j| if i == j { scale } else { 0.0 }).collect()).collect();
    let solver = BFGS::new(MoreThuenteLineSearch::new())
        .with_tolerance_grad(tol_grad)
        .unwrap()
        .with_tolerance_cost(0.0)
        .unwrap();
    // Ok or Err (a zero-step breakdown), the best iterate is what argmin found.
    let _ = Executor::new(problem, solver)
        .configure(|s| s.param(p0).inv_hessian(inv_h).max_iters(400))
        .run();
    track.best()
}

/// argmin's ML location (and sigma) of a uniform + Gaussian window.
fn argmin_location(y: &[f64], d: f64, sigma: Option<f64>) -> f64 {
    let ybar = mean(y);
    let sd = (y.iter().map(|v| (v - ybar) * (v - ybar)).sum::<f64>() / y.len() as f64).sqrt();
    let s = sd.max(d);
    let moment = (sd * sd - d * d / 3.0).max((0.2 * d).powi(2)).sqrt();
    let p0 = if sigma.is_some() { vec![0.0] } else { vec![0.0, (moment / s).ln()] };
    let law = UniformGauss::new(d).unwrap();
    let track = Track::default();
    let problem = UgNll { y, law, ybar, s, sigma, track: track.clone() };
    let n = y.len() as f64;
    let p = argmin_bfgs(problem, &track, p0, 1.0 / n, 1e-7 * n.sqrt());
    ybar + s * p[0]
}

/// Checks one dataset and returns the difference in standard errors.
fn check(label: &str, i: usize, core: f64, se: f64, reference: f64) -> f64 {
    let diff = (core - reference).abs();
    assert!(
        diff <= TOL * se,
        "{label} dataset {i}: core {core} argmin {reference} differ by {:.3e} standard errors",
        diff / se
    );
    diff / se
}

/// Prints the worst case (shown with `--nocapture`).
fn report(label: &str, compared: usize, worst: f64) {
    eprintln!("{label}: {compared} datasets, worst difference {worst:.2e} standard errors");
}

#[test]
fn gyro_joint_ml_agrees_with_argmin() {
    let (d, m, b) = (0.5, 1.7, -0.2);
    let gyro = Gyro::new(d, m, b).unwrap();
    let mut r = rng(101);
    let mut compared = 0;
    let mut worst: f64 = 0.0;
    for i in 0..130 {
        let n = 30 + (i * 37) % 270;
        let h = [0.3, 1.0, 3.0][i % 3];
        let y = uniform_gauss(&mut r, n, m * 0.8 + b, d, d / h);
        let e = gyro.estimate(&y, None).unwrap();
        if e.flags.fallback() {
            continue;
        }
        let mu = argmin_location(&y, d, None);
        worst = worst.max(check("gyro", i, e.value, e.std_error(), (mu - b) / m));
        compared += 1;
    }
    assert!(compared >= 100, "only {compared} datasets compared");
    report("gyro", compared, worst);
}

#[test]
fn gyro_bfgs_method_agrees_with_argmin() {
    let (d, m, b) = (0.5, 1.0, 0.0);
    let opts = ratefuse_core::FitOptions::new()
        .with_method(Method::Bfgs)
        .with_solver(ratefuse_core::Options::new().with_tol_decrement(1e-16).unwrap());
    let gyro = Gyro::new(d, m, b).unwrap().with_options(opts);
    let mut r = rng(102);
    let mut compared = 0;
    let mut worst: f64 = 0.0;
    for i in 0..110 {
        let n = 50 + (i * 13) % 150;
        let h = [0.5, 2.0][i % 2];
        let y = uniform_gauss(&mut r, n, 0.3, d, d / h);
        let e = gyro.estimate(&y, None).unwrap();
        if e.flags.fallback() {
            continue;
        }
        worst = worst.max(check(
            "gyro (core BFGS)",
            i,
            e.value,
            e.std_error(),
            argmin_location(&y, d, None),
        ));
        compared += 1;
    }
    assert!(compared >= 100, "only {compared} datasets compared");
    report("gyro (core BFGS)", compared, worst);
}

#[test]
fn gyro_known_sigma_agrees_with_argmin() {
    let (d, m, b) = (0.5, 2.0, 0.1);
    let mut r = rng(103);
    let mut compared = 0;
    let mut worst: f64 = 0.0;
    for i in 0..130 {
        let n = 20 + (i * 29) % 200;
        let sigma = d / [0.5, 2.0, 10.0, 40.0][i % 4];
        let gyro = Gyro::new(d, m, b).unwrap().with_noise(NoiseScale::Known(sigma)).unwrap();
        let y = uniform_gauss(&mut r, n, m * -1.3 + b, d, sigma);
        let e = gyro.estimate(&y, None).unwrap();
        // a plateau (range below 2d, sigma far below the spacing): the ML is not unique
        if e.variance_source == VarianceSource::ClosedForm {
            continue;
        }
        let mu = argmin_location(&y, d, Some(sigma));
        worst = worst.max(check("gyro, sigma known", i, e.value, e.std_error(), (mu - b) / m));
        compared += 1;
    }
    assert!(compared >= 100, "only {compared} datasets compared");
    report("gyro, sigma known", compared, worst);
}

#[test]
fn centripetal_agrees_with_argmin() {
    let (d, m, b, radius) = (0.02, 1.1, 0.05, 0.25);
    let acc = Centripetal::new(d, m, b, radius).unwrap();
    let mut r = rng(104);
    let mut compared = 0;
    let mut worst: f64 = 0.0;
    for i in 0..130 {
        let n = 40 + (i * 17) % 200;
        let omega: f64 = if i % 2 == 0 { 3.0 } else { -5.0 };
        let sigma = d / [0.5, 1.0, 3.0][i % 3];
        let y = uniform_gauss(&mut r, n, m * omega * omega * radius + b, d, sigma);
        let e = acc.estimate(&y, Some(omega * 1.01), None).unwrap();
        if e.rate.flags.fallback() {
            continue;
        }
        let a = (argmin_location(&y, d, None) - b) / m;
        let rate = omega.signum() * (a.max(0.0) / radius).sqrt();
        worst = worst.max(check("centripetal", i, e.rate.value, e.rate.std_error(), rate));
        compared += 1;
    }
    assert!(compared >= 100, "only {compared} datasets compared");
    report("centripetal", compared, worst);
}

#[test]
fn tangential_agrees_with_argmin() {
    let (d, m, b, radius) = (0.01, 0.9, -0.02, 0.3);
    let acc = Tangential::new(d, m, b, radius).unwrap();
    let mut r = rng(105);
    let mut compared = 0;
    let mut worst: f64 = 0.0;
    for i in 0..130 {
        let n = 40 + (i * 23) % 200;
        let alpha = 0.5 * i as f64 - 20.0;
        let sigma = d / [0.5, 1.0, 3.0][i % 3];
        let y = uniform_gauss(&mut r, n, m * radius * alpha + b, d, sigma);
        let e = acc.estimate(&y, None).unwrap();
        if e.flags.fallback() {
            continue;
        }
        let a = (argmin_location(&y, d, None) - b) / (m * radius);
        worst = worst.max(check("tangential", i, e.value, e.std_error(), a));
        compared += 1;
    }
    assert!(compared >= 100, "only {compared} datasets compared");
    report("tangential", compared, worst);
}

/// Minus the encoder log-likelihood in `p = (theta - cbar, (omega - omega_ls) T, ln lambda)`
/// (counts, counts over the span `T`), or without the last with `lambda` fixed.
struct EncNll<'a> {
    t: &'a [f64],
    c: &'a [f64],
    mix: GaussMixture<f64, 3>,
    tbar: f64,
    cbar: f64,
    omega_ls: f64,
    span: f64,
    lambda: Option<f64>,
    track: Track,
}

impl EncNll<'_> {
    fn unpack(&self, p: &[f64]) -> (f64, f64, f64) {
        let theta = self.cbar + p[0];
        let omega = self.omega_ls + p[1] / self.span;
        (theta, omega, self.lambda.unwrap_or_else(|| p[2].exp()))
    }
}

impl CostFunction for EncNll<'_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, ArgminError> {
        self.track.count(p)?;
        let (theta, omega, lambda) = self.unpack(p);
        let f: f64 = self
            .t
            .iter()
            .zip(self.c)
            .map(|(&t, &c)| self.mix.ln_pdf(c - theta - omega * (t - self.tbar), lambda))
            .sum();
        Ok(-f)
    }
}

impl Gradient for EncNll<'_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, p: &Vec<f64>) -> Result<Vec<f64>, ArgminError> {
        let (theta, omega, lambda) = self.unpack(p);
        let (mut ga, mut gb, mut gl) = (0.0, 0.0, 0.0);
        for (&t, &c) in self.t.iter().zip(self.c) {
            let d = self.mix.derivs(c - theta - omega * (t - self.tbar), lambda);
            ga += d.d_e;
            gb += d.d_e * (t - self.tbar) / self.span;
            gl -= d.d_l;
        }
        let g = if self.lambda.is_some() { vec![ga, gb] } else { vec![ga, gb, gl] };
        self.track.gradient(p, &g);
        Ok(g)
    }
}

/// argmin's rate and the log-likelihood there (of the counts, as the core reports it).
fn argmin_encoder_rate(times: &[f64], counts: &[i64], lambda: Option<f64>, k: f64) -> (f64, f64) {
    let c: Vec<f64> = counts.iter().map(|&x| (x - counts[0]) as f64).collect();
    let tbar = mean(times);
    let cbar = mean(&c);
    let stt: f64 = times.iter().map(|t| (t - tbar) * (t - tbar)).sum();
    let omega_ls = times.iter().zip(&c).map(|(t, c)| (t - tbar) * (c - cbar)).sum::<f64>() / stt;
    let span = times[times.len() - 1] - times[0];
    let mix = encoder_mixture();
    let p0 = if lambda.is_some() { vec![-mix.mean(), 0.0] } else { vec![-mix.mean(), 0.0, 0.0] };
    let track = Track::default();
    let problem =
        EncNll { t: times, c: &c, mix, tbar, cbar, omega_ls, span, lambda, track: track.clone() };
    let n = times.len() as f64;
    // the Hessian of this parameterisation is about I_mix N (slope: I_mix N/3), I_mix ~ 0.07
    let p = argmin_bfgs(problem, &track, p0, 4.0 / n, 1e-8 * n.sqrt());
    let again = EncNll { t: times, c: &c, mix, tbar, cbar, omega_ls, span, lambda, track };
    let ll = -again.cost(&p).unwrap_or(f64::NAN);
    ((omega_ls + p[1] / span) / k, ll)
}

#[test]
fn encoder_agrees_with_argmin() {
    let k = 2.0e5;
    let mix = encoder_mixture();
    let free = Encoder::new(mix, k).unwrap().with_noise(NoiseScale::Estimated).unwrap();
    let known = free.with_noise(NoiseScale::Known(1.0)).unwrap();
    let mut r = rng(106);
    let mut compared = 0;
    let mut worst: f64 = 0.0;
    let mut worst_known: f64 = 0.0;
    // windows where the core found a higher maximum of the (multimodal) likelihood than argmin
    let mut higher = 0;
    for i in 0..110 {
        let n = 30 + (i * 31) % 250;
        let omega = 0.7 + 0.01 * i as f64;
        // jittered (non-uniform) timestamps, absolute counts near 2^31
        let w = encoder(&mut r, &mix, n, 5_000_000, 200, 40, 1e-6, (1 << 31) + 777, omega * k, 1.0);
        let e = free.estimate_ticks(&w.ticks, 1e-6, &w.counts, None).unwrap();
        if !e.rate.flags.fallback() {
            let (rate, ll) = argmin_encoder_rate(&w.times, &w.counts, None, k);
            // the mixture's likelihood can have two maxima: where the answers differ, the
            // core's must be the higher one (by more than argmin's rounding, 1e-6 nats)
            let apart = (e.rate.value - rate).abs() > TOL * e.rate.std_error();
            if apart && e.rate.log_likelihood > ll + 1e-6 {
                eprintln!(
                    "encoder dataset {i}: core {} (ln L {:.6}) above argmin's {rate} (ln L {ll:.6})",
                    e.rate.value, e.rate.log_likelihood
                );
                higher += 1;
            } else {
                worst = worst.max(check("encoder", i, e.rate.value, e.rate.std_error(), rate));
                compared += 1;
            }
        }
        let e = known.estimate_ticks(&w.ticks, 1e-6, &w.counts, None).unwrap();
        let (reference, _) = argmin_encoder_rate(&w.times, &w.counts, Some(1.0), k);
        worst_known = worst_known.max(check(
            "encoder, lambda known",
            i,
            e.rate.value,
            e.rate.std_error(),
            reference,
        ));
    }
    assert!(compared >= 100, "only {compared} datasets compared");
    assert!(higher <= 2, "the core's maximum is above argmin's in {higher} datasets");
    report("encoder", compared, worst);
    report("encoder, lambda known", 110, worst_known);
}
