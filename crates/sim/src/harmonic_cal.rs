//! Calibration of the encoder's periodic angle errors from a constant-rate run (METHOD.md
//! section 7): the amplitudes and phases of chosen harmonics of the scale angle, with their
//! standard errors.
//!
//! Over a run at constant rate the counts follow
//!
//! ```text
//! c_i = c_bar + K omega (t_i - t_bar) + K sum_k [a_k sin(n_k theta_i) + b_k cos(n_k theta_i)] + e_i
//! ```
//!
//! with `theta_i` the scale angle the count reads (`2 pi ((c_i - c_0) mod C) / C`, its phase
//! formed in integers as the core's [`Compensation`] does), `e_i` the reading's noise and its
//! rounding. This is linear in `(c_bar, omega, a_k, b_k)`: least squares gives them, and the
//! residual variance times the inverse normal matrix their covariance. The orders are
//! identifiable from one another and from the line when the run covers at least one revolution
//! of the lowest order; a run at a rate whose sampling aliases the interpolation error (its
//! period, one line, passing many times between samples) still separates it, since the phase
//! comes from each count, not from time. Correlated errors (a rate that is not constant, bias
//! instability of the table's drive) would make the standard errors optimistic; the coverage
//! test over simulated runs (`tests`) checks them where they hold. For the default stand they
//! are about 10 % conservative (chi2/dof 0.82 over 1200 coefficients): the residual variance
//! holds the rounding to whole counts, which at a constant rate repeats with a period of a few
//! samples and so hardly reaches the low harmonics' coefficients.

use std::f64::consts::TAU;

use nalgebra::{DMatrix, DVector};
use ratefuse_core::harmonics::Harmonic;
use ratefuse_core::{Compensation, Real};
use serde::{Deserialize, Serialize};

/// One calibrated harmonic of the encoder's angle error, rad.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HarmonicCal {
    /// Cycles per revolution.
    pub order: u64,
    /// Coefficient of `sin(order theta)`, rad.
    pub sin_rad: f64,
    /// Coefficient of `cos(order theta)`, rad.
    pub cos_rad: f64,
    /// Standard error of `sin_rad`, rad.
    pub sin_se_rad: f64,
    /// Standard error of `cos_rad`, rad.
    pub cos_se_rad: f64,
}

impl HarmonicCal {
    /// The amplitude `(a^2 + b^2)^(1/2)`, rad.
    pub fn amplitude(&self) -> f64 {
        self.sin_rad.hypot(self.cos_rad)
    }

    /// The rms amplitude of what the calibration leaves, `(se_a^2 + se_b^2)^(1/2)`, rad: the
    /// amplitude of the encoder budget's periodic term for this harmonic.
    pub fn residual_amplitude(&self) -> f64 {
        self.sin_se_rad.hypot(self.cos_se_rad)
    }
}

/// What a harmonic calibration gives.
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicFit {
    /// The harmonics, in the order asked for.
    pub harmonics: Vec<HarmonicCal>,
    /// The run's rate, rad/s.
    pub rate: f64,
    /// The counts less the fitted line and harmonics, counts (real-valued).
    pub residuals: Vec<f64>,
    /// The residuals' standard deviation, counts.
    pub residual_sd: f64,
}

/// Rate of the study's harmonic calibration run, rad/s: one revolution a second.
pub const RUN_RATE: f64 = TAU;

/// Duration of the study's harmonic calibration run, s: one revolution.
pub const RUN_S: f64 = 1.0;

/// Fits the harmonics of `cal`'s periodic budget terms ([`crate::calibration::Calibration::periodic_orders`])
/// to a constant-rate recording's encoder stream.
///
/// # Errors
/// As [`fit_harmonics`].
pub fn fit_recording(
    rec: &crate::Recording,
    cal: &crate::calibration::Calibration,
) -> Result<HarmonicFit, String> {
    fit_harmonics(
        rec.encoder.times(),
        rec.encoder.values(),
        cal.encoder.counts_per_revolution,
        cal.encoder.count_offset,
        &cal.periodic_orders(),
    )
}

