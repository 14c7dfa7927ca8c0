//! Inverse-variance fusion of per-sensor rate estimates (paper eq. 10, METHOD.md section 5).
//!
//! Each sensor `k` offers a rate `omega_k` with the variance of its random error `v_k` (from the
//! observed or calibrated Fisher information) and a systematic error budget from calibration.
//! The budget's variance at a rate `omega` is
//!
//! ```text
//! s_k(omega) = bias_k^2 + (scale_k omega)^2 + (inv_rate_k / omega)^2
//! ```
//!
//! (`bias_k`: residual bias in rate units; `scale_k`: relative scale-factor uncertainty;
//! `inv_rate_k`: a term that grows at low rates, as a centripetal accelerometer's residual
//! bias `b` does: `inv_rate = b / (2 R)`). The weights are
//! `p_k = 1 / (v_k + s_k(omega_pilot))`, the fused rate `sum p_k omega_k / sum p_k` and its
//! variance `1 / sum p_k`. The pilot is the fusion itself: first with each budget at the
//! sensor's own rate, then twice more at the fused rate (a fixed number of passes).
//!
//! `chi2 = sum p_k (omega_k - omega)^2` is the consistency statistic of the used sensors
//! (chi-square with `used - 1` degrees of freedom when the variances are right).

use crate::Real;
use crate::error::{Error, Reason, finite};

/// A sensor's systematic error budget, in rate units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Systematic<T> {
    /// Standard deviation of the residual bias, rad/s.
    pub bias: T,
    /// Relative standard deviation of the scale factor (dimensionless).
    pub scale: T,
    /// Coefficient of a `1/omega` term, rad^2/s^2 (a centripetal sensor's residual bias
    /// `b` at radius `R` gives `b / (2R)`).
    pub inv_rate: T,
}

impl<T: Real> Systematic<T> {
    /// No systematic error: fusion weighted by random noise alone.
    pub fn none() -> Self {
        Self { bias: T::zero(), scale: T::zero(), inv_rate: T::zero() }
    }

    /// A budget of a residual bias (rad/s) and a relative scale-factor uncertainty.
    ///
    /// # Errors
    /// `InvalidParameter` for negative or non-finite values.
    pub fn new(bias: T, scale: T) -> Result<Self, Error> {
        Self::with_inv_rate(bias, scale, T::zero())
    }

    /// A budget with all three terms.
    ///
    /// # Errors
    /// `InvalidParameter` for negative or non-finite values.
    pub fn with_inv_rate(bias: T, scale: T, inv_rate: T) -> Result<Self, Error> {
        for (name, v) in [("bias", bias), ("scale", scale), ("inv_rate", inv_rate)] {
            finite(name, v)?;
            if v < T::zero() {
                return Err(Error::invalid(name, Reason::Negative));
            }
        }
        Ok(Self { bias, scale, inv_rate })
    }

    /// The systematic variance at `rate` (`+inf` at rest when `inv_rate > 0`).
    pub fn variance_at(&self, rate: T) -> T {
        let s = self.scale * rate;
        let mut v = self.bias * self.bias + s * s;
        if self.inv_rate > T::zero() {
            let r = self.inv_rate / rate.abs();
            v += r * r;
        }
        v
    }
}

/// One sensor's offer to the fusion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate<T> {
    /// Its rate estimate, rad/s.
    pub rate: T,
    /// The variance of its random error, (rad/s)^2.
    pub variance: T,
    /// Its systematic error budget.
    pub systematic: Systematic<T>,
}

impl<T: Real> Candidate<T> {
    /// A candidate, validated.
    ///
    /// # Errors
    /// `InvalidParameter` for a non-finite rate or a variance that is not positive and finite.
    pub fn new(rate: T, variance: T, systematic: Systematic<T>) -> Result<Self, Error> {
        finite("rate", rate)?;
        crate::error::positive("variance", variance)?;
        Ok(Self { rate, variance, systematic })
    }
}

