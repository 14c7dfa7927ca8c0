//! Identification of the encoder's Gaussian mixture by EM, the number of components chosen by
//! BIC (METHOD.md section 4, step 1).
//!
//! Samples `x_i` with optional frequency weights `c_i >= 0` (`n = sum c_i`). One EM step from
//! `(rho_j, mu_j, sigma_j)`:
//!
//! ```text
//! r_ij   = rho_j N(x_i; mu_j, sigma_j^2) / sum_k rho_k N(x_i; mu_k, sigma_k^2)   (log-sum-exp)
//! W_j    = sum_i c_i r_ij,   rho_j' = W_j / n,   mu_j' = sum_i c_i r_ij x_i / W_j
//! sigma_j'^2 = sum_i c_i r_ij (x_i - mu_j')^2 / W_j   (floored at 1e-10 of the data variance)
//! ```
//!
//! Everything is accumulated in one pass per step over the caller's slice: no allocation, so it
//! also runs on the MCU. The data are centred and scaled first (weighted mean and standard
//! deviation) for conditioning. Two deterministic starts are tried, the better kept: means at
//! the weighted quantiles `(j + 1/2)/k` (from a 256-bin histogram) with equal weights, and means
//! spread evenly over `mean +- 1.5 sd`. `BIC = -2 ln L + (3k - 1) ln n`.

use crate::Real;
use crate::error::{Error, Reason};
use crate::mixture::GaussMixture;
use crate::special::LN_SQRT_2PI;

/// Options of [`fit_mixture`] and [`fit_mixture_bic`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmOptions {
    /// Iteration limit per start.
    pub max_iter: usize,
    /// Stop when the log-likelihood per unit weight improves by less than this.
    pub tol: f64,
}

impl Default for EmOptions {
    fn default() -> Self {
        Self { max_iter: 500, tol: 1e-10 }
    }
}

/// A fitted mixture.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmFit<T: Real, const R: usize> {
    /// The mixture, in the data's units.
    pub mixture: GaussMixture<T, R>,
    /// Its log-likelihood `sum c_i ln g(x_i)`.
    pub loglike: T,
    /// `-2 ln L + (3k - 1) ln n`.
    pub bic: T,
    /// EM iterations of the start that was kept.
    pub iterations: usize,
    /// Whether the kept start met the tolerance before the iteration limit.
    pub converged: bool,
}

#[derive(Clone, Copy)]
struct Params<T, const R: usize> {
    k: usize,
    w: [T; R],
    mu: [T; R],
    var: [T; R],
}

/// Weighted mean, standard deviation, min and max, and total weight.
fn moments<T: Real>(x: &[T], c: Option<&[T]>) -> Result<(T, T, T, T, T), Error> {
    if let Some(c) = c
        && c.len() != x.len()
    {
        return Err(Error::LengthMismatch { expected: x.len(), got: c.len() });
    }
    let mut n = T::zero();
    let mut s = T::zero();
    let mut lo = T::INF;
    let mut hi = -T::INF;
    for (i, &xi) in x.iter().enumerate() {
        let ci = weight(c, i);
        if !xi.finite() {
            return Err(Error::NonFiniteSample { index: i });
        }
        if !ci.finite() || ci < T::zero() {
            return Err(Error::invalid("weights", Reason::OutOfRange));
        }
        n += ci;
        s += ci * xi;
        if ci > T::zero() {
            lo = lo.min(xi);
            hi = hi.max(xi);
        }
    }
    if !(n > T::zero()) {
        return Err(Error::invalid("weights", Reason::Empty));
    }
    let mean = s / n;
    let mut ss = T::zero();
    for (i, &xi) in x.iter().enumerate() {
        let d = xi - mean;
        ss += weight(c, i) * d * d;
    }
    Ok((mean, (ss / n).sqrt(), lo, hi, n))
}

#[inline]
fn weight<T: Real>(c: Option<&[T]>, i: usize) -> T {
    c.and_then(|c| c.get(i).copied()).unwrap_or_else(T::one)
}

