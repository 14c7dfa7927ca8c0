//! Maximum-likelihood location (and noise scale) of uniform + Gaussian samples.
//!
//! `y_i = mu + u_i + n_i`, `u ~ U(-d, d)` with `d` known, `n ~ N(0, sigma^2)`. This is the
//! likelihood of every sensor with a digital output (gyro, accelerometers; METHOD.md section 3);
//! the sensor modules map `mu = M g(omega) + b` to the rate. With `f` the density of
//! [`UniformGauss`] and `s = ln sigma`:
//!
//! ```text
//! L(mu, s) = sum_i ln f(y_i - mu; e^s)
//! Var(mu)  = [(-H)^{-1}]_{mu mu}   at the estimate (observed information)
//! ```
//!
//! Numerics (METHOD.md section 6):
//!
//! - The window is centred on its midrange `c` and scaled by `S = max(half-range, d)`, so the
//!   solver sees `x_i = (y_i - c)/S` in `[-1, 1]` whatever the units or the offset; `ln sigma`
//!   is fitted, not `sigma`, with a floor `sigma >= d / ratio`
//!   ([`FitOptions::with_scale_floor_ratio`]).
//! - Pilot (the "standard start"): the mean and `sigma^2 = var(y) - d^2/3` when the Gaussian
//!   part dominates (`sigma > d/3` by that moment); the midrange and, from the mean overshoot
//!   of the step, `sigma^2 = 4 d mean((|y - c| - d)+)`, when the uniform part does. A warm start (the previous window's
//!   estimate) replaces the pilot only in the second case: in the first the moments of the
//!   current window are already closer to its ML than any previous estimate.
//! - Collapse: if the range is below `2d`, every `mu` in `[max - d, min + d]` reaches the
//!   supremum `-N ln 2d` as `sigma -> 0`, so the joint ML does not exist. The same happens on
//!   the ridge of quantised outputs with one or two distinct levels. Then, with a calibrated
//!   `sigma`, the location is fitted with `sigma` fixed (a one-parameter ML, concave since `f` is
//!   log-concave); without one the closed form is the midrange with the uniform law's variance
//!   `2 d^2 / ((N+1)(N+2))` (continuous data), or the mean with the variance of a quantisation
//!   cell `(d^2 + r^2)/3` (`r` the half-range) when the window holds at most two distinct
//!   values.
//! - After the joint fit: a fit at the floor, a Hessian that is not positive definite, or a
//!   location/log-scale correlation above [`FitOptions::with_max_correlation`] is treated the
//!   same way.
//! - With `sigma` fixed, a window inside one step (range below `2d`) or with at most two levels
//!   leaves the likelihood flat between the edges (a plateau) and its observed information
//!   near zero; the variance is then capped by the closed form: `2 d^2/((N+1)(N+2))` plus the
//!   expected variance, or the quantisation cell.
//! - A digital output's window (every sample on the grid of its step `2d`, within 32 steps)
//!   is summed once per distinct value with its count ([`FitOptions::with_grouping`]); the
//!   passes evaluate four samples (or values) at a time through
//!   [`UniformGauss::sum_derivs`]'s straight-line kernel, bitwise equal to one at a time.
//! - Small windows (below [`FitOptions::with_small_window`]) with a calibrated `sigma` are fitted
//!   with `sigma` held at its calibrated value, and report the observed information of the
//!   location at it: a scale estimated from ten samples makes the interval too narrow (for a
//!   nearly Gaussian sensor, by Student's t: 0.88 coverage at N = 5), while the expected
//!   information, `sigma^2 / (N J(d/sigma))`, ignores what the window's values say about where
//!   the grid lies (a quantised output at constant rate: 0.99 coverage at N = 10).
//!
//! Known limitation: with `sigma` estimated and nothing calibrated, the uniform law's variance of
//! a collapsed window is honest only when `sigma` is well below the sample spacing `2d/N`; for
//! `sigma` comparable to it (h = 100 at N = 1000) it understates, and so does the midrange's
//! efficiency (docs/efficiency.md). A calibrated `sigma` removes both.

use nalgebra::{SMatrix, SVector};

use crate::Real;
use crate::error::{Error, positive};
use crate::estimate::{Estimate, FitOptions, Flags, Method, NoiseScale, VarianceSource};
#[cfg(feature = "bfgs")]
use crate::solver::bfgs;
use crate::solver::{Problem, Report, Solution, Termination, newton};
use crate::steady::{self, TrendSums};
use crate::uniform_gauss::{UgDerivs, UniformGauss};

/// ML location of uniform(+-d) + Gaussian(sigma) samples with known `d`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniformGaussLocation<T> {
    d: T,
    noise: NoiseScale<T>,
    options: FitOptions<T>,
    /// `J(d / sigma)` at the calibrated or known `sigma` (NaN without one): the quadrature
    /// runs once, at configuration, not in every small-window fit.
    j_cal: T,
}

/// Capacity of the grouped (quantised) form: windows whose samples fall on at most this many
/// consecutive steps of the output grid are summed once per distinct value (a power of two:
/// the grouping pass bins a step by its index modulo `GROUPS`).
pub const GROUPS: usize = 32;
const _: () = assert!(GROUPS.is_power_of_two());

/// Distinct values of a quantised window and their counts.
#[derive(Clone, Copy)]
struct Groups<T> {
    values: [T; GROUPS],
    counts: [T; GROUPS],
    len: usize,
}

/// Samples the grouping pass takes between its tests of the grid (continuous data fail the
/// first block, at a cost of at most this many samples).
const GRID_BLOCK: usize = 16;

