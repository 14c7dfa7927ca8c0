//! The encoder's continuous error mixture from whole-count residuals: EM for interval-censored
//! data, with BIC over the number of components (METHOD.md section 7).
//!
//! A calibration run gives counts `c_i` and a reference line `m_i` (real-valued counts). The
//! reading's continuous error `e_i` is only known to lie in the counting cell
//! `[c_i - m_i - 1/2, c_i - m_i + 1/2]`; its law is a Gaussian mixture `sum_j w_j N(mu_j, s_j^2)`.
//! EM treats `e_i` as missing: with `alpha = (lo - mu_j)/s_j`, `beta = (hi - mu_j)/s_j` and
//! `P_ij = Phi(beta) - Phi(alpha)`,
//!
//! ```text
//! gamma_ij            = w_j P_ij / sum_k w_k P_ik
//! E[e | i, j]         = mu_j + s_j (phi(alpha) - phi(beta)) / P_ij
//! E[(e - mu_j)^2 | ..] = s_j^2 (1 + (alpha phi(alpha) - beta phi(beta)) / P_ij)
//! ```
//!
//! and the M-step takes the weighted moments. This is the law the encoder fits under
//! [`Encoder::with_counting`](ratefuse_core::encoder::Encoder::with_counting): the mixture of
//! the continuous error, with the rounding to whole counts outside it. Fitting an ordinary
//! mixture to the rounded residuals instead folds the counting's uniform `+-1/2` into the
//! mixture, which is right only while every sample's rounding is an independent draw.

use ratefuse_core::GaussMixture;
use ratefuse_core::em::{EmOptions, fit_mixture_bic};
use ratefuse_core::special::{ln_gauss_mass, ln_npdf};
use rayon::prelude::*;

/// The smallest component standard deviation, counts: below it a component is a point mass
/// inside one cell, which the counts cannot tell from any other point of that cell.
pub const MIN_SIGMA: f64 = 1e-3;

/// Iterations of EM per number of components.
const ITERATIONS: usize = 400;

/// Relative change of the log-likelihood below which EM stops.
const TOL: f64 = 1e-10;

/// A fitted continuous mixture with its censored log-likelihood and BIC.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CountFit {
    /// The mixture of the continuous error, counts.
    pub mixture: GaussMixture<f64, 5>,
    /// `sum_i ln P(c_i)`.
    pub log_likelihood: f64,
    /// `-2 ln L + p ln n`, `p = 3 R - 1`.
    pub bic: f64,
}

/// `ln P` of one cell under component `(mu, s)` and the truncated moments
/// `(E[e], E[(e - mu)^2])` of `e` inside it.
fn cell(lo: f64, hi: f64, mu: f64, s: f64) -> (f64, f64, f64) {
    let (a, b) = ((lo - mu) / s, (hi - mu) / s);
    let lp = ln_gauss_mass(a, b);
    if !lp.is_finite() {
        // no mass here at working precision: the cell's midpoint
        let m = 0.5 * (lo + hi);
        return (lp, m, (m - mu) * (m - mu));
    }
    let pa = (ln_npdf(a) - lp).exp();
    let pb = (ln_npdf(b) - lp).exp();
    let mean = mu + s * (pa - pb);
    let second = s * s * (1.0 + a * pa - b * pb).max(0.0);
    (lp, mean, second)
}

/// EM from a start, for the residuals `r_i = c_i - m_i` (cells `[r - 1/2, r + 1/2]`).
fn em(r: &[f64], start: &GaussMixture<f64, 5>) -> Option<CountFit> {
    let k = start.len();
    let mut w = start.weights().to_vec();
    let mut mu = start.means().to_vec();
    let mut s: Vec<f64> = start.sigmas().iter().map(|&x| x.max(MIN_SIGMA)).collect();
    let n = r.len();
    let mut last = f64::NEG_INFINITY;
    let mut ll = f64::NEG_INFINITY;
    let mut lp = vec![0.0; k];
    let mut mean = vec![0.0; k];
    let mut second = vec![0.0; k];
    for _ in 0..ITERATIONS {
        let (mut sw, mut sm, mut ss) = (vec![0.0; k], vec![0.0; k], vec![0.0; k]);
        ll = 0.0;
        for &ri in r {
            let (lo, hi) = (ri - 0.5, ri + 0.5);
            let mut mx = f64::NEG_INFINITY;
            for j in 0..k {
                let (l, m, q) = cell(lo, hi, mu[j], s[j]);
                lp[j] = w[j].ln() + l;
                mean[j] = m;
                second[j] = q;
                mx = mx.max(lp[j]);
            }
            if !mx.is_finite() {
                return None;
            }
            let tot: f64 = lp.iter().map(|&l| (l - mx).exp()).sum();
            ll += mx + tot.ln();
            for j in 0..k {
                let g = (lp[j] - mx).exp() / tot;
                sw[j] += g;
                sm[j] += g * mean[j];
                // about the current mean; moved to the new one below
                ss[j] += g * second[j];
            }
        }
        for j in 0..k {
            if sw[j] <= 0.0 {
                return None;
            }
            let new_mu = sm[j] / sw[j];
            // E[(e - new_mu)^2] = E[(e - mu)^2] - (new_mu - mu)^2 (weighted, new_mu the mean)
            let d = new_mu - mu[j];
            let var = ss[j] / sw[j] - d * d;
            w[j] = sw[j] / n as f64;
            mu[j] = new_mu;
            s[j] = var.max(MIN_SIGMA * MIN_SIGMA).sqrt();
        }
        if (ll - last).abs() <= TOL * ll.abs().max(1.0) {
            break;
        }
        last = ll;
    }
    let sum: f64 = w.iter().sum();
    let w: Vec<f64> = w.iter().map(|x| x / sum).collect();
    let mixture = GaussMixture::new(&w, &mu, &s).ok()?;
    let p = (3 * k - 1) as f64;
    Some(CountFit { mixture, log_likelihood: ll, bic: -2.0 * ll + p * (n as f64).ln() })
}

