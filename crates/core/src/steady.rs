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
//! steady  <=>  trend <= max(ALARM_CHI2 / N, 1) * law_variance
//! ```
//!
//! with `law_variance` the calibrated error law's variance of one sample, for windows of at
//! least [`MIN_SAMPLES`]. For a steady window with independent errors, `N trend /
//! law_variance` is about chi-square with 2 degrees of freedom (exactly so for Gaussian
//! errors), so a false alarm needs `chi2_2 > max(ALARM_CHI2, N)`: probability
//! `e^-(ALARM_CHI2 / 2) = e^-16` (1e-7) up to 32 samples, `e^-(N/2)` beyond (1e-28 at 128).
//! Past 32 samples the ratio stays at 1, a trend that explains more than the law's whole
//! variance of a sample: a long window's slight wobble (a servo's ripple, a residual periodic
//! error) is not called a ramp on a significance alone that the law's calibration could not
//! carry. (It was a fixed ratio of 4, `e^-(2N)`, until the firmware's ramps showed bends
//! between 1 and 4 law variances whose windows the held fit found already inconsistent with
//! the encoder's law: refitted jointly on the exact law, 319 k instructions on the MCU, and
//! 117 k for the held fits just before. Neither `ratefuse reproduce`'s tables nor
//! `docs/sweep` moved: no study window is gated at either ratio.) A single outlier of `k`
//! standard deviations raises the trend by about `3 k^2 / N^2` law variances (it projects
//! weakly onto a smooth trend): it takes `k > N / sqrt(3)` to fire beyond 32 samples, 74
//! standard deviations at `N = 128`, and `k > sqrt(32 N / 3)`, 9 at `N = 8`, below.
//!
//! A window that fails the gate gets the closed form: the mean (the window's average rate,
//! whatever the trend) or the encoder's least-squares line (the rate at the window's centre
//! under constant acceleration), with the variance of that estimator under the larger of the
//! calibrated law's variance and the window's scatter about its fitted trend (the quadratic, or
//! the encoder's cubic): a ramp's scatter is the law's, while a jump or a dead reading (a
//! fault, not a ramp) leaves its step in the scatter and its interval widens with it
//! ([`Flags::not_steady`](crate::estimate::Flags::not_steady)). The gate needs the error law's
//! scale: it applies only where that is calibrated or known, never with the scale estimated.
//! It is one formula for the MCU's stream and the host's pipeline (both call the estimators).

use nalgebra::{SMatrix, SVector};

use crate::Real;

/// The gate's ratio at its smallest window, [`MIN_SAMPLES`]: `ALARM_CHI2 / 8` (see
/// [`ratio`]).
pub const STEADY_RATIO: f64 = 4.0;