/// The fused rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fused<T, const K: usize> {
    /// Fused rate, rad/s.
    pub rate: T,
    /// Its variance `1 / sum p_k`, (rad/s)^2.
    pub variance: T,
    /// Normalised weights `p_k / sum p`, in the order of the candidates (0 for absent ones).
    pub weights: [T; K],
    /// Number of candidates used.
    pub used: usize,
    /// Consistency statistic `sum p_k (omega_k - omega)^2`.
    pub chi2: T,
}

impl<T: Real, const K: usize> Fused<T, K> {
    /// Standard error of the fused rate.
    pub fn std_err(&self) -> T {
        self.variance.sqrt()
    }
}

/// Number of re-weighting passes at the fused rate after the first pass.
const PASSES: usize = 2;

fn weighted<T: Real, const K: usize>(
    cands: &[Option<Candidate<T>>; K],
    pilot: Option<T>,
) -> Option<(T, T, [T; K])> {
    let mut p = [T::zero(); K];
    let mut sp = T::zero();
    let mut spw = T::zero();
    for (pk, c) in p.iter_mut().zip(cands) {
        if let Some(c) = c {
            let at = pilot.unwrap_or(c.rate);
            let v = c.variance + c.systematic.variance_at(at);
            if v.finite() && v > T::zero() {
                *pk = v.recip();
                sp += *pk;
                spw += *pk * c.rate;
            }
        }
    }
    (sp > T::zero() && sp.finite()).then(|| (spw / sp, sp, p))
}

/// Fuses up to `K` candidates (`None` for a sensor that offers nothing this window).
///
/// # Errors
/// `Degenerate { what: "no usable sensor" }` when no candidate has a finite total variance.
pub fn fuse<T: Real, const K: usize>(
    cands: &[Option<Candidate<T>>; K],
) -> Result<Fused<T, K>, Error> {
    let mut cur = weighted(cands, None);
    for _ in 0..PASSES {
        if let Some((rate, ..)) = cur {
            cur = weighted(cands, Some(rate)).or(cur);
        }
    }
    let Some((rate, sp, p)) = cur else {
        return Err(Error::Degenerate { what: "no usable sensor" });
    };
    let mut weights = [T::zero(); K];
    let mut chi2 = T::zero();
    let mut used = 0;
    for ((w, &pk), c) in weights.iter_mut().zip(&p).zip(cands) {
        if let Some(c) = c
            && pk > T::zero()
        {
            *w = pk / sp;
            let r = c.rate - rate;
            chi2 += pk * r * r;
            used += 1;
        }
    }
    Ok(Fused { rate, variance: sp.recip(), weights, used, chi2 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_equal_sensors_halve_the_variance() {
        let c = |r| Some(Candidate::new(r, 4.0_f64, Systematic::none()).unwrap());
        let f = fuse(&[c(1.0), c(3.0)]).unwrap();
        assert_eq!(f.rate, 2.0);
        assert_eq!(f.variance, 2.0);
        assert_eq!(f.weights, [0.5, 0.5]);
        assert_eq!(f.chi2, 0.5);
    }

    #[test]
    fn systematic_scale_error_moves_weight_at_high_rate() {
        let gyro = Candidate::new(100.0_f64, 1e-6, Systematic::new(0.0, 1e-4).unwrap()).unwrap();
        let enc = Candidate::new(100.001, 1e-4, Systematic::none()).unwrap();
        let f = fuse(&[Some(gyro), Some(enc)]).unwrap();
        // gyro's total variance 1e-6 + (1e-4 * 100)^2 = 1.0001e-4 ~ encoder's: about equal
        assert!((f.weights[0] - 0.5).abs() < 0.01, "{:?}", f.weights);
        let f0 =
            fuse(&[Some(Candidate { systematic: Systematic::none(), ..gyro }), Some(enc)]).unwrap();
        assert!(f0.weights[0] > 0.98);
    }

    #[test]
    fn nothing_usable_is_an_error() {
        let none: [Option<Candidate<f64>>; 3] = [None, None, None];
        assert!(fuse(&none).is_err());
        assert!(Candidate::new(f64::NAN, 1.0, Systematic::none()).is_err());
        assert!(Candidate::new(1.0, 0.0, Systematic::none()).is_err());
        assert!(Systematic::new(-1.0_f64, 0.0).is_err());
    }
}
