//! Per-sample Fisher information for the location parameter, by fixed-node quadrature.
//!
//! `I = Int (d ln f / de)^2 f(e) de`. Both integrals use composite 8-node Gauss-Legendre
//! rules on fixed panels: no allocation, a fixed cost, and accuracy documented in
//! `docs/accuracy.md` (test `fisher_information_reference` in `tests/kernel_vectors.rs`).
//!
//! - Uniform + Gaussian, `J(h) = sigma^2 I` as a function of `h = d/sigma`: the integrand is
//!   even and, beyond the edges, falls like `phi(|z| - h)`; inside `|z| < h - 10` it is below
//!   `exp(-100)`. So `J = 2 Int_{max(0, h-10)}^{h+10}` on 20 panels (each at most one
//!   standard deviation wide). Limits: `J -> 1` as `h -> 0` and `J -> 0.903197 / h` as
//!   `h -> inf` (the two Gaussian edges alone carry the information).
//! - Gaussian mixture: the integral over `[min(mu_j - 12 sigma_j), max(mu_j + 12 sigma_j)]`
//!   on panels half the smallest `sigma_j` wide (at most 4096 panels; a mixture whose span is
//!   wider than 2048 of its narrowest sigmas is integrated more coarsely).

use crate::Real;
use crate::mixture::GaussMixture;
use crate::special::GL8;
use crate::uniform_gauss::UniformGauss;

/// Composite 8-node Gauss-Legendre over `[lo, hi]` in `panels` equal panels.
fn composite<T: Real>(lo: T, hi: T, panels: usize, mut f: impl FnMut(T) -> T) -> T {
    let width = (hi - lo) / T::count(panels);
    let half = T::cst(0.5) * width;
    let mut total = T::zero();
    for p in 0..panels {
        let mid = lo + (T::count(p) + T::cst(0.5)) * width;
        let mut s = T::zero();
        for &(t, w) in &GL8 {
            let dt = half * T::cst(t);
            s += T::cst(w) * (f(mid - dt) + f(mid + dt));
        }
        total += s * half;
    }
    total
}

/// `J(h) = sigma^2 I(h)`: the dimensionless location information per sample of the
/// uniform(+-d) + Gaussian(sigma) law at `h = d / sigma`. NaN unless `h` is positive and finite.
pub fn uniform_gauss_location<T: Real>(h: T) -> T {
    let Ok(ug) = UniformGauss::new(h) else {
        return T::NAN;
    };
    let tail = T::cst(10.0);
    let lo = if h > tail { h - tail } else { T::zero() };
    let hi = h + tail;
    let panels = 20;
    let integral = composite(lo, hi, panels, |z| {
        let d = ug.derivs(z, T::one());
        d.d_e * d.d_e * d.ln_f.exp()
    });
    integral + integral
}

/// Location information per sample of the unscaled mixture,
/// `Int ((ln g)'(x))^2 g(x) dx`.
pub fn mixture_location<T: Real, const R: usize>(m: &GaussMixture<T, R>) -> T {
    let twelve = T::cst(12.0);
    let mut lo = T::INF;
    let mut hi = -T::INF;
    let mut smin = T::INF;
    for (&mu, &s) in m.means().iter().zip(m.sigmas()) {
        lo = lo.min(mu - twelve * s);
        hi = hi.max(mu + twelve * s);
        smin = smin.min(s);
    }
    let span = (hi - lo) / (T::cst(0.5) * smin);
    let panels =
        if span.finite() && span < T::cst(4096.0) { span.to_f64() as usize + 1 } else { 4096 };
    composite(lo, hi, panels, |x| {
        let (lg, g1, _) = m.ln_g_derivs(x);
        g1 * g1 * lg.exp()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_mixture_information_is_inverse_variance() {
        let m = GaussMixture::<f64, 1>::gaussian(0.5).unwrap();
        assert!((mixture_location(&m) - 4.0).abs() < 1e-12);
    }

    #[test]
    fn uniform_gauss_values_from_method_md() {
        // METHOD.md section 6, to the digits given there.
        for &(h, j) in &[
            (0.01_f64, 0.99997_f64),
            (0.1, 0.99668),
            (1.0, 0.75082),
            (10.0, 0.090320),
            (100.0, 0.0090320),
        ] {
            let got = uniform_gauss_location(h);
            // equal when rounded to the 5 significant digits METHOD.md gives
            let scale = 10f64.powi(4 - j.log10().floor() as i32);
            assert_eq!((got * scale).round(), (j * scale).round(), "h={h} got={got} want={j}");
        }
    }
}
