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
//! - Gaussian mixture: over the union of the windows `mu_j +- 12 sigma_j`, on panels no wider
//!   than half the `sigma_j` of any window they lie in (at most `49 R` panels; see
//!   [`mixture_location`]), so a tight core inside wide outliers is resolved on both scales.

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

/// Per-sample information (counts^-2) of an integer count `round(x + n)` about `x`, averaged
/// over the phase of `x` on the count grid, for white noise `n ~ N(0, s^2)` of `s` counts:
/// `J(1 / (2 s)) / s^2` (the reading is the uniform(+-1/2) + Gaussian(s) law's). The encoder's
/// count-quantisation floor ([`Encoder::with_count_information`](crate::Encoder)). 0 for a
/// non-positive or non-finite `s` (no floor).
pub fn count_information<T: Real>(s: T) -> T {
    if !(s.finite() && s > T::zero()) {
        return T::zero();
    }
    let i = uniform_gauss_location(T::cst(0.5) / s) / (s * s);
    if i.finite() { i } else { T::zero() }
}

/// The variance of the slope of a line fitted to readings at `times` that each carry
/// `information` about their mean: `1 / (information sum (t - tbar)^2)` (the slope's bound
/// when the intercept is unknown). `+inf` for fewer than two distinct times.
pub fn line_slope_variance<T: Real>(information: T, times: &[T]) -> T {
    let n = T::count(times.len().max(1));
    let first = times.first().copied().unwrap_or(T::zero());
    let mean = times.iter().fold(T::zero(), |s, &t| s + (t - first)) / n;
    let ss = times.iter().fold(T::zero(), |s, &t| {
        let d = t - first - mean;
        s + d * d
    });
    (information * ss).recip()
}

/// Half-width of each component's integration window, in its standard deviations.
const MIX_WINDOW: f64 = 12.0;
/// Panel width inside a window, in the component's standard deviations.
const MIX_STEP: f64 = 0.5;

/// Location information per sample of the unscaled mixture,
/// `Int ((ln g)'(x))^2 g(x) dx`.
///
/// One 8-node Gauss-Legendre panel between each pair of consecutive points of the union of the
/// component grids `mu_j + k sigma_j / 2`, `k = -24..24`: a sweep that finds the next grid
/// point above the current one (no sorting, no storage, at most `49 R` panels), so every
/// component is resolved on its own scale however different the scales are, and the gaps
/// between windows (where the integrand is below `exp(-72)` of its peak) take one panel each.
pub fn mixture_location<T: Real, const R: usize>(m: &GaussMixture<T, R>) -> T {
    let (means, sigmas) = (m.means(), m.sigmas());
    let kmax = T::cst(MIX_WINDOW / MIX_STEP);
    let mut x = T::INF;
    for (&mu, &s) in means.iter().zip(sigmas) {
        x = x.min(mu - T::cst(MIX_WINDOW) * s);
    }
    let f = |x: T| {
        let (lg, g1, _) = m.ln_g_derivs(x);
        g1 * g1 * lg.exp()
    };
    let steps = (2 * (MIX_WINDOW / MIX_STEP) as usize + 1) * means.len();
    let mut total = T::zero();
    for _ in 0..steps {
        // the smallest grid point strictly above x
        let mut next = T::INF;
        for (&mu, &s) in means.iter().zip(sigmas) {
            let g = T::cst(MIX_STEP) * s;
            let mut k = (((x - mu) / g).floor() + T::one()).max(-kmax);
            let mut p = mu + k * g;
            if !(p > x) {
                k += T::one();
                p = mu + k * g;
            }
            if k <= kmax && p > x {
                next = next.min(p);
            }
        }
        if !next.finite() {
            break;
        }
        total += composite(x, next, 1, f);
        x = next;
    }
    total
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