/// One pass over a window that may be quantised: [`scan`]'s range and distinct values, and the
/// samples grouped by their position on the grid `first + k step` (`step = 2d`, the output step
/// of a digital sensor), if every sample lies on it (to 1e-6 of a step, or to the readings' own
/// rounding, `8 eps |y| / step` steps, where that is coarser: `f32`) within `GROUPS`
/// consecutive steps. `None` otherwise (and for a non-finite sample: [`scan`] reports it).
///
/// Each group keeps the exact value of its last sample and the groups are in increasing
/// order, so the grouped likelihood is the per-sample one with the terms of equal values
/// added first. The grid is anchored at the first sample, so that the range, the check and
/// the counts need one pass, not two; the test of each sample is accumulated without a
/// branch and checked once per `GRID_BLOCK` samples.
// its bins in a frame of their own, gone before the solver's frames (on the Cortex-M4F,
// inlined, they added 384 B to the update's stack)
#[inline(never)]
fn scan_grouped<T: Real>(y: &[T], step: T, g: &mut Groups<T>) -> Option<Scan<T>> {
    let &first = y.first()?;
    let inv = step.recip();
    if !first.finite() || !inv.finite() {
        return None;
    }
    // on the grid to 1e-6 of a step, or to the rounding of the readings themselves (in f32 an
    // output near 0.1 on a step of 1e-4 is only representable to about 1e-4 of a step)
    let reach = step * T::count(GROUPS);
    let scale = (first - reach).abs().max((first + reach).abs());
    let tol = T::cst(1e-6).max(T::cst(8.0) * T::EPS * scale * inv);
    let limit = T::count(GROUPS);
    // a sample k steps from the first goes to bin k mod GROUPS: over a window that spans fewer
    // than GROUPS steps (the only kind kept) no two steps share a bin
    let mut values = [T::zero(); GROUPS];
    // integer counts (an increment of the same bin by consecutive samples waits on the store
    // before it, and an integer add is a quarter of a floating-point one's latency), and two
    // sets of counts and of extremes, for even and odd samples, so that each sample waits on
    // the one two before it, not on its neighbour
    let mut counts = [[0_u32; GROUPS]; 2];
    let (mut min, mut max) = ([first; 2], [first; 2]);
    let mut take = |lane: usize, v: T, off_grid: &mut bool| {
        let k = (v - first) * inv;
        // round to nearest by the magic-number trick (no libm call, no float-to-integer
        // conversion): exact for |k| < 2^22, and the range test refuses anything beyond. A
        // NaN or infinite sample fails the test.
        let (kr, ki) = k.round_small();
        *off_grid |= !((k - kr).abs() <= tol && kr.abs() < limit);
        let i = (ki & (GROUPS as i32 - 1)) as usize;
        let cs = counts.get_mut(lane & 1).and_then(|c| c.get_mut(i));
        if let (Some(vs), Some(cs)) = (values.get_mut(i), cs) {
            *vs = v;
            *cs += 1;
        }
        // selects, not `min`/`max` (whose NaN handling costs four instructions each); a NaN
        // sample has failed the test above
        if let (Some(lo), Some(hi)) = (min.get_mut(lane & 1), max.get_mut(lane & 1)) {
            *lo = if v < *lo { v } else { *lo };
            *hi = if v > *hi { v } else { *hi };
        }
    };
    for block in y.chunks(GRID_BLOCK) {
        let mut off_grid = false;
        let mut pairs = block.chunks_exact(2);
        for pair in &mut pairs {
            for (lane, &v) in pair.iter().enumerate() {
                take(lane, v, &mut off_grid);
            }
        }
        for &v in pairs.remainder() {
            take(0, v, &mut off_grid);
        }
        if off_grid {
            return None;
        }
    }
    let [min_even, min_odd] = min;
    let [max_even, max_odd] = max;
    let min = if min_odd < min_even { min_odd } else { min_even };
    let max = if max_odd > max_even { max_odd } else { max_even };
    // the steps of the extremes (samples themselves, so as in the loop): fewer than GROUPS
    // apart, or the bins have wrapped
    let (k_lo, k_hi) =
        (((min - first) * inv).round_small().1, ((max - first) * inv).round_small().1);
    if k_hi - k_lo >= GROUPS as i32 {
        return None;
    }
    // the occupied bins, compacted to the front of `g` in increasing order (built in place:
    // the table is 2 x GROUPS values)
    g.len = 0;
    let [even, odd] = &counts;
    for k in k_lo..=k_hi {
        let i = (k & (GROUPS as i32 - 1)) as usize;
        let c = even.get(i)? + odd.get(i)?;
        if c > 0 {
            *g.counts.get_mut(g.len)? = T::count(c as usize);
            *g.values.get_mut(g.len)? = *values.get(i)?;
            g.len += 1;
        }
    }
    // three groups hold three distinct values; with fewer, count them exactly as `scan` does
    // (two readings one rounding apart share a group but not a value)
    if g.len >= 3 { Some(Scan { min, max, distinct: 3 }) } else { scan(y).ok() }
}

/// Steps from the first sample within which [`scan_grouped_wide`] groups (its step indices are
/// exact to `2^22`).
const WIDE_STEPS: f64 = (1 << 20) as f64;

/// The grouping of a window on the grid that spans [`GROUPS`] steps or more but holds at most
/// `GROUPS` distinct steps (a young ramp: the steady part's few codes and a handful of new
/// ones), after [`scan_grouped`] has refused it: the steps found by an open-addressed table of
/// `GROUPS` slots, then put in increasing order, so that the groups are what
/// [`scan_grouped`] makes of a narrower window (the last sample's exact value, in increasing
/// order). A sample is on the grid within `max(1e-6, 8 eps (|y| + |first|) / step)` steps
/// (the readings' own rounding, as there). `None` off the grid, beyond [`WIDE_STEPS`] or
/// with more than `GROUPS` distinct steps. A continuous window leaves at its second sample.
///
/// Measured on the Cortex-M4F (crates/firmware, the centripetal accelerometer in a ramp's
/// first milliseconds): each of the joint fit's passes then costs `GROUPS` evaluations of the
/// kernel rather than 128.
// a frame of its own, gone before the solver's, as `scan_grouped`'s
#[inline(never)]
fn scan_grouped_wide<T: Real>(y: &[T], step: T, g: &mut Groups<T>) -> Option<Scan<T>> {
    let &first = y.first()?;
    let inv = step.recip();
    if !first.finite() || !inv.finite() {
        return None;
    }
    let eps8 = T::cst(8.0) * T::EPS * inv;
    let floor = T::cst(1e-6);
    let limit = T::cst(WIDE_STEPS);
    let first_abs = first.abs();
    let mut keys = [0_i32; GROUPS];
    let mut counts = [0_u32; GROUPS];
    let mut values = [T::zero(); GROUPS];
    let (mut min, mut max) = (first, first);
    for &v in y {
        let k = (v - first) * inv;
        let (kr, ki) = k.round_small();
        let tol = floor.max(eps8 * (v.abs() + first_abs));
        // a NaN or infinite sample fails here
        if !((k - kr).abs() <= tol && kr.abs() < limit) {
            return None;
        }
        min = if v < min { v } else { min };
        max = if v > max { v } else { max };
        let mut slot = (ki as usize) & (GROUPS - 1);
        let mut placed = false;
        for _ in 0..GROUPS {
            let (Some(key), Some(c), Some(val)) =
                (keys.get_mut(slot), counts.get_mut(slot), values.get_mut(slot))
            else {
                return None;
            };
            if *c == 0 || *key == ki {
                *key = ki;
                *c += 1;
                *val = v;
                placed = true;
                break;
            }
            slot = (slot + 1) & (GROUPS - 1);
        }
        if !placed {
            return None;
        }
    }
    // the occupied slots in increasing order of their steps (insertion sort of at most
    // GROUPS), into the front of `g`
    let mut order = [0_u8; GROUPS];
    let mut len = 0;
    for (i, &c) in counts.iter().enumerate() {
        if c == 0 {
            continue;
        }
        let key = *keys.get(i)?;
        let mut j = len;
        while j > 0 && *keys.get(usize::from(*order.get(j - 1)?))? > key {
            *order.get_mut(j)? = *order.get(j - 1)?;
            j -= 1;
        }
        *order.get_mut(j)? = i as u8;
        len += 1;
    }
    g.len = 0;
    for &i in order.get(..len)? {
        let i = usize::from(i);
        *g.counts.get_mut(g.len)? = T::count(*counts.get(i)? as usize);
        *g.values.get_mut(g.len)? = *values.get(i)?;
        g.len += 1;
    }
    if g.len >= 3 { Some(Scan { min, max, distinct: 3 }) } else { scan(y).ok() }
}