/// The smallest window the gate judges: below it a trend and noise are not told apart at the
/// gate's false-alarm rate (`e^-16` at 8 samples).
pub const MIN_SAMPLES: usize = 8;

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

    /// The sums of `n` samples on the even grid `tau_i = 2 i / (n - 1) - 1`, before any value
    /// is added ([`add_value`](Self::add_value)): the time sums in closed form (with
    /// `u = (n - 1) tau` running over `-(n-1), -(n-3), .., n-1`, `sum u^2 = n (n^2-1) / 3` and
    /// `sum u^4 = n (n^2-1) (3 n^2 - 7) / 15`; the odd sums vanish), enough for the trend
    /// beyond a constant (`trend_variance(1)`; the sixth power is not kept, so `(2)` gives
    /// `None`). `None` below two samples.
    pub fn on_grid(n: usize) -> Option<Self> {
        if n < 2 {
            return None;
        }
        let nf = T::count(n);
        let h = T::count(n - 1);
        let n2m1 = nf * nf - T::one();
        let m2 = nf * n2m1 / (T::cst(3.0) * h * h);
        let m4 = nf * n2m1 * (T::cst(3.0) * nf * nf - T::cst(7.0)) / (T::cst(15.0) * h * h * h * h);
        let z = T::zero();
        Some(Self { m: [nf, z, m2, z, m4, z, T::NAN], v: [z; 4] })
    }

    /// Adds the value `y` of a sample at `tau`, its time already in the sums
    /// ([`on_grid`](Self::on_grid)).
    #[inline]
    pub fn add_value(&mut self, tau: T, y: T) {
        let yt = y * tau;
        let [v0, v1, v2, v3] = &mut self.v;
        *v0 += y;
        *v1 += yt;
        *v2 += yt * tau;
        *v3 += yt * tau * tau;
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

    /// The least-squares coefficients of `y` on `1, tau, .., tau^(p-1)` (`p <= 4`; the rest
    /// 0): the trend the closed form's variance is measured about, by
    /// [`trend_at`](Self::trend_at). `None` when the design is singular.
    pub fn coefficients(&self, p: usize) -> Option<[T; 4]> {
        let mut a = SMatrix::<T, 4, 4>::identity();
        let mut b = SVector::<T, 4>::zeros();
        for i in 0..p.min(4) {
            for j in 0..p.min(4) {
                *a.get_mut((i, j))? = *self.m.get(i + j)?;
            }
            *b.get_mut(i)? = *self.v.get(i)?;
        }
        let beta = a.cholesky()?.solve(&b);
        let c = [beta.x, beta.y, beta.z, beta.w];
        c.iter().all(|x| x.finite()).then_some(c)
    }

    /// The fitted trend at `tau` (coefficients from [`coefficients`](Self::coefficients)).
    #[inline]
    pub fn trend_at(c: &[T; 4], tau: T) -> T {
        let [c0, c1, c2, c3] = *c;
        c0 + tau * (c1 + tau * (c2 + tau * c3))
    }

    /// `v' beta` of the least-squares fit of `y` on `1, tau, .., tau^(p-1)` (`p <= 4` terms):
    /// the sum of squares the fit explains. `None` when the design is singular.
    fn explained(&self, p: usize) -> Option<T> {
        let c = self.coefficients(p)?;
        let e = c.iter().zip(&self.v).take(p).fold(T::zero(), |acc, (&ci, &vi)| acc + ci * vi);
        e.finite().then_some(e)
    }

    /// The trend's variance per sample: what the terms `tau^base .. tau^(base+1)` explain
    /// beyond the fit on `1 .. tau^(base-1)` (`base` 1 for a constant model, 2 for a line),
    /// over the number of samples. `None` when the times do not determine the terms (fewer
    /// than `base + 2` distinct times) or a sum is not finite.
    pub fn trend_variance(&self, base: usize) -> Option<T> {
        let n = self.m[0];
        if base == 0 || base > 2 || !(n >= T::count(MIN_SAMPLES.max(base + 2))) {
            return None;
        }
        let full = self.explained(base + 2)?;
        let model = self.explained(base)?;
        let t = (full - model) / n;
        t.finite().then_some(t.max(T::zero()))
    }
}

/// The gate's threshold on the chi-square statistic `N trend / law_variance` (about
/// chi-square with 2 degrees of freedom for a steady window): `2 ln(1e7)`, rounded, a false
/// alarm once in `e^16 = 9e6` windows.
pub const ALARM_CHI2: f64 = 32.0;

/// The gate's ratio for a window of `n` samples: `max(ALARM_CHI2 / n, 1)`. From
/// [`MIN_SAMPLES`] (8: [`STEADY_RATIO`]) to 32 samples it is the chi-square alarm, a false
/// alarm in `e^-16` of steady windows; beyond, a trend must also explain more than the law's
/// own variance of a sample, so that a long window's slight wobble (a servo's ripple, a
/// residual periodic error) is not taken for a ramp at a significance the law's calibration
/// cannot carry.
#[inline]
pub fn ratio<T: Real>(n: usize) -> T {
    // in `T`: an `f64` division is software on an `f32`-only FPU
    (T::cst(ALARM_CHI2) / T::count(n.max(1))).max(T::one())
}

