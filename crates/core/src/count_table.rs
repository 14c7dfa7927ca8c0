//! The encoder's count law tabulated once, for the fits that hold its scale.
//!
//! Under the count law ([`Encoder::with_counting`](crate::Encoder::with_counting)) with the
//! noise scale held (calibrated or known: every window of whole counts), the log-probability
//! of a count is a function of one variable, the count minus the line in the frame's units
//! (`e`, the calibrated scale's counts):
//!
//! ```text
//! f(e) = ln sum_j w_j [Phi((e + h - mu_j) / s_j) - Phi((e - h - mu_j) / s_j)] / (2 h)
//! ```
//!
//! with `h` half a count in those units ([`GaussMixture::count_derivs`] at `lambda = 1`). Its
//! exact evaluation costs two `erfc`s and an `exp` per component and sample, with the scale's
//! derivatives that a held scale does not need: about 2 400 instructions a sample on the
//! Cortex-M4F (crates/firmware/README.md). [`CountTable`] holds `f`, `f'` and `f''` at
//! [`NODES`] equally spaced points over the law's support and interpolates between two of them
//! by a polynomial they determine: value, slope and curvature of one
//! polynomial (so Newton's steps and the line search see one consistent function): the slope is
//! the cubic Hermite interpolant of the nodes' slopes and curvatures (error `O(h^4)`), the
//! curvature its derivative (`O(h^3)`) and the value its integral from the first node (one
//! function, twice continuously differentiable). (A quintic in
//! the value loses too much to cancellation in `f32`: its curvature is a difference of terms
//! 80 times larger.) Outside
//! the support (an outlier more than [`SPAN_SDS`] standard deviations beyond the cell from
//! every component) the exact law is evaluated. The nodes resolve the law when the narrowest
//! component's standard deviation is above about a fifth of their spacing: a continuous
//! noise above about 1/25 of a count for a one-component law (the default stand's is 0.16).
//!
//! The table is built and **validated against the exact law when the encoder is configured**
//! ([`CountTable::build`]): at three points inside every interval, slope and curvature must
//! agree within [`TOLERANCE`] and [`CURVATURE_TOLERANCE`] of the law's peak curvature scale, or no table is
//! kept and every sample takes the exact law. The host's fits and the MCU's stream use the same
//! table, so the stream runs what the study validated.

use crate::Real;
use crate::mixture::GaussMixture;
use crate::uniform_gauss::UniformGauss;

/// Nodes of the table (128 intervals). In `f32`, 1.5 kB.
pub const NODES: usize = 129;

/// Half-width of the tabulated support beyond the cell, in component standard deviations:
/// `[min_j (mu_j - SPAN_SDS s_j) - h, max_j (mu_j + SPAN_SDS s_j) + h]`. At 8 standard
/// deviations from every component a count has `-ln P` above 18 nats (a Gaussian tail
/// probability of 2e-9): a sample there is an outlier, and the exact law is cheap to pay
/// for it.
pub const SPAN_SDS: f64 = 6.0;

/// Largest slope error accepted, relative to the law's curvature scale: below
/// `TOLERANCE sqrt(C)`, with `C` the largest `|f''|` at the nodes. The slope decides where the
/// fit lands: an error `delta` common to every sample of a window of `n` moves the fitted
/// rate by at most about `sqrt(n) delta / sqrt(C)` standard errors, at `1e-4` and `n = 128`
/// about 1e-3, 50 times below the firmware's 0.05.
pub const TOLERANCE: f64 = 1e-4;

/// Largest curvature error accepted: below `CURVATURE_TOLERANCE C`. The curvature sets the
/// Newton steps and the reported variance, not the answer: at `1e-3` the variance moves by
/// at most 0.1 %, ten times below the firmware's 1 % (the cubic's `O(h^3)` error at 129 nodes
/// is 1.4e-4 for the default stand's law, measured in the tests).
pub const CURVATURE_TOLERANCE: f64 = 1e-3;

