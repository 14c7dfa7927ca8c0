//! The Gaussian-mixture ("polygaussian") error law of an angle encoder.
//!
//! `g(x) = sum_j rho_j N(x; mu_j, sigma_j^2)`, `j = 1..len <= R` (the capacity `R` is a const
//! generic, so a mixture lives on the stack). At run time the shape is fixed and an overall
//! scale `lambda` may be estimated: `f(e; lambda) = g(e / lambda) / lambda`. With
//! `l = ln lambda`, `x = e / lambda`, and responsibilities `r_j(x)`:
//!
//! ```text
//! (ln g)'(x)  = -sum_j r_j k_j,               k_j = (x - mu_j) / sigma_j^2
//! (ln g)''(x) = -sum_j r_j / sigma_j^2 + Var_r(k)
//! d ln f / de = (ln g)'(x) / lambda,          d ln f / dl = -1 - x (ln g)'(x)
//! d2 / de2    = (ln g)''(x) / lambda^2,       d2 / dl2    = x^2 (ln g)'' + x (ln g)'
//! d2 / de dl  = -(x (ln g)'' + (ln g)') / lambda
//! ```
//!
//! `ln g` by log-sum-exp (no underflow however far `x` lies), and `Var_r(k)` in two passes
//! (no cancellation of `E[k^2]` against `E[k]^2` in the tails). The log-sum-exp's `exp` and
//! `ln` are the inline polynomials of `fastmath` (2 ulp, the same code on every target), as
//! in the uniform + Gaussian kernel: through `libm`'s calls the host's encoder fit was 1.2x
//! slower (docs/benchmarks.md, "Rerun for issue #17").

use crate::Real;
use crate::error::{Error, Reason, finite, positive};
use crate::fastmath;
use crate::special::{LN_SQRT_2PI, veltkamp_split};
use crate::uniform_gauss::UniformGauss;

/// A Gaussian mixture with at most `R` components.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaussMixture<T, const R: usize> {
    len: usize,
    weights: [T; R],
    means: [T; R],
    sigmas: [T; R],
    /// `ln rho_j - ln sigma_j - ln sqrt(2 pi)`.
    ln_norm: [T; R],
    inv_sigma: [T; R],
    inv_var: [T; R],
    /// Veltkamp split of each mean, for the exact product `lambda mu_j`.
    mu_hi: [T; R],
    mu_lo: [T; R],
}

/// `ln f` of a mixture and its derivatives in `e` and `l = ln lambda`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MixDerivs<T> {
    /// `ln f(e; lambda)`.
    pub ln_f: T,
    /// `d ln f / de`.
    pub d_e: T,
    /// `d ln f / d ln lambda`.
    pub d_l: T,
    /// `d2 ln f / de2`.
    pub d_ee: T,
    /// `d2 ln f / de d ln lambda`.
    pub d_el: T,
    /// `d2 ln f / d (ln lambda)^2`.
    pub d_ll: T,
}

/// Relative tolerance on the sum of the weights.
const WEIGHT_SUM_TOL: f64 = 1e-6;

/// `a[j] = v` when `j` is in range (it always is: `j < len <= R`).
fn put<T: Copy, const R: usize>(a: &mut [T; R], j: usize, v: T) {
    if let Some(x) = a.get_mut(j) {
        *x = v;
    }
}

impl<T: Real, const R: usize> GaussMixture<T, R> {
    /// A mixture from its weights, means and standard deviations (equal lengths, 1 to `R`).
    ///
    /// # Errors
    /// `LengthMismatch` for unequal lengths; `InvalidParameter` with `name` `"weights"`
    /// (`Empty`, `TooMany`, `NotFinite`, `NotPositive`: drop zero-weight components,
    /// `NotNormalised`: the sum differs from 1 by more than 1e-6), `"means"` (`NotFinite`) or
    /// `"sigmas"` (`NotFinite`, `NotPositive`, `OutOfRange`: so small, subnormal, that
    /// `1 / sigma` overflows).
    pub fn new(weights: &[T], means: &[T], sigmas: &[T]) -> Result<Self, Error> {
        Self::build(weights, means, sigmas, true)
    }