/// A starting point: location and (if known) the noise scale, in the data's units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Start<T> {
    /// The location.
    pub location: T,
    /// The noise scale `sigma`, if a previous fit gave one.
    pub sigma: Option<T>,
}

/// What one pass over the window found.
struct Scan<T> {
    min: T,
    max: T,
    /// Distinct values seen, capped at 3.
    distinct: u8,
}

fn scan<T: Real>(y: &[T]) -> Result<Scan<T>, Error> {
    let mut it = y.iter().copied().enumerate();
    let Some((_, first)) = it.next() else {
        return Err(Error::TooFewSamples { needed: 1, got: 0 });
    };
    if !first.finite() {
        return Err(Error::NonFiniteSample { index: 0 });
    }
    let mut s = Scan { min: first, max: first, distinct: 1 };
    let mut second: Option<T> = None;
    for (i, v) in it {
        if !v.finite() {
            return Err(Error::NonFiniteSample { index: i });
        }
        s.min = s.min.min(v);
        s.max = s.max.max(v);
        if s.distinct < 3 && v != first {
            match second {
                None => {
                    second = Some(v);
                    s.distinct = 2;
                }
                Some(w) if w != v => s.distinct = 3,
                Some(_) => {}
            }
        }
    }
    Ok(s)
}

/// The window in solver coordinates `x = (y - c) * inv_s`.
#[derive(Clone, Copy)]
struct Scaled<'a, T> {
    y: &'a [T],
    c: T,
    s: T,
    inv_s: T,
    /// `d / s`.
    d: T,
    law: UniformGauss<T>,
    /// Borrowed, so the solver's problem structs stay small (the table is 2 x GROUPS values).
    groups: Option<&'a Groups<T>>,
}

impl<T: Real> Scaled<'_, T> {
    fn x(&self, y: T) -> T {
        (y - self.c) * self.inv_s
    }

    /// Calls `f(y, weight)` once per sample, or once per distinct value with its count.
    #[inline]
    fn each(&self, mut f: impl FnMut(T, T)) {
        match self.groups {
            Some(g) => {
                for (&v, &c) in g.values.iter().zip(&g.counts).take(g.len) {
                    f(v, c);
                }
            }
            None => {
                for &y in self.y {
                    f(y, T::one());
                }
            }
        }
    }

    /// Calls `f(derivs, weight)` for every sample (or distinct value) at location `m`, in
    /// order, through [`UniformGauss::for_each_derivs`] (four at a time where it can).
    #[inline]
    fn each_derivs(&self, m: T, sigma: T, f: impl FnMut(&UgDerivs<T>, T)) {
        if let Some(g) = self.groups {
            let items = g.values.iter().zip(&g.counts).take(g.len);
            self.law.for_each_derivs(items.map(|(&v, &c)| (self.x(v) - m, c)), sigma, f);
        } else {
            let items = self.y.iter().map(|&y| (self.x(y) - m, T::one()));
            self.law.for_each_derivs(items, sigma, f);
        }
    }
}

/// Minus the log-likelihood in `(m, ln sigma)`, scaled coordinates.
struct Joint<'a, T> {
    w: Scaled<'a, T>,
    l_min: T,
    l_max: T,
    /// Calibration prior on `ln sigma` (scaled units): centre and precision `1/sd^2`; a
    /// precision of 0 is no prior.
    prior: (T, T),
}

impl<T: Real> Joint<'_, T> {
    /// Minus the log-prior and its derivative and curvature in `l`.
    fn penalty(&self, l: T) -> (T, T, T) {
        let (c, p) = self.prior;
        if p > T::zero() {
            let dl = l - c;
            (T::cst(0.5) * p * dl * dl, p * dl, p)
        } else {
            (T::zero(), T::zero(), T::zero())
        }
    }
}

impl<T: Real> Problem<T, 2> for Joint<'_, T> {
    fn value(&self, p: &SVector<T, 2>) -> T {
        let (m, l) = (p.x, p.y);
        if !(l >= self.l_min && l <= self.l_max && m.finite()) {
            return T::INF;
        }
        // l is within [l_min, l_max] (a few units): the inline exponential
        let sigma = crate::fastmath::exp(l);
        let mut f = self.penalty(l).0;
        self.w.each(|y, c| f -= c * self.w.law.ln_pdf(self.w.x(y) - m, sigma));
        f
    }

    fn value_gradient_hessian(
        &self,
        p: &SVector<T, 2>,
        g: &mut SVector<T, 2>,
        h: &mut SMatrix<T, 2, 2>,
    ) -> T {
        let (m, l) = (p.x, p.y);
        if !(l >= self.l_min && l <= self.l_max && m.finite()) {
            return T::INF;
        }
        // l is within [l_min, l_max] (a few units): the inline exponential
        let sigma = crate::fastmath::exp(l);
        let (pf, pg, ph) = self.penalty(l);
        let (mut f, mut gm, mut gl) = (pf, T::zero(), pg);
        let (mut hmm, mut hml, mut hll) = (T::zero(), T::zero(), ph);
        self.w.each_derivs(m, sigma, |d, c| {
            f -= c * d.ln_f;
            gm += c * d.d_e;
            gl -= c * d.d_s;
            hmm -= c * d.d_ee;
            hml += c * d.d_es;
            hll -= c * d.d_ss;
        });
        *g = SVector::<T, 2>::new(gm, gl);
        *h = SMatrix::<T, 2, 2>::new(hmm, hml, hml, hll);
        f
    }
}