/// Whether a window of `n` samples whose trend explains `trend` variance per sample is steady
/// under an error law of `law_variance` per sample ([`ratio`]). Steady when either is not
/// finite or the law's variance is not positive (nothing to judge by).
#[inline]
pub fn is_steady<T: Real>(trend: T, law_variance: T, n: usize) -> bool {
    !(law_variance > T::zero() && trend > ratio::<T>(n) * law_variance)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec::Vec;

    fn mean(x: &[f64]) -> f64 {
        x.iter().sum::<f64>() / x.len() as f64
    }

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
        let mean2 =
            (0..n).map(|i| (2.0 * i as f64 / (n - 1) as f64 - 1.0).powi(2)).sum::<f64>() / n as f64;
        let s = sums(n, |t| t * t - mean2);
        let var = (0..n)
            .map(|i| {
                let t = 2.0 * i as f64 / (n - 1) as f64 - 1.0;
                (t * t - mean2).powi(2)
            })
            .sum::<f64>()
            / n as f64;
        assert!((s.trend_variance(1).unwrap() - var).abs() < 1e-12 * var.max(1.0));
        // a cubic beyond a line, likewise: the quadratic and cubic terms explain all that the
        // least-squares line leaves, so the trend is the residual variance about that line
        let f = |t: f64| t * t * t + 0.5 * t * t;
        let taus: Vec<f64> = (0..n).map(|i| 2.0 * i as f64 / (n - 1) as f64 - 1.0).collect();
        let (tm, ym) = (mean(&taus), taus.iter().map(|&t| f(t)).sum::<f64>() / n as f64);
        let stt: f64 = taus.iter().map(|t| (t - tm) * (t - tm)).sum();
        let b = taus.iter().map(|&t| (t - tm) * (f(t) - ym)).sum::<f64>() / stt;
        let resid =
            taus.iter().map(|&t| (f(t) - ym - b * (t - tm)).powi(2)).sum::<f64>() / n as f64;
        let tr = sums(n, f).trend_variance(2).unwrap();
        assert!((tr - resid).abs() < 1e-12 * resid, "{tr} vs {resid}");
    }

    #[test]
    fn the_grids_closed_form_sums_are_the_summed_ones() {
        // every size from 2 to 300, and a trend beyond a constant through both
        for n in 2..300_usize {
            let direct = sums(n, |t| 0.3 * t + t * t);
            let mut grid = TrendSums::on_grid(n).unwrap();
            for i in 0..n {
                let tau = 2.0 * i as f64 / (n - 1) as f64 - 1.0;
                grid.add_value(tau, 0.3 * tau + tau * tau);
            }
            for k in 0..5 {
                let (a, b) = (direct.m[k], grid.m[k]);
                // 1e-12 relative: rounding of n terms
                assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "n={n} k={k}: {a} vs {b}");
            }
            if n >= MIN_SAMPLES {
                let (a, b) = (direct.trend_variance(1).unwrap(), grid.trend_variance(1).unwrap());
                assert!((a - b).abs() <= 1e-10 * a.abs().max(1e-12), "n={n}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn the_gate_fires_only_beyond_its_ratio() {
        // the chi-square alarm up to 32 samples, then the law's own variance
        assert_eq!(ratio::<f64>(MIN_SAMPLES), STEADY_RATIO);
        assert_eq!(ratio::<f32>(MIN_SAMPLES), STEADY_RATIO as f32);
        for n in [8, 10, 16, 31, 32, 33, 64, 128, 1000, 1 << 20] {
            let r = (ALARM_CHI2 / n as f64).max(1.0);
            assert_eq!(ratio::<f64>(n), r, "n={n}");
            assert!(is_steady(r, 1.0, n), "n={n}");
            assert!(!is_steady(r * 1.01, 1.0, n), "n={n}");
            assert!(is_steady(f64::NAN, 1.0, n));
            assert!(is_steady(1.0e9, 0.0, n));
            // in the law's units, whatever they are
            for unit in [1e-9, 1e-3, 1.0, 1e6] {
                let law = unit * unit;
                assert!(is_steady(r * law * 0.99, law, n) && !is_steady(r * law * 1.01, law, n));
            }
        }
        assert_eq!(ratio::<f64>(0), ALARM_CHI2);
        // too few samples for the gate
        assert!(sums(MIN_SAMPLES - 1, |t| t * t).trend_variance(1).is_none());
        assert!(sums(MIN_SAMPLES, |t| t * t).trend_variance(1).is_some());
    }
}