    /// As [`new`](Self::new), but the weights are kept as given instead of divided by their
    /// sum (which must still be 1 within 1e-6): a mixture rebuilt from another's
    /// [`weights`](Self::weights), [`means`](Self::means) and [`sigmas`](Self::sigmas) is then
    /// that mixture exactly (`new` would divide them once more by a sum that may differ from 1
    /// in the last place).
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn with_exact_weights(weights: &[T], means: &[T], sigmas: &[T]) -> Result<Self, Error> {
        Self::build(weights, means, sigmas, false)
    }

    fn build(weights: &[T], means: &[T], sigmas: &[T], renormalise: bool) -> Result<Self, Error> {
        if means.len() != weights.len() {
            return Err(Error::LengthMismatch { expected: weights.len(), got: means.len() });
        }
        if sigmas.len() != weights.len() {
            return Err(Error::LengthMismatch { expected: weights.len(), got: sigmas.len() });
        }
        if weights.is_empty() {
            return Err(Error::invalid("weights", Reason::Empty));
        }
        if weights.len() > R {
            return Err(Error::invalid("weights", Reason::TooMany));
        }
        let mut sum = T::zero();
        for &w in weights {
            sum += positive("weights", w)?;
        }
        if (sum - T::one()).abs() > T::cst(WEIGHT_SUM_TOL) {
            return Err(Error::invalid("weights", Reason::NotNormalised));
        }
        let mut m = Self {
            len: weights.len(),
            weights: [T::zero(); R],
            means: [T::zero(); R],
            sigmas: [T::one(); R],
            ln_norm: [-T::INF; R],
            inv_sigma: [T::one(); R],
            inv_var: [T::one(); R],
            mu_hi: [T::zero(); R],
            mu_lo: [T::zero(); R],
        };
        for (j, ((&wj, &mj), &sj)) in weights.iter().zip(means).zip(sigmas).enumerate().take(R) {
            let mu = finite("means", mj)?;
            let s = positive("sigmas", sj)?;
            if !s.recip().finite() {
                return Err(Error::invalid("sigmas", Reason::OutOfRange));
            }
            // renormalise exactly so ln f integrates to 1 at working precision
            let w = if renormalise { wj / sum } else { wj };
            let inv_s = s.recip();
            let (hi, lo) = veltkamp_split(mu);
            put(&mut m.weights, j, w);
            put(&mut m.means, j, mu);
            put(&mut m.sigmas, j, s);
            put(&mut m.ln_norm, j, w.ln() - s.ln() - T::cst(LN_SQRT_2PI));
            put(&mut m.inv_sigma, j, inv_s);
            put(&mut m.inv_var, j, inv_s * inv_s);
            put(&mut m.mu_hi, j, hi);
            put(&mut m.mu_lo, j, lo);
        }
        Ok(m)
    }

    /// A single Gaussian `N(0, sigma^2)`.
    pub fn gaussian(sigma: T) -> Result<Self, Error> {
        Self::new(&[T::one()], &[T::zero()], &[sigma])
    }

    /// Number of components.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a mixture has at least one component.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The weights.
    pub fn weights(&self) -> &[T] {
        self.weights.get(..self.len).unwrap_or(&self.weights)
    }

    /// The means.
    pub fn means(&self) -> &[T] {
        self.means.get(..self.len).unwrap_or(&self.means)
    }

    /// The standard deviations.
    pub fn sigmas(&self) -> &[T] {
        self.sigmas.get(..self.len).unwrap_or(&self.sigmas)
    }

    /// The mixture's mean `sum rho_j mu_j`.
    pub fn mean(&self) -> T {
        let mut m = T::zero();
        for (&w, &mu) in self.weights.iter().zip(&self.means).take(self.len) {
            m += w * mu;
        }
        m
    }

    /// The mixture's variance.
    pub fn variance(&self) -> T {
        let mean = self.mean();
        let mut v = T::zero();
        let comps = self.weights.iter().zip(&self.means).zip(&self.sigmas).take(self.len);
        for ((&w, &mu), &s) in comps {
            let d = mu - mean;
            v += w * (s * s + d * d);
        }
        v
    }

    /// Standardised offsets `t_j = (x - mu_j) / sigma_j` of a point of the unscaled mixture.
    #[inline]
    fn offsets(&self, x: T) -> [T; R] {
        let mut t = [T::zero(); R];
        let comps = self.means.iter().zip(&self.inv_sigma).take(self.len);
        for (tj, (&mu, &inv_s)) in t.iter_mut().zip(comps) {
            *tj = (x - mu) * inv_s;
        }
        t
    }