/// Largest error of the value accepted, nats: it is the slope's integral from the first node,
/// so its error is the slope's accumulated, far below what a solve's stopping rule or the
/// inconsistent-window test (20 nats a sample) could see.
pub const VALUE_TOLERANCE: f64 = 1e-3;

/// Value, slope and curvature of the tabulated law at one point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CountDerivs<T> {
    /// `ln f(e)`.
    pub ln_f: T,
    /// `d ln f / de`.
    pub d_e: T,
    /// `d2 ln f / de2`.
    pub d_ee: T,
}

/// The count law of a held scale, tabulated (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CountTable<T> {
    /// The frame's inverse scale `1 / lambda_0` the table was built for (the cell's half-width
    /// in frame units is half of it).
    inv_l0: T,
    lo: T,
    hi: T,
    step: T,
    inv_step: T,
    /// `f` at each node.
    f: [T; NODES],
    /// `f'` at each node.
    g: [T; NODES],
    /// `step f''` at each node.
    c: [T; NODES],
}

/// One interval's law from its nodes' `(f, f', step f'')`: the slope `f'` is the cubic Hermite
/// polynomial of the nodes' slopes and curvatures, the curvature its derivative and the value
/// its integral from the left node's, all in `t` in `[0, 1]`, as `(f, f', step f'')`.
#[inline]
fn hermite<T: Real>(n0: (T, T, T), n1: (T, T, T), t: T, step: T) -> (T, T, T) {
    let (f0, p0, g0) = n0;
    let (_, p1, g1) = n1;
    let d = p1 - p0;
    let k = T::cst;
    let b2 = k(3.0) * d - k(2.0) * g0 - g1;
    let b3 = g0 + g1 - k(2.0) * d;
    let slope = p0 + t * (g0 + t * (b2 + t * b3));
    let curv = g0 + t * (k(2.0) * b2 + t * k(3.0) * b3);
    let value =
        f0 + step * t * (p0 + t * (k(0.5) * g0 + t * (b2 * k(1.0 / 3.0) + t * k(0.25) * b3)));
    (value, slope, curv)
}

impl<T: Real> CountTable<T> {
    /// The table of `mixture`'s count law at the held scale `lambda0`, for counts whose half
    /// cell is `half` in the mixture's unit (1/2 for a mixture in counts; the encoder's frame
    /// has its own unit), validated against the exact law; `None` when `lambda0` or `half` is
    /// not finite and positive, the law is not finite on the support, or the interpolation
    /// misses [`TOLERANCE`] (components too different in width for [`NODES`] points).
    pub fn build<const R: usize>(
        mixture: &GaussMixture<T, R>,
        half: T,
        lambda0: T,
    ) -> Option<Self> {
        let inv_l0 = lambda0.recip();
        if !(lambda0 > T::zero() && inv_l0.finite() && lambda0.finite()) {
            return None;
        }
        let cell = UniformGauss::new(half * inv_l0).ok()?;
        let half = cell.half_width();
        let (mut lo, mut hi) = (T::INF, -T::INF);
        let reach = T::cst(SPAN_SDS);
        let comps = mixture.means().iter().zip(mixture.sigmas());
        for (&mu, &s) in comps {
            lo = lo.min(mu - reach * s);
            hi = hi.max(mu + reach * s);
        }
        let (lo, hi) = (lo - half, hi + half);
        let step = (hi - lo) / T::count(NODES - 1);
        let inv_step = step.recip();
        if !(step > T::zero() && inv_step.finite() && lo.finite() && hi.finite()) {
            return None;
        }
        let mut table = Self {
            inv_l0,
            lo,
            hi,
            step,
            inv_step,
            f: [T::zero(); NODES],
            g: [T::zero(); NODES],
            c: [T::zero(); NODES],
        };
        let mut curv = T::zero();
        let nodes = table.f.iter_mut().zip(table.g.iter_mut()).zip(table.c.iter_mut());
        for (i, ((f, g), c)) in nodes.enumerate() {
            let e = lo + step * T::count(i);
            let d = mixture.count_derivs(e, T::one(), &cell);
            if !(d.ln_f.finite() && d.d_e.finite() && d.d_ee.finite()) {
                return None;
            }
            *f = d.ln_f;
            *g = d.d_e;
            *c = step * d.d_ee;
            curv = curv.max(d.d_ee.abs());
        }
        if !(curv > T::zero() && curv.finite()) {
            return None;
        }
        // the value as the integral of the interpolated slope from the first node, so that
        // value, slope and curvature are one twice-differentiable function (a solve's line
        // search and its Newton steps then agree to the last bit, and two solves of a window
        // from different starts stop at the same point)
        for i in 0..NODES - 1 {
            let (Some(&f0), Some(&p0), Some(&g0), Some(&p1), Some(&g1)) = (
                table.f.get(i),
                table.g.get(i),
                table.c.get(i),
                table.g.get(i + 1),
                table.c.get(i + 1),
            ) else {
                return None;
            };
            let (v, _, _) = hermite((f0, p0, g0), (f0, p1, g1), T::one(), step);
            if let Some(f1) = table.f.get_mut(i + 1) {
                *f1 = v;
            }
        }
        let tol = T::cst(TOLERANCE);
        let (tol_e, tol_ee) = (tol * curv.sqrt(), T::cst(CURVATURE_TOLERANCE) * curv);
        for i in 0..NODES - 1 {
            for q in [0.25, 0.5, 0.75] {
                let e = lo + step * (T::count(i) + T::cst(q));
                let exact = mixture.count_derivs(e, T::one(), &cell);
                let approx = table.derivs(e)?;
                let ok = (approx.d_e - exact.d_e).abs() <= tol_e
                    && (approx.d_ee - exact.d_ee).abs() <= tol_ee
                    && (approx.ln_f - exact.ln_f).abs() <= T::cst(VALUE_TOLERANCE);
                if !ok {
                    return None;
                }
            }
        }
        Some(table)
    }

