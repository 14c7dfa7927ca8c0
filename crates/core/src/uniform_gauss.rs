//! The uniform + Gaussian error law of a digital gyro or accelerometer.
//!
//! `e = u + n`, `u ~ U(-d, d)` (half the output step), `n ~ N(0, sigma^2)`. With `z = e/sigma`,
//! `h = d/sigma`:
//!
//! ```text
//! f(e; sigma) = [Phi(z + h) - Phi(z - h)] / (2d)
//! ```
//!
//! Every derivative is a moment of the *posterior* of the normalised Gaussian part
//! `w = (e - u)/sigma`, which is a standard normal truncated to `[z - h, z + h]`
//! (`s = ln sigma`):
//!
//! ```text
//! d ln f / de      = -E[w] / sigma
//! d ln f / ds      =  E[w^2] - 1
//! d2 ln f / de2    = (Var w - 1) / sigma^2
//! d2 ln f / de ds  = (2 E[w] - Cov(w, w^2)) / sigma
//! d2 ln f / ds2    =  Var(w^2) - 2 E[w^2]
//! ```
//!
//! Numerics (METHOD.md section 6). `f` is even in `e`, so with `u = |z|` the mass is that of
//! `[-u - h, h - u]`. The truncated-normal moments, with `alpha = u - h`, `beta = u + h`:
//!
//! - narrow intervals (`h < 0.1`, `u h < 1`): the 8-node Gauss-Legendre form of METHOD.md,
//!   whose central moments come out directly with no cancellation;
//! - `alpha <= 8` (the centre, the edges, the near tail; `h >= 0.1` here): the mass `P` and
//!   `rho = phi(alpha)/P` from the scaled function `erfcx` (a table: no exponential) and
//!   `E = exp(-2uh) = phi(beta)/phi(alpha)` (see `central_mass`: two inline exponentials, two
//!   table look-ups and one inline logarithm a sample, without a branch on the sign of
//!   `alpha`); then raw moments from Stein's recursion
//!   `E w^k = (k-1) E w^(k-2) + (alpha^(k-1) phi(alpha) - beta^(k-1) phi(beta)) / P`, with
//!   `alpha^k - beta^k E` through `1 - E` near the centre; every term is at most
//!   O(alpha^4) <= 4096, so the central moments lose at most ~12 bits, absolutely;
//! - `alpha > 8` (the far tail, and every wide interval with `h < 0.1`): `ln P` through
//!   [`ln_ndtr`](crate::special::ln_ndtr) split into its quadratic and scaled parts (the
//!   `x^2/2` terms of the two logs cancel exactly), and the moments of the scaled offset
//!   `t = alpha (w - alpha)`, O(1) however large alpha is, from the Laplace continued fraction
//!   of the Mills ratio (see `tail_moments`). Raw moments about 0 would cancel there
//!   (`Var w^2 = E w^4 - (E w^2)^2` loses `alpha^2` ulp: 1e-4 relative at `|z| = 1e6`,
//!   `h = 1e-6`) and overflow with `alpha^4`.
//!
//! Division by `sigma` is a multiplication by `1/sigma` (one division a sample).
//!
//! Accuracy against 50-digit references: `docs/accuracy.md` (`tests/kernel_vectors.rs`).

use crate::Real;
use crate::error::{Error, positive};
use crate::fastmath;
use crate::special::{
    FRAC_1_SQRT_2, LN_SQRT_2PI, erfcx_nonneg, ln_ndtr_split, log1mexp, narrow_moments,
};

/// `1 / sqrt(2 pi)`.
const FRAC_1_SQRT_2PI: f64 = 0.398_942_280_401_432_677_939_946_059_934_381_9;
/// `sqrt(2 / pi)`.
const SQRT_2_OVER_PI: f64 = 0.797_884_560_802_865_355_879_892_119_868_763_7;

/// The uniform(+-d) + Gaussian(sigma) law with known half-width `d`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniformGauss<T> {
    d: T,
    ln_2d: T,
}

/// `ln f` and its first and second derivatives in `e` and in `s = ln sigma`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UgDerivs<T> {
    /// `ln f(e; sigma)`.
    pub ln_f: T,
    /// `d ln f / de`.
    pub d_e: T,
    /// `d ln f / d ln sigma`.
    pub d_s: T,
    /// `d2 ln f / de2`.
    pub d_ee: T,
    /// `d2 ln f / de d ln sigma`.
    pub d_es: T,
    /// `d2 ln f / d (ln sigma)^2`.
    pub d_ss: T,
}

/// Division by `sigma` as a multiplication by `1/sigma` (one division a sample instead of
/// six), except where `1/sigma` overflows (a subnormal `sigma`), where it divides.
struct Scale<T> {
    sigma: T,
    inv: T,
}

impl<T: Real> Scale<T> {
    #[inline]
    fn new(sigma: T) -> Self {
        Self { sigma, inv: sigma.recip() }
    }

    /// `x / sigma`.
    #[inline]
    fn of(&self, x: T) -> T {
        if self.inv.finite() { x * self.inv } else { divide(x, self.sigma) }
    }
}

/// `x / sigma`, out of line: written inline in [`Scale::of`], the compiler computed the
/// division beside the multiplication on every use and selected one (both are pure), five
/// divisions a sample that the Cortex-M4F spends 14 cycles each on and that are almost never
/// wanted (only for a `sigma` whose reciprocal overflows); a call is not speculated.
#[cold]
#[inline(never)]
fn divide<T: Real>(x: T, sigma: T) -> T {
    x / sigma
}

/// Moments of `w` for `z = u >= 0`: `(ln P, m1, m2, var w, cov(w, w^2), var w^2)`.
struct Moments<T> {
    ln_p: T,
    m1: T,
    m2: T,
    var_w: T,
    cov_w_w2: T,
    var_w2: T,
}

impl<T: Real> UniformGauss<T> {
    /// The law with half-width `d` (half the quantisation step).
    ///
    /// # Errors
    /// `InvalidParameter { name: "half_width" }` unless `d` is finite and positive.
    pub fn new(d: T) -> Result<Self, Error> {
        let d = positive("half_width", d)?;
        Ok(Self { d, ln_2d: (d + d).ln() })
    }

    /// The half-width `d`.
    pub fn half_width(&self) -> T {
        self.d
    }