/// Log-likelihood of the standardised data and, optionally, one EM step's new parameters.
fn step<T: Real, const R: usize>(
    z: &(impl Iterator<Item = (T, T)> + Clone),
    p: &Params<T, R>,
    n: T,
    var_floor: T,
) -> (T, Params<T, R>) {
    let mut ln_norm = [-T::INF; R];
    for ((ln, &w), &v) in ln_norm.iter_mut().zip(&p.w).zip(&p.var).take(p.k) {
        *ln = w.ln() - T::cst(0.5) * v.ln() - T::cst(LN_SQRT_2PI);
    }
    let mut sw = [T::zero(); R];
    let mut sx = [T::zero(); R];
    let mut sxx = [T::zero(); R];
    let mut ll = T::zero();
    for (zi, ci) in z.clone() {
        if ci == T::zero() {
            continue;
        }
        let mut lt = [-T::INF; R];
        let mut mx = -T::INF;
        for (j, l) in lt.iter_mut().enumerate().take(p.k) {
            let mu = p.mu.get(j).copied().unwrap_or_else(T::zero);
            let v = p.var.get(j).copied().unwrap_or_else(T::one);
            let d = zi - mu;
            *l = ln_norm.get(j).copied().unwrap_or(-T::INF) - T::cst(0.5) * d * d / v;
            mx = mx.max(*l);
        }
        let mut s = T::zero();
        for l in lt.iter_mut().take(p.k) {
            *l = (*l - mx).exp();
            s += *l;
        }
        ll += ci * (mx + s.ln());
        for (j, &r) in lt.iter().enumerate().take(p.k) {
            let rc = ci * r / s;
            // accumulate around the old mean for accuracy
            let d = zi - p.mu.get(j).copied().unwrap_or_else(T::zero);
            if let (Some(a), Some(b), Some(q)) = (sw.get_mut(j), sx.get_mut(j), sxx.get_mut(j)) {
                *a += rc;
                *b += rc * d;
                *q += rc * d * d;
            }
        }
    }
    let mut next = *p;
    for j in 0..p.k {
        let (Some(&a), Some(&b), Some(&q)) = (sw.get(j), sx.get(j), sxx.get(j)) else { continue };
        if a > T::zero() {
            let dm = b / a;
            if let (Some(w), Some(mu), Some(v)) =
                (next.w.get_mut(j), next.mu.get_mut(j), next.var.get_mut(j))
            {
                *w = a / n;
                *mu += dm;
                *v = (q / a - dm * dm).max(var_floor);
            }
        }
    }
    (ll, next)
}

/// Fits a `k`-component mixture (`1 <= k <= R`) by EM.
///
/// # Errors
/// `InvalidParameter` for `k` out of `1..=R` (`"components"`) or bad weights (`"weights"`);
/// `LengthMismatch`; `NonFiniteSample`; `TooFewSamples` when fewer than `3k` samples carry
/// weight; `Degenerate` when the data have no spread.
pub fn fit_mixture<T: Real, const R: usize>(
    x: &[T],
    c: Option<&[T]>,
    k: usize,
    opts: &EmOptions,
) -> Result<EmFit<T, R>, Error> {
    if k == 0 || k > R {
        return Err(Error::invalid("components", Reason::OutOfRange));
    }
    let (mean, sd, lo, hi, n) = moments(x, c)?;
    let n_pos = (0..x.len()).filter(|&i| weight(c, i) > T::zero()).count();
    if n_pos < 3 * k {
        return Err(Error::TooFewSamples { needed: 3 * k, got: n_pos });
    }
    if !(sd > T::zero()) {
        return Err(Error::Degenerate { what: "samples have no spread" });
    }
    let z = x.iter().enumerate().map(move |(i, &xi)| ((xi - mean) / sd, weight(c, i)));
    let var_floor = T::cst(1e-10);
    let kf = T::count(k);

    // start 1: weighted quantiles from a histogram of the standardised data
    let (zlo, zhi) = ((lo - mean) / sd, (hi - mean) / sd);
    let mut hist = [T::zero(); 256];
    let width = (zhi - zlo) / T::cst(256.0);
    for (zi, ci) in z.clone() {
        let b = ((zi - zlo) / width).to_f64();
        let b = if b.is_finite() && b > 0.0 { (b as usize).min(255) } else { 0 };
        if let Some(h) = hist.get_mut(b) {
            *h += ci;
        }
    }
    let mut p1 = Params { k, w: [kf.recip(); R], mu: [T::zero(); R], var: [kf.recip().powi(2); R] };
    let mut acc = T::zero();
    let mut j = 0;
    for (b, &h) in hist.iter().enumerate() {
        acc += h;
        while j < k && acc >= n * (T::count(j) + T::cst(0.5)) / kf {
            if let Some(m) = p1.mu.get_mut(j) {
                *m = zlo + (T::count(b) + T::cst(0.5)) * width;
            }
            j += 1;
        }
    }
    // start 2: evenly spread over mean +- 1.5 sd
    let mut p2 = p1;
    for (j, m) in p2.mu.iter_mut().enumerate().take(k) {
        *m = if k == 1 {
            T::zero()
        } else {
            T::cst(-1.5) + T::cst(3.0) * T::count(j) / T::count(k - 1)
        };
    }

    let mut best: Option<(T, Params<T, R>, usize, bool)> = None;
    for start in [p1, p2] {
        let mut p = start;
        let mut kept = start;
        let mut prev = -T::INF;
        let mut it = 0;
        let mut converged = false;
        let mut ll = -T::INF;
        while it < opts.max_iter {
            let (l, next) = step(&z, &p, n, var_floor);
            it += 1;
            if !l.finite() {
                break;
            }
            // `l` is the likelihood of `p`, the parameters this E-step used
            ll = l;
            kept = p;
            if (l - prev).abs() <= T::cst(opts.tol) * n {
                converged = true;
                break;
            }
            prev = l;
            p = next;
        }
        if ll.finite() && best.as_ref().is_none_or(|b| ll > b.0) {
            best = Some((ll, kept, it, converged));
        }
    }
    let Some((ll_z, p, iterations, converged)) = best else {
        return Err(Error::Degenerate { what: "EM produced no finite likelihood" });
    };
    // back to data units; ln L changes by -n ln sd under the scaling
    let mut w = [T::zero(); R];
    let mut mu = [T::zero(); R];
    let mut s = [T::zero(); R];
    let mut wsum = T::zero();
    for j in 0..k {
        let (Some(&pw), Some(&pm), Some(&pv)) = (p.w.get(j), p.mu.get(j), p.var.get(j)) else {
            continue;
        };
        wsum += pw;
        if let (Some(a), Some(b), Some(c)) = (w.get_mut(j), mu.get_mut(j), s.get_mut(j)) {
            *a = pw;
            *b = mean + sd * pm;
            *c = sd * pv.sqrt();
        }
    }
    for a in w.iter_mut().take(k) {
        *a /= wsum;
    }
    let mixture = GaussMixture::new(
        w.get(..k).unwrap_or(&[]),
        mu.get(..k).unwrap_or(&[]),
        s.get(..k).unwrap_or(&[]),
    )?;
    let loglike = ll_z - n * sd.ln();
    let bic = -T::cst(2.0) * loglike + T::count(3 * k - 1) * n.ln();
    Ok(EmFit { mixture, loglike, bic, iterations, converged })
}