    /// Whether this table is the law of a frame whose inverse scale is `inv_l0` (bit for bit:
    /// a frame built from the held scale itself).
    #[inline]
    pub(crate) fn fits(&self, inv_l0: T) -> bool {
        self.inv_l0 == inv_l0
    }

    /// The tabulated support `[lo, hi]` in frame units.
    pub fn support(&self) -> (T, T) {
        (self.lo, self.hi)
    }

    /// The law's value, slope and curvature at `e` (frame units) by interpolation, or `None`
    /// outside the support (or for a NaN `e`): the caller then evaluates the exact law.
    #[inline]
    pub fn derivs(&self, e: T) -> Option<CountDerivs<T>> {
        let x = (e - self.lo) * self.inv_step;
        if !(x >= T::zero() && e <= self.hi) {
            return None;
        }
        // the interval's index: `x - 1/2` rounded (exact here, `x < NODES`), so `t` is in [0, 1]
        let (iv, ii) = (x - T::cst(0.5)).round_small();
        let t = x - iv;
        let i = usize::try_from(ii).ok()?;
        let j = i.checked_add(1)?;
        let n0 = (*self.f.get(i)?, *self.g.get(i)?, *self.c.get(i)?);
        let (n1, t) = match (self.f.get(j), self.g.get(j), self.c.get(j)) {
            (Some(&f), Some(&g), Some(&c)) => ((f, g, c), t),
            // `e == hi` exactly: the last node
            _ => {
                return Some(CountDerivs { ln_f: n0.0, d_e: n0.1, d_ee: n0.2 * self.inv_step });
            }
        };
        let (v, p1, p2) = hermite(n0, n1, t, self.step);
        Some(CountDerivs { ln_f: v, d_e: p1, d_ee: p2 * self.inv_step })
    }

