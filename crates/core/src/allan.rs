//! The overlapping Allan deviation of static gyro data (IEEE Std 952 / 1554), with its
//! white-noise and bias-instability read-outs.
//!
//! For rate samples `y_i` at interval `tau0` and averaging factor `m` (`tau = m tau0`), with
//! `ybar_j` the mean of `y_j .. y_{j+m-1}`:
//!
//! ```text
//! sigma^2(tau) = 1 / (2 (N - 2m + 1)) sum_{j=0}^{N-2m} (ybar_{j+m} - ybar_j)^2
//! ```
//!
//! which equals the phase form `sum (x_{i+2m} - 2 x_{i+m} + x_i)^2 / (2 tau^2 (N + 1 - 2m))`
//! with `x` the integrated rate (allantools' `oadev` on frequency data). The window sums slide
//! by one sample per term (no allocation); the data are centred on their first sample, which
//! changes nothing in exact arithmetic and keeps the sums small.
//!
//! Read-outs: the angle random walk `N = sigma(tau) sqrt(tau)`, from the least-squares fit of
//! slope -1/2 in log-log to the points whose local slope lies in `[-0.75, -0.25]` (white rate
//! noise; a per-sample noise `sigma_y = N / sqrt(tau0)`); the bias instability
//! `B = min sigma(tau) / 0.664` (the flicker floor, `sqrt(2 ln 2 / pi) = 0.664`).

use crate::Real;
use crate::error::{Error, positive};

/// Overlapping Allan deviation at `tau = m tau0` and the number of terms averaged.
///
/// # Errors
/// `InvalidParameter` for `tau0` not positive or `m == 0` (`"m"`); `TooFewSamples` when
/// `N < 2m`; `NonFiniteSample`.
pub fn oadev<T: Real>(y: &[T], tau0: T, m: usize) -> Result<(T, usize), Error> {
    positive("tau0", tau0)?;
    if m == 0 {
        return Err(Error::invalid("m", crate::Reason::NotPositive));
    }
    let n = y.len();
    if n < 2 * m {
        return Err(Error::TooFewSamples { needed: 2 * m, got: n });
    }
    if let Some(i) = y.iter().position(|v| !v.finite()) {
        return Err(Error::NonFiniteSample { index: i });
    }
    let shift = y.first().copied().unwrap_or_else(T::zero);
    let at = |i: usize| y.get(i).map_or(T::zero(), |&v| v - shift);
    let mut a = T::zero(); // sum of y[j .. j+m]
    let mut b = T::zero(); // sum of y[j+m .. j+2m]
    for i in 0..m {
        a += at(i);
        b += at(i + m);
    }
    let terms = n - 2 * m + 1;
    let mut ss = T::zero();
    for j in 0..terms {
        let d = b - a;
        ss += d * d;
        if j + 1 < terms {
            a += at(j + m) - at(j);
            b += at(j + 2 * m) - at(j + m);
        }
    }
    let mf = T::count(m);
    let var = ss / (mf * mf) / (T::cst(2.0) * T::count(terms));
    Ok((var.sqrt(), terms))
}

/// Allan-deviation read-outs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AllanReadout<T> {
    /// Angle random walk `N` (rate units times sqrt(s)); NaN when no white-noise region.
    pub arw: T,
    /// Bias instability `B` (rate units).
    pub bias_instability: T,
    /// The `tau` of the Allan-deviation minimum.
    pub tau_min: T,
}

/// Read-outs from an Allan-deviation curve given as parallel slices of `tau` (ascending) and
/// `sigma(tau)`.
///
/// # Errors
/// `LengthMismatch`; `TooFewSamples` below 2 points; `NonFiniteSample` or
/// `InvalidParameter { name: "tau" }` for non-positive values.
pub fn allan_readout<T: Real>(tau: &[T], adev: &[T]) -> Result<AllanReadout<T>, Error> {
    if tau.len() != adev.len() {
        return Err(Error::LengthMismatch { expected: tau.len(), got: adev.len() });
    }
    if tau.len() < 2 {
        return Err(Error::TooFewSamples { needed: 2, got: tau.len() });
    }
    for (i, (&t, &s)) in tau.iter().zip(adev).enumerate() {
        if !t.finite() || !s.finite() {
            return Err(Error::NonFiniteSample { index: i });
        }
        positive("tau", t)?;
        positive("adev", s)?;
    }
    let mut min = T::INF;
    let mut tau_min = T::NAN;
    for (&t, &s) in tau.iter().zip(adev) {
        if s < min {
            min = s;
            tau_min = t;
        }
    }
    // ln N = mean of ln sigma + ln(tau)/2 over the points in a slope -1/2 region
    let mut acc = T::zero();
    let mut cnt = T::zero();
    let k = tau.len();
    for i in 0..k {
        let lo = i.saturating_sub(1);
        let hi = (i + 1).min(k - 1);
        let (Some(&t0), Some(&t1), Some(&s0), Some(&s1)) =
            (tau.get(lo), tau.get(hi), adev.get(lo), adev.get(hi))
        else {
            continue;
        };
        let slope = (s1 / s0).ln() / (t1 / t0).ln();
        if slope >= T::cst(-0.75)
            && slope <= T::cst(-0.25)
            && let (Some(&t), Some(&s)) = (tau.get(i), adev.get(i))
        {
            acc += s.ln() + T::cst(0.5) * t.ln();
            cnt += T::one();
        }
    }
    let arw = if cnt > T::zero() { (acc / cnt).exp() } else { T::NAN };
    Ok(AllanReadout { arw, bias_instability: min / T::cst(0.664), tau_min })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_phase_form() {
        let y: [f64; 9] = [0.3, -1.2, 0.8, 2.0, -0.4, 0.1, 0.9, -0.7, 1.5];
        let tau0 = 0.5;
        let mut x = [0.0; 10];
        for i in 0..9 {
            x[i + 1] = x[i] + y[i] * tau0;
        }
        for m in 1..=4 {
            let tau = m as f64 * tau0;
            let terms = 10 - 2 * m;
            let mut ss = 0.0;
            for i in 0..terms {
                let d = x[i + 2 * m] - 2.0 * x[i + m] + x[i];
                ss += d * d;
            }
            let want = (ss / (2.0 * tau * tau * terms as f64)).sqrt();
            let (got, n) = oadev(&y, tau0, m).unwrap();
            assert_eq!(n, terms);
            assert!((got - want).abs() < 1e-14 * want, "m={m}");
        }
        assert!(oadev(&y, tau0, 5).is_err());
        assert!(oadev(&y, 0.0, 1).is_err());
    }

    #[test]
    fn readout_of_pure_white_noise_curve() {
        let tau = [0.01_f64, 0.1, 1.0, 10.0];
        let adev = tau.map(|t| 0.002 / t.sqrt());
        let r = allan_readout(&tau, &adev).unwrap();
        assert!((r.arw - 0.002).abs() < 1e-12);
        assert_eq!(r.tau_min, 10.0);
    }
}