    /// `t_j = (e / lambda - mu_j) / sigma_j` with `e - lambda mu_j` formed from the exact product
    /// `lambda mu_j` (Dekker's two-product on Veltkamp splits): forming `e / lambda` first would
    /// cost `|mu_j| / sigma_j` ulp of `t_j` near a far-off mean.
    #[inline]
    fn scaled_offsets(&self, e: T, lambda: T, inv_l: T) -> [T; R] {
        let (l_hi, l_lo) = veltkamp_split(lambda);
        let mut t = [T::zero(); R];
        let splits = self.mu_hi.iter().zip(&self.mu_lo);
        let comps = self.means.iter().zip(&self.inv_sigma).zip(splits).take(self.len);
        for (tj, ((&mu, &inv_s), (&m_hi, &m_lo))) in t.iter_mut().zip(comps) {
            let p = lambda * mu;
            let err = ((l_hi * m_hi - p) + l_hi * m_lo + l_lo * m_hi) + l_lo * m_lo;
            let off = if err.finite() { (e - p) - err } else { e - p };
            *tj = off * inv_l * inv_s;
        }
        t
    }

    /// Log-terms `ln rho_j + ln N(x; mu_j, sigma_j)` from the offsets, and their maximum.
    #[inline]
    fn log_terms(&self, t: &[T; R]) -> ([T; R], T) {
        let mut lt = [-T::INF; R];
        let mut mx = -T::INF;
        for ((l, &n), &tj) in lt.iter_mut().zip(&self.ln_norm).zip(t).take(self.len) {
            let v = n - T::cst(0.5) * tj * tj;
            *l = v;
            if v > mx {
                mx = v;
            }
        }
        (lt, mx)
    }

    /// `ln g` by log-sum-exp from the offsets.
    #[inline]
    fn ln_sum(&self, t: &[T; R]) -> T {
        let (lt, mx) = self.log_terms(t);
        if !mx.finite() {
            return mx;
        }
        let mut s = T::zero();
        for &v in lt.iter().take(self.len) {
            s += fastmath::exp(v - mx);
        }
        mx + fastmath::ln(s)
    }

    /// `(ln g, (ln g)', (ln g)'')` from the offsets.
    fn ln_sum_derivs(&self, t: &[T; R]) -> (T, T, T) {
        let (lt, mx) = self.log_terms(t);
        if !mx.finite() {
            return (mx, T::NAN, T::NAN);
        }
        let mut r = [T::zero(); R];
        let mut s = T::zero();
        for (rj, &l) in r.iter_mut().zip(&lt).take(self.len) {
            *rj = fastmath::exp(l - mx);
            s += *rj;
        }
        let inv = s.recip();
        let mut kbar = T::zero();
        let mut prec = T::zero();
        let mut k = [T::zero(); R];
        let comps = r.iter_mut().zip(k.iter_mut()).zip(t).zip(&self.inv_sigma).zip(&self.inv_var);
        for ((((rj, kj), &tj), &inv_s), &inv_v) in comps.take(self.len) {
            *rj *= inv;
            // a component with no responsibility left adds nothing (and its k_j may be infinite)
            if *rj > T::zero() {
                *kj = tj * inv_s;
                kbar += *rj * *kj;
                prec += *rj * inv_v;
            }
        }
        let mut var_k = T::zero();
        for (&rj, &kj) in r.iter().zip(&k).take(self.len) {
            if rj > T::zero() {
                let d = kj - kbar;
                var_k += rj * d * d;
            }
        }
        (mx + fastmath::ln(s), -kbar, var_k - prec)
    }

    /// `ln g(x)` of the unscaled mixture. NaN for NaN `x`.
    pub fn ln_g(&self, x: T) -> T {
        if x.is_nan() {
            return T::NAN;
        }
        self.ln_sum(&self.offsets(x))
    }

    /// `ln f(e; lambda) = ln g(e / lambda) - ln lambda`. NaN for NaN `e` or a `lambda` that is
    /// not positive and finite, or so small (subnormal) that `1 / lambda` overflows.
    pub fn ln_pdf(&self, e: T, lambda: T) -> T {
        if !(lambda > T::zero()) || !lambda.recip().finite() || !lambda.finite() || e.is_nan() {
            return T::NAN;
        }
        self.ln_sum(&self.scaled_offsets(e, lambda, lambda.recip())) - lambda.ln()
    }

