//! The optical angle encoder: the rate as the slope of an ML straight-line fit over a window.
//!
//! `c_i = theta0 + omega t_i + lambda e_i` (counts), `e` from the calibrated Gaussian mixture
//! `g` (`f(e; lambda) = g(e / lambda) / lambda`), timestamps `t_i` strictly increasing but not
//! necessarily uniform (METHOD.md section 3). `(theta0, omega, ln lambda)` are fitted jointly
//! (or `(theta0, omega)` with `lambda` known), and
//!
//! ```text
//! Cov(theta0, omega, ln lambda) = (-H)^{-1}     (observed information at the estimate)
//! rate = omega / K,   Var(rate) = Var(omega) / K^2     (K counts per radian)
//! ```
//!
//! Precision (the window must lose nothing to `f32` on an MCU, where absolute counts reach
//! `2^31` and more):
//!
//! - counts are taken as `i64` and the first count is subtracted in integer arithmetic before
//!   any conversion, then (with the mixture) expressed in the frame's unit `u`, the power of
//!   two at or below the mixture's standard deviation (an exact scaling), so that the solver's
//!   absolute limits (its step cap, its Levenberg floor, its gradient and rounding tests, the
//!   inconsistency threshold in nats per sample) meet the same problem at every count
//!   resolution (counts and mixture times `2^k` give the solver the same problem, but for
//!   what is fixed in whole counts: the count law's cell and the least-squares fallback's
//!   `1/12` floor);
//! - times are taken relative to the first sample (in `T`, or exactly in integer ticks with
//!   [`Encoder::estimate_ticks`]) and then centred on their mean and scaled by half the
//!   window's span, `tau_i = (t_i - tbar) / t_half`;
//! - a least-squares pilot `c = a + beta tau` is fitted first, and the ML parameters are
//!   corrections to it in units of the pilot's noise scale `lambda_0`:
//!   `theta = a + lambda_0 a'`, `beta = beta_ls + lambda_0 b'`, `lambda = lambda_0 e^{l'}`;
//!   the residuals `(c_i - a - beta_ls tau_i) / lambda_0` are recomputed identically at every
//!   pass, so rounding in them is a fixed perturbation of the data, not noise in the solver.
//!   `f32` is exact while the window's count span stays below `2^24`.
//!
//! Collapse (`lambda -> 0`, only possible for degenerate windows such as exactly collinear
//! counts) and a non-positive-definite information fall back to the fit with `lambda` fixed at
//! its calibrated value, or, with [`NoiseScale::Estimated`], to the least-squares slope with the
//! variance `max(s_r^2, 1/12) / sum (t_i - tbar)^2` (`s_r` the residual standard deviation,
//! `1/12` the variance of rounding to whole counts).

use nalgebra::{SMatrix, SVector};

use crate::Real;
use crate::count_table::CountTable;
use crate::error::{Error, positive};
use crate::estimate::{Estimate, FitOptions, Flags, NoiseScale, VarianceSource};
use crate::harmonics::Compensation;
use crate::location::solve;
use crate::mixture::GaussMixture;
use crate::solver::{Problem, Report, Solution, Termination, newton_from};
use crate::steady::{self, TrendSums};
use crate::uniform_gauss::UniformGauss;

/// Mean `-ln P` per sample (frame units: the calibrated scale) above which a window fitted with
/// its calibrated scale held is taken as inconsistent with it and fitted jointly instead. The
/// law's own entropy is a few nats at most (0.3 for the default stand's counts); a count 10
/// continuous standard deviations off the line costs 50 by itself.
const INCONSISTENT_NATS: f64 = 20.0;

/// One encoder reading: a timestamp and an absolute count.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EncoderSample<T> {
    /// Time (s).
    pub time: T,
    /// Absolute count.
    pub count: i64,
}

/// The encoder's rate estimator with a calibrated error mixture of at most `R` components.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoder<T, const R: usize> {
    /// The mixture as given (in counts).
    mixture: GaussMixture<T, R>,
    /// The frame's unit `u`, in counts: the power of two at or below the mixture's standard
    /// deviation. Every window is solved in units of `u` (counts, angles, the mixture and
    /// every quantity below divided by it, exactly), so that the solver sees a mixture of
    /// standard deviation in `[1, 2)` whatever the counts' resolution (docs/accuracy.md,
    /// "Invariance to units and resolution").
    unit: T,
    /// `1 / unit`.
    inv_unit: T,
    /// The mixture in the frame's unit (`mixture / u`).
    frame_mixture: GaussMixture<T, R>,
    /// Frame units (`u`) per radian.
    counts_per_rad: T,
    noise: NoiseScale<T>,
    options: FitOptions<T>,
    /// Location information of the unscaled mixture, in the frame's unit.
    information: T,
    /// The mixture's mean and standard deviation in the frame's unit.
    mixture_mean: T,
    mixture_sd: T,
    /// Per-sample information of the integer counts about the line (0: no floor), in the
    /// frame's unit.
    count_information: T,
    /// Whether whole counts are fitted under the count law (the mixture is the continuous
    /// error, the count its rounding).
    counting: bool,
    /// The calibrated periodic angle errors subtracted from the counts.
    compensation: Compensation<T>,
    /// The count law at the held scale, tabulated ([`crate::count_table`]): with the count
    /// law and a known or calibrated scale, `None` otherwise (or when the nodes cannot
    /// resolve the law).
    table: Option<CountTable<T>>,
}

/// The encoder's estimate: the rate, and the angle at the window's mean time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EncoderEstimate<T> {
    /// The rate (rad/s); `noise_scale` is `lambda` (1 when the calibration holds).
    pub rate: Estimate<T>,
    /// The angle (rad) at `time`, counted from the window's first count.
    pub angle: T,
    /// Its variance.
    pub angle_variance: T,
    /// The window's mean time, relative to its first sample (s).
    pub time: T,
    /// The window's first count (add `angle * K` to it for the absolute count at `time`); 0
    /// from [`Encoder::estimate_real`], whose angles are counted from the first sample's.
    pub first_count: i64,
    /// The least-squares slope of the same window (rad/s), the classical estimate.
    pub ls_rate: T,
    /// The least-squares angle at `time` (rad, from the first count).
    pub ls_angle: T,
}

/// The window after validation: relative, centred and scaled.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Frame<T> {
    n: usize,
    tbar: T,
    inv_th: T,
    t_half: T,
    a_ls: T,
    b_ls: T,
    /// The least-squares slope as the chord's slope per time unit `s0` and the rest `db` (per
    /// `tau`), summed apart (`b_ls = s0 t_half + db` but for rounding).
    s0: T,
    db: T,
    lambda0: T,
    inv_l0: T,
    sum_tau2: T,
    resid_var: T,
    /// The variance per sample that a quadratic and a cubic term explain beyond the line
    /// ([`crate::steady`]; 0 without a calibrated or known scale, where the gate does not
    /// apply).
    trend: T,
    /// A gated window's residual variance about its fitted cubic (0 for a steady window).
    trend_scatter: T,
    /// Whether the window's values are whole counts under the count law
    /// ([`Encoder::with_counting`]).
    counted: bool,
}

impl<T: Real> Frame<T> {
    /// The least-squares slope per time unit, summed as the chord's slope plus the rest, so
    /// that f32 rounds the large part once (the steady-window gate's closed form).
    #[inline]
    fn chord_slope(&self) -> T {
        self.s0 + self.db * self.inv_th
    }
}

/// The solved slope `b'` (counted from the least-squares slope), or exactly 0 where the window's
/// values lie exactly on a line (a stuck count, say): at any scale every term of the likelihood
/// is then at its largest where each residual sits at the law's mode, so the ML slope is the
/// line's own, which the solve reaches only to the rounding of its sums.
#[inline]
fn on_line_slope<T: Real>(fr: &Frame<T>, b: T) -> T {
    if fr.resid_var > T::zero() { b } else { T::zero() }
}

/// Minus the log-likelihood in `(a', b', l')` (`P = 3`) or `(a', b')` with `l'` fixed (`P = 2`).
struct Line<'a, T: Real, const R: usize, F> {
    data: &'a F,
    mix: &'a GaussMixture<T, R>,
    fr: Frame<T>,
    fixed_l: T,
    l_min: T,
    l_max: T,
    /// The counting cell in the frame's units (half a count), under the count law.
    cell: Option<UniformGauss<T>>,
    /// The count law at the fixed scale, tabulated (the 2-parameter fit of a held scale only).
    table: Option<&'a CountTable<T>>,
}

#[derive(Default)]
struct Sums<T> {
    f: T,
    ga: T,
    gb: T,
    gl: T,
    haa: T,
    hab: T,
    hbb: T,
    hal: T,
    hbl: T,
    hll: T,
}

impl<T: Real> Sums<T> {
    fn gradient(&self) -> SVector<T, 3> {
        SVector::<T, 3>::new(self.ga, self.gb, self.gl)
    }

    fn hessian(&self) -> SMatrix<T, 3, 3> {
        SMatrix::<T, 3, 3>::new(
            self.haa, self.hab, self.hal, //
            self.hab, self.hbb, self.hbl, //
            self.hal, self.hbl, self.hll,
        )
    }
}

impl<T: Real, const R: usize, I, F> Line<'_, T, R, F>
where
    I: Iterator<Item = (T, T)>,
    F: Fn() -> I,
{
    fn residual(&self, t: T, c: T) -> (T, T) {
        let tau = (t - self.fr.tbar) * self.fr.inv_th;
        let r = (c - self.fr.a_ls - self.fr.b_ls * tau) * self.fr.inv_l0;
        (tau, r)
    }

    fn value_at(&self, a: T, b: T, l: T) -> T {
        if !(l >= self.l_min && l <= self.l_max && a.finite() && b.finite()) {
            return T::INF;
        }
        let lam = l.exp();
        let mut f = T::zero();
        for (t, c) in (self.data)() {
            let (tau, r) = self.residual(t, c);
            let e = r - a - b * tau;
            f -= match &self.cell {
                Some(cell) => self.mix.count_ln_pdf(e, lam, cell),
                None => self.mix.ln_pdf(e, lam),
            };
        }
        f
    }

    fn sums(&self, a: T, b: T, l: T) -> Option<Sums<T>> {
        self.sums_over((self.data)(), a, b, l)
    }

    /// The sums over `items` (relative `(t, c)` pairs, in this problem's frame).
    fn sums_over(&self, items: impl Iterator<Item = (T, T)>, a: T, b: T, l: T) -> Option<Sums<T>> {
        if !(l >= self.l_min && l <= self.l_max && a.finite() && b.finite()) {
            return None;
        }
        let lam = l.exp();
        let mut s = Sums::default();
        for (t, c) in items {
            let (tau, r) = self.residual(t, c);
            let e = r - a - b * tau;
            let d = match &self.cell {
                Some(cell) => self.mix.count_derivs(e, lam, cell),
                None => self.mix.derivs(e, lam),
            };
            s.f -= d.ln_f;
            s.ga += d.d_e;
            s.gb += tau * d.d_e;
            s.gl -= d.d_l;
            s.haa -= d.d_ee;
            s.hab -= tau * d.d_ee;
            s.hbb -= tau * tau * d.d_ee;
            s.hal += d.d_el;
            s.hbl += tau * d.d_el;
            s.hll -= d.d_ll;
        }
        Some(s)
    }
}

