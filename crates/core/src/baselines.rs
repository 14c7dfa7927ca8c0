//! The methods ratefuse is compared with (METHOD.md section 5).
//!
//! 1. [`SpeedSwitch`]: one sensor per speed range (the paper's method 1). Range `i` covers
//!    `upper[i-1] <= |pilot| < upper[i]` and uses sensor `sensor[i]`.
//! 2. [`mean`]: the arithmetic mean of the sensors' rates (method 2), with the variance of a mean
//!    of independent errors, `sum (v_k + s_k) / n^2`.
//! 3. Classical per-sensor estimators for the inverse-variance fusion of classical estimates
//!    (fused with [`fusion::fuse`](crate::fusion::fuse)):
//!    [`sample_mean_rate`] (gyro: `(mean y - b) / M`, variance `s^2 / (N M^2)`),
//!    [`ls_slope`] (encoder: least-squares slope of angle on time, variance
//!    `s^2 / sum (t - tbar)^2` with `s^2` the residual variance on `N - 2` degrees of freedom),
//!    [`two_point_rate`] (encoder: `(theta_N - theta_1) / (t_N - t_1)`).
//! 4. The constant-velocity Kalman filter is in [`kalman`](crate::kalman).

use crate::Real;
use crate::error::{Error, Reason, finite, positive};
use crate::fusion::Candidate;

/// Switching by speed range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedSwitch<T, const K: usize> {
    upper: [T; K],
    sensor: [usize; K],
}

impl<T: Real, const K: usize> SpeedSwitch<T, K> {
    /// Ranges with ascending upper bounds of `|rate|` (the last may be `+inf`) and the sensor
    /// index each uses.
    ///
    /// # Errors
    /// `InvalidParameter { name: "upper" }` unless the bounds are positive and ascending
    /// (`K == 0` is `Empty`).
    pub fn new(upper: [T; K], sensor: [usize; K]) -> Result<Self, Error> {
        if K == 0 {
            return Err(Error::invalid("upper", Reason::Empty));
        }
        let mut prev = T::zero();
        for &u in &upper {
            if u.is_nan() || u <= prev {
                return Err(Error::invalid("upper", Reason::OutOfRange));
            }
            prev = u;
        }
        Ok(Self { upper, sensor })
    }

    /// The sensor index for a pilot rate (the last range's sensor beyond the last bound).
    pub fn select(&self, pilot: T) -> usize {
        let a = pilot.abs();
        let mut chosen = self.sensor.last().copied().unwrap_or(0);
        for (&u, &s) in self.upper.iter().zip(&self.sensor) {
            if a < u {
                chosen = s;
                break;
            }
        }
        chosen
    }

    /// The selected candidate, if that sensor offers one.
    pub fn choose<const N: usize>(
        &self,
        pilot: T,
        cands: &[Option<Candidate<T>>; N],
    ) -> Option<Candidate<T>> {
        cands.get(self.select(pilot)).copied().flatten()
    }
}

/// The arithmetic mean of the offered rates and its variance (independent errors, with each
/// systematic budget at the sensor's own rate). `None` when no sensor offers a rate.
pub fn mean<T: Real, const N: usize>(cands: &[Option<Candidate<T>>; N]) -> Option<(T, T)> {
    let mut n = T::zero();
    let mut s = T::zero();
    let mut v = T::zero();
    for c in cands.iter().flatten() {
        n += T::one();
        s += c.rate;
        v += c.variance + c.systematic.variance_at(c.rate);
    }
    (n > T::zero()).then(|| (s / n, v / (n * n)))
}

/// Gyro classical estimate: the sample mean of the outputs, corrected for bias `b` and scale
/// factor `m`: `((mean y) - b) / m` and the variance `s^2 / (N m^2)`.
///
/// # Errors
/// `TooFewSamples` below 2 samples, `NonFiniteSample`, `InvalidParameter` for `m` not finite and
/// non-zero or `b` not finite.
pub fn sample_mean_rate<T: Real>(y: &[T], m: T, b: T) -> Result<(T, T), Error> {
    if y.len() < 2 {
        return Err(Error::TooFewSamples { needed: 2, got: y.len() });
    }
    finite("scale", m)?;
    if m == T::zero() {
        return Err(Error::invalid("scale", Reason::Zero));
    }
    finite("bias", b)?;
    let n = T::count(y.len());
    // two passes around a shift (the first sample) for accuracy
    let shift = y.first().copied().unwrap_or_else(T::zero);
    let mut s = T::zero();
    for (i, &v) in y.iter().enumerate() {
        if !v.finite() {
            return Err(Error::NonFiniteSample { index: i });
        }
        s += v - shift;
    }
    let mean = shift + s / n;
    let mut ss = T::zero();
    for &v in y {
        let d = v - mean;
        ss += d * d;
    }
    let var = ss / (n - T::one()) / (n * m * m);
    Ok(((mean - b) / m, var))
}

