//! The steady-window gate: is the rate constant over the window, as every estimator's
//! likelihood assumes?
//!
//! Each per-sensor likelihood holds the rate constant over its window (the encoder's angle a
//! line, the gyro's and the accelerometers' outputs a constant plus noise). In a ramp or a
//! manoeuvre it is not, and a window holds a trend that the error law cannot explain: a gyro
//! window in a 2.5 rad/s^2 ramp spans 0.32 rad/s in 128 ms, 10^4 times its noise; an encoder
//! window's angle bends by thousands of counts from a line. The constant-rate fit of such a
//! window is misspecified, and slow: the joint fit inflates the noise scale until the trend is
//! "noise", in dozens of passes on the MCU (issue #17: 9 M instructions for one encoder solve).
//!
//! The gate measures the trend as the least-squares variance that polynomial terms beyond the
//! model explain (degree 1 and 2 for a constant, 2 and 3 for the encoder's line), per sample:
//!
//! ```text
//! trend = (SS_res(model) - SS_res(model + terms)) / N
//! steady  <=>  trend <= STEADY_RATIO * law_variance
//! ```
//!
//! with `law_variance` the calibrated error law's variance of one sample. For a steady window
//! with independent errors, `N trend / law_variance` is about chi-square with 2 degrees of
//! freedom (exactly so for Gaussian errors), so a false alarm needs `chi2_2 > STEADY_RATIO N`:
//! `e^-24` (4e-11) at `N = 3`, less for every longer window. A single outlier of `k` standard
//! deviations raises the trend by about `3 k^2 / N^2` law variances (it projects weakly onto a
//! smooth trend): at `N = 128` it takes `k > 300` to fire.
//!
//! A window that fails the gate gets the closed form: the mean (the window's average rate,
//! whatever the trend) or the encoder's least-squares line (the rate at the window's centre
//! under constant acceleration), with the variance the calibrated law gives that estimator
//! ([`Flags::not_steady`](crate::estimate::Flags::not_steady)). The gate needs the error law's
//! scale: it applies only where that is calibrated or known, never with the scale estimated.
//! It is one formula for the MCU's stream and the host's pipeline (both call the estimators).

use nalgebra::{SMatrix, SVector};

use crate::Real;

/// The gate's threshold: a window is steady while the variance its trend explains is at most
/// this many times the calibrated law's variance of a sample (see the module's text for the
/// false-alarm rate: `e^-24` at three samples).
pub const STEADY_RATIO: f64 = 16.0;

/// Power sums of a window's normalised times `tau` in `[-1, 1]` and of its centred values
/// `y`, enough to fit a cubic: `m[k] = sum tau^k` (`k = 0..=6`) and `v[k] = sum y tau^k`
/// (`k = 0..=3`).
#[derive(Clone, Copy, Debug, Default)]
pub struct TrendSums<T> {
    m: [T; 7],
    v: [T; 4],
}

impl<T: Real> TrendSums<T> {
    /// Empty sums.
    pub fn new() -> Self {
        Self { m: [T::zero(); 7], v: [T::zero(); 4] }
    }

    /// Adds one sample at normalised time `tau` with centred value `y`.
    #[inline]
    pub fn add(&mut self, tau: T, y: T) {
        let t2 = tau * tau;
        let t3 = t2 * tau;
        let [m0, m1, m2, m3, m4, m5, m6] = &mut self.m;
        *m0 += T::one();
        *m1 += tau;
        *m2 += t2;
        *m3 += t3;
        *m4 += t2 * t2;
        *m5 += t2 * t3;
        *m6 += t3 * t3;
        let [v0, v1, v2, v3] = &mut self.v;
        *v0 += y;
        *v1 += y * tau;
        *v2 += y * t2;
        *v3 += y * t3;
    }

    /// The sum of the centred values.
    pub fn sum(&self) -> T {
        self.v[0]
    }