/// Minus the log-likelihood in `m` with `sigma` fixed, scaled coordinates.
struct Fixed<'a, T> {
    w: Scaled<'a, T>,
    sigma: T,
}

impl<T: Real> Problem<T, 1> for Fixed<'_, T> {
    fn value(&self, p: &SVector<T, 1>) -> T {
        let m = p.x;
        if !m.finite() {
            return T::INF;
        }
        let mut f = T::zero();
        self.w.each(|y, c| f -= c * self.w.law.ln_pdf(self.w.x(y) - m, self.sigma));
        f
    }

    fn value_gradient_hessian(
        &self,
        p: &SVector<T, 1>,
        g: &mut SVector<T, 1>,
        h: &mut SMatrix<T, 1, 1>,
    ) -> T {
        let m = p.x;
        if !m.finite() {
            return T::INF;
        }
        let (mut f, mut gm, mut hmm) = (T::zero(), T::zero(), T::zero());
        self.w.each_derivs(m, self.sigma, |d, c| {
            f -= c * d.ln_f;
            gm += c * d.d_e;
            hmm -= c * d.d_ee;
        });
        g.x = gm;
        h.x = hmm;
        f
    }
}

/// Points of the grid on which [`plateau_variance`] integrates the likelihood (odd: one at the
/// estimate).
const PLATEAU_GRID: usize = 129;

/// Nats below the largest value beyond which [`plateau_variance`] stops evaluating (the rest
/// of the grid holds under `PLATEAU_GRID e^-PLATEAU_CUT` of the mass: below half an ulp of
/// `f64`).
const PLATEAU_CUT: f64 = 48.0;

/// The variance whose normal 95 % interval has the width of the likelihood's own: the
/// half-width `h` of the interval about `m` that holds 95 % of the normalised likelihood of
/// `problem` (a flat prior over the location: at a grid phase that is not known, every phase
/// is as likely), as `(h / 1.96)^2`, in the problem's scaled units; `None` if the likelihood
/// is not finite on the grid. The grid spans `m +- half` in [`PLATEAU_GRID`] points.
///
/// For a window whose values sit on one or two levels of the output grid the likelihood is a
/// plateau with Gaussian edges, not a parabola: the observed information at the estimate says
/// nothing of its width, and the cell's uniform variance `d^2 / 3` makes the interval too wide
/// (the edges sharpen with every sample). This is what the window holds.
// a frame of its own: its grid of likelihoods is live only here, not below the rest of the
// fixed-scale fit's calls
#[inline(never)]
fn plateau_variance<T: Real>(problem: &Fixed<'_, T>, m: T, half: T) -> Option<T> {
    let mid = PLATEAU_GRID / 2;
    let step = half / T::count(mid);
    let at =
        |i: usize| -problem.value(&SVector::<T, 1>::new(m + step * (T::count(i) - T::count(mid))));
    let fine = |l: T| l < T::INF && !l.is_nan();
    let mut ll = [-T::INF; PLATEAU_GRID];
    let mut mx = at(mid);
    if !fine(mx) {
        return None;
    }
    *ll.get_mut(mid)? = mx;
    // outward from the estimate, each side until the likelihood is PLATEAU_CUT nats below its
    // largest value so far: it is log-concave in the location (a sum of logs of the uniform +
    // Gaussian density, a convolution of log-concave laws), so every point beyond lies lower
    // still, and those points hold less than 129 e^-48 = 2e-19 of the mass (left at 0)
    for side in [false, true] {
        for j in 1..=mid {
            let i = if side { mid + j } else { mid - j };
            let l = at(i);
            if !fine(l) {
                return None;
            }
            *ll.get_mut(i)? = l;
            if l > mx {
                mx = l;
            }
            if l < mx - T::cst(PLATEAU_CUT) {
                break;
            }
        }
    }
    if !mx.finite() {
        return None;
    }
    // the mass in place of the log-likelihood (one array of the grid on the stack, not two)
    let mut total = T::zero();
    for l in &mut ll {
        *l = (*l - mx).exp();
        total += *l;
    }
    let mass = ll;
    // outward from the estimate, pair by pair, to 95 % of the mass
    let target = T::cst(0.95) * total;
    let mut acc = mass.get(mid).copied().unwrap_or(T::zero());
    if acc >= target {
        let h = step * T::cst(0.5) * target / acc;
        return Some(h * h / T::cst(1.959_963_984_540_054 * 1.959_963_984_540_054));
    }
    for j in 1..=mid {
        let pair = mass.get(mid - j).copied().unwrap_or(T::zero())
            + mass.get(mid + j).copied().unwrap_or(T::zero());
        if acc + pair >= target {
            // the pair's cells span (j - 1/2, j + 1/2) steps: interpolate within them
            let frac = (target - acc) / pair;
            let h = step * (T::count(j) - T::cst(0.5) + frac);
            let z = T::cst(1.959_963_984_540_054);
            return Some(h * h / (z * z));
        }
        acc += pair;
    }
    None
}

/// Runs the configured solver; for BFGS one more pass gives the Hessian at the answer.
pub(crate) fn solve<T: Real, const P: usize, Q: Problem<T, P>>(
    problem: &Q,
    x0: &SVector<T, P>,
    options: &FitOptions<T>,
) -> Result<Solution<T, P>, Error> {
    match options.method {
        Method::Newton => newton(problem, x0, &options.solver),
        #[cfg(feature = "bfgs")]
        Method::Bfgs => {
            let mut sol = bfgs(problem, x0, &options.solver)?;
            let mut g = SVector::<T, P>::zeros();
            let mut h = SMatrix::<T, P, P>::zeros();
            let f = problem.value_gradient_hessian(&sol.x, &mut g, &mut h);
            sol.report.evaluations += 1;
            if f.finite() {
                sol.gradient = g;
                sol.hessian = Some(h);
                sol.report.value = f;
            }
            Ok(sol)
        }
    }
}