    /// `ln f(e; sigma)`. NaN for NaN `e` or a `sigma` that is not positive and finite; `-inf`
    /// for an infinite `e` (as for any `e` whose density underflows); the uniform law's value
    /// where `|e| / sigma` or `d / sigma` overflows.
    pub fn ln_pdf(&self, e: T, sigma: T) -> T {
        if !(sigma > T::zero()) || !sigma.finite() || e.is_nan() {
            return T::NAN;
        }
        if !e.finite() {
            return -T::INF;
        }
        let sc = Scale::new(sigma);
        if let Some(lim) = self.uniform_limit(e, sigma, &sc) {
            return lim.ln_f;
        }
        self.ln_mass(e.abs(), &sc) - self.ln_2d
    }

    /// Where `|e| / sigma` or `d / sigma` overflows `T` (sigma negligible against `e` or `d`:
    /// the law is the uniform one to working precision), the limits as `sigma -> 0`: inside
    /// the step `ln f = -ln 2d` with every derivative 0 (the Gaussian part is untruncated); at
    /// its edge `ln f = -ln 4d`; outside `ln f = -inf` and the far tail's limits (see
    /// [`derivs`](Self::derivs)). `None` when nothing overflows. (Fuzzing finding F1: the
    /// general path gave NaN there, `-inf - -inf`.)
    fn uniform_limit(&self, e: T, sigma: T, sc: &Scale<T>) -> Option<UgDerivs<T>> {
        let ae = e.abs();
        if sc.of(ae).finite() && sc.of(self.d).finite() {
            return None;
        }
        let z = T::zero();
        if ae < self.d {
            return Some(UgDerivs { ln_f: -self.ln_2d, d_e: z, d_s: z, d_ee: z, d_es: z, d_ss: z });
        }
        if ae == self.d {
            let ln_f = -self.ln_2d - T::ln_2();
            return Some(UgDerivs { ln_f, d_e: z, d_s: z, d_ee: z, d_es: z, d_ss: z });
        }
        Some(far_tail_limit(e, sigma))
    }

    /// `ln P = ln(Phi(z + h) - Phi(z - h))` for `ae = |e|`, the value alone.
    #[inline]
    fn ln_mass(&self, ae: T, sc: &Scale<T>) -> T {
        let u = sc.of(ae);
        let h = sc.of(self.d);
        if h < T::cst(0.1) && u * h < T::one() {
            let (ln_i, ..) = narrow_moments(u * h, h);
            return -T::cst(0.5) * u * u - T::cst(LN_SQRT_2PI) + h.ln() + ln_i;
        }
        let a = -sc.of(ae + self.d);
        let b = sc.of(self.d - ae);
        if -b <= T::cst(CENTRAL_ALPHA) {
            let (big_e, _) = exp_and_complement(T::cst(2.0) * u * h);
            return central_mass(-b, -a, big_e).0;
        }
        let (ra, qa) = ln_ndtr_split(a);
        let (rb, qb) = ln_ndtr_split(b);
        let dq = if qa > T::zero() && qb > T::zero() { T::cst(2.0) * u * h } else { qa - qb };
        rb - qb + log1mexp((ra - rb) - dq)
    }

    fn moments(&self, ae: T, sc: &Scale<T>) -> Moments<T> {
        let u = sc.of(ae);
        let h = sc.of(self.d);
        let uh = u * h;
        let half = T::cst(0.5);
        if h < T::cst(0.1) && uh < T::one() {
            let (ln_i, t1, c2, c3, c4) = narrow_moments(uh, h);
            let ln_p = -half * u * u - T::cst(LN_SQRT_2PI) + h.ln() + ln_i;
            // w = u + h t
            let m1 = u + h * t1;
            let h2 = h * h;
            let var_w = h2 * c2;
            let m2 = m1 * m1 + var_w;
            let cov_w_w2 = T::cst(2.0) * m1 * var_w + h2 * h * c3;
            let var_w2 = T::cst(4.0) * m1 * m1 * var_w
                + T::cst(4.0) * m1 * h2 * h * c3
                + h2 * h2 * fastmath::max(c4 - c2 * c2, T::zero());
            return Moments { ln_p, m1, m2, var_w, cov_w_w2, var_w2 };
        }
        // w is N(0,1) truncated to [alpha, beta] = [u - h, u + h].
        let alpha = sc.of(ae - self.d);
        let beta = sc.of(ae + self.d);
        if alpha <= T::cst(CENTRAL_ALPHA) {
            let (big_e, em) = exp_and_complement(uh + uh);
            let (ln_p, rho) = central_mass(alpha, beta, big_e);
            return stein_moments(ln_p, rho, big_e, em, alpha, beta, u, h);
        }
        let (ra, qa) = ln_ndtr_split(-beta);
        let (rb, qb) = ln_ndtr_split(-alpha);
        let dq = if qa > T::zero() && qb > T::zero() { T::cst(2.0) * uh } else { qa - qb };
        // delta = ln Q(beta) - ln Q(alpha), Q the upper tail
        let delta = (ra - rb) - dq;
        let ln_p = rb - qb + log1mexp(delta);
        // alpha > TAIL_ALPHA here
        tail_moments(alpha, beta, sc.of(self.d + self.d), delta, ln_p)
    }

    /// `ln f` with its first and second derivatives in `e` and `ln sigma`.
    ///
    /// All fields are NaN for NaN `e` or a `sigma` that is not positive and finite. For an
    /// infinite `e` they are the limits as `|e|` grows (the Gaussian tail's): `ln_f = -inf`,
    /// `d_e = -sign(e) inf`, `d_s = +inf`, `d_ee = -1 / sigma^2`, `d_es = sign(e) inf`,
    /// `d_ss = -inf`; only `d_ee` is finite (the estimators refuse non-finite samples before
    /// they get here).
    pub fn derivs(&self, e: T, sigma: T) -> UgDerivs<T> {
        if !(sigma > T::zero()) || !sigma.finite() || e.is_nan() {
            let n = T::NAN;
            return UgDerivs { ln_f: n, d_e: n, d_s: n, d_ee: n, d_es: n, d_ss: n };
        }
        if !e.finite() {
            return far_tail_limit(e, sigma);
        }
        let sc = Scale::new(sigma);
        if let Some(lim) = self.uniform_limit(e, sigma, &sc) {
            return lim;
        }
        self.assemble(&self.moments(e.abs(), &sc), e, sc.inv)
    }