    /// `ln f(e)` alone by interpolation, or `None` outside the support.
    #[inline]
    pub fn ln_f(&self, e: T) -> Option<T> {
        self.derivs(e).map(|d| d.ln_f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mixtures() -> [GaussMixture<f64, 2>; 4] {
        [
            GaussMixture::new(&[1.0], &[0.0], &[0.16]).unwrap(),
            GaussMixture::new(&[0.7, 0.3], &[-0.05, 0.12], &[0.15, 0.3]).unwrap(),
            GaussMixture::new(&[1.0], &[0.0], &[2.0]).unwrap(),
            GaussMixture::new(&[0.5, 0.5], &[-300.0, 250.0], &[400.0, 700.0]).unwrap(),
        ]
    }

    /// The interpolated law against the exact one at 4 000 points over the support, at
    /// sub-count and multi-count noise and several held scales: value within 1e-5 nats (the
    /// `O(h^5)` error), slope and curvature within the build's own tolerance.
    #[test]
    fn table_matches_the_exact_law() {
        for mix in mixtures() {
            for &l0 in &[0.7, 1.0, 1.7] {
                let tab = CountTable::build(&mix, 0.5, l0)
                    .unwrap_or_else(|| panic!("no table: {mix:?} {l0}"));
                let cell = UniformGauss::new(0.5 / l0).unwrap();
                let (lo, hi) = tab.support();
                let curv = tab.c.iter().map(|c| (c / tab.step).abs()).fold(0.0, f64::max);
                for k in 0..4000 {
                    let e = lo + (hi - lo) * f64::from(k) / 4000.0;
                    let a = tab.derivs(e).unwrap();
                    let x = mix.count_derivs(e, 1.0, &cell);
                    assert!((a.ln_f - x.ln_f).abs() < 1e-5, "{e}: {} vs {}", a.ln_f, x.ln_f);
                    assert!((a.d_e - x.d_e).abs() <= TOLERANCE * curv.sqrt(), "{e}");
                    assert!((a.d_ee - x.d_ee).abs() <= CURVATURE_TOLERANCE * curv, "{e}");
                }
                assert!(tab.derivs(lo - 1e-9 * (hi - lo)).is_none());
                assert!(tab.derivs(hi + 1e-9 * (hi - lo)).is_none());
                assert!(tab.derivs(f64::NAN).is_none());
            }
        }
    }

    /// Components too different in width for 129 nodes get no table (the exact law is used).
    #[test]
    fn a_law_the_nodes_cannot_resolve_gets_no_table() {
        let mix = GaussMixture::<f64, 2>::new(&[0.5, 0.5], &[0.0, 0.0], &[0.01, 50.0]).unwrap();
        assert!(CountTable::build(&mix, 0.5, 1.0).is_none());
        // a noise of 1/500 of a count: its cell's edges are too sharp for the nodes
        let sharp = GaussMixture::<f64, 1>::gaussian(0.002).unwrap();
        assert!(CountTable::build(&sharp, 0.5, 1.0).is_none());
        let one = GaussMixture::<f64, 1>::gaussian(0.2).unwrap();
        assert!(CountTable::build(&one, 0.5, 0.0).is_none());
        assert!(CountTable::build(&one, 0.5, f64::NAN).is_none());
    }

    /// f32: the table built in f32 against the exact law in f64.
    #[test]
    fn f32_table_is_close_to_the_f64_law() {
        let mix = GaussMixture::<f32, 2>::new(&[0.7, 0.3], &[-0.05, 0.12], &[0.15, 0.3]).unwrap();
        let mix64 = GaussMixture::<f64, 2>::new(&[0.7, 0.3], &[-0.05, 0.12], &[0.15, 0.3]).unwrap();
        let tab = CountTable::build(&mix, 0.5, 1.0_f32).expect("a table");
        let cell = UniformGauss::new(0.5).unwrap();
        let (lo, hi) = tab.support();
        for k in 0..1000 {
            let e = lo + (hi - lo) * k as f32 / 1000.0;
            let a = tab.derivs(e).unwrap();
            let x = mix64.count_derivs(f64::from(e), 1.0, &cell);
            // f32 resolves ln f to about 1e-7 of its magnitude (up to ~35 nats at the edges)
            assert!((f64::from(a.ln_f) - x.ln_f).abs() < 2e-5 * (1.0 + x.ln_f.abs()), "{e}");
            assert!((f64::from(a.d_e) - x.d_e).abs() < 1e-3 * (1.0 + x.d_e.abs()), "{e}");
        }
    }
}