impl<T: Real, const R: usize, I, F> Line<'_, T, R, F>
where
    I: Iterator<Item = (T, T)>,
    F: Fn() -> I,
{
    /// `-ln L` at `(a, b)` with the scale fixed, through the table where it covers a sample.
    fn value2(&self, a: T, b: T) -> T {
        let (Some(tab), Some(cell)) = (self.table, &self.cell) else {
            return self.value_at(a, b, self.fixed_l);
        };
        if !(a.finite() && b.finite()) {
            return T::INF;
        }
        let lam = self.fixed_l.exp();
        let mut f = T::zero();
        for (t, c) in (self.data)() {
            let (tau, r) = self.residual(t, c);
            let e = r - a - b * tau;
            f -= match tab.ln_f(e) {
                Some(v) => v,
                None => self.mix.count_ln_pdf(e, lam, cell),
            };
        }
        f
    }

    /// Value, gradient and Hessian at `(a, b)` with the scale fixed, through the table where
    /// it covers a sample.
    fn vgh2(&self, a: T, b: T, g: &mut SVector<T, 2>, h: &mut SMatrix<T, 2, 2>) -> T {
        self.vgh2_over((self.data)(), a, b, g, h)
    }

    /// [`vgh2`](Self::vgh2) over `items` (relative `(t, c)` pairs, in this problem's frame).
    fn vgh2_over(
        &self,
        items: impl Iterator<Item = (T, T)>,
        a: T,
        b: T,
        g: &mut SVector<T, 2>,
        h: &mut SMatrix<T, 2, 2>,
    ) -> T {
        let (Some(tab), Some(cell)) = (self.table, &self.cell) else {
            let Some(s) = self.sums_over(items, a, b, self.fixed_l) else {
                return T::INF;
            };
            *g = SVector::<T, 2>::new(s.ga, s.gb);
            *h = SMatrix::<T, 2, 2>::new(s.haa, s.hab, s.hab, s.hbb);
            return s.f;
        };
        if !(a.finite() && b.finite()) {
            return T::INF;
        }
        let lam = self.fixed_l.exp();
        let (mut f, mut ga, mut gb, mut haa, mut hab, mut hbb) =
            (T::zero(), T::zero(), T::zero(), T::zero(), T::zero(), T::zero());
        for (t, c) in items {
            let (tau, r) = self.residual(t, c);
            let e = r - a - b * tau;
            let (ln_f, d_e, d_ee) = if let Some(d) = tab.derivs(e) {
                (d.ln_f, d.d_e, d.d_ee)
            } else {
                let d = self.mix.count_derivs(e, lam, cell);
                (d.ln_f, d.d_e, d.d_ee)
            };
            f -= ln_f;
            ga += d_e;
            gb += tau * d_e;
            haa -= d_ee;
            hab -= tau * d_ee;
            hbb -= tau * tau * d_ee;
        }
        *g = SVector::<T, 2>::new(ga, gb);
        *h = SMatrix::<T, 2, 2>::new(haa, hab, hab, hbb);
        f
    }
}

impl<T: Real, const R: usize, I, F> Problem<T, 3> for Line<'_, T, R, F>
where
    I: Iterator<Item = (T, T)>,
    F: Fn() -> I,
{
    fn value(&self, p: &SVector<T, 3>) -> T {
        self.value_at(p.x, p.y, p.z)
    }

    fn value_gradient_hessian(
        &self,
        p: &SVector<T, 3>,
        g: &mut SVector<T, 3>,
        h: &mut SMatrix<T, 3, 3>,
    ) -> T {
        let Some(s) = self.sums(p.x, p.y, p.z) else {
            return T::INF;
        };
        *g = s.gradient();
        *h = s.hessian();
        s.f
    }
}

impl<T: Real, const R: usize, I, F> Problem<T, 2> for Line<'_, T, R, F>
where
    I: Iterator<Item = (T, T)>,
    F: Fn() -> I,
{
    fn value(&self, p: &SVector<T, 2>) -> T {
        self.value2(p.x, p.y)
    }

    fn value_gradient_hessian(
        &self,
        p: &SVector<T, 2>,
        g: &mut SVector<T, 2>,
        h: &mut SMatrix<T, 2, 2>,
    ) -> T {
        self.vgh2(p.x, p.y, g, h)
    }
}

/// The joint solution with its covariance `H^{-1}`, whether `l'` sits at its floor, and
/// whether it is usable (finite, converged or stopped close, positive definite, off the floor).
#[allow(clippy::type_complexity)]
fn joint_solution<T: Real, const R: usize, I, F>(
    problem: &Line<'_, T, R, F>,
    sol: Result<Solution<T, 3>, Error>,
) -> Option<(Solution<T, 3>, SMatrix<T, 3, 3>, bool, bool)>
where
    I: Iterator<Item = (T, T)>,
    F: Fn() -> I,
{
    let sol = sol.ok()?;
    let h = sol.hessian?;
    h.cholesky()?;
    let cov = h.try_inverse()?;
    let at_floor = sol.x.z < problem.l_min + T::ln_2();
    let usable = matches!(
        sol.report.termination,
        Termination::Converged | Termination::LineSearchFailed | Termination::MaxIterations
    ) && sol.report.decrement < T::one();
    let fine = crate::solver::all_finite(&sol.x) && !at_floor && usable;
    Some((sol, cov, at_floor, fine))
}

/// A joint solve's frame and the likelihood's value, gradient and Hessian at the last point
/// it evaluated: what the next window of a slide updates instead of evaluating afresh.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Solved<T> {
    frame: Frame<T>,
    x: SVector<T, 3>,
    f: T,
    g: SVector<T, 3>,
    h: SMatrix<T, 3, 3>,
    /// The scale was held at `x.z` (the fixed-scale fit: `g` and `h` hold its angle and slope
    /// only, the scale's row and column are 0).
    held: bool,
}

impl<T: Real> Solved<T> {
    /// The state of the solve `sol` in the frame `frame` (`None` from BFGS: no Hessian).
    fn of(frame: Frame<T>, sol: &Solution<T, 3>) -> Option<Self> {
        let h = sol.hessian?;
        Some(Self { frame, x: sol.evaluated, f: sol.report.value, g: sol.gradient, h, held: false })
    }

    /// The state of the fixed-scale solve `sol` (angle and slope) at the scale `l` held.
    fn held(frame: Frame<T>, sol: &Solution<T, 2>, l: T) -> Option<Self> {
        let h = sol.hessian?;
        let z = T::zero();
        Some(Self {
            frame,
            x: SVector::<T, 3>::new(sol.evaluated.x, sol.evaluated.y, l),
            f: sol.report.value,
            g: SVector::<T, 3>::new(sol.gradient.x, sol.gradient.y, z),
            h: SMatrix::<T, 3, 3>::new(h.m11, h.m12, z, h.m21, h.m22, z, z, z, z),
            held: true,
        })
    }
}

/// What [`Encoder::slide_ticks`] keeps from one window for the next: the estimate, and (when
/// the joint ML fit or the held scale's fixed-scale fit made it) the frame of the solve and the
/// likelihood's value, gradient and
/// Hessian at the last point evaluated, with what identifies the window (its first and last
/// samples, its length, and the sums of its ticks and counts).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EncoderSlide<T> {
    /// The window's estimate.
    pub estimate: EncoderEstimate<T>,
    solved: Option<Solved<T>>,
    /// The tick and count the frame's relative times and counts are taken from.
    origin: (i64, i64),
    /// Samples the window has moved since the frame was set.
    moved: usize,
    /// Whether the estimate came from the previous solve's updated derivatives.
    updated: bool,
    id: WindowId<T>,
}

/// What identifies a window of ticks and counts for the next slide.
#[derive(Clone, Copy, Debug, PartialEq)]
struct WindowId<T> {
    period: T,
    /// The first and last `(tick, count)`.
    first: (i64, i64),
    last: (i64, i64),
    /// Wrapping sums of the ticks and of the counts (the length is the estimate's `samples`).
    sums: (i64, i64),
}

impl<T: Real> EncoderSlide<T> {
    /// Whether the next window can be solved from this one's derivatives (the joint ML fit, or
    /// the fixed-scale fit of a held scale, made this estimate); otherwise the next slide is a
    /// warm-started solve of its own.
    pub fn updatable(&self) -> bool {
        self.solved.is_some()
    }

    /// Whether this estimate was solved from the previous window's updated derivatives (not
    /// a solve of its own: the first window, a renewed frame, a fallback).
    pub fn from_update(&self) -> bool {
        self.updated
    }
}

/// Where each count's periodic-error compensation comes from: computed from the calibration
/// at every use, or given per sample (computed once when the count arrived, as the stream
/// does: a harmonic costs a `sin` and a `cos` a sample, and a solve passes over its window
/// several times).
#[derive(Clone, Copy)]
enum Corr<'a, T> {
    Computed(&'a Compensation<T>),
    Given(&'a [T]),
}

impl<T: Real> Corr<'_, T> {
    /// The correction of the `i`-th sample, count `c` (counts).
    #[inline]
    fn at(&self, i: usize, c: i64) -> T {
        match self {
            Corr::Computed(comp) => comp.counts_at(c),
            Corr::Given(s) => s.get(i).copied().unwrap_or(T::zero()),
        }
    }

    /// The same from the `from`-th sample on.
    fn tail(self, from: usize) -> Self {
        match self {
            Corr::Computed(_) => self,
            Corr::Given(s) => Corr::Given(s.get(from..).unwrap_or(&[])),
        }
    }
}

/// `(t, c)` relative to `origin = (tick, count)`: `((k - tick) period, (c - count - corr) / u)`,
/// the differences in integer arithmetic (the caller has checked that they do not overflow),
/// the counts less their compensation `corr` in the frame's unit (`inv_unit = 1 / u` per
/// count, a power of two: exact).
fn relative<'a, T: Real>(
    ticks: &'a [i64],
    counts: &'a [i64],
    period: T,
    origin: (i64, i64),
    corr: Corr<'a, T>,
    inv_unit: T,
) -> impl Iterator<Item = (T, T)> + 'a {
    ticks.iter().zip(counts).enumerate().map(move |(i, (&k, &c))| {
        let t = count_to_real::<T>(k.wrapping_sub(origin.0)) * period;
        (t, corrected(c, origin.1, corr.at(i, c), inv_unit))
    })
}

/// The count `c` relative to `c0`, less the calibrated periodic error at `c` (in counts), in
/// the frame's unit (`inv_unit` per count, a power of two: exact): the difference is taken in
/// integers first, so a large absolute count loses nothing.
#[inline]
fn compensated<T: Real>(c: i64, c0: i64, comp: &Compensation<T>, inv_unit: T) -> T {
    corrected(c, c0, comp.counts_at(c), inv_unit)
}