    /// The derivatives from the moments of `w` at `|e|` (`inv_s = 1 / sigma`).
    #[inline]
    fn assemble(&self, m: &Moments<T>, e: T, inv_s: T) -> UgDerivs<T> {
        let sign = if e < T::zero() { -T::one() } else { T::one() };
        UgDerivs {
            ln_f: m.ln_p - self.ln_2d,
            d_e: -sign * m.m1 * inv_s,
            d_s: m.m2 - T::one(),
            d_ee: (m.var_w - T::one()) * inv_s * inv_s,
            d_es: sign * (T::cst(2.0) * m.m1 - m.cov_w_w2) * inv_s,
            d_ss: m.var_w2 - T::cst(2.0) * m.m2,
        }
    }

    /// [`derivs`](Self::derivs) of `LANES` values at once for the common case, bitwise equal
    /// to it lane by lane, or `None` when some lane needs another branch (the caller then
    /// evaluates that chunk with `derivs`).
    ///
    /// The mass and `rho` of `central_mass` written out as one straight-line body per lane,
    /// with selects for its cases and the inline `exp`, `ln` and `erfcx` without their range
    /// fallbacks, then the same `stein_moments` and `assemble` as `derivs`. (Calling
    /// `central_mass` itself, with those fallbacks and its rare-case branch, measured 1.4x
    /// slower per solve.) The lane conditions make the fallbacks unnecessary: `h >= 0.1` (never
    /// the narrow branch), `alpha <= 8`, both `erfcx` arguments below
    /// [`Real::ERFCX_ASYMPTOTIC`], both exponents within [`Real::EXP_INLINE_MAX`] (or past
    /// [`Real::EXP_NEG_ZERO`], where the exponential and its product are exactly 0), and not
    /// the rare `P < 1/8` case of `central_mass`. The compiler can then keep several samples in
    /// flight (and vectorise what it can) where the branchy general path runs one at a time.
    // inlined into the pass loop: a call per chunk copies the 24 results through memory
    #[inline(always)]
    // `&` between the lane conditions on purpose: no short-circuit branch in the loop body
    #[allow(clippy::needless_bitwise_bool, clippy::inline_always)]
    pub(crate) fn derivs_lanes(&self, e: &[T; LANES], sigma: T) -> Option<[UgDerivs<T>; LANES]> {
        let inv_s = sigma.recip();
        let h = self.d * inv_s;
        if !(sigma > T::zero() && inv_s.finite() && h >= T::cst(0.1) && h.finite()) {
            return None;
        }
        let half = T::cst(0.5);
        let r = T::cst(FRAC_1_SQRT_2);
        let lim_x = T::ERFCX_ASYMPTOTIC;
        let lim_e = T::EXP_INLINE_MAX;
        let zero_e = T::EXP_NEG_ZERO;
        let mut out = [UgDerivs::default(); LANES];
        let mut ok = true;
        for (o, &e) in out.iter_mut().zip(e) {
            let ae = e.abs();
            let u = ae * inv_s;
            let uh = u * h;
            let alpha = (ae - self.d) * inv_s;
            let beta = (ae + self.d) * inv_s;
            let two_uh = uh + uh;
            let am = fastmath::min(alpha, T::zero());
            let x_ga = half * am * am;
            // E is 0 past EXP_INLINE_MAX (`exp_and_complement`), and exp(-alpha^2/2) past
            // EXP_NEG_ZERO (libm's exponential in `central_mass`), and so is each one's product
            // with the erfcx it multiplies, whatever that erfcx's (clamped) argument: a step
            // many sigma wide at a small trial sigma (E = 0 for samples far from the centre,
            // exp(-alpha^2/2) = 0 near it)
            let e_zero = two_uh > lim_e;
            let g_zero = x_ga > zero_e;
            ok &= e.finite()
                & (alpha <= T::cst(CENTRAL_ALPHA))
                & ((alpha.abs() * r < lim_x) | g_zero)
                & ((x_ga <= lim_e) | g_zero);
            // exp_and_complement
            let big_e = if e_zero { T::zero() } else { fastmath::exp_in_range(-two_uh) };
            let em = T::one() - big_e;
            // central_mass
            let neg = alpha < T::zero();
            let a = crate::special::erfcx_piecewise(fastmath::min(alpha.abs() * r, lim_x));
            let b = big_e * crate::special::erfcx_piecewise(fastmath::min(beta * r, lim_x));
            // past the table (beta / sqrt 2 >= ERFCX_ASYMPTOTIC) `derivs` takes erfcx from its
            // asymptotic series; b enters only through a + b or a - b, and erfcx decreases, so
            // where b at the table's end is below a eps / 4 (under half an ulp of a, and of the
            // ulp below a) both round to a and the exact b does not matter
            let tiny_b = b < a * T::EPS * T::cst(0.25);
            ok &= (beta * r < lim_x) | e_zero | tiny_b;
            let ga = if g_zero {
                T::zero()
            } else {
                fastmath::exp_in_range(-fastmath::min(x_ga, lim_e))
            };
            let x = if neg { a + b } else { a - b };
            let c = half * ga * x;
            let y = if neg { T::one() - c } else { x };
            ok &= !(neg & (c > T::cst(COMPLEMENT_MAX))) & (y >= T::TINY);
            let offset = if neg { T::zero() } else { -half * alpha * alpha - T::ln_2() };
            let num = if neg { ga * T::cst(FRAC_1_SQRT_2PI) } else { T::cst(SQRT_2_OVER_PI) };
            let ln_p = offset + fastmath::ln_normal(y);
            let rho = num / y;
            let m = stein_moments(ln_p, rho, big_e, em, alpha, beta, u, h);
            *o = self.assemble(&m, e, inv_s);
        }
        if ok { Some(out) } else { None }
    }

    /// One likelihood pass: the sums over `e` of [`derivs`](Self::derivs) at one `sigma`,
    /// equal to adding `derivs(e_i, sigma)` in order (bitwise), through the same loop as the
    /// location estimators' passes (`for_each_derivs`: four samples at a time through a
    /// straight-line copy of the central branch wherever it applies).
    pub fn sum_derivs(&self, e: &[T], sigma: T) -> UgDerivs<T> {
        let mut acc = UgDerivs::default();
        self.for_each_derivs(e.iter().map(|&x| (x, T::one())), sigma, |d, _| {
            acc.ln_f += d.ln_f;
            acc.d_e += d.d_e;
            acc.d_s += d.d_s;
            acc.d_ee += d.d_ee;
            acc.d_es += d.d_es;
            acc.d_ss += d.d_ss;
        });
        acc
    }

