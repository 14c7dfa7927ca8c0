//! Scale factors from rotations at known rates (paper section 3, METHOD.md section 4).
//!
//! At each calibration rate `omega_i` a sensor gives a mean reading `y_i` (its ML location over
//! the segment) with variance `v_i`. Its transfer function `g(omega_i)` is known (`omega` for a
//! gyro, `omega^2 R` for a centripetal accelerometer), so `y_i = b + M g_i + e_i` is a weighted
//! linear regression with weights `w_i = 1 / v_i`:
//!
//! ```text
//! [S0  S1] [b]   [Sy ]      S0 = sum w, S1 = sum w g, S2 = sum w g^2,
//! [S1  S2] [M] = [Sgy]      Sy = sum w y, Sgy = sum w g y
//! ```
//!
//! solved in centred form (`g - gbar`, no cancellation), with covariance
//! `[[S0, S1], [S1, S2]]^-1` (the variances are taken as known; `chi2` on `n - 2` degrees of
//! freedom tells whether they were right). With the bias fixed from the rest measurement,
//! [`fit_scale_through_origin`] fits `M` alone: `M = sum w g (y - b) / sum w g^2`,
//! `var M = 1 / sum w g^2`.
//!
//! IEEE Std 952 read-outs: the scale-factor nonlinearity is the largest residual from the fitted
//! line relative to the full-scale output, in ppm; the asymmetry is the difference of the scale
//! factors fitted to the positive (CW) and negative (CCW) rates relative to their mean, in ppm.

use crate::Real;
use crate::error::{Error, Reason, finite, positive};

/// A weighted least-squares scale-factor fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScaleFit<T> {
    /// Scale factor `M`.
    pub scale: T,
    /// Its standard error.
    pub scale_se: T,
    /// Bias `b` (the fixed value for a fit through the origin).
    pub bias: T,
    /// Its standard error (0 when fixed).
    pub bias_se: T,
    /// Covariance of `(b, M)`.
    pub cov_bias_scale: T,
    /// `sum w_i r_i^2` of the residuals.
    pub chi2: T,
    /// Degrees of freedom of `chi2`.
    pub dof: usize,
    /// Largest `|r_i|` over the full-scale output `|M| max|g_i|`, in ppm.
    pub nonlinearity_ppm: T,
}

fn check<T: Real>(g: &[T], y: &[T], var: &[T], needed: usize) -> Result<(), Error> {
    if y.len() != g.len() {
        return Err(Error::LengthMismatch { expected: g.len(), got: y.len() });
    }
    if var.len() != g.len() {
        return Err(Error::LengthMismatch { expected: g.len(), got: var.len() });
    }
    if g.len() < needed {
        return Err(Error::TooFewSamples { needed, got: g.len() });
    }
    for (i, ((&gi, &yi), &vi)) in g.iter().zip(y).zip(var).enumerate() {
        if !gi.finite() || !yi.finite() {
            return Err(Error::NonFiniteSample { index: i });
        }
        positive("variance", vi)?;
    }
    Ok(())
}

fn nonlinearity<T: Real>(g: &[T], y: &[T], b: T, m: T) -> T {
    let mut rmax = T::zero();
    let mut gmax = T::zero();
    for (&gi, &yi) in g.iter().zip(y) {
        rmax = rmax.max((yi - b - m * gi).abs());
        gmax = gmax.max(gi.abs());
    }
    let fs = (m * gmax).abs();
    if fs > T::zero() { rmax / fs * T::cst(1e6) } else { T::zero() }
}

/// Fits bias and scale factor jointly (at least 3 points, two distinct `g`).
///
/// # Errors
/// `LengthMismatch`, `TooFewSamples`, `NonFiniteSample`, `InvalidParameter { name: "variance" }`,
/// `Degenerate` when all `g_i` are equal.
pub fn fit_scale_and_bias<T: Real>(g: &[T], y: &[T], var: &[T]) -> Result<ScaleFit<T>, Error> {
    check(g, y, var, 3)?;
    let mut s0 = T::zero();
    let mut sg = T::zero();
    let mut sy = T::zero();
    for ((&gi, &yi), &vi) in g.iter().zip(y).zip(var) {
        let w = vi.recip();
        s0 += w;
        sg += w * gi;
        sy += w * yi;
    }
    let gbar = sg / s0;
    let ybar = sy / s0;
    let mut sgg = T::zero();
    let mut sgy = T::zero();
    for ((&gi, &yi), &vi) in g.iter().zip(y).zip(var) {
        let w = vi.recip();
        let dg = gi - gbar;
        sgg += w * dg * dg;
        sgy += w * dg * (yi - ybar);
    }
    if !(sgg > T::zero()) {
        return Err(Error::Degenerate { what: "all calibration rates give the same g" });
    }
    let m = sgy / sgg;
    let b = ybar - m * gbar;
    let var_m = sgg.recip();
    // b = ybar - M gbar with ybar and M uncorrelated in the centred form
    let var_b = s0.recip() + gbar * gbar * var_m;
    let cov = -gbar * var_m;
    let mut chi2 = T::zero();
    for ((&gi, &yi), &vi) in g.iter().zip(y).zip(var) {
        let r = yi - b - m * gi;
        chi2 += r * r / vi;
    }
    Ok(ScaleFit {
        scale: m,
        scale_se: var_m.sqrt(),
        bias: b,
        bias_se: var_b.sqrt(),
        cov_bias_scale: cov,
        chi2,
        dof: g.len() - 2,
        nonlinearity_ppm: nonlinearity(g, y, b, m),
    })
}