/// The inverse of a 2x2 symmetric positive-definite matrix's `(0, 0)` entry and the
/// correlation `h01 / sqrt(h00 h11)`; `None` unless positive definite and finite.
pub(crate) fn inv00_2x2<T: Real>(h: &SMatrix<T, 2, 2>) -> Option<(T, T)> {
    let (a, b, c) = (h.m11, h.m12, h.m22);
    let det = a * c - b * b;
    let ok = a > T::zero() && c > T::zero() && det > T::zero() && det.finite();
    if !ok {
        return None;
    }
    let v = c / det;
    let rho = b / (a.sqrt() * c.sqrt());
    if v.finite() && v > T::zero() { Some((v, rho)) } else { None }
}

impl<T: Real> UniformGaussLocation<T> {
    /// The estimator for half-width `d` (half the output step), with `sigma` estimated.
    ///
    /// # Errors
    /// `InvalidParameter { name: "half_width" }` unless `d` is finite and positive.
    pub fn new(d: T) -> Result<Self, Error> {
        Ok(Self {
            d: positive("half_width", d)?,
            noise: NoiseScale::Estimated,
            options: FitOptions::new(),
            j_cal: T::NAN,
        })
    }

    /// How `sigma` is treated.
    ///
    /// # Errors
    /// `InvalidParameter { name: "sigma" }` for a calibrated or known `sigma` that is not finite
    /// and positive.
    pub fn with_noise(mut self, noise: NoiseScale<T>) -> Result<Self, Error> {
        self.noise = noise.validated("sigma")?;
        self.j_cal = self
            .noise
            .value()
            .map_or(T::NAN, |s| crate::fisher::uniform_gauss_location(self.d / s));
        Ok(self)
    }

    /// The fit options.
    #[must_use]
    pub fn with_options(mut self, options: FitOptions<T>) -> Self {
        self.options = options;
        self
    }

    /// The half-width `d`.
    pub fn half_width(&self) -> T {
        self.d
    }

    /// How `sigma` is treated.
    pub fn noise(&self) -> NoiseScale<T> {
        self.noise
    }

    /// The fit options.
    pub fn options(&self) -> &FitOptions<T> {
        &self.options
    }

    /// The expected (Fisher-information) variance of the location from `n` samples at `sigma`.
    pub fn expected_variance(&self, sigma: T, n: usize) -> T {
        let j = if self.noise.value() == Some(sigma) && self.j_cal.finite() {
            self.j_cal
        } else {
            crate::fisher::uniform_gauss_location(self.d / sigma)
        };
        sigma * sigma / (T::count(n) * j)
    }

    /// Fits the location of `y` (and `sigma`, unless known), from `start` or the pilot.
    ///
    /// The [`Estimate`]'s `value` is the location in the units of `y`.
    ///
    /// # Errors
    /// `TooFewSamples` for an empty window, `NonFiniteSample` for a NaN or infinite sample,
    /// `Degenerate` when the answer is not representable (extreme scales: a variance that
    /// overflows).
    pub fn fit(&self, y: &[T], start: Option<Start<T>>) -> Result<Estimate<T>, Error> {
        self.fit_unchecked(y, start)?.checked()
    }

    fn fit_unchecked(&self, y: &[T], start: Option<Start<T>>) -> Result<Estimate<T>, Error> {
        if let Some(est) = self.not_steady(y) {
            return Ok(est);
        }
        // one pass for a quantised window (range, grid and counts), else the plain scan
        let mut groups =
            Groups { values: [T::zero(); GROUPS], counts: [T::zero(); GROUPS], len: 0 };
        let step = self.d + self.d;
        let grouped = if self.options.grouping {
            scan_grouped(y, step, &mut groups).or_else(|| scan_grouped_wide(y, step, &mut groups))
        } else {
            None
        };
        let (sc, table) = match grouped {
            Some(sc) => (sc, Some(&groups)),
            None => (scan(y)?, None),
        };
        let n = y.len();
        let half = T::cst(0.5);
        let c = half * sc.min + half * sc.max;
        let r = half * sc.max - half * sc.min;
        let s = r.max(self.d);
        let inv_s = s.recip();
        // d relative to the window's scale; negligible d is kept positive for the kernel
        let d_rel = (self.d * inv_s).max(T::EPS * T::EPS).min(T::one());
        let law = UniformGauss::new(d_rel)?;
        let w = Scaled { y, c, s, inv_s, d: d_rel, law, groups: table };
        // pilot moments in scaled units (once per distinct value when grouped)
        let mut sum = T::zero();
        w.each(|v, c| sum += c * w.x(v));
        let mean = sum / T::count(n);
        let mut ss = T::zero();
        w.each(|v, c| {
            let dv = w.x(v) - mean;
            ss += c * dv * dv;
        });
        let var = ss / T::count(n);
        let pilot = Pilot::new(&w, mean, var, r * inv_s, n, self.options.max_scale_ratio);
        let start = start.and_then(|st| {
            let m = (st.location - c) * inv_s;
            if !m.finite() {
                return None;
            }
            let l = st.sigma.and_then(|sg| {
                let l = (sg * inv_s).ln();
                if l.finite() && l > pilot.l_min && l < pilot.l_max { Some(l) } else { None }
            });
            Some((m, l))
        });
        // Where the Gaussian part dominates, the pilot moments are (nearly) the ML of this very
        // window, closer than the previous window's estimate: keep them.
        let start = start.filter(|_| !pilot.gaussian);
        let warm = start.is_some();
        let calibrated = self.noise.value().map(|sg| sg * inv_s);
        let flags = Flags { warm_start: warm, ..Flags::default() };

        // a known scale, or a calibrated one below the small-window size, is held fixed
        let quantised = sc.distinct <= 2 && n >= 3 || sc.distinct == 1 && n >= 2;
        if let NoiseScale::Known(_) = self.noise {
            let m0 = start.map(|s| s.0);
            return Ok(self.fit_fixed(&w, &pilot, calibrated, m0, flags, n, sc.distinct));
        }
        if matches!(self.noise, NoiseScale::Calibrated(_)) && n < self.options.small_window {
            // held at its calibration; the window's diagnosis as the joint fit would flag it
            let flags = Flags { not_identifiable: quantised, scale_collapsed: r < self.d, ..flags };
            let m0 = start.map(|s| s.0);
            return Ok(self.fit_fixed(&w, &pilot, calibrated, m0, flags, n, sc.distinct));
        }
        // a calibration prior on ln sigma: the joint maximum exists even for a range below 2d
        let prior = match (self.noise, self.options.scale_prior()) {
            (NoiseScale::Calibrated(sg), Some(sd)) => {
                let centre = (sg * inv_s).ln();
                let precision = (sd * sd).recip();
                if centre.finite() && precision.finite() { Some((centre, precision)) } else { None }
            }
            _ => None,
        };
        let collapsed = r < self.d && prior.is_none();
        if quantised || collapsed {
            let flags = Flags { scale_collapsed: collapsed, not_identifiable: quantised, ..flags };
            return Ok(self.fallback(&w, &pilot, calibrated, start.map(|s| s.0), flags, n, &sc));
        }
        let l_pilot = prior.map_or(pilot.l0, |p| p.0.max(pilot.l_min + T::ln_2()).min(pilot.l_max));
        let (m0, l0) = match start {
            Some((m, Some(l))) => (m, l),
            Some((m, None)) => (m, l_pilot),
            None => (pilot.m0, l_pilot),
        };
        let prior = prior.unwrap_or((T::zero(), T::zero()));
        let problem = Joint { w, l_min: pilot.l_min, l_max: pilot.l_max, prior };
        let sol = solve(&problem, &SVector::<T, 2>::new(m0, l0), &self.options);
        let fit = sol.ok().and_then(|sol| {
            let h = sol.hessian?;
            let (v, rho) = inv00_2x2(&h)?;
            let at_floor = sol.x.y < pilot.l_min + T::ln_2();
            let usable = matches!(
                sol.report.termination,
                Termination::Converged | Termination::LineSearchFailed | Termination::MaxIterations
            ) && sol.report.decrement < T::one();
            let fine = sol.x.x.finite() && sol.x.y.finite() && !at_floor && usable;
            Some((sol, v, rho, at_floor, fine))
        });
        match fit {
            Some((sol, v, rho, _, true)) if rho.abs() <= self.options.max_correlation => {
                let sigma = s * sol.x.y.exp();
                let mut variance = v * s * s;
                let mut source = VarianceSource::Observed;
                // with a calibration prior a window inside one step is fitted jointly; its
                // likelihood is a plateau in the location, capped as in the fixed-sigma fit
                if r < self.d
                    && let Some(sc) = self.noise.value()
                {
                    let nf = T::count(n);
                    let cap = T::cst(2.0) * self.d * self.d
                        / ((nf + T::one()) * (nf + T::cst(2.0)))
                        + self.expected_variance(sc, n);
                    if !(variance <= cap) && cap.finite() {
                        variance = cap;
                        source = VarianceSource::ClosedForm;
                    }
                }
                Ok(Estimate {
                    value: c + s * sol.x.x,
                    variance,
                    variance_source: source,
                    noise_scale: sigma,
                    // the data's log-likelihood, without the calibration prior
                    log_likelihood: -sol.report.value + problem.penalty(sol.x.y).0
                        - T::count(n) * s.ln(),
                    samples: n,
                    report: sol.report,
                    flags,
                })
            }
            other => {
                let at_floor = other.as_ref().is_some_and(|f| f.3);
                let flags =
                    Flags { scale_collapsed: at_floor, not_identifiable: !at_floor, ..flags };
                Ok(self.fallback(&w, &pilot, calibrated, start.map(|s| s.0), flags, n, &sc))
            }
        }
    }