    /// Calls `f(derivs(e, sigma), w)` for every `(e, w)` of `items`, in order: `LANES` at a
    /// time through [`derivs_lanes`](Self::derivs_lanes) where it applies, one by one through
    /// `derivs` elsewhere. The lane kernel is bitwise equal to `derivs`, so nothing depends on
    /// which path a chunk took.
    ///
    /// On targets without wide floating-point units (the Cortex-M4F: no SIMD, 32 single
    /// registers) the lane kernel costs instructions and flash instead of saving time, and
    /// every item goes through `derivs` (`LANE_PASS`).
    ///
    /// With the `std` feature on x86-64, a CPU with AVX2 (detected at run time) runs a copy
    /// of the loop compiled for it, where the four lanes go through 256-bit registers. No
    /// multiply-add is fused (Rust never contracts `a * b + c`), so both copies compute the
    /// same IEEE operations and give the same bits (test `wide_pass_is_bitwise_the_pass`).
    #[inline]
    pub(crate) fn for_each_derivs(
        &self,
        items: impl Iterator<Item = (T, T)>,
        sigma: T,
        f: impl FnMut(&UgDerivs<T>, T),
    ) {
        #[cfg(all(any(test, feature = "std"), target_arch = "x86_64"))]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: `for_each_derivs_avx2` needs AVX2 and nothing else; the CPU has it.
            #[allow(unsafe_code)]
            unsafe {
                self.for_each_derivs_avx2(items, sigma, f);
            }
            return;
        }
        self.for_each_derivs_baseline(items, sigma, f);
    }

    /// [`for_each_derivs`](Self::for_each_derivs) compiled for AVX2.
    #[cfg(all(any(test, feature = "std"), target_arch = "x86_64"))]
    #[target_feature(enable = "avx2")]
    fn for_each_derivs_avx2(
        &self,
        items: impl Iterator<Item = (T, T)>,
        sigma: T,
        f: impl FnMut(&UgDerivs<T>, T),
    ) {
        self.for_each_derivs_baseline(items, sigma, f);
    }

    /// The pass loop for the target's baseline instruction set (inlined into the AVX2 copy).
    #[inline(always)]
    #[allow(clippy::inline_always)]
    fn for_each_derivs_baseline(
        &self,
        items: impl Iterator<Item = (T, T)>,
        sigma: T,
        mut f: impl FnMut(&UgDerivs<T>, T),
    ) {
        if !LANE_PASS {
            for (e, w) in items {
                f(&self.derivs(e, sigma), w);
            }
            return;
        }
        let mut es = [T::zero(); LANES];
        let mut ws = [T::zero(); LANES];
        let mut k = 0;
        for (e, w) in items {
            if let (Some(es_k), Some(ws_k)) = (es.get_mut(k), ws.get_mut(k)) {
                *es_k = e;
                *ws_k = w;
            }
            k += 1;
            if k == LANES {
                k = 0;
                if let Some(ds) = self.derivs_lanes(&es, sigma) {
                    for (d, &w) in ds.iter().zip(&ws) {
                        f(d, w);
                    }
                } else {
                    for (&e, &w) in es.iter().zip(&ws) {
                        f(&self.derivs(e, sigma), w);
                    }
                }
            }
        }
        for (&e, &w) in es.iter().zip(&ws).take(k) {
            f(&self.derivs(e, sigma), w);
        }
    }

    /// Fisher information per sample for the location, `J(d/sigma) / sigma^2`
    /// (see [`fisher::uniform_gauss_location`](crate::fisher::uniform_gauss_location)).
    pub fn fisher_information(&self, sigma: T) -> T {
        crate::fisher::uniform_gauss_location(self.d / sigma) / (sigma * sigma)
    }
}

/// The limits as `|e| / sigma` grows past the step (the Gaussian tail's): `ln f = -inf`,
/// `d_e = -sign(e) inf`, `d_s = +inf`, `d_ee = -1 / sigma^2`, `d_es = sign(e) inf`,
/// `d_ss = -inf`.
fn far_tail_limit<T: Real>(e: T, sigma: T) -> UgDerivs<T> {
    let sign = if e < T::zero() { -T::one() } else { T::one() };
    let inf = T::INF;
    UgDerivs {
        ln_f: -inf,
        d_e: -sign * inf,
        d_s: inf,
        d_ee: -(sigma * sigma).recip(),
        d_es: sign * inf,
        d_ss: -inf,
    }
}

/// Moments of `w ~ N(0, 1)` truncated to `[alpha, beta] = [u - h, u + h]` from `ln P` and
/// `rho = phi(alpha) / P`, for `alpha <= TAIL_ALPHA`. Raw moments by
/// `E[w^k] = (k-1) E[w^(k-2)] + rho alpha^(k-1) - q beta^(k-1)`, with `q = phi(beta)/P = rho E`,
/// `E = exp(-2 u h)`: every term is O(alpha^k) here.
#[inline(always)]
#[allow(clippy::inline_always)]
fn stein_moments<T: Real>(
    ln_p: T,
    rho: T,
    big_e: T,
    em: T,
    alpha: T,
    beta: T,
    u: T,
    h: T,
) -> Moments<T> {
    let half = T::cst(0.5);
    let uh = u * h;
    let q = rho * big_e;
    let m1 = rho * em;
    let m2 = T::one() + rho * (alpha - big_e * beta);
    // alpha^k - beta^k E: near E = 1 (centre of the law, u h small) through the exact
    // alpha^k - beta^k and 1 - E = em, so that nothing cancels but em's own rounding;
    // elsewhere directly, multiplied out from rho and q so that beta^k never overflows.
    // Both forms are computed and one selected, without a branch (the lane kernel runs this
    // for four samples at once); the form not selected may overflow, and is discarded.
    let centre = big_e >= half && beta <= T::cst(40.0);
    let b2c = rho * (beta * beta * em - T::cst(4.0) * uh);
    let b3c = rho * (beta * beta * beta * em - T::cst(2.0) * h * (T::cst(3.0) * u * u + h * h));
    let b2o = rho * alpha * alpha - q * beta * beta;
    let b3o = rho * alpha * alpha * alpha - q * beta * beta * beta;
    let (b2, b3) = if centre { (b2c, b3c) } else { (b2o, b3o) };
    let m3 = T::cst(2.0) * m1 + b2;
    let m4 = T::cst(3.0) * m2 + b3;
    let var_w = fastmath::min(fastmath::max(m2 - m1 * m1, T::zero()), T::one());
    let cov_w_w2 = m3 - m1 * m2;
    let var_w2 = fastmath::max(m4 - m2 * m2, T::zero());
    Moments { ln_p, m1, m2, var_w, cov_w_w2, var_w2 }
}