/// Fits the harmonics of `orders` (cycles per revolution, each at least 1) with a line to a
/// constant-rate run's `times` (s) and absolute `counts`.
///
/// # Errors
/// A message naming what is wrong: lengths differ, fewer samples than `2 + 2 orders + 8`, a
/// non-finite time, an order of 0 or repeated, a run that covers less than one period of the
/// lowest order (to 1 %), or a singular fit.
pub fn fit_harmonics(
    times: &[f64],
    counts: &[i64],
    counts_per_revolution: u64,
    count_offset: i64,
    orders: &[u64],
) -> Result<HarmonicFit, String> {
    let n = times.len();
    if counts.len() != n {
        return Err(format!("{n} times but {} counts", counts.len()));
    }
    let p = 2 + 2 * orders.len();
    if n < p + 8 {
        return Err(format!(
            "{n} samples: a fit of {} harmonics needs at least {}",
            orders.len(),
            p + 8
        ));
    }
    if counts_per_revolution == 0 || counts_per_revolution > 1 << 62 {
        return Err("counts per revolution must be in 1..=2^62".to_owned());
    }
    if let Some(i) = times.iter().position(|t| !t.is_finite()) {
        return Err(format!("time {i} is not finite"));
    }
    for (i, &o) in orders.iter().enumerate() {
        if o == 0 {
            return Err("harmonic order 0 (a constant, not a harmonic)".to_owned());
        }
        if orders[..i].contains(&o) {
            return Err(format!("harmonic order {o} given twice"));
        }
    }
    let (Some(&c0), Some(&cl)) = (counts.first(), counts.last()) else {
        return Err("no samples".to_owned());
    };
    let k = counts_per_revolution as f64 / TAU;
    // the angle the run covers, its n samples each standing for one sample interval (as the
    // stream's window duration counts them: ratefuse_core::policy::window_duration)
    let span = ratefuse_core::policy::window_duration((cl.wrapping_sub(c0) as f64 / k).abs(), n);
    if let Some(&lowest) = orders.iter().min() {
        let need = TAU / lowest as f64;
        // (within 1 %: a run of one revolution counts, whatever its counts' rounding)
        if span < need * 0.99 {
            return Err(format!(
                "the run covers {span:.3} rad: order {lowest} needs at least one of its periods, {need:.3} rad"
            ));
        }
    }
    // (at most 2^62: checked above)
    let cpr = counts_per_revolution as i64;
    let tbar = times.iter().sum::<f64>() / n as f64;
    let half = times.iter().map(|t| (t - tbar).abs()).fold(0.0, f64::max);
    if !(half > 0.0) {
        return Err("the run has no time span".to_owned());
    }
    let mut x = DMatrix::<f64>::zeros(n, p);
    let mut y = DVector::<f64>::zeros(n);
    for (i, (&t, &c)) in times.iter().zip(counts).enumerate() {
        y[i] = c.wrapping_sub(c0) as f64;
        x[(i, 0)] = 1.0;
        x[(i, 1)] = (t - tbar) / half;
        for (j, &o) in orders.iter().enumerate() {
            let (sin, cos) = ratefuse_core::harmonics::sin_cos::<f64>(c, o, cpr, count_offset);
            x[(i, 2 + 2 * j)] = sin;
            x[(i, 3 + 2 * j)] = cos;
        }
    }
    let xtx = x.transpose() * &x;
    let xty = x.transpose() * &y;
    let chol = xtx.clone().cholesky().ok_or("the harmonic fit is singular")?;
    let beta = chol.solve(&xty);
    let fitted = &x * &beta;
    let residuals: Vec<f64> = y.iter().zip(fitted.iter()).map(|(a, b)| a - b).collect();
    let rss: f64 = residuals.iter().map(|r| r * r).sum();
    let s2 = rss / (n - p) as f64;
    let cov = chol.inverse() * s2;
    let harmonics = orders
        .iter()
        .enumerate()
        .map(|(j, &order)| HarmonicCal {
            order,
            sin_rad: beta[2 + 2 * j] / k,
            cos_rad: beta[3 + 2 * j] / k,
            sin_se_rad: cov[(2 + 2 * j, 2 + 2 * j)].sqrt() / k,
            cos_se_rad: cov[(3 + 2 * j, 3 + 2 * j)].sqrt() / k,
        })
        .collect();
    Ok(HarmonicFit { harmonics, rate: beta[1] / half / k, residuals, residual_sd: s2.sqrt() })
}