    /// The steady-window gate ([`crate::steady`]): with a calibrated or known `sigma`, a window
    /// whose linear and quadratic trend (over the sample index) explains more than
    /// [`STEADY_RATIO`](crate::steady::STEADY_RATIO) times the law's variance `sigma^2 + d^2/3`
    /// is not a constant plus noise; it gets the mean (the window's average, whatever the
    /// trend) with the variance of a mean, `max(sigma^2 + d^2/3, s^2) / N`, `s^2` the scatter
    /// about the fitted trend (a ramp's is the law's; a jump's is not). `None` for a steady
    /// window, without a scale, with the gate off, or when the sums are not finite (the fit
    /// then reports what is wrong).
    fn not_steady(&self, y: &[T]) -> Option<Estimate<T>> {
        if !self.options.steady_gate {
            return None;
        }
        let sigma = self.noise.value()?;
        let n = y.len();
        let &y0 = y.first()?;
        if n < steady::MIN_SAMPLES {
            return None;
        }
        let to_tau = T::cst(2.0) / T::count(n - 1);
        let mut sums = TrendSums::on_grid(n)?;
        for (i, &v) in y.iter().enumerate() {
            sums.add_value(T::count(i) * to_tau - T::one(), v - y0);
        }
        let law = sigma * sigma + self.d * self.d / T::cst(3.0);
        let trend = sums.trend_variance(1)?;
        if steady::is_steady(trend, law, n) {
            return None;
        }
        // the scatter about the fitted trend, at least the law's: a ramp's is the law's, while a
        // jump (a fault, not a ramp) leaves its step in it, and its window says so
        let c = sums.coefficients(3)?;
        let mut ss = T::zero();
        for (i, &v) in y.iter().enumerate() {
            let e = v - y0 - TrendSums::trend_at(&c, T::count(i) * to_tau - T::one());
            ss += e * e;
        }
        let scatter = ss / T::count(n - 3);
        let nf = T::count(n);
        let value = y0 + sums.sum() / nf;
        let variance = law.max(scatter) / nf;
        let est = Estimate {
            value,
            variance,
            variance_source: if scatter > law {
                VarianceSource::ClosedForm
            } else {
                VarianceSource::Expected
            },
            noise_scale: sigma,
            log_likelihood: -T::INF,
            samples: n,
            report: Report::not_run(),
            flags: Flags { not_steady: true, scale_fixed: true, ..Flags::default() },
        };
        (value.finite() && variance > T::zero() && variance.finite()).then_some(est)
    }

    /// The closed form, or the fixed-`sigma` fit with a calibrated `sigma`.
    #[allow(clippy::too_many_arguments)]
    fn fallback(
        &self,
        w: &Scaled<'_, T>,
        pilot: &Pilot<T>,
        calibrated: Option<T>,
        m_start: Option<T>,
        flags: Flags,
        n: usize,
        sc: &Scan<T>,
    ) -> Estimate<T> {
        if calibrated.is_some() {
            return self.fit_fixed(w, pilot, calibrated, m_start, flags, n, sc.distinct);
        }
        self.closed_form(w, pilot, flags, n, sc.distinct)
    }