/// Samples evaluated together by [`UniformGauss::derivs_lanes`].
pub(crate) const LANES: usize = 4;

/// Whether the passes go through the lane kernel: on 64-bit hosts (x86-64, AArch64).
const LANE_PASS: bool = cfg!(any(target_arch = "x86_64", target_arch = "aarch64"));

/// Up to this `alpha = |z| - h` (and off the narrow branch, so `h >= 0.1`) the mass and `rho`
/// come from [`central_mass`]; above it the far tail's scaled moments take over.
const CENTRAL_ALPHA: f64 = TAIL_ALPHA;

/// `(ln P, rho)` for `P = Phi(beta) - Phi(alpha)` and `rho = phi(alpha) / P`, with
/// `alpha = u - h <= CENTRAL_ALPHA`, `beta = u + h`, `h >= 0.1`, through the scaled function
/// `erfcx` (a table: no exponential) and `E = exp(-2 u h) = phi(beta) / phi(alpha)`, writing
/// `Q(x) = exp(-x^2 / 2) erfcx(x / sqrt 2) / 2` for the upper tail:
///
/// - `alpha >= 0`: `P = exp(-alpha^2 / 2) D / 2`, `D = erfcx(alpha/sqrt2) - E erfcx(beta/sqrt2)`,
///   so `ln P = -alpha^2/2 - ln 2 + ln D` and `rho = sqrt(2/pi) / D`. The difference loses at
///   most `1 / (1 - Q(alpha + 0.2) / Q(alpha)) <= 6.3` (Q is log-concave: the worst case is
///   `alpha = 0`), and `erfcx`'s relative condition is below 1, so the rounding of `alpha`
///   costs nothing beyond the `alpha^2 eps / 2 <= 32 eps` (absolute) of the quadratic term of
///   `ln P`.
/// - `alpha < 0`: `1 - P = Q(-alpha) + Q(beta) = exp(-alpha^2/2) [erfcx(-alpha/sqrt2)
///   + E erfcx(beta/sqrt2)] / 2`, a sum of positive terms, and `ln P = ln(1 - (1 - P))` while
///   `1 - P <= 7/8` ([`COMPLEMENT_MAX`]: the subtraction costs `P` at most a factor 8 in
///   relative precision, so `ln P` and `rho` are good to about `10 eps`, absolutely for
///   `ln P`, which is what a sum of log-likelihood terms needs); below that (possible only for
///   `h < 0.16`) `P = [erf(-alpha/sqrt2) + erf(beta/sqrt2)] / 2`, a sum of positive terms.
///
/// Both cases are computed by one straight-line sequence with selects (the sign of `alpha` is
/// a coin flip from sample to sample near the step's edge, so a branch would mispredict): one
/// inline exponential ([`fastmath::exp`]; `exp(0)` for `alpha >= 0`), two table look-ups, one
/// inline logarithm and one division; the caller adds one exponential for `E`.
#[inline]
fn central_mass<T: Real>(alpha: T, beta: T, big_e: T) -> (T, T) {
    let r = T::cst(FRAC_1_SQRT_2);
    let half = T::cst(0.5);
    let neg = alpha < T::zero();
    let a = erfcx_nonneg(alpha.abs() * r);
    let b = big_e * erfcx_nonneg(beta * r);
    // exp(-alpha^2 / 2) where alpha < 0, and exp(0) = 1 otherwise: no branch around the call
    // where the passes run four samples at a time (LANE_PASS, the 64-bit hosts, where the sign
    // of alpha would mispredict); where they run one at a time (the Cortex-M4F: a branch is a
    // cycle or two, the exponential about 30 instructions) the call only for alpha < 0, which
    // gives the same bits (`fastmath::exp(-0) = 1` exactly: test `exp_of_minus_zero_is_one`)
    let am = fastmath::min(alpha, T::zero());
    let ga = if LANE_PASS || neg { fastmath::exp(-half * am * am) } else { T::one() };
    // alpha < 0: 1 - P = ga (a + b) / 2; alpha >= 0: P = exp(-alpha^2 / 2) (a - b) / 2
    let x = if neg { a + b } else { a - b };
    let c = half * ga * x;
    if neg && c > T::cst(COMPLEMENT_MAX) {
        // P < 1/8 (possible only for a step narrower than about 0.32 sigma): 1 - c would
        // cancel, so the sum of two erf values instead
        let p = half * ((-alpha * r).erf() + (beta * r).erf());
        return (p.ln(), ga * T::cst(FRAC_1_SQRT_2PI) / p);
    }
    let y = if neg { T::one() - c } else { x };
    let offset = if neg { T::zero() } else { -half * alpha * alpha - T::ln_2() };
    let num = if neg { ga * T::cst(FRAC_1_SQRT_2PI) } else { T::cst(SQRT_2_OVER_PI) };
    (offset + fastmath::ln(y), num / y)
}

/// Up to this `1 - P` the central mass takes `P` as `1 - (1 - P)` (see [`central_mass`]);
/// above it, two `erf` calls. At 1/2 (before) the erf path declined one lane chunk in eight
/// of a continuous `d/sigma = 1` window (the solver's trial `sigma` makes the step narrower),
/// and the chunk's four samples went through the per-sample kernel.
const COMPLEMENT_MAX: f64 = 0.875;