/// Fits the scale factor with the bias fixed (from the rest measurement).
///
/// # Errors
/// As [`fit_scale_and_bias`], with at least 1 point and `InvalidParameter { name: "bias" }`
/// for a non-finite bias; `Degenerate` when every `g_i` is 0.
pub fn fit_scale_through_origin<T: Real>(
    g: &[T],
    y: &[T],
    var: &[T],
    bias: T,
) -> Result<ScaleFit<T>, Error> {
    check(g, y, var, 1)?;
    finite("bias", bias)?;
    let mut sgg = T::zero();
    let mut sgy = T::zero();
    for ((&gi, &yi), &vi) in g.iter().zip(y).zip(var) {
        let w = vi.recip();
        sgg += w * gi * gi;
        sgy += w * gi * (yi - bias);
    }
    if !(sgg > T::zero()) {
        return Err(Error::Degenerate { what: "every calibration rate gives g = 0" });
    }
    let m = sgy / sgg;
    let mut chi2 = T::zero();
    for ((&gi, &yi), &vi) in g.iter().zip(y).zip(var) {
        let r = yi - bias - m * gi;
        chi2 += r * r / vi;
    }
    Ok(ScaleFit {
        scale: m,
        scale_se: sgg.recip().sqrt(),
        bias,
        bias_se: T::zero(),
        cov_bias_scale: T::zero(),
        chi2,
        dof: g.len() - 1,
        nonlinearity_ppm: nonlinearity(g, y, bias, m),
    })
}

/// Scale-factor asymmetry (IEEE Std 952): `(M_cw - M_ccw) / ((M_cw + M_ccw)/2)` in ppm, with its
/// standard error, from fits to the positive-rate and negative-rate points separately.
///
/// # Errors
/// `InvalidParameter { name: "scale" }` when the mean scale factor is 0 or a fit is not finite.
pub fn asymmetry_ppm<T: Real>(cw: &ScaleFit<T>, ccw: &ScaleFit<T>) -> Result<(T, T), Error> {
    let mean = T::cst(0.5) * (cw.scale + ccw.scale);
    finite("scale", mean)?;
    if mean == T::zero() {
        return Err(Error::invalid("scale", Reason::Zero));
    }
    let a = (cw.scale - ccw.scale) / mean * T::cst(1e6);
    let se =
        (cw.scale_se * cw.scale_se + ccw.scale_se * ccw.scale_se).sqrt() / mean.abs() * T::cst(1e6);
    Ok((a, se))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_line_is_recovered() {
        let g = [-2.0_f64, -1.0, 0.0, 1.0, 2.0];
        let y = g.map(|g| 0.5 + 1.25 * g);
        let v = [1e-4; 5];
        let f = fit_scale_and_bias(&g, &y, &v).unwrap();
        assert!((f.scale - 1.25).abs() < 1e-14 && (f.bias - 0.5).abs() < 1e-14);
        assert!(f.chi2 < 1e-20 && f.nonlinearity_ppm < 1e-6);
        // var M = 1/sum w (g - gbar)^2 = 1e-4 / 10
        assert!((f.scale_se - (1e-5_f64).sqrt()).abs() < 1e-15);
        let o = fit_scale_through_origin(&g, &y, &v, 0.5).unwrap();
        assert!((o.scale - 1.25).abs() < 1e-14);
    }

    #[test]
    fn asymmetry_and_errors() {
        let cw = ScaleFit {
            scale: 1.0001_f64,
            scale_se: 1e-6,
            bias: 0.0,
            bias_se: 0.0,
            cov_bias_scale: 0.0,
            chi2: 0.0,
            dof: 1,
            nonlinearity_ppm: 0.0,
        };
        let ccw = ScaleFit { scale: 0.9999, ..cw };
        let (a, _) = asymmetry_ppm(&cw, &ccw).unwrap();
        assert!((a - 200.0).abs() < 1e-6);
        assert!(fit_scale_and_bias(&[1.0_f64, 1.0, 1.0], &[1.0, 2.0, 3.0], &[1.0; 3]).is_err());
        assert!(fit_scale_and_bias(&[1.0_f64, 2.0], &[1.0, 2.0, 3.0], &[1.0; 2]).is_err());
        assert!(fit_scale_through_origin(&[1.0_f64], &[1.0], &[0.0], 0.0).is_err());
    }
}