/// The count `c` relative to `c0` less its `correction` (counts), in the frame's unit.
#[inline]
fn corrected<T: Real>(c: i64, c0: i64, correction: T, inv_unit: T) -> T {
    (count_to_real::<T>(c.wrapping_sub(c0)) - correction) * inv_unit
}

/// How many of `ticks` entered after `prev`'s window, if the window is `prev`'s without the
/// `left` samples and with new ones after its last; else `InvalidParameter { name: "left" }`.
fn continues<T>(
    prev: &EncoderSlide<T>,
    left_ticks: &[i64],
    left_counts: &[i64],
    ticks: &[i64],
    counts: &[i64],
    sums: (i64, i64),
) -> Result<usize, Error> {
    let bad = Error::invalid("left", crate::error::Reason::OutOfRange);
    let first_left = left_ticks.first().zip(left_counts.first()).map(|(&k, &c)| (k, c));
    if first_left.is_some_and(|f| f != prev.id.first) {
        return Err(bad);
    }
    // the samples up to the previous window's last tick are the ones the windows share
    let common = ticks.iter().take_while(|&&k| k <= prev.id.last.0).count();
    if common + left_ticks.len() != prev.estimate.rate.samples {
        return Err(bad);
    }
    if let Some(i) = common.checked_sub(1) {
        let shared_last = ticks.get(i).zip(counts.get(i)).map(|(&k, &c)| (k, c));
        let after_left = left_ticks.last().zip(ticks.first()).is_none_or(|(l, f)| l < f);
        let first_kept = if left_ticks.is_empty() {
            ticks.first().zip(counts.first()).map(|(&k, &c)| (k, c)) == Some(prev.id.first)
        } else {
            true
        };
        if shared_last != Some(prev.id.last) || !after_left || !first_kept {
            return Err(bad);
        }
    }
    let (lt, lc) = window_sums(left_ticks, left_counts);
    let (et, ec) =
        window_sums(ticks.get(common..).unwrap_or(&[]), counts.get(common..).unwrap_or(&[]));
    let expect = (
        prev.id.sums.0.wrapping_sub(lt).wrapping_add(et),
        prev.id.sums.1.wrapping_sub(lc).wrapping_add(ec),
    );
    if expect != sums {
        return Err(bad);
    }
    Ok(ticks.len() - common)
}

/// Wrapping sums of the ticks and of the counts: with the first and last samples and the
/// length, what tells a window from the previous one advanced.
fn window_sums(ticks: &[i64], counts: &[i64]) -> (i64, i64) {
    let st = ticks.iter().fold(0_i64, |a, &k| a.wrapping_add(k));
    let sc = counts.iter().fold(0_i64, |a, &c| a.wrapping_add(c));
    (st, sc)
}

/// Validated relative window: `(t_i - t_0, c_i - c_0)` pairs, converted.
fn validate<T: Real, C>(
    n: usize,
    needed: usize,
    mut pairs: impl Iterator<Item = Result<(T, C), Error>>,
) -> Result<(), Error> {
    if n < needed {
        return Err(Error::TooFewSamples { needed, got: n });
    }
    let mut prev: Option<T> = None;
    for (index, p) in pairs.by_ref().enumerate() {
        let (t, _) = p?;
        if let Some(q) = prev
            && !(t > q)
        {
            return Err(Error::NonIncreasingTime { index });
        }
        prev = Some(t);
    }
    Ok(())
}

/// `t - t0` for the `i`-th timestamp: `NonFiniteSample` for a non-finite `t`, `Degenerate`
/// when the difference is not representable.
fn rel_time<T: Real>(i: usize, t: T, t0: T) -> Result<T, Error> {
    if !t.finite() {
        return Err(Error::NonFiniteSample { index: i });
    }
    let tr = t - t0;
    if tr.finite() {
        Ok(tr)
    } else {
        Err(Error::Degenerate { what: "the time span is not representable" })
    }
}

fn rel_count(c: i64, c0: i64) -> Result<i64, Error> {
    c.checked_sub(c0).ok_or(Error::Degenerate { what: "count differences overflow i64" })
}

fn count_to_real<T: Real>(c: i64) -> T {
    T::from_int(c)
}

/// `mixture` with its means and standard deviations times `inv` (a power of two: exact) and
/// its weights as they are.
fn scaled_mixture<T: Real, const R: usize>(
    m: &GaussMixture<T, R>,
    inv: T,
) -> Result<GaussMixture<T, R>, Error> {
    let (mut means, mut sigmas) = ([T::zero(); R], [T::one(); R]);
    for ((mu, sd), (&m0, &s0)) in
        means.iter_mut().zip(sigmas.iter_mut()).zip(m.means().iter().zip(m.sigmas()))
    {
        *mu = m0 * inv;
        *sd = s0 * inv;
    }
    let len = m.len();
    let bad = Error::Degenerate { what: "the mixture is not representable in counts" };
    let (Some(means), Some(sigmas)) = (means.get(..len), sigmas.get(..len)) else {
        return Err(bad);
    };
    GaussMixture::with_exact_weights(m.weights(), means, sigmas).map_err(|_| bad)
}

impl<T: Real, const R: usize> Encoder<T, R> {
    /// An encoder with the calibrated error mixture (in counts) and `counts_per_rad` counts per
    /// radian; `lambda` estimated, with the calibrated value 1 as the fallback.
    ///
    /// # Errors
    /// `InvalidParameter { name: "counts_per_rad" }` unless finite and positive.
    pub fn new(mixture: GaussMixture<T, R>, counts_per_rad: T) -> Result<Self, Error> {
        let counts_per_rad = positive("counts_per_rad", counts_per_rad)?;
        let information = mixture.location_information();
        let mixture_sd = mixture.variance().sqrt();
        if !(information.finite() && information > T::zero() && mixture_sd > T::zero()) {
            return Err(Error::Degenerate { what: "the mixture's information is not finite" });
        }
        let unit = mixture_sd.pow2_floor();
        let inv_unit = unit.recip();
        let frame_mixture = scaled_mixture(&mixture, inv_unit)?;
        let enc = Self {
            mixture,
            unit,
            inv_unit,
            frame_mixture,
            counts_per_rad: T::one(),
            noise: NoiseScale::Calibrated(T::one()),
            options: FitOptions::new(),
            information: information * unit * unit,
            mixture_mean: mixture.mean() * inv_unit,
            mixture_sd: mixture_sd * inv_unit,
            count_information: T::zero(),
            counting: false,
            compensation: Compensation::none(),
            table: None,
        };
        if !(unit > T::zero() && inv_unit.finite() && enc.information.finite()) {
            return Err(Error::Degenerate { what: "the mixture is not representable in counts" });
        }
        enc.with_counts_per_rad(counts_per_rad)
    }

    /// Rebuilds the count law's table after a change of the law or of the scale.
    fn retable(&mut self) {
        self.table = match (self.counting, self.noise) {
            (true, NoiseScale::Known(l) | NoiseScale::Calibrated(l)) => {
                CountTable::build(&self.frame_mixture, T::cst(0.5) * self.inv_unit, l)
            }
            _ => None,
        };
    }

    /// The count law's table the held-scale fits use, if any ([`crate::count_table`]).
    pub fn count_table(&self) -> Option<&CountTable<T>> {
        self.table.as_ref()
    }

    /// The same encoder without the count law's table: every sample through the exact law
    /// (for tests and comparisons; slower).
    #[must_use]
    pub fn without_count_table(mut self) -> Self {
        self.table = None;
        self
    }

    /// The same encoder with another scale `counts_per_rad`, keeping what [`new`](Self::new)
    /// computed from the mixture (its location information, by quadrature: the costly part of
    /// building an encoder).
    ///
    /// # Errors
    /// `InvalidParameter { name: "counts_per_rad" }` unless it is finite and positive.
    pub fn with_counts_per_rad(mut self, counts_per_rad: T) -> Result<Self, Error> {
        let k = positive("counts_per_rad", counts_per_rad)? * self.inv_unit;
        if !(k.finite() && k > T::zero()) {
            return Err(Error::invalid("counts_per_rad", crate::error::Reason::OutOfRange));
        }
        self.counts_per_rad = k;
        Ok(self)
    }

    /// How `lambda` is treated ([`NoiseScale::Calibrated`]`(1)` by default).
    ///
    /// # Errors
    /// `InvalidParameter { name: "lambda" }` for a given `lambda` that is not finite and
    /// positive.
    pub fn with_noise(mut self, noise: NoiseScale<T>) -> Result<Self, Error> {
        self.noise = noise.validated("lambda")?;
        self.retable();
        Ok(self)
    }

    /// The fit options.
    #[must_use]
    pub fn with_options(mut self, options: FitOptions<T>) -> Self {
        self.options = options;
        self
    }

    /// Floors every rate variance at the count-quantisation bound `1 / (I sum (t - tbar)^2)
    /// / K^2`, with `I` the per-sample information (counts^-2) of the integer counts about the
    /// line: [`fisher::count_information`](crate::fisher::count_information) of the reading's
    /// white noise in counts. The mixture, identified over many angles, treats the counting
    /// error as an independent draw; when a window spans few counts it is not (the count
    /// barely changes), and the mixture's variance is too small. 0 turns the floor off (the
    /// default).
    ///
    /// # Errors
    /// `InvalidParameter { name: "count_information" }` for a negative or non-finite value
    /// (`+inf`, a noiseless reading, is refused too: it floors nothing, so pass 0).
    pub fn with_count_information(mut self, information: T) -> Result<Self, Error> {
        let i = crate::error::non_negative("count_information", information)?;
        let i = i * self.unit * self.unit;
        if !i.finite() {
            return Err(Error::invalid("count_information", crate::error::Reason::OutOfRange));
        }
        self.count_information = i;
        Ok(self)
    }

    /// Fits whole counts under their exact law (METHOD.md section 7): the mixture is taken as
    /// the continuous error of the reading, in counts, and a count as its rounding to the
    /// nearest whole number, so that the probability of a count given the line
    /// `m_i = theta0 + omega t_i` is the interval-censored
    ///
    /// ```text
    /// P(c_i) = sum_j w_j [Phi((c_i + 1/2 - m_i - lambda mu_j) / (lambda s_j))
    ///                     - Phi((c_i - 1/2 - m_i - lambda mu_j) / (lambda s_j))]
    /// ```
    ///
    /// ([`GaussMixture::count_derivs`]). Where the noise is below a count the counting error
    /// is a deterministic sawtooth of the angle, not an independent draw, and a window whose
    /// counts change a few times holds its information in the times of the changes: this
    /// law, not a mixture fitted to rounded residuals, gives the likelihood and the observed
    /// information there. The count-quantisation floor
    /// ([`with_count_information`](Self::with_count_information)) is then not applied: the
    /// law holds the counting exactly. Off by default (a mixture identified from whole-count
    /// residuals already holds the rounding); [`estimate_real`](Self::estimate_real), whose
    /// angles are not counts, never applies it.
    #[must_use]
    pub fn with_counting(mut self, counting: bool) -> Self {
        self.counting = counting;
        self.retable();
        self
    }