/// `E = exp(-x)` and `1 - E` for `x >= 0`. `1 - E` is formed as the difference, so near
/// `x = 0` it is exact only absolutely (to `eps`), which is all the moments need: it enters
/// them multiplied by `rho <= 1` and the kernel is held to absolute accuracy there.
///
/// Past [`Real::EXP_INLINE_MAX`] (`E < 1e-304` in f64, `1.6e-38` in f32) `E` is taken as 0:
/// everything it enters is a sum with a term at least `1e300` times larger (`erfcx(alpha)`
/// beside `E erfcx(beta)`, `rho alpha^k` beside `rho E beta^k`, `1` beside `E`), so the
/// moments move by less than `1e-300` absolutely, and the lane kernel needs no subnormal
/// exponential (a step many sigma wide at a small trial sigma puts many samples there).
#[inline]
fn exp_and_complement<T: Real>(x: T) -> (T, T) {
    let e = if x > T::EXP_INLINE_MAX { T::zero() } else { fastmath::exp_in_range(-x) };
    (e, T::one() - e)
}

/// Above this `alpha = |z| - h` the moments are taken about `alpha` (see [`tail_moments`]):
/// the raw moments about 0 would cancel to `alpha^4 eps` and overflow with `alpha^4`.
const TAIL_ALPHA: f64 = 8.0;

/// `E[t^k]`, `k = 1..4`, of `t = x (w - x)` for `w ~ N(0, 1)` truncated to `[x, inf)`, `x >= 8`.
///
/// The ratios `r_k = E[t^k] / E[t^(k-1)]` satisfy `r_k = k / (1 + r_(k+1) / x^2)` (Stein's
/// identity; this is the Laplace continued fraction of the Mills ratio, scaled so that every
/// `r_k` is O(k)). Evaluated backwards from the recursion's fixed point at depth 24 (12 in
/// f32): relative error below 2e-16 for `x >= 8`. All terms are positive, so nothing cancels,
/// and `x^2` overflowing only makes `t` exponential (`r_k = k`).
fn tail_raw_moments<T: Real>(x: T) -> [T; 4] {
    let y = (x * x).recip();
    let depth: usize = if T::EPS > T::cst(1e-10) { 12 } else { 24 };
    let kp1 = T::count(depth + 1);
    // f32: from r = k + 1 (the fixed point as y -> 0, within y (k + 1) <= 13/64 relative of
    // it) instead of the fixed point itself, whose square root is libm's software sqrtf on the
    // Cortex-M4F (about 65 instructions, two a far-tail sample): each backward step multiplies
    // the starting error by about k y <= k/64, the twelve steps by below 1.3e-12, so r_1..r_4
    // move by below 3e-13 relative, 1/200 000 of f32's epsilon
    let mut r = if T::EPS > T::cst(1e-10) {
        kp1
    } else {
        (kp1 + kp1) / (T::one() + (T::one() + T::cst(4.0) * y * kp1).sqrt())
    };
    let mut rs = [T::zero(); 4];
    for k in (1..=depth).rev() {
        r = T::count(k) / (T::one() + y * r);
        if let Some(slot) = rs.get_mut(k.wrapping_sub(1)) {
            *slot = r;
        }
    }
    let n2 = rs[0] * rs[1];
    let n3 = n2 * rs[2];
    [rs[0], n2, n3, n3 * rs[3]]
}

/// Moments of `w ~ N(0, 1)` truncated to `[alpha, beta]` for `alpha > TAIL_ALPHA`, through the
/// scaled offset `t = alpha (w - alpha)` (O(1) whatever alpha): the one-sided moments of `t`
/// from `alpha`, minus those from `beta` weighted by `theta = Q(beta)/Q(alpha) = exp(delta)`,
/// over `1 - theta`; then central moments of `t`, and back to `w = alpha + t / alpha`. Here
/// `theta <= exp(-alpha L) <= e^-1.6` (`L = beta - alpha = 2h`, and `h >= 0.1` or `u h >= 1` on
/// the wide branch), so the division by `1 - theta` cannot amplify errors.
fn tail_moments<T: Real>(alpha: T, beta: T, big_l: T, delta: T, ln_p: T) -> Moments<T> {
    let mut n = tail_raw_moments(alpha);
    let theta = delta.exp();
    if theta > T::zero() {
        // E[t^k | w > beta] with t = alpha L + (alpha/beta) t', t' = beta (w - beta)
        let nb = tail_raw_moments(beta);
        let r = alpha / beta;
        let a1 = r * nb[0];
        let a2 = r * r * nb[1];
        let a3 = r * r * r * nb[2];
        let a4 = r * r * r * r * nb[3];
        let t1 = alpha * big_l;
        let t2 = t1 * t1;
        let t3 = t2 * t1;
        let (c3, c4, c6) = (T::cst(3.0), T::cst(4.0), T::cst(6.0));
        let mk = [
            t1 + a1,
            t2 + T::cst(2.0) * t1 * a1 + a2,
            t3 + c3 * t2 * a1 + c3 * t1 * a2 + a3,
            t3 * t1 + c4 * t3 * a1 + c6 * t2 * a2 + c4 * t1 * a3 + a4,
        ];
        let inv = (-delta.exp_m1()).recip();
        for (nk, mk) in n.iter_mut().zip(mk) {
            *nk = (*nk - theta * mk) * inv;
        }
    }
    let mu = n[0];
    let mu2 = mu * mu;
    let c2 = fastmath::max(n[1] - mu2, T::zero());
    let c3 = n[2] - T::cst(3.0) * mu * n[1] + T::cst(2.0) * mu2 * mu;
    let c4 = fastmath::max(
        n[3] - T::cst(4.0) * mu * n[2] + T::cst(6.0) * mu2 * n[1] - T::cst(3.0) * mu2 * mu2,
        T::zero(),
    );
    // w = alpha + s t, s = 1/alpha; products arranged so that alpha^2 never multiplies s^2
    let s = alpha.recip();
    let s2 = s * s;
    let m1 = alpha + mu * s;
    let ms = m1 * s;
    let var_w = c2 * s2;
    let cov_w_w2 = c3 * s2 * s + T::cst(2.0) * ms * c2 * s;
    let var_w2 = fastmath::max(c4 - c2 * c2, T::zero()) * s2 * s2
        + T::cst(4.0) * ms * c3 * s2
        + T::cst(4.0) * ms * ms * c2;
    let m2 = m1 * m1 + var_w;
    Moments { ln_p, m1, m2, var_w, cov_w_w2, var_w2 }
}

#[cfg(test)]
mod tests {