    /// `(ln g(x), (ln g)'(x), (ln g)''(x))`.
    pub fn ln_g_derivs(&self, x: T) -> (T, T, T) {
        if x.is_nan() {
            return (T::NAN, T::NAN, T::NAN);
        }
        self.ln_sum_derivs(&self.offsets(x))
    }

    /// `ln f(e; lambda)` with its derivatives in `e` and `ln lambda`; all NaN where
    /// [`ln_pdf`](Self::ln_pdf) is.
    pub fn derivs(&self, e: T, lambda: T) -> MixDerivs<T> {
        if !(lambda > T::zero()) || !lambda.recip().finite() || !lambda.finite() || e.is_nan() {
            let n = T::NAN;
            return MixDerivs { ln_f: n, d_e: n, d_l: n, d_ee: n, d_el: n, d_ll: n };
        }
        let inv_l = lambda.recip();
        let x = e * inv_l;
        let (lg, g1, g2) = self.ln_sum_derivs(&self.scaled_offsets(e, lambda, inv_l));
        // x^2 g'' + x g' as x (x g'' + g'): x^2 alone may overflow where the sum does not
        let xg2_g1 = x * g2 + g1;
        MixDerivs {
            ln_f: lg - lambda.ln(),
            d_e: g1 * inv_l,
            d_l: -T::one() - x * g1,
            d_ee: g2 * inv_l * inv_l,
            d_el: -xg2_g1 * inv_l,
            d_ll: x * xg2_g1,
        }
    }

    /// The law of a reading rounded to a cell of half-width `cell.half_width()` (half a count)
    /// when its continuous error follows this mixture at scale `lambda`: the probability of
    /// the cell, divided by its width,
    ///
    /// ```text
    /// f(e) = sum_j rho_j [Phi((e + h - lambda mu_j) / (lambda s_j))
    ///                     - Phi((e - h - lambda mu_j) / (lambda s_j))] / (2 h)
    ///      = sum_j rho_j u_h(e - lambda mu_j; lambda s_j)
    /// ```
    ///
    /// with `u_h` the uniform(+-h) + Gaussian density ([`UniformGauss`]) and `e` the reading
    /// minus the line, with its derivatives in `e` and `l = ln lambda` (the cell does not scale
    /// with `lambda`). Per component, `d/dl` moves the mean (`-lambda mu_j`) and the scale
    /// (`d ln sigma_j / dl = 1`); the mixture's derivatives are the responsibility-weighted
    /// ones plus the variance of the components' gradients. All NaN where
    /// [`derivs`](Self::derivs) is.
    pub fn count_derivs(&self, e: T, lambda: T, cell: &UniformGauss<T>) -> MixDerivs<T> {
        if !(lambda > T::zero()) || !lambda.recip().finite() || !lambda.finite() || e.is_nan() {
            let n = T::NAN;
            return MixDerivs { ln_f: n, d_e: n, d_l: n, d_ee: n, d_el: n, d_ll: n };
        }
        let mut comp = [MixDerivs::default(); R];
        let mut mx = -T::INF;
        let parts = self.weights.iter().zip(&self.means).zip(&self.sigmas).take(self.len);
        for (c, ((&w, &mu), &s)) in comp.iter_mut().zip(parts) {
            let m = lambda * mu;
            let u = cell.derivs(e - m, lambda * s);
            let ln_f = w.ln() + u.ln_f;
            *c = MixDerivs {
                ln_f,
                d_e: u.d_e,
                d_l: u.d_s - m * u.d_e,
                d_ee: u.d_ee,
                d_el: u.d_es - m * u.d_ee,
                d_ll: u.d_ss - T::cst(2.0) * m * u.d_es + m * m * u.d_ee - m * u.d_e,
            };
            if ln_f > mx {
                mx = ln_f;
            }
        }
        if !mx.finite() {
            let n = T::NAN;
            return MixDerivs { ln_f: mx, d_e: n, d_l: n, d_ee: n, d_el: n, d_ll: n };
        }
        let mut r = [T::zero(); R];
        let mut sum = T::zero();
        for (rj, c) in r.iter_mut().zip(&comp).take(self.len) {
            *rj = (c.ln_f - mx).exp();
            sum += *rj;
        }
        let inv = sum.recip();
        let (mut ge, mut gl) = (T::zero(), T::zero());
        for (rj, c) in r.iter_mut().zip(&comp).take(self.len) {
            *rj *= inv;
            if *rj > T::zero() {
                ge += *rj * c.d_e;
                gl += *rj * c.d_l;
            }
        }
        let (mut hee, mut hel, mut hll) = (T::zero(), T::zero(), T::zero());
        for (&rj, c) in r.iter().zip(&comp).take(self.len) {
            if rj > T::zero() {
                let (de, dl) = (c.d_e - ge, c.d_l - gl);
                hee += rj * (c.d_ee + de * de);
                hel += rj * (c.d_el + de * dl);
                hll += rj * (c.d_ll + dl * dl);
            }
        }
        MixDerivs { ln_f: mx + sum.ln(), d_e: ge, d_l: gl, d_ee: hee, d_el: hel, d_ll: hll }
    }