    /// Subtracts the calibrated periodic angle errors `compensation` from every count before the
    /// line is fitted ([`crate::harmonics`]); under the count law the cell of a compensated
    /// count is centred on the compensated value. Its counts per revolution should be this
    /// encoder's (`2 pi counts_per_rad`). Integer counts only: [`estimate_real`](Self::estimate_real)
    /// takes angles as they are.
    #[must_use]
    pub fn with_compensation(mut self, compensation: Compensation<T>) -> Self {
        self.compensation = compensation;
        self
    }

    /// The compensation of the periodic angle errors.
    pub fn compensation(&self) -> &Compensation<T> {
        &self.compensation
    }

    /// Whether whole counts are fitted under the count law ([`with_counting`](Self::with_counting)).
    pub fn counting(&self) -> bool {
        self.counting
    }

    /// The mixture.
    pub fn mixture(&self) -> &GaussMixture<T, R> {
        &self.mixture
    }

    /// Counts per radian.
    pub fn counts_per_rad(&self) -> T {
        self.counts_per_rad * self.unit
    }

    /// The mixture's location information per sample (at `lambda = 1`).
    pub fn information(&self) -> T {
        self.information * self.inv_unit * self.inv_unit
    }

    /// The Cramér-Rao bound on the variance of the rate (rad/s)^2 for the sample times `times`
    /// at scale `lambda`: `lambda^2 / (I sum (t_i - tbar)^2) / K^2` (the slope's information
    /// is orthogonal to the intercept's and the scale's once the times are centred).
    pub fn crlb(&self, lambda: T, times: &[T]) -> T {
        let k = self.counts_per_rad;
        lambda * lambda * crate::fisher::line_slope_variance(self.information, times) / (k * k)
    }

    fn needed(&self) -> usize {
        if let NoiseScale::Known(_) = self.noise { 2 } else { 3 }
    }

    /// The rate from timestamps `times` (s; made relative to the first) and absolute `counts`.
    ///
    /// # Errors
    /// `LengthMismatch`, `TooFewSamples` (3, or 2 with `lambda` known), `NonFiniteSample` for a
    /// non-finite time, `NonIncreasingTime`, `Degenerate` when count differences overflow `i64`
    /// or the time span is not representable.
    pub fn estimate(
        &self,
        times: &[T],
        counts: &[i64],
        warm: Option<&EncoderEstimate<T>>,
    ) -> Result<EncoderEstimate<T>, Error> {
        if times.len() != counts.len() {
            return Err(Error::LengthMismatch { expected: times.len(), got: counts.len() });
        }
        let n = times.len();
        let (Some(&t0), Some(&c0)) = (times.first(), counts.first()) else {
            return Err(Error::TooFewSamples { needed: self.needed(), got: 0 });
        };
        let pairs = times
            .iter()
            .zip(counts)
            .enumerate()
            .map(|(i, (&t, &c))| Ok((rel_time(i, t, t0)?, rel_count(c, c0)?)));
        validate(n, self.needed(), pairs)?;
        let data = || {
            times.iter().zip(counts).map(move |(&t, &c)| {
                (t - t0, compensated(c, c0, &self.compensation, self.inv_unit))
            })
        };
        self.fit::<true, _, _>(&data, n, c0, warm)
    }

    /// The rate from a window of [`EncoderSample`]s.
    ///
    /// # Errors
    /// As [`Encoder::estimate`].
    pub fn estimate_samples(
        &self,
        samples: &[EncoderSample<T>],
        warm: Option<&EncoderEstimate<T>>,
    ) -> Result<EncoderEstimate<T>, Error> {
        let n = samples.len();
        let Some(&first) = samples.first() else {
            return Err(Error::TooFewSamples { needed: self.needed(), got: 0 });
        };
        let (t0, c0) = (first.time, first.count);
        let pairs = samples
            .iter()
            .enumerate()
            .map(|(i, s)| Ok((rel_time(i, s.time, t0)?, rel_count(s.count, c0)?)));
        validate(n, self.needed(), pairs)?;
        let data = || {
            samples.iter().map(move |s| {
                (s.time - t0, compensated(s.count, c0, &self.compensation, self.inv_unit))
            })
        };
        self.fit::<true, _, _>(&data, n, c0, warm)
    }

    /// The rate from timestamps `times` (s) and real-valued `angles` in the mixture's unit
    /// (`counts_per_rad` of them per radian): interpolated or logged angles, in any unit, where
    /// [`estimate`](Self::estimate) takes whole counts. Both are made relative to the first
    /// sample, in `T`, before anything else, so a large absolute angle costs only the rounding
    /// of that one subtraction.
    ///
    /// As every window, it is solved in units of the largest power of two not above the
    /// mixture's standard deviation (the differences and the mixture divided by it exactly),
    /// so the answer does not depend on the angles' unit; the log-likelihood is reported in the
    /// angles' unit. Whole numbers of magnitude below `2^52` (exact in `f64`) give
    /// [`estimate`](Self::estimate)'s computation bit for bit, but for the least-squares
    /// fallback, whose variance here is the residuals' alone, with no floor at the `1/12` of
    /// rounding to whole counts.
    ///
    /// The estimate's `first_count` is 0 and its angles are counted from the first sample's.
    ///
    /// # Errors
    /// As [`Encoder::estimate`]; `NonFiniteSample` for a non-finite angle, and `Degenerate`
    /// when an angle difference is not representable.
    pub fn estimate_real(
        &self,
        times: &[T],
        angles: &[T],
        warm: Option<&EncoderEstimate<T>>,
    ) -> Result<EncoderEstimate<T>, Error> {
        if times.len() != angles.len() {
            return Err(Error::LengthMismatch { expected: times.len(), got: angles.len() });
        }
        let n = times.len();
        let (Some(&t0), Some(&a0)) = (times.first(), angles.first()) else {
            return Err(Error::TooFewSamples { needed: self.needed(), got: 0 });
        };
        let pairs = times.iter().zip(angles).enumerate().map(|(i, (&t, &a))| {
            if !a.finite() {
                return Err(Error::NonFiniteSample { index: i });
            }
            let (tr, ar) = (rel_time(i, t, t0)?, a - a0);
            if !ar.finite() {
                return Err(Error::Degenerate { what: "angle differences are not representable" });
            }
            Ok((tr, ar))
        });
        validate(n, self.needed(), pairs)?;
        let inv = self.inv_unit;
        let data = || times.iter().zip(angles).map(move |(&t, &a)| (t - t0, (a - a0) * inv));
        self.fit::<false, _, _>(&data, n, 0, warm)
    }

    /// The variance of rounding to whole counts, `1/12`, in the frame's unit.
    fn rounding_variance(&self) -> T {
        T::cst(1.0 / 12.0) * self.inv_unit * self.inv_unit
    }

    /// The rate from integer timestamps `ticks` of `tick_period` seconds and absolute `counts`:
    /// both are made relative to the first sample in integer arithmetic, so nothing is lost to
    /// large absolute values in either.
    ///
    /// # Errors
    /// As [`Encoder::estimate`], and `InvalidParameter { name: "tick_period" }` unless finite
    /// and positive.
    pub fn estimate_ticks(
        &self,
        ticks: &[i64],
        tick_period: T,
        counts: &[i64],
        warm: Option<&EncoderEstimate<T>>,
    ) -> Result<EncoderEstimate<T>, Error> {
        let (period, k0, c0) = self.check_ticks(ticks, tick_period, counts)?;
        let data = || {
            relative(
                ticks,
                counts,
                period,
                (k0, c0),
                Corr::Computed(&self.compensation),
                self.inv_unit,
            )
        };
        self.fit::<true, _, _>(&data, ticks.len(), c0, warm)
    }

    /// `(tick_period, first tick, first count)` of a valid window of ticks and counts (the
    /// checks of [`estimate_ticks`](Self::estimate_ticks)).
    fn check_ticks(
        &self,
        ticks: &[i64],
        tick_period: T,
        counts: &[i64],
    ) -> Result<(T, i64, i64), Error> {
        let period = positive("tick_period", tick_period)?;
        if ticks.len() != counts.len() {
            return Err(Error::LengthMismatch { expected: ticks.len(), got: counts.len() });
        }
        let (Some(&k0), Some(&c0)) = (ticks.first(), counts.first()) else {
            return Err(Error::TooFewSamples { needed: self.needed(), got: 0 });
        };
        if let Some(ok) = self.check_ticks_exact(ticks, counts, period, k0, c0) {
            return ok.map(|()| (period, k0, c0));
        }
        self.check_ticks_converted(ticks, counts, period, k0, c0).map(|()| (period, k0, c0))
    }

    /// The checks of [`check_ticks`](Self::check_ticks) on the converted times.
    fn check_ticks_converted(
        &self,
        ticks: &[i64],
        counts: &[i64],
        period: T,
        k0: i64,
        c0: i64,
    ) -> Result<(), Error> {
        let n = ticks.len();
        let pairs = ticks.iter().zip(counts).map(|(&k, &c)| {
            let kr = k
                .checked_sub(k0)
                .ok_or(Error::Degenerate { what: "tick differences overflow i64" })?;
            let tr = count_to_real::<T>(kr) * period;
            if !tr.finite() {
                return Err(Error::Degenerate { what: "the time span is not representable" });
            }
            rel_count(c, c0).map(|cr| (tr, cr))
        });
        validate(n, self.needed(), pairs)
    }

    /// The checks of [`check_ticks`](Self::check_ticks) in integers, with the same outcome,
    /// for a window whose tick differences are exact in `T` and whose times stay apart when
    /// rounded: there `(k - k0) period` increases with `k`, so integer comparisons decide what
    /// the converted times would. Below `1 / EPS` every step of a tick keeps two times apart;
    /// from `1 / EPS` to `2 / EPS` (integers still exact) a step of 3 ticks does (two products
    /// `x1 p < x2 p` round to one value only if `(x2 - x1) p` is at most its ulp, at most
    /// `2^-p x2 p` for a `p`-bit significand, which is below `2 p` for `x2 < 2 / EPS`). `None`
    /// for another window (the caller then converts every time): a tick difference from
    /// `2 / EPS`, or a step below 3 ticks above `1 / EPS`. On the Cortex-M4F this saves a pass
    /// of conversions a solve (a 128 ms window of a 100 MHz timer spans 1.28e7 ticks, above
    /// f32's `1 / EPS`, 8.4e6).
    fn check_ticks_exact(
        &self,
        ticks: &[i64],
        counts: &[i64],
        period: T,
        k0: i64,
        c0: i64,
    ) -> Option<Result<(), Error>> {
        let exact = T::EPS.recip();
        let exact2 = exact + exact;
        if !(exact2 * period).finite() {
            return None;
        }
        let n = ticks.len();
        if n < self.needed() {
            return Some(Err(Error::TooFewSamples { needed: self.needed(), got: n }));
        }
        let mut prev = 0_i64;
        for (index, (&k, &c)) in ticks.iter().zip(counts).enumerate() {
            let kr = k.checked_sub(k0)?;
            let x = T::from_int(kr).abs();
            if !(x < exact2) {
                return None;
            }
            if let Err(e) = rel_count(c, c0) {
                return Some(Err(e));
            }
            if index > 0 && kr <= prev {
                return Some(Err(Error::NonIncreasingTime { index }));
            }
            if index > 0 && !(x < exact) && kr.wrapping_sub(prev) < 3 {
                return None;
            }
            prev = kr;
        }
        Some(Ok(()))
    }