/// Least-squares line `theta = theta0 + omega (t - tbar)`: `(omega, var omega, theta at tbar,
/// tbar)`. Times and angles should be window-relative.
///
/// # Errors
/// `TooFewSamples` below 3 points, `LengthMismatch`, `NonFiniteSample`, `Degenerate` when all
/// times are equal.
pub fn ls_slope<T: Real>(t: &[T], theta: &[T]) -> Result<(T, T, T, T), Error> {
    if t.len() != theta.len() {
        return Err(Error::LengthMismatch { expected: t.len(), got: theta.len() });
    }
    if t.len() < 3 {
        return Err(Error::TooFewSamples { needed: 3, got: t.len() });
    }
    let n = T::count(t.len());
    let mut st = T::zero();
    let mut sy = T::zero();
    for (i, (&ti, &yi)) in t.iter().zip(theta).enumerate() {
        if !ti.finite() || !yi.finite() {
            return Err(Error::NonFiniteSample { index: i });
        }
        st += ti;
        sy += yi;
    }
    let tbar = st / n;
    let ybar = sy / n;
    let mut stt = T::zero();
    let mut sty = T::zero();
    for (&ti, &yi) in t.iter().zip(theta) {
        let dt = ti - tbar;
        stt += dt * dt;
        sty += dt * (yi - ybar);
    }
    if !(stt > T::zero()) {
        return Err(Error::Degenerate { what: "all timestamps equal" });
    }
    let omega = sty / stt;
    let mut rss = T::zero();
    for (&ti, &yi) in t.iter().zip(theta) {
        let r = yi - ybar - omega * (ti - tbar);
        rss += r * r;
    }
    let s2 = rss / (n - T::cst(2.0));
    Ok((omega, s2 / stt, ybar, tbar))
}

/// Two-point difference `(theta_1 - theta_0) / (t_1 - t_0)` and its variance for independent
/// angle errors of variance `angle_var` each: `2 angle_var / (t_1 - t_0)^2`.
///
/// # Errors
/// `InvalidParameter` for non-finite inputs or a non-positive `angle_var`;
/// `NonIncreasingTime { index: 1 }` unless `t1 > t0`.
pub fn two_point_rate<T: Real>(
    t0: T,
    theta0: T,
    t1: T,
    theta1: T,
    angle_var: T,
) -> Result<(T, T), Error> {
    for (name, v) in [("t0", t0), ("theta0", theta0), ("t1", t1), ("theta1", theta1)] {
        finite(name, v)?;
    }
    positive("angle_var", angle_var)?;
    let dt = t1 - t0;
    if !(dt > T::zero()) {
        return Err(Error::NonIncreasingTime { index: 1 });
    }
    Ok(((theta1 - theta0) / dt, T::cst(2.0) * angle_var / (dt * dt)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fusion::Systematic;

    #[test]
    fn switch_selects_by_range() {
        let sw = SpeedSwitch::new([1.0_f64, 10.0, f64::INFINITY], [0, 1, 2]).unwrap();
        assert_eq!(sw.select(0.5), 0);
        assert_eq!(sw.select(-5.0), 1);
        assert_eq!(sw.select(1e9), 2);
        assert!(SpeedSwitch::new([10.0_f64, 1.0], [0, 1]).is_err());
        let c = Some(Candidate::new(2.0, 1.0, Systematic::none()).unwrap());
        assert_eq!(sw.choose(5.0, &[None, c]).map(|c| c.rate), Some(2.0));
        assert_eq!(sw.choose(0.5, &[None, c]), None);
    }

    #[test]
    fn ls_slope_recovers_a_line_exactly() {
        let t = [0.0, 0.1, 0.25, 0.3, 0.5];
        let y: [f64; 5] = t.map(|t| 3.0 + 2.0 * t);
        let (w, v, _, _) = ls_slope(&t, &y).unwrap();
        assert!((w - 2.0).abs() < 1e-14 && v < 1e-25);
        assert!(ls_slope(&[0.0, 0.0, 0.0], &[1.0, 2.0, 3.0]).is_err());
        assert!(ls_slope(&[0.0, 1.0], &[1.0, 2.0]).is_err());
    }

    #[test]
    fn sample_mean_and_two_point() {
        let (r, v) = sample_mean_rate(&[1.0_f64, 3.0], 2.0, 1.0).unwrap();
        assert_eq!(r, 0.5);
        assert_eq!(v, 2.0 / (2.0 * 4.0));
        let (r, v) = two_point_rate(0.0_f64, 1.0, 2.0, 5.0, 0.5).unwrap();
        assert_eq!((r, v), (2.0, 0.25));
        assert!(two_point_rate(1.0_f64, 0.0, 1.0, 0.0, 1.0).is_err());
        assert!(sample_mean_rate(&[1.0_f64, f64::NAN], 1.0, 0.0).is_err());
    }

    #[test]
    fn mean_of_candidates() {
        let c = |r, v| Some(Candidate::new(r, v, Systematic::none()).unwrap());
        assert_eq!(mean(&[c(1.0_f64, 1.0), None, c(3.0, 3.0)]), Some((2.0, 1.0)));
        assert_eq!(mean::<f64, 1>(&[None]), None);
    }
}