    /// `ln f` of [`count_derivs`](Self::count_derivs) alone.
    pub fn count_ln_pdf(&self, e: T, lambda: T, cell: &UniformGauss<T>) -> T {
        if !(lambda > T::zero()) || !lambda.recip().finite() || !lambda.finite() || e.is_nan() {
            return T::NAN;
        }
        let mut terms = [-T::INF; R];
        let mut mx = -T::INF;
        let parts = self.weights.iter().zip(&self.means).zip(&self.sigmas).take(self.len);
        for (t, ((&w, &mu), &s)) in terms.iter_mut().zip(parts) {
            *t = w.ln() + cell.ln_pdf(e - lambda * mu, lambda * s);
            if *t > mx {
                mx = *t;
            }
        }
        if !mx.finite() {
            return mx;
        }
        let mut sum = T::zero();
        for &t in terms.iter().take(self.len) {
            sum += (t - mx).exp();
        }
        mx + sum.ln()
    }

    /// Fisher information per sample for the location of the unscaled mixture (`lambda = 1`);
    /// divide by `lambda^2` for a scaled one. See [`fisher::mixture_location`](crate::fisher::mixture_location).
    pub fn location_information(&self) -> T {
        crate::fisher::mixture_location(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn with_exact_weights_rebuilds_a_mixture_exactly() {
        type M = GaussMixture<f64, 3>;
        // 0.1 + 0.2 + 0.7 = 1 + 2^-52: new divides the weights by that sum
        let m = M::new(&[0.1, 0.2, 0.7], &[-1.0, 0.0, 0.5], &[0.3, 0.2, 0.4]).unwrap();
        let back = M::with_exact_weights(m.weights(), m.means(), m.sigmas()).unwrap();
        assert_eq!(back, m);
        assert!(M::with_exact_weights(&[0.5], &[0.0], &[1.0]).is_err());
    }

    #[test]
    fn validates() {
        type M = GaussMixture<f64, 3>;
        assert!(M::new(&[1.0], &[0.0], &[1.0]).is_ok());
        assert!(matches!(
            M::new(&[], &[], &[]),
            Err(Error::InvalidParameter { name: "weights", .. })
        ));
        assert!(M::new(&[0.5, 0.5], &[0.0], &[1.0, 1.0]).is_err());
        assert!(M::new(&[0.5, 0.6], &[0.0, 1.0], &[1.0, 1.0]).is_err());
        assert!(M::new(&[1.0, 0.0], &[0.0, 1.0], &[1.0, 1.0]).is_err());
        assert!(M::new(&[1.0], &[0.0], &[0.0]).is_err());
        assert!(M::new(&[1.0], &[f64::NAN], &[1.0]).is_err());
        assert!(M::new(&[0.25; 4], &[0.0; 4], &[1.0; 4]).is_err());
        // a subnormal sigma (1 / sigma overflows) is refused, a subnormal lambda gives NaN:
        // both made the offsets 0 * inf = NaN (fuzzing finding F2)
        assert!(matches!(
            M::new(&[0.5, 0.5], &[0.0, 0.0], &[1.0, 1e-310]),
            Err(Error::InvalidParameter { name: "sigmas", reason: Reason::OutOfRange })
        ));
        let g = M::new(&[1.0], &[0.0], &[1.0]).unwrap();
        assert!(g.ln_pdf(0.0, 1e-310).is_nan() && g.derivs(0.0, 1e-310).d_e.is_nan());
        assert!(g.ln_pdf(0.0, 1e-300).is_finite());
    }

    #[test]
    fn single_component_is_the_normal_law() {
        let m = GaussMixture::<f64, 1>::gaussian(2.0).unwrap();
        for &e in &[-7.0, -1.0, 0.0, 0.5, 30.0] {
            let d = m.derivs(e, 1.5);
            let s = 3.0_f64;
            let want = -0.5 * (e / s) * (e / s) - s.ln() - LN_SQRT_2PI;
            assert!((d.ln_f - want).abs() < 1e-14 * want.abs().max(1.0));
            assert!((d.d_e + e / (s * s)).abs() < 1e-14);
            assert!((d.d_ee + 1.0 / (s * s)).abs() < 1e-14);
        }
    }

    #[test]
    fn d_ll_does_not_overflow_before_its_value_does() {
        // x = e / lambda = 2.3e19: x^2 alone overflows f32, x (x g'' + g') = -1.2e19 does not
        let g = GaussMixture::<f32, 1>::gaussian(9.7e9).unwrap();
        let d = g.derivs(3.7e27, 1.6e8);
        assert!(d.d_ll.is_finite() && d.d_ll < 0.0, "{d:?}");
    }

    #[test]
    fn count_law_matches_its_erf_differences_and_finite_differences() {
        let m =
            GaussMixture::<f64, 3>::new(&[0.2, 0.5, 0.3], &[-0.3, 0.05, 0.4], &[0.1, 0.2, 0.15])
                .unwrap();
        let cell = UniformGauss::new(0.5).unwrap();
        let phi = |x: f64| 0.5 * libm::erfc(-x / core::f64::consts::SQRT_2);
        for &lam in &[0.3, 1.0, 2.5] {
            for &e in &[-1.7, -0.6, -0.1, 0.0, 0.33, 0.8, 2.2] {
                let want: f64 = (0..3)
                    .map(|j| {
                        let (w, mu, s) = (m.weights()[j], m.means()[j], m.sigmas()[j]);
                        let (a, b) =
                            ((e - 0.5 - lam * mu) / (lam * s), (e + 0.5 - lam * mu) / (lam * s));
                        w * (phi(b) - phi(a))
                    })
                    .sum::<f64>()
                    .ln();
                let d = m.count_derivs(e, lam, &cell);
                // the plain erf differences lose their digits (then underflow) in the far tail
                if want > -20.0 {
                    assert!((d.ln_f - want).abs() < 1e-9 * want.abs().max(1.0), "{e} {lam} {d:?}");
                } else {
                    assert!(d.ln_f.is_finite() && d.ln_f < -15.0, "{e} {lam} {d:?}");
                }
                assert!((m.count_ln_pdf(e, lam, &cell) - d.ln_f).abs() < 1e-12);
                // finite differences in e and l = ln lambda
                let h = 1e-5;
                let f = |e: f64, l: f64| m.count_derivs(e, l.exp(), &cell);
                let l = lam.ln();
                let (pe, me) = (f(e + h, l), f(e - h, l));
                let (pl, ml) = (f(e, l + h), f(e, l - h));
                let tol = |x: f64| 1e-5 * x.abs().max(1.0);
                assert!(
                    (d.d_e - (pe.ln_f - me.ln_f) / (2.0 * h)).abs() < tol(d.d_e),
                    "d_e {e} {lam}"
                );
                assert!(
                    (d.d_l - (pl.ln_f - ml.ln_f) / (2.0 * h)).abs() < tol(d.d_l),
                    "d_l {e} {lam}"
                );
                assert!(
                    (d.d_ee - (pe.d_e - me.d_e) / (2.0 * h)).abs() < tol(d.d_ee),
                    "d_ee {e} {lam}"
                );
                assert!(
                    (d.d_el - (pl.d_e - ml.d_e) / (2.0 * h)).abs() < tol(d.d_el),
                    "d_el {e} {lam}"
                );
                assert!(
                    (d.d_ll - (pl.d_l - ml.d_l) / (2.0 * h)).abs() < tol(d.d_ll),
                    "d_ll {e} {lam}"
                );
            }
        }
        assert!(m.count_derivs(f64::NAN, 1.0, &cell).d_e.is_nan());
        assert!(m.count_ln_pdf(0.0, 0.0, &cell).is_nan());
    }

    #[test]
    fn far_tail_is_finite() {
        let m = GaussMixture::<f64, 2>::new(&[0.3, 0.7], &[-1.0, 1.0], &[0.1, 0.5]).unwrap();
        let d = m.derivs(1e6, 1.0);
        assert!(d.ln_f.is_finite() && d.d_e.is_finite() && d.d_ll.is_finite());
    }
}