/// The harmonics of several fits of the same stand combined by inverse variance, each
/// coefficient on its own (the orders of the first fit; a fit without an order adds nothing
/// to it).
pub fn combine(fits: &[HarmonicFit]) -> Vec<HarmonicCal> {
    let Some(first) = fits.first() else { return Vec::new() };
    first
        .harmonics
        .iter()
        .map(|h0| {
            let (mut ws, mut wa, mut wc, mut wb) = (0.0, 0.0, 0.0, 0.0);
            for h in fits.iter().filter_map(|f| f.harmonics.iter().find(|h| h.order == h0.order)) {
                let (pa, pb) = (h.sin_se_rad.powi(-2), h.cos_se_rad.powi(-2));
                if pa.is_finite() && pb.is_finite() {
                    ws += pa;
                    wa += pa * h.sin_rad;
                    wc += pb;
                    wb += pb * h.cos_rad;
                }
            }
            if ws > 0.0 && wc > 0.0 {
                HarmonicCal {
                    order: h0.order,
                    sin_rad: wa / ws,
                    cos_rad: wb / wc,
                    sin_se_rad: ws.recip().sqrt(),
                    cos_se_rad: wc.recip().sqrt(),
                }
            } else {
                *h0
            }
        })
        .collect()
}

/// The core's compensation of these harmonics, in `T`.
///
/// # Errors
/// The core's error (more than [`ratefuse_core::harmonics::MAX_HARMONICS`], a non-finite
/// coefficient, an order of 0).
pub fn compensation<T: Real>(
    harmonics: &[HarmonicCal],
    counts_per_revolution: u64,
    count_offset: i64,
) -> Result<Compensation<T>, ratefuse_core::Error> {
    let terms: Vec<Harmonic<T>> = harmonics
        .iter()
        .map(|h| Harmonic { order: h.order, sin: T::cst(h.sin_rad), cos: T::cst(h.cos_rad) })
        .collect();
    Compensation::new(&terms, counts_per_revolution, count_offset)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::StandProfile;
    use crate::encoder::RAD_PER_ARCSEC;
    use crate::motion::Motion;
    use crate::simulate::Simulator;
    use crate::stand::Scenario;

    /// The default stand's harmonics from simulated 1 s runs at one revolution a second: each
    /// coefficient within its stated standard error as often as a normal law says.
    #[test]
    fn recovers_the_harmonics_within_their_standard_errors() {
        let profile = StandProfile::default();
        let e = &profile.encoder;
        let orders = [1, 2, e.lines];
        let runs = 200;
        let motion = Motion::Constant { rate: TAU, duration: 1.0 };
        let sim = Simulator::new(&profile, &motion, Scenario::WithSystematic, 77).unwrap();
        let mut inst = sim.instance(0);
        let mut rec = sim.new_recording();
        let (mut inside, mut total, mut z2) = (0usize, 0usize, 0.0);
        for trial in 0..runs {
            sim.trial_into(trial, 0.0, 1.0, &mut inst, &mut rec);
            let fit = fit_harmonics(
                rec.encoder.times(),
                rec.encoder.values(),
                e.counts_per_revolution(),
                e.count_offset,
                &orders,
            )
            .unwrap();
            let truth = inst.encoder.harmonic_coefficients();
            for (h, &(order, a, b)) in fit.harmonics.iter().zip(&truth) {
                assert_eq!(h.order, order);
                for (est, want, se) in [(h.sin_rad, a, h.sin_se_rad), (h.cos_rad, b, h.cos_se_rad)]
                {
                    let z = (est - want) / se;
                    z2 += z * z;
                    inside += usize::from(z.abs() <= 1.959964);
                    total += 1;
                }
            }
            // the fit leaves the noise: 0.2" and the rounding, about 0.33 counts
            assert!((fit.residual_sd - 0.33).abs() < 0.03, "{}", fit.residual_sd);
            assert!((fit.rate - TAU).abs() < 1e-5);
        }
        // 1200 coefficients: 95 % within 1.96 se, binomial sd 0.63 %: within 3 sd
        let cov = inside as f64 / total as f64;
        assert!((cov - 0.95).abs() < 0.019, "coverage {cov}");
        // and the standard errors are not too small: chi2 / dof at most 3 sd above 1. They
        // are conservative by about 10 % (measured 0.82 here, seed 77): the residual variance
        // they come from includes the rounding to whole counts, which at a constant rate is a
        // pattern of a few samples' period, nearly orthogonal to the low harmonics
        let ratio = z2 / total as f64;
        assert!(ratio < 1.0 + 3.0 * (2.0 / total as f64).sqrt(), "chi2/dof {ratio}");
        assert!(ratio > 0.6, "chi2/dof {ratio}: the standard errors are far too large");
        // the standard error is of the order of the noise's, 0.41" per sample over 1000
        // samples times sqrt(2/N), larger for the once-per-revolution terms, which over one
        // revolution share part of their shape with the line's slope
        let se = 0.41 * RAD_PER_ARCSEC * (2.0 / 1000.0_f64).sqrt();
        let last = fit_once(&profile, &orders);
        for h in &last.harmonics {
            for r in [h.sin_se_rad / se, h.cos_se_rad / se] {
                assert!((0.8..3.0).contains(&r), "order {}: se / noise's {r}", h.order);
            }
        }
    }

    fn fit_once(profile: &StandProfile, orders: &[u64]) -> HarmonicFit {
        let motion = Motion::Constant { rate: TAU, duration: 1.0 };
        let sim = Simulator::new(profile, &motion, Scenario::WithSystematic, 5).unwrap();
        let mut inst = sim.instance(0);
        let mut rec = sim.new_recording();
        sim.trial_into(0, 0.0, 1.0, &mut inst, &mut rec);
        let e = &profile.encoder;
        fit_harmonics(
            rec.encoder.times(),
            rec.encoder.values(),
            e.counts_per_revolution(),
            e.count_offset,
            orders,
        )
        .unwrap()
    }

    #[test]
    fn refuses_what_it_cannot_fit() {
        let t: Vec<f64> = (0..100).map(|i| f64::from(i) * 1e-3).collect();
        let c: Vec<i64> = (0..100).map(|i| i * 10).collect();
        let cpr = 1 << 20;
        assert!(fit_harmonics(&t, &c[..99], cpr, 0, &[1]).unwrap_err().contains("counts"));
        assert!(fit_harmonics(&t, &c, cpr, 0, &[0]).unwrap_err().contains("order 0"));
        assert!(fit_harmonics(&t, &c, cpr, 0, &[2, 2]).unwrap_err().contains("twice"));
        // 990 counts of 2^20: far less than a revolution
        assert!(fit_harmonics(&t, &c, cpr, 0, &[1]).unwrap_err().contains("covers"));
        assert!(fit_harmonics(&t[..5], &c[..5], cpr, 0, &[]).unwrap_err().contains("samples"));
        let mut bad = t.clone();
        bad[3] = f64::NAN;
        assert!(fit_harmonics(&bad, &c, cpr, 0, &[]).unwrap_err().contains("time 3"));
        // no harmonics: the line alone
        let fit = fit_harmonics(&t, &c, cpr, 0, &[]).unwrap();
        assert!((fit.rate - 10_000.0 / (cpr as f64 / TAU)).abs() < 1e-9);
    }
}