/// Fits 1 to `max_k` components and keeps the lowest BIC.
///
/// # Errors
/// As [`fit_mixture`]; `max_k` out of `1..=R` is `InvalidParameter { name: "components" }`.
/// Component counts for which the data are too few are skipped (an error only if even one
/// component cannot be fitted).
pub fn fit_mixture_bic<T: Real, const R: usize>(
    x: &[T],
    c: Option<&[T]>,
    max_k: usize,
    opts: &EmOptions,
) -> Result<EmFit<T, R>, Error> {
    if max_k == 0 || max_k > R {
        return Err(Error::invalid("components", Reason::OutOfRange));
    }
    let mut best = fit_mixture::<T, R>(x, c, 1, opts)?;
    for k in 2..=max_k {
        match fit_mixture::<T, R>(x, c, k, opts) {
            Ok(f) if f.bic < best.bic => best = f,
            Ok(_) | Err(Error::TooFewSamples { .. }) => {}
            Err(e) => return Err(e),
        }
    }
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_component_is_the_sample_moments() {
        let x = [1.0_f64, 2.0, 4.0, 7.0, 11.0, 3.0];
        let f = fit_mixture::<f64, 3>(&x, None, 1, &EmOptions::default()).unwrap();
        let mean = x.iter().sum::<f64>() / 6.0;
        let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / 6.0;
        assert!((f.mixture.means()[0] - mean).abs() < 1e-12);
        assert!((f.mixture.sigmas()[0] - var.sqrt()).abs() < 1e-12);
        let ll: f64 = x.iter().map(|&v| f.mixture.ln_pdf(v, 1.0)).sum();
        assert!((f.loglike - ll).abs() < 1e-10);
    }

    #[test]
    fn frequency_weights_equal_repeated_samples() {
        let x = [0.0_f64, 1.0, 5.0, 6.0, 6.5, 0.5, 5.5];
        let c = [2.0, 1.0, 1.0, 3.0, 1.0, 1.0, 2.0];
        let mut rep = [0.0_f64; 11];
        let mut n = 0;
        for (&xi, &ci) in x.iter().zip(&c) {
            for _ in 0..ci as usize {
                rep[n] = xi;
                n += 1;
            }
        }
        let a = fit_mixture::<f64, 2>(&x, Some(&c), 2, &EmOptions::default()).unwrap();
        let b = fit_mixture::<f64, 2>(&rep, None, 2, &EmOptions::default()).unwrap();
        assert!((a.loglike - b.loglike).abs() < 1e-8, "{} {}", a.loglike, b.loglike);
    }

    #[test]
    fn bad_input() {
        let o = EmOptions::default();
        assert!(fit_mixture::<f64, 2>(&[1.0; 10], None, 1, &o).is_err());
        assert!(fit_mixture::<f64, 2>(&[1.0, 2.0], None, 1, &o).is_err());
        assert!(fit_mixture::<f64, 2>(&[1.0, f64::NAN, 3.0], None, 1, &o).is_err());
        assert!(fit_mixture::<f64, 2>(&[1.0, 2.0, 3.0], None, 3, &o).is_err());
        assert!(fit_mixture::<f64, 2>(&[1.0, 2.0, 3.0], Some(&[1.0, -1.0, 1.0]), 1, &o).is_err());
    }
}