    /// The rate of a sliding window of integer timestamps and counts (as
    /// [`estimate_ticks`](Self::estimate_ticks)), from the previous window's state: `prev` is
    /// `None` for the first window, then `(previous, left_ticks, left_counts)`, the samples of
    /// the previous window that are not in this one (its first ones; none for a window that
    /// only grew). The window is then the previous one without them and with any number of new
    /// samples after its last.
    ///
    /// Where the previous window was fitted jointly, or with its calibrated scale held (its
    /// [`EncoderSlide::updatable`]; the same kind of fit as this window's own would be), this
    /// window's likelihood at the previous solve's last evaluated point is that one's value,
    /// gradient and Hessian minus the terms of the samples that left plus those of the samples
    /// that entered: `k` sample terms instead of a pass over all `N`, in the previous solve's
    /// frame (its time origin, centring and least-squares pilot), so the first Newton
    /// direction costs no pass and `report.evaluations` counts only the full passes made
    /// after it (1 when the first step lands within the tolerance). The frame is renewed (a
    /// warm-started solve of the window's own, as [`estimate_ticks`](Self::estimate_ticks) with
    /// `warm`) once the window has moved by more than half its length since it was set, when
    /// the tick period changes, for a known `lambda`, with BFGS, and whenever the updated
    /// solve is not usable (not converged, or under a held scale inconsistent with the law or
    /// on a line: the cold path decides those); the estimate is always reported in the
    /// window's own frame (its angle at its own mean time).
    ///
    /// # Errors
    /// As [`estimate_ticks`](Self::estimate_ticks); `LengthMismatch` when `left_ticks` and
    /// `left_counts` differ in length; `InvalidParameter { name: "left" }` (`OutOfRange`) when
    /// the window is not the previous one advanced by the samples given as left (checked on
    /// the first and last samples, the length, and the sums of the ticks and of the counts).
    /// On an error nothing is lost: `prev` still describes the previous window.
    pub fn slide_ticks(
        &self,
        ticks: &[i64],
        tick_period: T,
        counts: &[i64],
        prev: Option<(&EncoderSlide<T>, &[i64], &[i64])>,
    ) -> Result<EncoderSlide<T>, Error> {
        let comp = Corr::Computed(&self.compensation);
        self.slide(ticks, tick_period, counts, comp, prev.map(|(p, lt, lc)| (p, lt, lc, comp)))
    }

    /// [`slide_ticks`](Self::slide_ticks) with each count's compensation given:
    /// `corrections[i]` is [`compensation`](Self::compensation)`().counts_at(counts[i])`, and
    /// `prev`'s fourth slice the same for the samples that left, computed once when each count
    /// arrived (the stream's way: a harmonic costs a `sin` and a `cos` a sample, and a solve
    /// passes over its window several times). The same answer as `slide_ticks`, bit for bit,
    /// when they are.
    ///
    /// # Errors
    /// As [`slide_ticks`](Self::slide_ticks); `LengthMismatch` when a slice of corrections
    /// differs in length from its counts.
    #[allow(clippy::type_complexity)]
    pub fn slide_ticks_corrected(
        &self,
        ticks: &[i64],
        tick_period: T,
        counts: &[i64],
        corrections: &[T],
        prev: Option<(&EncoderSlide<T>, &[i64], &[i64], &[T])>,
    ) -> Result<EncoderSlide<T>, Error> {
        if corrections.len() != counts.len() {
            return Err(Error::LengthMismatch { expected: counts.len(), got: corrections.len() });
        }
        if let Some((_, _, lc, lk)) = prev
            && lk.len() != lc.len()
        {
            return Err(Error::LengthMismatch { expected: lc.len(), got: lk.len() });
        }
        let prev = prev.map(|(p, lt, lc, lk)| (p, lt, lc, Corr::Given(lk)));
        self.slide(ticks, tick_period, counts, Corr::Given(corrections), prev)
    }