/// Fits the continuous error mixture (1 to `max_components` <= 5 components, chosen by BIC)
/// to residuals `r_i = c_i - m_i` of whole counts against a reference line, in counts.
///
/// Each EM starts from the ordinary mixture of the same size fitted to the residuals
/// ([`fit_mixture_bic`] with that size only), its variances less the rounding's `1/12` (floored
/// at a tenth of their value).
///
/// # Errors
/// A message when fewer than 10 residuals are given, a residual is not finite, or no size
/// gives a fit.
pub fn fit_count_mixture(r: &[f64], max_components: usize) -> Result<CountFit, String> {
    if r.len() < 10 {
        return Err(format!("{} residuals: at least 10 are needed", r.len()));
    }
    if let Some(i) = r.iter().position(|x| !x.is_finite()) {
        return Err(format!("residual {i} is not finite"));
    }
    // each size is fitted on its own (in parallel: the sizes' EMs are independent, so the fits
    // and the choice, the first of the least BIC in size order, are those of a serial loop)
    let fit = |k: usize| -> Option<CountFit> {
        let start = fit_mixture_bic::<f64, 5>(r, None, k, &EmOptions::default()).ok()?;
        if start.mixture.len() != k && k > 1 {
            return None;
        }
        let m = &start.mixture;
        let sig: Vec<f64> =
            m.sigmas().iter().map(|&x| (x * x - 1.0 / 12.0).max(0.1 * x * x).sqrt()).collect();
        em(r, &GaussMixture::new(m.weights(), m.means(), &sig).ok()?)
    };
    let fits: Vec<Option<CountFit>> =
        (1..=max_components.clamp(1, 5)).into_par_iter().map(fit).collect();
    let mut best: Option<CountFit> = None;
    for fit in fits.into_iter().flatten() {
        if best.is_none_or(|b| fit.bic < b.bic) {
            best = Some(fit);
        }
    }
    best.ok_or_else(|| "no mixture could be fitted to the counts".to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_distr::StandardNormal;

    /// Counts of a line through a continuous Gaussian error, residuals against the line.
    fn residuals(sigma: f64, n: usize, step: f64, seed: u64) -> Vec<f64> {
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
        (0..n)
            .map(|i| {
                let m = 0.3 + step * i as f64;
                let e: f64 = rng.sample(StandardNormal);
                (m + sigma * e).round() - m
            })
            .collect()
    }

    #[test]
    fn recovers_a_sub_count_gaussian_from_its_counts() {
        // 0.16 counts of noise (the default stand's 0.2" at 1.236" a count); the rounded
        // residuals have sd 0.33, an ordinary fit of them 0.33
        for (seed, sigma) in [(1, 0.16), (2, 0.05), (3, 0.6), (4, 2.0)] {
            let r = residuals(sigma, 4000, 267.123, seed);
            let fit = fit_count_mixture(&r, 3).unwrap();
            let sd = fit.mixture.variance().sqrt();
            // 4000 samples: the sd is known to a few per cent (2 % for a Gaussian; the
            // censoring costs more below a count)
            assert!((sd / sigma - 1.0).abs() < 0.08, "sigma {sigma}: {sd} ({:?})", fit.mixture);
            assert!(fit.mixture.mean().abs() < 0.05 + 0.05 * sigma, "{:?}", fit.mixture);
        }
    }

    #[test]
    fn refuses_too_few_or_non_finite_residuals() {
        assert!(fit_count_mixture(&[0.0; 5], 3).is_err());
        let mut r = residuals(0.3, 100, 3.7, 5);
        r[7] = f64::NAN;
        assert!(fit_count_mixture(&r, 3).unwrap_err().contains("residual 7"));
    }
}