    fn closed_form(
        &self,
        w: &Scaled<'_, T>,
        pilot: &Pilot<T>,
        flags: Flags,
        n: usize,
        distinct: u8,
    ) -> Estimate<T> {
        let nf = T::count(n);
        let d = self.d;
        let s = w.s;
        let r = pilot.r * s;
        let few_levels = distinct <= 2 && n >= 2;
        let (value, variance) = if flags.scale_collapsed && !few_levels {
            // continuous data inside one step: midrange, uniform law
            (w.c, T::cst(2.0) * d * d / ((nf + T::one()) * (nf + T::cst(2.0))))
        } else if few_levels || distinct <= 3 {
            // quantised: the mean, with the variance of a quantisation cell
            (w.c + s * pilot.mean, (d * d + r * r) / T::cst(3.0))
        } else {
            // a ridge in continuous data: the mean with its own variance
            (w.c + s * pilot.mean, (pilot.var * s * s + d * d / T::cst(3.0)) / nf)
        };
        // a variance that overflows (a half-width near `T::MAX`) or underflows stays as it is:
        // `Estimate::checked` turns it into `Degenerate`, as everywhere else
        Estimate {
            value,
            variance,
            variance_source: VarianceSource::ClosedForm,
            noise_scale: T::zero(),
            log_likelihood: -nf * (d + d).ln(),
            samples: n,
            report: Report::not_run(),
            flags,
        }
    }

    /// The one-parameter ML with `sigma` fixed (scaled `sigma_rel`).
    ///
    /// On a plateau (continuous data inside one step, or one or two quantised levels) the
    /// likelihood is flat between the edges and the observed information is near zero; the
    /// variance is then capped by the closed-form law (uniform law plus the expected variance,
    /// or the quantisation cell).
    #[allow(clippy::too_many_arguments)]
    fn fit_fixed(
        &self,
        w: &Scaled<'_, T>,
        pilot: &Pilot<T>,
        sigma_rel: Option<T>,
        m_start: Option<T>,
        flags: Flags,
        n: usize,
        distinct: u8,
    ) -> Estimate<T> {
        let Some(sigma) = sigma_rel.filter(|s| s.finite() && *s > T::zero()) else {
            return self.closed_form(w, pilot, flags, n, distinct);
        };
        let flags = Flags { scale_fixed: true, ..flags };
        let h_rel = w.d / sigma;
        let m0 = m_start.unwrap_or(if h_rel > T::cst(3.0) { T::zero() } else { pilot.mean });
        let problem = Fixed { w: *w, sigma };
        let Ok(sol) = solve(&problem, &SVector::<T, 1>::new(m0), &self.options) else {
            return self.closed_form(w, pilot, flags, n, distinct);
        };
        let s = w.s;
        let m = if sol.x.x.finite() { sol.x.x } else { m0 };
        let info = sol.hessian.map_or(T::zero(), |h| h.x);
        let mut variance = s * s / info;
        let mut source = VarianceSource::Observed;
        let sigma_abs = sigma * s;
        let nf = T::count(n);
        let d = self.d;
        let r = pilot.r * s;
        let cell = (d * d + r * r) / T::cst(3.0);
        let cap = if distinct <= 2 && n >= 2 && !(variance < cell / T::cst(16.0)) {
            // the plateau's own width; the cell's uniform law if it cannot be integrated
            // over the plateau and its edges, but no wider than 10 of the observed standard
            // deviations, so that a sharp likelihood is resolved (it then gives the observed
            // variance back). Integrated only where the observed standard deviation is above a
            // quarter of the cell's: a sharper likelihood (many samples on two levels, a
            // constant rate's window of 128) is its parabola, and the integral (129 evaluations
            // of the window) would only give it back, at 400 k instructions on the MCU
            let mut half = pilot.r + w.d + T::cst(8.0) * sigma;
            let sd_obs = info.recip().sqrt();
            if info > T::zero() && sd_obs.finite() {
                half = half.min(T::cst(10.0) * sd_obs);
            }
            plateau_variance(&problem, m, half)
                .map(|v| v * s * s)
                .filter(|v| v.finite() && *v > T::zero())
                .unwrap_or(cell)
        } else if distinct <= 2 && n >= 2 {
            cell
        } else if r < d {
            T::cst(2.0) * d * d / ((nf + T::one()) * (nf + T::cst(2.0)))
                + self.expected_variance(sigma_abs, n)
        } else {
            T::INF
        };
        if !(variance <= cap) && cap.finite() {
            variance = cap;
            source = VarianceSource::ClosedForm;
        }
        if !(variance.finite() && variance > T::zero()) {
            let e = self.expected_variance(sigma_abs, n);
            if e.finite() && (e > variance || !variance.finite() || variance <= T::zero()) {
                variance = e;
                source = VarianceSource::Expected;
            }
        }
        if !(variance.finite() && variance > T::zero()) {
            variance = (d * d + r * r) / T::cst(3.0);
            source = VarianceSource::ClosedForm;
        }
        let ll = -sol.report.value - T::count(n) * s.ln();
        Estimate {
            value: w.c + s * m,
            variance,
            variance_source: source,
            noise_scale: sigma_abs,
            log_likelihood: if ll.finite() { ll } else { -T::INF },
            samples: n,
            report: sol.report,
            flags,
        }
    }
}

/// The standard start and the bounds on `ln sigma`, in scaled units.
struct Pilot<T> {
    mean: T,
    var: T,
    /// Half-range (scaled).
    r: T,
    m0: T,
    l0: T,
    l_min: T,
    l_max: T,
    /// The Gaussian part dominates (`var - d^2/3 > (d/3)^2`): the moments are near the ML.
    gaussian: bool,
}