    #[allow(clippy::type_complexity)]
    fn slide(
        &self,
        ticks: &[i64],
        tick_period: T,
        counts: &[i64],
        corr: Corr<'_, T>,
        prev: Option<(&EncoderSlide<T>, &[i64], &[i64], Corr<'_, T>)>,
    ) -> Result<EncoderSlide<T>, Error> {
        let (period, k0, c0) = self.check_ticks(ticks, tick_period, counts)?;
        let (Some(&kl), Some(&cl)) = (ticks.last(), counts.last()) else {
            return Err(Error::TooFewSamples { needed: self.needed(), got: 0 });
        };
        let id =
            WindowId { period, first: (k0, c0), last: (kl, cl), sums: window_sums(ticks, counts) };
        if let Some((p, lt, lc, lk)) = prev {
            if lt.len() != lc.len() {
                return Err(Error::LengthMismatch { expected: lt.len(), got: lc.len() });
            }
            let entered = continues(p, lt, lc, ticks, counts, id.sums)?;
            let left = (lt, lc, lk);
            if let Some(next) = self.slide_update(id, p, left, (ticks, counts, corr), entered) {
                return Ok(next);
            }
        }
        let data = || relative(ticks, counts, period, (k0, c0), corr, self.inv_unit);
        let warm = prev.map(|p| &p.0.estimate);
        let (estimate, solved) = self.fit_state::<true, _, _>(&data, ticks.len(), c0, warm)?;
        Ok(EncoderSlide { estimate, solved, origin: (k0, c0), moved: 0, updated: false, id })
    }

    /// The window `id` (`window`: its ticks and counts) solved from `prev`'s derivatives
    /// updated by the `left` samples and the last `entered` of the window, or `None` where
    /// that does not apply (see [`slide_ticks`](Self::slide_ticks)).
    // not inlined into `slide_ticks`: its frame would add to the fallback solve's (on the
    // Cortex-M4F the update's stack grew by 584 B with both in one frame)
    #[inline(never)]
    fn slide_update(
        &self,
        id: WindowId<T>,
        prev: &EncoderSlide<T>,
        left: (&[i64], &[i64], Corr<'_, T>),
        window: (&[i64], &[i64], Corr<'_, T>),
        entered: usize,
    ) -> Option<EncoderSlide<T>> {
        let solved = prev.solved?;
        let ((left_ticks, left_counts, left_corr), (ticks, counts, corr)) = (left, window);
        let n = ticks.len();
        let common = n.checked_sub(entered)?;
        let moved = prev.moved + left_ticks.len();
        let fresh_frame = common == 0 || moved > n / 2 || prev.id.period != id.period;
        let newton = self.options.method == crate::estimate::Method::Newton;
        // with the scale held (calibrated, under the count law or below the small-window size)
        // a window's own solve is the fixed-scale fit, jointly only when the window is
        // inconsistent with the law: a joint solve slid on from such a window would keep
        // fitting the scale where the cold solve holds it (measured: 30 windows after a ramp
        // at another optimum than the host's cold solves, crates/sim/tests/stream_parity.rs)
        let held = matches!(self.noise, NoiseScale::Calibrated(_))
            && (self.counting || n < self.options.small_window);
        if fresh_frame
            || held != solved.held
            || matches!(self.noise, NoiseScale::Known(_))
            || !newton
        {
            return None;
        }
        // every sample relative to the frame's origin in i64 (the ticks increase from an
        // earlier window's first, so the last bounds them all)
        let (tk0, tc0) = prev.origin;
        ticks.last()?.checked_sub(tk0)?;
        for &c in counts.iter().chain(left_counts) {
            c.checked_sub(tc0)?;
        }
        let period = id.period;
        // this window's own frame, where the estimate is reported; a window the steady-window
        // gate refuses, or a plateau, is the cold path's (its closed form), before any pass of
        // the solve
        let own_data = || relative(ticks, counts, period, id.first, corr, self.inv_unit);
        let own = self.frame(&own_data, n, self.counting).ok()?;
        if self.law_variance(own.counted).is_some_and(|law| !steady::is_steady(own.trend, law, n))
            || Self::flat(&own, &own_data).is_some()
        {
            return None;
        }
        let left = (left_ticks, left_counts, left_corr);
        let window = (ticks, counts, corr);
        if held {
            self.slide_held(id, prev, &solved, &own, left, window, common)
        } else {
            self.slide_joint(id, prev, &solved, &own, left, window, common)
        }
    }

    /// [`slide_update`](Self::slide_update) of a joint solve (angle, slope and scale).
    // its own frame, beside `slide_held`'s rather than under it (the update's stack)
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn slide_joint(
        &self,
        id: WindowId<T>,
        prev: &EncoderSlide<T>,
        solved: &Solved<T>,
        own: &Frame<T>,
        left: (&[i64], &[i64], Corr<'_, T>),
        window: (&[i64], &[i64], Corr<'_, T>),
        common: usize,
    ) -> Option<EncoderSlide<T>> {
        let ((left_ticks, left_counts, left_corr), (ticks, counts, corr)) = (left, window);
        let n = ticks.len();
        let period = id.period;
        let moved = prev.moved + left_ticks.len();
        let data = || relative(ticks, counts, period, prev.origin, corr, self.inv_unit);
        let problem = self.joint_line(&data, solved.frame);
        let x = solved.x;
        let out = problem.sums_over(
            relative(left_ticks, left_counts, period, prev.origin, left_corr, self.inv_unit),
            x.x,
            x.y,
            x.z,
        )?;
        let new_ticks = ticks.get(common..)?;
        let new_counts = counts.get(common..)?;
        let inn = problem.sums_over(
            relative(new_ticks, new_counts, period, prev.origin, corr.tail(common), self.inv_unit),
            x.x,
            x.y,
            x.z,
        )?;
        let f0 = solved.f - out.f + inn.f;
        let g0 = solved.g - out.gradient() + inn.gradient();
        let h0 = solved.h - out.hessian() + inn.hessian();
        let sol = newton_from(&problem, &x, f0, &g0, &h0, &self.options.solver);
        let Some((sol, cov, _, true)) = joint_solution(&problem, sol) else {
            return None;
        };
        let lambda = solved.frame.lambda0 * sol.x.z.exp();
        let flags = Flags { warm_start: true, ..Flags::default() };
        let line = (sol.x.x, sol.x.y, cov.m11, cov.m12, cov.m22);
        let state = Solved::of(solved.frame, &sol)?;
        self.slid(id, prev, own, line, lambda, sol.report, flags, n, state, moved)
    }

    /// A slide's answer: the line `(a, b)` of the solve's frame (`state.frame`) with its
    /// covariance `(c_aa, c_ab, c_bb)` (scaled units) taken to this window's frame `own` (its
    /// angle at its own mean time, from its first count), assembled with the scale `lambda`,
    /// and the state kept for the next slide.
    // inlined into both slides: as a call of its own its frame sat on top of theirs, 160 B more
    // stack on the Cortex-M4F (4 100 B, over the 4 KiB budget)
    #[allow(clippy::too_many_arguments, clippy::inline_always)]
    #[inline(always)]
    fn slid(
        &self,
        id: WindowId<T>,
        prev: &EncoderSlide<T>,
        own: &Frame<T>,
        (xa, xb, m11, m12, m22): (T, T, T, T, T),
        lambda: T,
        report: Report<T>,
        flags: Flags,
        n: usize,
        state: Solved<T>,
        moved: usize,
    ) -> Option<EncoderSlide<T>> {
        // the line in the solve's frame: counts from the origin's at times from its tick
        let fo = state.frame;
        let (tk0, tc0) = prev.origin;
        let l0 = fo.lambda0;
        let slope = (fo.b_ls + l0 * xb) * fo.inv_th;
        let dt = count_to_real::<T>(id.first.0.wrapping_sub(tk0)) * id.period;
        let dc = count_to_real::<T>(id.first.1.wrapping_sub(tc0)) * self.inv_unit;
        // from the frame's mean time to this window's, and the angle there from its first count
        let delta = own.tbar + dt - fo.tbar;
        let theta = fo.a_ls + l0 * xa + slope * delta - dc;
        let c_aa = m11 * l0 * l0;
        let c_ab = m12 * l0 * l0 * fo.inv_th;
        let c_bb = m22 * l0 * l0 * fo.inv_th * fo.inv_th;
        let var_theta = c_aa + T::cst(2.0) * delta * c_ab + delta * delta * c_bb;
        // in this window's frame
        let a = (theta - own.a_ls) * own.inv_l0;
        let b = (slope * own.t_half - own.b_ls) * own.inv_l0;
        let var_b = c_bb * own.t_half * own.t_half;
        let mut est = self.assemble(own, a, b, var_theta, var_b, lambda, report, flags, id.first.1);
        // the likelihood in the solve's units
        est.rate.log_likelihood = -report.value - T::count(n) * (l0 * self.unit).ln();
        self.floor_counts(&mut est, own);
        Some(EncoderSlide {
            estimate: Self::checked(est).ok()?,
            solved: Some(state),
            origin: prev.origin,
            moved,
            updated: true,
            id,
        })
    }

    /// [`slide_update`](Self::slide_update) with the scale held (calibrated, under the count
    /// law): the fixed-scale fit's angle and slope, their derivatives updated by the samples
    /// that left and entered, then Newton in the previous frame from there, as the joint
    /// slide does: usually one pass over the window where the cold fixed-scale fit from its
    /// warm start makes two (crates/core/tests/sliding.rs: 1.2-1.7 passes a window against
    /// 2.1-2.7; on the Cortex-M4F the encoder's solve at rest 75 k -> 62 k instructions, at
    /// constant rate 74 k -> 59 k). `None`, for the cold path to decide, unless it converges on a
    /// positive-definite Hessian with counts consistent with the law (and off a line:
    /// `own.resid_var > 0`), as the cold fit's answer would be taken.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn slide_held(
        &self,
        id: WindowId<T>,
        prev: &EncoderSlide<T>,
        solved: &Solved<T>,
        own: &Frame<T>,
        left: (&[i64], &[i64], Corr<'_, T>),
        window: (&[i64], &[i64], Corr<'_, T>),
        common: usize,
    ) -> Option<EncoderSlide<T>> {
        let ((left_ticks, left_counts, left_corr), (ticks, counts, corr)) = (left, window);
        let n = ticks.len();
        let lambda = self.noise.value()?;
        if !(own.resid_var > T::zero()) {
            return None;
        }
        let period = id.period;
        let fo = solved.frame;
        let l = solved.x.z;
        let data = || relative(ticks, counts, period, prev.origin, corr, self.inv_unit);
        let base = self.joint_line(&data, fo);
        // the cold fit's problem (`fit_fixed`) in the previous window's frame
        let table = self.table.as_ref().filter(|t| fo.counted && t.fits(fo.inv_l0));
        let fixed = Line { fixed_l: l, l_min: l - T::one(), l_max: l + T::one(), table, ..base };
        let x = SVector::<T, 2>::new(solved.x.x, solved.x.y);
        let (mut g_out, mut h_out) = (SVector::<T, 2>::zeros(), SMatrix::<T, 2, 2>::zeros());
        let (mut g_in, mut h_in) = (SVector::<T, 2>::zeros(), SMatrix::<T, 2, 2>::zeros());
        let left_items =
            relative(left_ticks, left_counts, period, prev.origin, left_corr, self.inv_unit);
        let f_out = fixed.vgh2_over(left_items, x.x, x.y, &mut g_out, &mut h_out);
        let new_items = relative(
            ticks.get(common..)?,
            counts.get(common..)?,
            period,
            prev.origin,
            corr.tail(common),
            self.inv_unit,
        );
        let f_in = fixed.vgh2_over(new_items, x.x, x.y, &mut g_in, &mut h_in);
        if !(f_out.finite() && f_in.finite()) {
            return None;
        }
        let g_prev = SVector::<T, 2>::new(solved.g.x, solved.g.y);
        let h_prev =
            SMatrix::<T, 2, 2>::new(solved.h.m11, solved.h.m12, solved.h.m21, solved.h.m22);
        let f0 = solved.f - f_out + f_in;
        let g0 = g_prev - g_out + g_in;
        let h0 = h_prev - h_out + h_in;
        let sol = newton_from(&fixed, &x, f0, &g0, &h0, &self.options.solver).ok()?;
        if sol.report.termination != Termination::Converged || !Self::consistent(&sol.report, n) {
            return None;
        }
        let cov = sol.hessian.filter(|h| h.cholesky().is_some()).and_then(SMatrix::try_inverse);
        let cov =
            cov.filter(|c| crate::solver::all_finite(c) && crate::solver::all_finite(&sol.x))?;
        let flags = Flags { warm_start: true, scale_fixed: true, ..Flags::default() };
        let line = (sol.x.x, sol.x.y, cov.m11, cov.m12, cov.m22);
        let state = Solved::held(fo, &sol, l)?;
        let moved = prev.moved + left_ticks.len();
        self.slid(id, prev, own, line, lambda, sol.report, flags, n, state, moved)
    }

    /// The noise scale `lambda` the window's least-squares residual variance says, relative to
    /// the mixture (under the count law less the rounding's `1/12`); `None` when that is not
    /// finite and positive.
    fn residual_scale(&self, resid_var: T, counted: bool) -> Option<T> {
        let v = if counted { resid_var - self.rounding_variance() } else { resid_var };
        let l = v.sqrt() / self.mixture_sd;
        (l > T::zero() && l.finite()).then_some(l)
    }

    /// Least squares on the centred, scaled times: the frame of the ML fit.
    fn frame<I, F>(&self, data: &F, n: usize, counted: bool) -> Result<Frame<T>, Error>
    where
        I: Iterator<Item = (T, T)>,
        F: Fn() -> I,
    {
        let nf = T::count(n);
        let (mut st, mut sc, mut t_last, mut c_last) = (T::zero(), T::zero(), T::zero(), T::zero());
        for (t, c) in data() {
            st += t;
            sc += c;
            t_last = t;
            c_last = c;
        }
        let tbar = st / nf;
        let cbar = sc / nf;
        let t_half = T::cst(0.5) * t_last;
        let inv_th = t_half.recip();
        if !(t_half > T::zero() && inv_th.finite() && tbar.finite() && cbar.finite()) {
            return Err(Error::Degenerate { what: "the time span is not representable" });
        }
        // The slope is also summed about the chord (first to last sample, `s0` per time unit),
        // for the steady-window gate's closed form: those sums hold the window's bend and
        // noise, not its whole span. In f32 at 1.3 rad/s the span is 10^5 units, and the plain
        // sum of `tau (c - cbar)` lost 0.18 standard errors of the closed-form rate to rounding
        // (the firmware's check against f64). The likelihood's frame keeps the plain sum: its
        // rounding is not the same, and the toggling counts of a coarse encoder at sub-count
        // motion (flat likelihoods: where the solve stops depends on its start) moved by it
        // (docs/sweep's 4x-interpolation candidate at 1e-3 deg/s).
        let s0 = c_last * t_last.recip();
        let s0 = if s0.finite() { s0 } else { T::zero() };
        let (mut stt, mut stc, mut stc_chord) = (T::zero(), T::zero(), T::zero());
        for (t, c) in data() {
            let dt = t - tbar;
            let tau = dt * inv_th;
            stt += tau * tau;
            stc += tau * (c - cbar);
            stc_chord += tau * (c - cbar - s0 * dt);
        }
        let b_ls = stc / stt;
        let db = stc_chord / stt;
        let mut ss = T::zero();
        // the steady-window gate's trend, where a scale to judge it by is given
        let gate = self.options.steady_gate && self.noise.value().is_some();
        let mut sums = TrendSums::new();
        for (t, c) in data() {
            let tau = (t - tbar) * inv_th;
            let r = c - cbar - b_ls * tau;
            ss += r * r;
            if gate {
                sums.add(tau, r);
            }
        }
        let dof = if n > 2 { T::count(n - 2) } else { T::one() };
        let resid_var = ss / dof;
        let trend = if gate { sums.trend_variance(2).unwrap_or(T::zero()) } else { T::zero() };
        // a gated window's scatter about its fitted cubic: a ramp's is the law's, while a jump
        // or a dead reading (a fault, not a ramp) leaves its step in it
        let mut trend_scatter = T::zero();
        if let Some(law) = self.law_variance(counted)
            && !steady::is_steady(trend, law, n)
            && let Some(co) = sums.coefficients(4)
            && n > 4
        {
            let mut ss4 = T::zero();
            for (t, c) in data() {
                let tau = (t - tbar) * inv_th;
                let e = c - cbar - b_ls * tau - TrendSums::trend_at(&co, tau);
                ss4 += e * e;
            }
            trend_scatter = ss4 / T::count(n - 4);
        }
        if !(b_ls.finite() && resid_var.finite() && stt > T::zero()) {
            return Err(Error::Degenerate { what: "the window's counts are not representable" });
        }
        let lambda0 = match self.noise {
            NoiseScale::Known(l) => l,
            // under the count law the residuals hold the rounding too: the calibrated scale
            // is the better start, and without one the residuals less the rounding's 1/12
            NoiseScale::Calibrated(l) if counted => l,
            _ => self
                .residual_scale(resid_var, counted)
                .unwrap_or(self.noise.value().unwrap_or(T::one())),
        };
        Ok(Frame {
            n,
            tbar,
            inv_th,
            t_half,
            a_ls: cbar,
            b_ls,
            s0,
            db,
            lambda0,
            inv_l0: lambda0.recip(),
            sum_tau2: stt,
            resid_var,
            trend,
            trend_scatter,
            counted,
        })
    }

    /// The first value of a window of whole counts under the count law when every value
    /// equals it, bit for bit (a plateau, [`plateau`](Self::plateau)); `None` otherwise.
    /// Equal values leave residuals of their mean's rounding alone (`n eps |c|` at most), so
    /// only such a window is scanned, exactly: one pass, rarely taken.
    fn flat<I, F>(fr: &Frame<T>, data: &F) -> Option<T>
    where
        I: Iterator<Item = (T, T)>,
        F: Fn() -> I,
    {
        if !fr.counted {
            return None;
        }
        let (_, first) = data().next()?;
        let rounding = T::cst(2.0) * T::count(fr.n) * T::EPS * first.abs();
        let flat = fr.resid_var <= rounding * rounding && data().all(|(_, c)| c == first);
        flat.then_some(first)
    }

    /// `WHOLE`: the counts are whole numbers (the least-squares fallback's variance is then
    /// floored at `1/12`, the variance of rounding to whole counts); false for real-valued
    /// angles ([`estimate_real`](Self::estimate_real)).
    fn fit<const WHOLE: bool, I, F>(
        &self,
        data: &F,
        n: usize,
        first_count: i64,
        warm: Option<&EncoderEstimate<T>>,
    ) -> Result<EncoderEstimate<T>, Error>
    where
        I: Iterator<Item = (T, T)>,
        F: Fn() -> I,
    {
        self.fit_state::<WHOLE, I, F>(data, n, first_count, warm).map(|(e, _)| e)
    }

    /// [`fit`](Self::fit), and, when the joint ML fit gave the estimate, its frame and the
    /// likelihood's value and derivatives at the last point evaluated.
    fn fit_state<const WHOLE: bool, I, F>(
        &self,
        data: &F,
        n: usize,
        first_count: i64,
        warm: Option<&EncoderEstimate<T>>,
    ) -> Result<(EncoderEstimate<T>, Option<Solved<T>>), Error>
    where
        I: Iterator<Item = (T, T)>,
        F: Fn() -> I,
    {
        let fr = self.frame(data, n, WHOLE && self.counting)?;
        // a count that never changed: the band of lines inside its cell (`plateau`), not a solve
        if let Some(first) = Self::flat(&fr, data) {
            return self.plateau(&fr, first, first_count).map(|e| (e, None));
        }
        let problem = self.joint_line(data, fr);
        let k = self.counts_per_rad;
        // Warm start: the previous slope and scale; the angle from this window's LS pilot plus
        // the previous window's ML - LS angle correction (consecutive windows share most
        // samples, so the corrections are close; measured, this is nearer the new optimum than
        // either the LS angle or, for the slope, the same correction applied to the LS slope).
        // (not from a closed form of the steady-window gate: its line is no ML solve, and a
        // cold start is what the host's per-window solve makes)
        let warm_start = warm.filter(|w| !w.rate.flags.not_steady).and_then(|w| {
            let scale = k * fr.inv_l0;
            let a = (w.angle - w.ls_angle) * scale;
            let b = (w.rate.value * k * fr.t_half - fr.b_ls) * fr.inv_l0;
            let l = (w.rate.noise_scale * fr.inv_l0).ln();
            let l =
                if l.finite() && l > problem.l_min && l < problem.l_max { l } else { T::zero() };
            if a.finite() && b.finite() { Some((a, b, l)) } else { None }
        });
        let flags = Flags { warm_start: warm_start.is_some(), ..Flags::default() };
        // a window the line does not describe (a ramp: its angle bends by far more than the
        // law's noise) gets the least-squares line (crate::steady)
        if let Some(law) = self.law_variance(fr.counted)
            && !steady::is_steady(fr.trend, law, n)
        {
            return self.not_steady(&fr, law, flags, first_count).map(|e| (e, None));
        }
        let (a0, b0, l0) = warm_start.unwrap_or((-self.mixture_mean, T::zero(), T::zero()));
        // under the count law a calibrated scale is held: below a count the window's counts
        // say little about lambda (a window whose counts all fit a line inside their cells
        // drives it to 0), and the rate's information is the law's at the calibrated scale
        // (and below the small-window size, as for the uniform + Gaussian sensors)
        let fixed = match self.noise {
            NoiseScale::Known(_) => true,
            NoiseScale::Calibrated(_) => fr.counted || n < self.options.small_window,
            NoiseScale::Estimated => false,
        };
        if fixed {
            // counts exactly on a line (a count that does not move, say) determine only a band
            // of lines, and a joint fit's scale would collapse to 0 on them: flagged both ways
            let held = !matches!(self.noise, NoiseScale::Known(_));
            let on_a_line = held && !(fr.resid_var > T::zero());
            let flags = Flags { not_identifiable: on_a_line, scale_collapsed: on_a_line, ..flags };
            let est = self.fit_fixed::<WHOLE, I, F>(
                &problem,
                warm_start.map(|w| (w.0, w.1)),
                flags,
                first_count,
            );
            // a calibrated scale is held only while the window is consistent with it: counts
            // the law gives (on average) less than e^-INCONSISTENT_NATS are not what it
            // describes (a dead or jumping reading, counts toggling at sub-count motion, a bend
            // that has just begun, before the steady gate sees it), and the joint fit, whose
            // scale grows with them, reports what the window holds. (The least-squares line in
            // its place cost the MCU 0.2 M instructions less at worst, but fitted the coarse
            // encoder's toggling windows of docs/sweep 4 % worse: not taken.)
            let consistent = est.as_ref().is_ok_and(|(e, _)| Self::consistent(&e.rate.report, n));
            if !held || consistent || est.is_err() {
                return est;
            }
        }
        // (the joint fit of an inconsistent window starts from the scale of its residuals)
        let (fr, problem, a0, b0, l0) = if fixed {
            let l = self.residual_scale(fr.resid_var, fr.counted).unwrap_or(fr.lambda0);
            let lambda0 = l.max(fr.lambda0);
            let f2 = Frame { lambda0, inv_l0: lambda0.recip(), ..fr };
            (f2, self.joint_line(data, f2), -self.mixture_mean, T::zero(), T::zero())
        } else {
            (fr, problem, a0, b0, l0)
        };
        let sol = solve(&problem, &SVector::<T, 3>::new(a0, b0, l0), &self.options);
        match joint_solution(&problem, sol) {
            Some((sol, cov, _, true)) => {
                let solved = Solved::of(fr, &sol);
                let l0 = fr.lambda0;
                let lambda = l0 * sol.x.z.exp();
                let (va, vb) = (cov.m11 * l0 * l0, cov.m22 * l0 * l0);
                let mut est = self.assemble(
                    &fr,
                    sol.x.x,
                    sol.x.y,
                    va,
                    vb,
                    lambda,
                    sol.report,
                    flags,
                    first_count,
                );
                self.floor_counts(&mut est, &fr);
                Self::checked(est).map(|e| (e, solved))
            }
            other => {
                let at_floor = other.as_ref().is_some_and(|f| f.2);
                let flags =
                    Flags { scale_collapsed: at_floor, not_identifiable: !at_floor, ..flags };
                let est = if self.noise.value().is_some() {
                    self.fit_fixed::<WHOLE, I, F>(
                        &problem,
                        warm_start.map(|w| (w.0, w.1)),
                        flags,
                        first_count,
                    )
                    .map(|(e, _)| e)
                } else {
                    self.finish(self.least_squares::<WHOLE>(&fr, flags, first_count), &fr)
                };
                est.map(|e| (e, None))
            }
        }
    }

    /// A window of whole counts under the count law whose count never changed (a plateau):
    /// the rate 0, with the variance of the band of lines its cell admits.
    ///
    /// Every line that stays inside the cell over the window explains the counts equally well
    /// when the noise is far below a count: the likelihood is flat over the band, and where a
    /// solve stops on it, and the curvature there, say nothing (the stated standard error of
    /// such windows ranged over 1.5e-6 to 7.5e46 rad/s with the calibration's scale and with
    /// rounding at 1e-16, docs/coverage.md). The band: with `u`, `v` the line at the first and
    /// last sample (`tau = tau_0` and `tau_0 + 2`), the cell is `|u|, |v| <= h` (`h` half a
    /// count) and the slope `b = (v - u) / 2` per half-window; taken uniform over it (a flat
    /// prior, the count's phase in its cell being uniform), `Var b = h^2 / 6` whatever the
    /// times, and the angle at the mean time `((1 - w)^2 + w^2) h^2 / 3` (`w = -tau_0 / 2`).
    /// The noise blurs the cell's edges by the continuous scale `sigma` of the held law at
    /// the line's two ends: `sigma^2 / sum tau^2` more (`sigma^2 / n` for the angle). Where the
    /// noise is large enough that the likelihood is smooth, the observed information of the
    /// law at the cell's centre (the line flat there, every sample at the law's mean) is the
    /// right measure, and it is the smaller: the variance is the lesser of the two.
    ///
    /// Against the exact flat-prior variance of the slope (the likelihood integrated over the
    /// angle and slope, `crates/core/tests/plateau.rs`), this standard error is within
    /// 0.97-1.76x for one Gaussian of `sigma` 0.002-1 count over 3-1000 samples and for two
    /// two-component laws: never more than 3 % below, up to 1.76x above (at `sigma` 0.1 count
    /// over 1000 samples, where the noise has already kept the line further inside the cell
    /// than the band says; 2.1x at 3000).
    /// O(1) beyond the frame: the same on the MCU's stream, whose slides leave a plateau to
    /// the cold path.
    fn plateau(
        &self,
        fr: &Frame<T>,
        first: T,
        first_count: i64,
    ) -> Result<EncoderEstimate<T>, Error> {
        let nf = T::count(fr.n);
        let h = T::cst(0.5) * self.inv_unit;
        let h2 = h * h;
        let w = T::cst(0.5) * fr.tbar * fr.inv_th;
        let (band_b, band_a) =
            (h2 / T::cst(6.0), ((T::one() - w) * (T::one() - w) + w * w) * h2 / T::cst(3.0));
        let lambda = self.noise.value();
        let l = lambda.unwrap_or(T::one());
        // the held law's curvature at the cell's centre, every residual at its mean
        let (blur, curvature, ln_f) = match (lambda, UniformGauss::new(h)) {
            (Some(l), Ok(cell)) => {
                let sd = l * self.mixture_sd;
                let d = self.frame_mixture.count_derivs(l * self.mixture_mean, l, &cell);
                (sd * sd, -d.d_ee, d.ln_f)
            }
            // no held law: nothing to blur the band, no likelihood to report (as the
            // least-squares closed form's)
            _ => (T::zero(), T::zero(), -T::INF),
        };
        let smooth = |count: T| {
            let v = (curvature * count).recip();
            if curvature > T::zero() && v.finite() { v } else { T::INF }
        };
        let var_b = (band_b + blur / fr.sum_tau2).min(smooth(fr.sum_tau2));
        let var_a = (band_a + blur / nf).min(smooth(nf));
        let k = self.counts_per_rad;
        let flags =
            Flags { not_identifiable: true, scale_fixed: lambda.is_some(), ..Flags::default() };
        let rate = Estimate {
            value: T::zero(),
            variance: var_b / (fr.t_half * fr.t_half) / (k * k),
            variance_source: VarianceSource::ClosedForm,
            noise_scale: lambda.unwrap_or(T::zero()),
            log_likelihood: nf * (ln_f - self.unit.ln()),
            samples: fr.n,
            report: Report::not_run(),
            flags,
        };
        Self::checked(EncoderEstimate {
            rate,
            angle: (first - l * self.mixture_mean) / k,
            angle_variance: var_a / (k * k),
            time: fr.tbar,
            first_count,
            ls_rate: fr.b_ls * fr.inv_th / k,
            ls_angle: fr.a_ls / k,
        })
    }

    /// The joint problem in `(a', b', l')` over `data` in the frame `fr`.
    #[inline]
    fn joint_line<'a, I, F>(&'a self, data: &'a F, fr: Frame<T>) -> Line<'a, T, R, F>
    where
        I: Iterator<Item = (T, T)>,
        F: Fn() -> I,
    {
        let l_max = self.options.max_scale_ratio.ln();
        // half a count in the frame's units (counts over u lambda_0)
        let half = T::cst(0.5) * self.inv_unit;
        let cell = if fr.counted { UniformGauss::new(half * fr.inv_l0).ok() } else { None };
        Line {
            data,
            mix: &self.frame_mixture,
            fr,
            fixed_l: T::zero(),
            l_min: -l_max,
            l_max,
            cell,
            table: None,
        }
    }

    /// The fit with `lambda` fixed at its known or calibrated value.
    fn fit_fixed<const WHOLE: bool, I, F>(
        &self,
        problem: &Line<'_, T, R, F>,
        start: Option<(T, T)>,
        flags: Flags,
        first_count: i64,
    ) -> Result<(EncoderEstimate<T>, Option<Solved<T>>), Error>
    where
        I: Iterator<Item = (T, T)>,
        F: Fn() -> I,
    {
        let fr = problem.fr;
        let lambda = self.noise.value().unwrap_or(T::one());
        let l = (lambda * fr.inv_l0).ln();
        let flags = Flags { scale_fixed: true, ..flags };
        if !l.finite() {
            return self
                .finish(self.least_squares::<WHOLE>(&fr, flags, first_count), &fr)
                .map(|e| (e, None));
        }
        // the table is the law of this frame's held scale (`l` is then 0 to rounding)
        let table = self.table.as_ref().filter(|t| fr.counted && t.fits(fr.inv_l0));
        let fixed =
            Line { fixed_l: l, l_min: l - T::one(), l_max: l + T::one(), table, ..*problem };
        let (a0, b0) = start.unwrap_or((-l.exp() * self.mixture_mean, T::zero()));
        let Ok(sol) = solve(&fixed, &SVector::<T, 2>::new(a0, b0), &self.options) else {
            return self
                .finish(self.least_squares::<WHOLE>(&fr, flags, first_count), &fr)
                .map(|e| (e, None));
        };
        let l0 = fr.lambda0;
        let cov = sol.hessian.filter(|h| h.cholesky().is_some()).and_then(SMatrix::try_inverse);
        let Some(cov) = cov.filter(|c| crate::solver::all_finite(c)) else {
            return self
                .finish(self.least_squares::<WHOLE>(&fr, flags, first_count), &fr)
                .map(|e| (e, None));
        };
        let (va, vb) = (cov.m11 * l0 * l0, cov.m22 * l0 * l0);
        let mut est =
            self.assemble(&fr, sol.x.x, sol.x.y, va, vb, lambda, sol.report, flags, first_count);
        self.floor_counts(&mut est, &fr);
        // the solve's state, for the next window's slide (`slide_held`)
        Self::checked(est).map(|e| (e, Solved::held(fr, &sol, l)))
    }

    /// The least-squares closed form; with `WHOLE` (whole counts) its variance is floored at
    /// the rounding's `1/12`.
    fn least_squares<const WHOLE: bool>(
        &self,
        fr: &Frame<T>,
        flags: Flags,
        first_count: i64,
    ) -> EncoderEstimate<T> {
        let v = if WHOLE { fr.resid_var.max(self.rounding_variance()) } else { fr.resid_var };
        self.least_squares_with(fr, v, flags, first_count)
    }

    /// Whether a fixed-scale solve over `n` samples that ended with `report` is consistent with
    /// the held law: `-ln P` below [`INCONSISTENT_NATS`] a sample on average.
    fn consistent(report: &Report<T>, n: usize) -> bool {
        report.value / T::count(n) < T::cst(INCONSISTENT_NATS)
    }

    /// The calibrated or known law's variance of one value in the frame's unit (the rounding's
    /// `1/12` included under the count law); `None` with the scale estimated.
    fn law_variance(&self, counted: bool) -> Option<T> {
        if !self.options.steady_gate {
            return None;
        }
        let l = self.noise.value()?;
        let sd = l * self.mixture_sd;
        let rounding = if counted { self.rounding_variance() } else { T::zero() };
        Some(sd * sd + rounding)
    }

    /// The steady-window gate's closed form ([`crate::steady`]): the least-squares line, its
    /// slope summed about the window's chord, with the larger of the law's variance `law` and
    /// the window's scatter about its fitted cubic, flagged `not_steady`.
    fn not_steady(
        &self,
        fr: &Frame<T>,
        law: T,
        flags: Flags,
        first_count: i64,
    ) -> Result<EncoderEstimate<T>, Error> {
        let flags = Flags { not_steady: true, scale_fixed: true, ..flags };
        let v = law.max(fr.trend_scatter);
        let mut est = self.least_squares_with(fr, v, flags, first_count);
        est.rate.value = fr.chord_slope() / self.counts_per_rad;
        est.rate.variance_source =
            if v > law { VarianceSource::ClosedForm } else { VarianceSource::Expected };
        est.rate.noise_scale = self.noise.value().unwrap_or(T::zero());
        self.finish(est, fr)
    }

    /// The least-squares line with the variance `v` of one value (in the frame's unit).
    fn least_squares_with(
        &self,
        fr: &Frame<T>,
        v: T,
        flags: Flags,
        first_count: i64,
    ) -> EncoderEstimate<T> {
        let k = self.counts_per_rad;
        let nf = T::count(fr.n);
        let rate_var = v / fr.sum_tau2 / (fr.t_half * fr.t_half) / (k * k);
        let rate = Estimate {
            value: fr.b_ls * fr.inv_th / k,
            variance: rate_var,
            variance_source: VarianceSource::ClosedForm,
            noise_scale: T::zero(),
            log_likelihood: T::NAN,
            samples: fr.n,
            report: Report::not_run(),
            flags,
        };
        EncoderEstimate {
            rate: Estimate { log_likelihood: -T::INF, ..rate },
            angle: fr.a_ls / k,
            angle_variance: v / nf / (k * k),
            time: fr.tbar,
            first_count,
            ls_rate: fr.b_ls * fr.inv_th / k,
            ls_angle: fr.a_ls / k,
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn assemble(
        &self,
        fr: &Frame<T>,
        a: T,
        b: T,
        var_a: T,
        var_b: T,
        lambda: T,
        report: Report<T>,
        flags: Flags,
        first_count: i64,
    ) -> EncoderEstimate<T> {
        let k = self.counts_per_rad;
        let l0 = fr.lambda0;
        let b = on_line_slope(fr, b);
        let rate = Estimate {
            value: (fr.b_ls + l0 * b) * fr.inv_th / k,
            variance: var_b / (fr.t_half * fr.t_half) / (k * k),
            variance_source: VarianceSource::Observed,
            noise_scale: lambda,
            log_likelihood: -report.value - T::count(fr.n) * (l0 * self.unit).ln(),
            samples: fr.n,
            report,
            flags,
        };
        EncoderEstimate {
            rate,
            angle: (fr.a_ls + l0 * a) / k,
            angle_variance: var_a / (k * k),
            time: fr.tbar,
            first_count,
            ls_rate: fr.b_ls * fr.inv_th / k,
            ls_angle: fr.a_ls / k,
        }
    }

    /// The estimate as returned: its rate variance floored at the count-quantisation bound
    /// (with [`with_count_information`](Self::with_count_information)), then checked.
    #[inline]
    fn finish(
        &self,
        mut est: EncoderEstimate<T>,
        fr: &Frame<T>,
    ) -> Result<EncoderEstimate<T>, Error> {
        self.floor_counts(&mut est, fr);
        Self::checked(est)
    }

    /// The count-quantisation floor, in place.
    #[inline]
    fn floor_counts(&self, est: &mut EncoderEstimate<T>, fr: &Frame<T>) {
        if self.count_information > T::zero() && !fr.counted {
            let k = self.counts_per_rad;
            let th2 = fr.t_half * fr.t_half;
            let floor = (self.count_information * fr.sum_tau2 * th2).recip() / (k * k);
            if floor.finite() && floor > est.rate.variance {
                est.rate.variance = floor;
                est.rate.variance_source = VarianceSource::Expected;
            }
        }
    }

    fn checked(est: EncoderEstimate<T>) -> Result<EncoderEstimate<T>, Error> {
        let rate = est.rate.checked()?;
        Ok(EncoderEstimate { rate, ..est })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec::Vec;

    /// The integer checks decide as the converted times do, wherever they decide: windows of
    /// f32 and f64 spanning up to and past `1 / EPS` and `2 / EPS` ticks, with steps of 1 to 4
    /// ticks near the end, repeated and decreasing ticks, at periods of 1e-8 s to 1 s.
    #[test]
    fn integer_tick_checks_decide_as_the_converted_times() {
        fn run<T: Real>(enc: &Encoder<T, 1>) -> usize {
            let exact = (T::EPS.recip()).to_f64() as i64;
            let mut decided = 0;
            for &period in &[1e-8, 1e-3, 0.37, 1.0] {
                let period = T::cst(period);
                for &end in &[exact / 2, exact - 2, exact, exact + 5, 2 * exact - 7, 2 * exact + 3]
                {
                    for step in 1..=4_i64 {
                        for fault in 0..3 {
                            // 40 samples spread to `end`, the last ten `step` apart
                            let mut ticks: Vec<i64> =
                                (0..30).map(|i| 1_000 + i * ((end - 40 * step) / 30)).collect();
                            let last = *ticks.last().unwrap();
                            ticks.extend(
                                (1..=10).map(|i| last + (end - last - 10 * step) + i * step),
                            );
                            match fault {
                                1 => ticks[35] = ticks[34],
                                2 => ticks.swap(36, 37),
                                _ => {}
                            }
                            let counts: Vec<i64> = (0..ticks.len() as i64).collect();
                            let (k0, c0) = (ticks[0], counts[0]);
                            let slow = enc.check_ticks_converted(&ticks, &counts, period, k0, c0);
                            if let Some(fast) =
                                enc.check_ticks_exact(&ticks, &counts, period, k0, c0)
                            {
                                assert_eq!(fast, slow, "end {end} step {step} fault {fault}");
                                decided += 1;
                            }
                        }
                    }
                }
            }
            decided
        }
        let enc32 = Encoder::new(GaussMixture::<f32, 1>::gaussian(0.3).unwrap(), 1.0e5).unwrap();
        let enc64 = Encoder::new(GaussMixture::<f64, 1>::gaussian(0.3).unwrap(), 1.0e5).unwrap();
        // most windows are decided in integers (those below 2 / EPS with steps of 3 or more
        // above 1 / EPS, and every one below 1 / EPS)
        let (d32, d64) = (run(&enc32), run(&enc64));
        assert!(d32 > 150 && d64 > 150, "{d32} {d64}");
    }
}