    /// `v' beta` of the least-squares fit of `y` on `1, tau, .., tau^(p-1)` (`p <= 4` terms):
    /// the sum of squares the fit explains. `None` when the design is singular.
    fn explained(&self, p: usize) -> Option<T> {
        // unused rows and columns carry the identity and a zero right-hand side
        let mut a = SMatrix::<T, 4, 4>::identity();
        let mut b = SVector::<T, 4>::zeros();
        for i in 0..p.min(4) {
            for j in 0..p.min(4) {
                *a.get_mut((i, j))? = *self.m.get(i + j)?;
            }
            *b.get_mut(i)? = *self.v.get(i)?;
        }
        let beta = a.cholesky()?.solve(&b);
        let e = beta.dot(&b);
        e.finite().then_some(e)
    }

    /// The trend's variance per sample: what the terms `tau^base .. tau^(base+1)` explain
    /// beyond the fit on `1 .. tau^(base-1)` (`base` 1 for a constant model, 2 for a line),
    /// over the number of samples. `None` when the times do not determine the terms (fewer
    /// than `base + 2` distinct times) or a sum is not finite.
    pub fn trend_variance(&self, base: usize) -> Option<T> {
        let n = self.m[0];
        if base == 0 || base > 2 || !(n > T::count(base + 1)) {
            return None;
        }
        let full = self.explained(base + 2)?;
        let model = self.explained(base)?;
        let t = (full - model) / n;
        t.finite().then_some(t.max(T::zero()))
    }
}

/// Whether a window whose trend explains `trend` variance per sample is steady under an error
/// law of `law_variance` per sample ([`STEADY_RATIO`]). Steady when either is not finite or
/// the law's variance is not positive (nothing to judge by).
#[inline]
pub fn is_steady<T: Real>(trend: T, law_variance: T) -> bool {
    !(law_variance > T::zero() && trend > T::cst(STEADY_RATIO) * law_variance)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sums(n: usize, f: impl Fn(f64) -> f64) -> TrendSums<f64> {
        let mut s = TrendSums::new();
        for i in 0..n {
            let tau = 2.0 * i as f64 / (n - 1) as f64 - 1.0;
            s.add(tau, f(tau));
        }
        s
    }

    #[test]
    fn a_constant_or_the_models_own_terms_have_no_trend() {
        // 1e-9: rounding of sums of about 100 terms of order 1
        let c = sums(100, |_| 3.0);
        assert!(c.trend_variance(1).unwrap().abs() < 1e-9);
        let line = sums(100, |t| 1.0 + 2.0 * t);
        assert!(line.trend_variance(2).unwrap().abs() < 1e-9);
    }

    #[test]
    fn a_trend_inside_the_terms_is_explained_whole() {
        // y = tau^2 - mean: a constant model's trend is its whole variance about the mean
        let n = 129;
        let mean2 = (0..n).map(|i| (2.0 * i as f64 / (n - 1) as f64 - 1.0).powi(2)).sum::<f64>()
            / n as f64;
        let s = sums(n, |t| t * t - mean2);
        let var = (0..n)
            .map(|i| {
                let t = 2.0 * i as f64 / (n - 1) as f64 - 1.0;
                (t * t - mean2).powi(2)
            })
            .sum::<f64>()
            / n as f64;
        assert!((s.trend_variance(1).unwrap() - var).abs() < 1e-12 * var.max(1.0));
        // a cubic beyond a line, likewise (its part along tau is the line's)
        let s = sums(n, |t| t * t * t + 0.5 * t * t);
        let tr = s.trend_variance(2).unwrap();
        assert!(tr > 0.0 && tr.is_finite());
    }

    #[test]
    fn the_gate_fires_only_beyond_its_ratio() {
        assert!(is_steady(16.0, 1.0));
        assert!(!is_steady(16.1, 1.0));
        assert!(is_steady(f64::NAN, 1.0));
        assert!(is_steady(1.0e9, 0.0));
        // too few samples for the terms
        assert!(sums(3, |t| t).trend_variance(2).is_none());
    }
}