    #[test]
    fn overflowing_ratios_give_the_uniform_limit() {
        // fuzzing finding F1: NaN once |e| / sigma or d / sigma overflows
        let u = UniformGauss::new(1.0_f64).unwrap();
        assert_eq!(u.ln_pdf(1e300, 1e-10), f64::NEG_INFINITY);
        assert_eq!(u.ln_pdf(0.5, 1e-310), -(2.0_f64).ln());
        let d = u.derivs(-1e300, 1e-10);
        assert!(d.ln_f == f64::NEG_INFINITY && d.d_e == f64::INFINITY && !d.d_ee.is_nan());
        let f = UniformGauss::new(f32::MIN_POSITIVE).unwrap();
        assert_eq!(f.ln_pdf(-341.34375, f32::MIN_POSITIVE), f32::NEG_INFINITY);
        let big = UniformGauss::new(1e300_f64).unwrap();
        assert!((big.ln_pdf(0.5, 1e-10) + (2e300_f64).ln()).abs() < 1e-12);
    }
    use super::*;

    /// The six derivatives' bits, for bitwise comparisons (`==` would take -0 for 0 and
    /// refuse NaN for NaN).
    fn bits<T: Real>(x: &UgDerivs<T>) -> [u64; 6] {
        [x.ln_f, x.d_e, x.d_s, x.d_ee, x.d_es, x.d_ss].map(|v| v.to_f64().to_bits())
    }

    /// The lane kernel is an exact re-expression of `derivs`' central branch: every lane it
    /// accepts is bitwise equal to `derivs`, and it declines chunks that need another branch.
    fn lanes_match<T: Real>(d: T, sigmas: &[T], zs: &[f64]) -> (usize, usize) {
        let ug = UniformGauss::new(d).unwrap();
        let (mut taken, mut declined) = (0, 0);
        for &sigma in sigmas {
            for chunk in zs.chunks_exact(LANES) {
                let mut e = [T::zero(); LANES];
                for (x, &z) in e.iter_mut().zip(chunk) {
                    *x = T::cst(z) * sigma;
                }
                match ug.derivs_lanes(&e, sigma) {
                    Some(ds) => {
                        taken += 1;
                        for (dl, &x) in ds.iter().zip(&e) {
                            let ds = ug.derivs(x, sigma);
                            assert_eq!(
                                bits(dl),
                                bits(&ds),
                                "d={d:?} sigma={sigma:?} e={x:?}: {dl:?} vs {ds:?}"
                            );
                        }
                    }
                    None => declined += 1,
                }
            }
        }
        (taken, declined)
    }

    #[test]
    fn lane_kernel_is_bitwise_derivs() {
        // z = e / sigma over the centre, the edges and beyond, in a scrambled order so that
        // chunks mix signs of alpha and branches
        let zs: std::vec::Vec<f64> =
            (0..4000).map(|i| f64::from((i * 7919) % 4000) / 100.0 - 20.0 + 1e-3).collect();
        // d / sigma from 0.05 (narrow: always declined) to 300 (tails beyond the lanes' range)
        let sigmas = [20.0, 10.0, 2.0, 1.0, 0.5, 0.1, 0.01, 1.0 / 300.0];
        let (t64, n64) = lanes_match(1.0_f64, &sigmas, &zs);
        let s32: std::vec::Vec<f32> = sigmas.iter().map(|&s| s as f32).collect();
        let (t32, n32) = lanes_match(1.0_f32, &s32, &zs);
        // both paths exercised in both precisions
        assert!(t64 > 1000 && n64 > 1000, "{t64} taken, {n64} declined");
        assert!(t32 > 1000 && n32 > 1000, "{t32} taken, {n32} declined");
        // and declined for the cases it must not take
        let ug = UniformGauss::new(1.0_f64).unwrap();
        assert!(ug.derivs_lanes(&[0.0, 0.1, f64::NAN, 0.3], 1.0).is_none());
        assert!(ug.derivs_lanes(&[0.0, 0.1, 0.2, 0.3], 20.0).is_none()); // narrow, h = 0.05
        assert!(ug.derivs_lanes(&[0.0, 0.1, 0.2, 0.3], 0.0).is_none());
        assert!(ug.derivs_lanes(&[0.0, 0.1, 0.2, 1e3], 1.0).is_none()); // far tail
        // and taken where an exponential is exactly 0 (E and exp(-alpha^2/2): h = 300) or b
        // is below half an ulp of a past the erfcx table (h = 50, |e| from 0.1 to 0.4)
        for (es, sigma) in [([0.5, -0.5, 0.7, 0.9], 1.0 / 300.0), ([0.1, -0.2, 0.3, -0.4], 0.02)] {
            let lanes = ug.derivs_lanes(&es, sigma).expect("taken");
            for (l, &e) in lanes.iter().zip(&es) {
                assert_eq!(bits(l), bits(&ug.derivs(e, sigma)), "e = {e}, sigma = {sigma}");
            }
        }
    }