impl<T: Real> Pilot<T> {
    fn new(w: &Scaled<'_, T>, mean: T, var: T, r: T, n: usize, ratio: T) -> Self {
        let d = w.d;
        let l_min = (d / ratio).ln();
        let l_max = T::cst(1e6).ln();
        let excess = var - d * d / T::cst(3.0);
        let third = T::cst(1.0 / 3.0);
        let gaussian = excess > (third * d) * (third * d);
        let (m0, sigma0) = if gaussian {
            (mean, excess.sqrt())
        } else {
            // uniform part dominates: the midrange, and sigma from the mean overshoot of the
            // step, E[(|e| - d)+] = sigma^2 / (4 d) (to within the Gaussian tail beyond 2h, which
            // is negligible on this branch, h >= 3), a moment of every sample outside the step;
            // the range's overshoot alone (one sample at each end) grows with N and started
            // Newton 1.2x (N = 128) to 1.9x (N = 1000) off at h = 10
            let nf = T::count(n);
            let spacing = T::cst(2.0) * d / (nf + T::one());
            let mut over = T::zero();
            w.each(|y, c| {
                let a = w.x(y).abs() - d;
                if a > T::zero() {
                    over += c * a;
                }
            });
            let s2 = T::cst(4.0) * d * over / nf;
            let sigma0 = if s2 > T::zero() { s2.sqrt() } else { (r - d + spacing).max(spacing) };
            (T::zero(), sigma0.max(spacing))
        };
        let l0 = sigma0.ln().max(l_min + T::ln_2()).min(l_max);
        let l0 = if l0.finite() { l0 } else { T::zero() };
        Self { mean, var, r, m0, l0, l_min, l_max, gaussian }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn groups() -> Groups<f64> {
        Groups { values: [0.0; GROUPS], counts: [0.0; GROUPS], len: 0 }
    }

    /// The wide grouping is the narrow one's where both apply (the same groups, in the same
    /// order), groups what the narrow one refuses for its span, and refuses more than `GROUPS`
    /// distinct steps, a sample off the grid and a NaN.
    #[test]
    fn wide_grouping_is_the_narrow_one_spread_out() {
        let step = 0.25;
        // narrow: both agree
        let y: std::vec::Vec<f64> =
            (0..100).map(|i| 3.0 + f64::from((i * 7) % 13) * step).collect();
        let (mut a, mut b) = (groups(), groups());
        assert!(scan_grouped(&y, step, &mut a).is_some());
        assert!(scan_grouped_wide(&y, step, &mut b).is_some());
        assert_eq!(a.len, b.len);
        assert_eq!(a.values[..a.len], b.values[..b.len]);
        assert_eq!(a.counts[..a.len], b.counts[..b.len]);
        // wide: 32 distinct steps over 1 000 steps, below and above the first sample
        let codes: std::vec::Vec<i32> = (0..32).map(|k| (k * 61) % 1000 - 500).collect();
        let y: std::vec::Vec<f64> =
            (0..128).map(|i| 3.0 + f64::from(codes[(i * 5) % 32]) * step).collect();
        let mut g = groups();
        assert!(scan_grouped(&y, step, &mut g).is_none());
        let sc = scan_grouped_wide(&y, step, &mut g).unwrap();
        assert_eq!(g.len, 32);
        assert!(g.values[..32].windows(2).all(|w| w[0] < w[1]), "increasing");
        assert_eq!(g.counts[..32].iter().sum::<f64>(), 128.0);
        let lo = y.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!((sc.min, sc.max), (lo, hi));
        assert_eq!((g.values[0], g.values[31]), (lo, hi));
        for (&v, &c) in g.values.iter().zip(&g.counts).take(32) {
            assert_eq!(c, y.iter().filter(|&&x| x == v).count() as f64);
        }
        // 33 distinct steps, off the grid, NaN: refused
        let mut y33 = y.clone();
        y33[7] = 3.0 + 700.0 * step;
        assert!(scan_grouped_wide(&y33, step, &mut g).is_none());
        let mut off = y.clone();
        off[9] += 0.01 * step;
        assert!(scan_grouped_wide(&off, step, &mut g).is_none());
        let mut nan = y;
        nan[3] = f64::NAN;
        assert!(scan_grouped_wide(&nan, step, &mut g).is_none());
    }

    /// The plateau's variance with the grid cut where the likelihood is `PLATEAU_CUT` nats
    /// down is the whole grid's, to 1e-12 relative: one and two levels, 2 to 1 000 samples,
    /// `d / sigma` from 0.3 to 30, the estimate anywhere on the plateau, half-widths from the
    /// plateau's own to 30 times it.
    #[test]
    fn the_plateaus_cut_grid_is_the_whole_grid() {
        fn whole(problem: &Fixed<'_, f64>, m: f64, half: f64) -> Option<f64> {
            let mid = PLATEAU_GRID / 2;
            let step = half / mid as f64;
            let ll: std::vec::Vec<f64> = (0..PLATEAU_GRID)
                .map(|i| {
                    -problem.value(&SVector::<f64, 1>::new(m + step * (i as f64 - mid as f64)))
                })
                .collect();
            let mx = ll.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let mass: std::vec::Vec<f64> = ll.iter().map(|l| (l - mx).exp()).collect();
            let total: f64 = mass.iter().sum();
            let target = 0.95 * total;
            let mut acc = mass[mid];
            let z2 = 1.959_963_984_540_054_f64.powi(2);
            if acc >= target {
                return Some((step * 0.5 * target / acc).powi(2) / z2);
            }
            for j in 1..=mid {
                let pair = mass[mid - j] + mass[mid + j];
                if acc + pair >= target {
                    return Some((step * (j as f64 - 0.5 + (target - acc) / pair)).powi(2) / z2);
                }
                acc += pair;
            }
            None
        }
        let mut worst = 0.0_f64;
        let mut cases = 0;
        for &n in &[2_usize, 10, 128, 1000] {
            for &h in &[0.3, 1.0, 3.0, 10.0, 30.0] {
                for &split in &[0.0, 0.1, 0.5] {
                    let d = 0.5;
                    let sigma = d / h;
                    let upper = (split * n as f64).round() as usize;
                    let y: std::vec::Vec<f64> =
                        (0..n).map(|i| if i < upper { 2.0 * d } else { 0.0 }).collect();
                    let law = UniformGauss::new(d).unwrap();
                    let w = Scaled { y: &y, c: 0.0, s: 1.0, inv_s: 1.0, d, law, groups: None };
                    let problem = Fixed { w, sigma };
                    for &m in &[0.0, 0.3 * d, d, 1.7 * d] {
                        for &k in &[1.0, 3.0, 30.0] {
                            let half = k * (2.0 * d + 8.0 * sigma);
                            let (a, b) =
                                (plateau_variance(&problem, m, half), whole(&problem, m, half));
                            match (a, b) {
                                (Some(a), Some(b)) => worst = worst.max((a - b).abs() / b),
                                (a, b) => assert_eq!(a.is_some(), b.is_some(), "n={n} h={h}"),
                            }
                            cases += 1;
                        }
                    }
                }
            }
        }
        assert_eq!(cases, 720);
        assert!(worst < 1e-12, "worst relative difference {worst:e}");
    }
}