    /// Every item's six derivatives through the pass loop's baseline copy and its AVX2 copy.
    #[cfg(target_arch = "x86_64")]
    fn wide_matches<T: Real>(d: T, sigmas: &[T], zs: &[f64]) -> usize {
        let ug = UniformGauss::new(d).unwrap();
        let mut compared = 0;
        for &sigma in sigmas {
            let items = || zs.iter().map(|&z| (T::cst(z) * sigma, T::one()));
            let mut base = std::vec::Vec::new();
            ug.for_each_derivs_baseline(items(), sigma, |x, _| base.push(bits(x)));
            let mut wide = std::vec::Vec::new();
            // SAFETY: only called where the CPU has AVX2 (checked by the caller)
            #[allow(unsafe_code)]
            unsafe {
                ug.for_each_derivs_avx2(items(), sigma, |x, _| wide.push(bits(x)));
            }
            assert_eq!((base.len(), wide.len()), (zs.len(), zs.len()));
            for (i, (b, w)) in base.iter().zip(&wide).enumerate() {
                assert_eq!(b, w, "sigma = {sigma:?}, z = {}", zs[i]);
            }
            compared += base.len();
        }
        compared
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn wide_pass_is_bitwise_the_pass() {
        if !std::is_x86_feature_detected!("avx2") {
            std::eprintln!("no AVX2 on this CPU: the wide copy cannot run here, nothing compared");
            return;
        }
        // the same spread as `lane_kernel_is_bitwise_derivs` (lanes taken and declined,
        // remainders: 4001 items), and non-finite samples
        let mut zs: std::vec::Vec<f64> =
            (0..4000).map(|i| f64::from((i * 7919) % 4000) / 100.0 - 20.0 + 1e-3).collect();
        zs.extend([f64::NAN, f64::INFINITY, -f64::INFINITY, 0.0, -0.0]);
        let sigmas = [20.0, 10.0, 2.0, 1.0, 0.5, 0.1, 0.01, 1.0 / 300.0];
        assert_eq!(wide_matches(1.0_f64, &sigmas, &zs), sigmas.len() * zs.len());
        let s32: std::vec::Vec<f32> = sigmas.iter().map(|&s| s as f32).collect();
        assert_eq!(wide_matches(1.0_f32, &s32, &zs), sigmas.len() * zs.len());
    }

    #[test]
    fn sum_derivs_is_the_sum_of_derivs_in_order() {
        let ug = UniformGauss::new(0.7_f64).unwrap();
        // 1003 samples: chunks through the lanes, chunks declined (the far tail), a remainder
        let e: std::vec::Vec<f64> =
            (0..1003).map(|i| f64::from((i * 7919) % 1003) / 40.0 - 12.5).collect();
        for sigma in [0.05, 0.3, 1.0, 9.0] {
            let got = ug.sum_derivs(&e, sigma);
            let mut want = UgDerivs::default();
            for &x in &e {
                let d = ug.derivs(x, sigma);
                want.ln_f += d.ln_f;
                want.d_e += d.d_e;
                want.d_s += d.d_s;
                want.d_ee += d.d_ee;
                want.d_es += d.d_es;
                want.d_ss += d.d_ss;
            }
            assert_eq!(got, want, "sigma = {sigma}");
        }
    }

    #[test]
    fn exp_of_minus_zero_is_one() {
        // central_mass skips exp(-am^2 / 2) for alpha >= 0 (am = 0) on targets without the lane
        // pass: its value there, -0.5 * 0 * 0 = -0, must give exactly 1 (and so must +0)
        for x in [-0.5 * 0.0 * 0.0, 0.0_f64] {
            assert_eq!(fastmath::exp(x).to_bits(), 1.0_f64.to_bits());
            assert_eq!(fastmath::exp(x as f32).to_bits(), 1.0_f32.to_bits());
        }
    }

    #[test]
    fn f32_tail_moments_do_not_need_the_fixed_point() {
        // tail_raw_moments in f32 starts its backward recursion from k + 1: against the f64
        // moments (started from the fixed point, depth 24) within 8 f32 ulp over x from 8 to 1e4
        // (a dozen rounded steps, each damped; the start's own error is below 3e-13), and
        // against the same f32 recursion started from the fixed point within 1 ulp
        let from_fixed_point = |x: f32| -> [f32; 4] {
            let y = 1.0 / (x * x);
            let kp1 = 13.0_f32;
            let mut r = (kp1 + kp1) / (1.0 + (1.0 + 4.0 * y * kp1).sqrt());
            let mut rs = [0.0_f32; 4];
            for k in (1..=12_usize).rev() {
                r = f32::count(k) / (1.0 + y * r);
                if k <= 4 {
                    rs[k - 1] = r;
                }
            }
            let n2 = rs[0] * rs[1];
            let n3 = n2 * rs[2];
            [rs[0], n2, n3, n3 * rs[3]]
        };
        let (mut worst64, mut worst_start): (f64, f64) = (0.0, 0.0);
        let mut x = 8.0_f32;
        while x < 1e4 {
            let got = tail_raw_moments(x);
            let want = tail_raw_moments(f64::from(x));
            let alt = from_fixed_point(x);
            for k in 0..4 {
                let g = f64::from(got[k]);
                worst64 = worst64.max(((g - want[k]) / want[k]).abs() / f64::from(f32::EPSILON));
                let a = f64::from(alt[k]);
                worst_start = worst_start.max(((g - a) / a).abs() / f64::from(f32::EPSILON));
            }
            x *= 1.01;
        }
        assert!(worst64 <= 8.0, "f32 tail moments vs f64: {worst64} ulp");
        assert!(worst_start <= 1.0, "start k + 1 vs the fixed point: {worst_start} ulp");
        std::eprintln!(
            "tail moments f32: {worst64:.2} ulp from f64, {worst_start:.2} from the old start"
        );
    }

    #[test]
    fn rejects_bad_half_width() {
        assert!(UniformGauss::new(0.0_f64).is_err());
        assert!(UniformGauss::new(-1.0_f64).is_err());
        assert!(UniformGauss::new(f64::NAN).is_err());
        assert!(UniformGauss::new(f64::INFINITY).is_err());
    }

    #[test]
    fn density_integrates_to_one() {
        // Simpson over a range wide enough for every tail.
        for &(d, s) in &[(1.0_f64, 0.01), (1.0, 1.0), (0.001, 1.0), (2.0, 0.3)] {
            let ug = UniformGauss::new(d).unwrap();
            let lim = d + 12.0 * s;
            let n = 20000;
            let hstep = 2.0 * lim / f64::from(n);
            let mut acc = 0.0;
            for i in 0..=n {
                let x = -lim + f64::from(i) * hstep;
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                acc += w * ug.ln_pdf(x, s).exp();
            }
            acc *= hstep / 3.0;
            assert!((acc - 1.0).abs() < 1e-6, "d={d} s={s} integral={acc}");
        }
    }

    #[test]
    fn branches_meet_at_the_narrow_switch() {
        let ug = UniformGauss::new(1.0_f64).unwrap();
        // h = 0.1 exactly at sigma = 10: just below and just above the switch.
        for &e in &[0.0, 3.0, 50.0, 99.0] {
            let (s_lo, s_hi) = (10.0 * (1.0 + 1e-12), 10.0 * (1.0 - 1e-12));
            let lo = ug.derivs(e, s_lo);
            let hi = ug.derivs(e, s_hi);
            // first-order change across the tiny step in ln sigma, then the branch mismatch
            let ds = s_lo.ln() - s_hi.ln();
            let tol = |x: f64| 1e-12 * x.abs().max(1.0);
            assert!((lo.ln_f - hi.ln_f - lo.d_s * ds).abs() < tol(lo.ln_f), "e={e}");
            assert!((lo.d_s - hi.d_s - lo.d_ss * ds).abs() < 1e-9, "e={e} {lo:?} {hi:?}");
            assert!((lo.d_ee - hi.d_ee).abs() < 1e-9 * lo.d_ee.abs().max(1e-2), "e={e}");
        }
    }
}
