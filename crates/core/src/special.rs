//! Special functions of the normal law, stable in the far tails.
//!
//! - `erf`, `erfc`: from the `libm` crate (through [`Real`]).
//! - `erfcx(x) = exp(x^2) erfc(x)`: for `x >= 0` below [`Real::ERFCX_ASYMPTOTIC`] a table of
//!   32 polynomials of degree 8 in `t = 4/(4 + x)` (`scripts/gen_erfcx_table.py`, from mpmath;
//!   4.2 ulp in f64 on its check grid), no exponential and no `erfc`; for `x < 0`
//!   `2 exp(x^2) - erfcx(-x)`, with `exp(x^2)` from an exact split of `x^2` (Veltkamp); above
//!   [`Real::ERFCX_ASYMPTOTIC`] the asymptotic series
//!   `erfcx(x) = 1/(x sqrt(pi)) sum_k (-1)^k (2k-1)!! / (2x^2)^k` (ten terms) takes over.
//! - `ln_ndtr(x) = ln Phi(x)`: `ln1p(-erfcx(x/sqrt2) exp(-x^2/2) / 2)` above 0 (with
//!   `exp(-x^2/2)` from the exact split, so the upper tail keeps its relative precision),
//!   `ln(erfc(-x/sqrt2)/2)` on `[-1, 0]`, and `ln(erfcx(-x/sqrt2)/2) - x^2/2` below -1 (no
//!   underflow down to -1e150).
//! - `log1mexp(x) = ln(1 - e^x)` for `x <= 0`: `ln(-expm1 x)` above `-ln 2`, `ln1p(-e^x)`
//!   below (Maechler's switch).
//! - `ln_gauss_mass(a, b) = ln(Phi(b) - Phi(a))` for `a < b`: reflected so the interval's
//!   centre is not positive, then `ln Phi(b) + log1mexp(ln Phi(a) - ln Phi(b))`; for a narrow
//!   interval (half-width `w < 0.1` and `|centre| w < 1`) the difference cancels, and
//!   `Phi(b) - Phi(a) = phi(c) w Int_{-1}^{1} exp(-c w t - w^2 t^2 / 2) dt` is summed by an
//!   8-node Gauss-Legendre rule instead (exact to rounding there: the integrand's exponent is
//!   below 1.005 in magnitude).
//!
//! Accuracy against 50-digit references: `docs/accuracy.md`.

use crate::Real;

/// `1 / sqrt(2)`.
pub(crate) const FRAC_1_SQRT_2: f64 = core::f64::consts::FRAC_1_SQRT_2;
/// `1 / sqrt(pi)`.
pub(crate) const FRAC_1_SQRT_PI: f64 = 0.564_189_583_547_756_286_948_079_451_560_772_6;
/// `ln sqrt(2 pi)`.
pub(crate) const LN_SQRT_2PI: f64 = 0.918_938_533_204_672_741_780_329_736_405_617_6;

/// Positive nodes and weights of the 8-point Gauss-Legendre rule on [-1, 1] (the rule is
/// symmetric: each node `t` stands for `+t` and `-t`).
pub(crate) const GL8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_804_94, 0.362_683_783_378_361_982_97),
    (0.525_532_409_916_328_985_82, 0.313_706_645_877_887_287_34),
    (0.796_666_477_413_626_739_59, 0.222_381_034_453_374_470_54),
    (0.960_289_856_497_536_231_68, 0.101_228_536_290_376_259_15),
];

/// The error function.
#[inline]
pub fn erf<T: Real>(x: T) -> T {
    x.erf()
}

/// The complementary error function `1 - erf(x)`.
#[inline]
pub fn erfc<T: Real>(x: T) -> T {
    x.erfc()
}

/// Veltkamp's split `a = hi + lo` with `hi` holding the upper half of the mantissa, so that a
/// product of two `hi` parts is exact (Dekker's two-product). Values too large to split
/// (`|a| > HUGE / SPLITTER / 2`, and non-finite ones) come back as `(a, 0)`, which makes the
/// two-product's error term 0 instead of NaN.
#[inline]
pub(crate) fn veltkamp_split<T: Real>(a: T) -> (T, T) {
    if !(a.abs() <= T::HUGE / T::SPLITTER * T::cst(0.5)) {
        return (a, T::zero());
    }
    let c = T::SPLITTER * a;
    let hi = c - (c - a);
    (hi, a - hi)
}

/// `exp(x^2)` with the square split exactly into a head and a tail, so that the result has the
/// relative precision of `exp` itself even where `x^2` is large.
#[inline]
fn exp_sq<T: Real>(x: T) -> T {
    let ax = x.abs();
    // Past this exp(x^2) overflows anyway; also keeps the split from overflowing.
    if ax > T::cst(1e9) || !ax.finite() {
        return if ax.is_nan() { T::NAN } else { T::INF };
    }
    let c = T::SPLITTER * ax;
    let hi = c - (c - ax);
    let lo = ax - hi;
    let sq_hi = hi * hi;
    // exp(sq_hi) overflows; testing here also keeps inf * exp(sq_lo) from meeting a sq_lo so
    // large and negative (it grows like x^2 2^-p/2) that exp(sq_lo) is 0 and the product NaN.
    if sq_hi > T::cst(1e3) {
        return T::INF;
    }
    let sq_lo = (hi + hi) * lo + lo * lo;
    sq_hi.exp() * sq_lo.exp()
}

/// `exp(-x^2 / 2)` from the same exact split of `x^2` (halving is exact), so that it keeps
/// the relative precision of `exp` where `x^2 / 2` is large. Underflows to 0 past `|x| ~ 38.6`
/// (f64) or `~ 14` (f32).
#[inline]
fn exp_neg_half_sq<T: Real>(x: T) -> T {
    let ax = x.abs();
    if ax > T::cst(1e9) || !ax.finite() {
        return if ax.is_nan() { T::NAN } else { T::zero() };
    }
    let c = T::SPLITTER * ax;
    let hi = c - (c - ax);
    let lo = ax - hi;
    let half = T::cst(0.5);
    let sq_hi = half * (hi * hi);
    // underflows (and keeps 0 * exp(-sq_lo) from becoming 0 * inf, as in `exp_sq`)
    if sq_hi > T::cst(1e3) {
        return T::zero();
    }
    let sq_lo = half * ((hi + hi) * lo + lo * lo);
    (-sq_hi).exp() * (-sq_lo).exp()
}

/// The scaled complementary error function `erfcx(x) = exp(x^2) erfc(x)`.
///
/// Accurate to a few ulp for `x >= 0`; for `x < 0` it is `2 exp(x^2) - erfcx(-x)`, which
/// overflows to `+inf` once `exp(x^2)` does. NaN in, NaN out.
pub fn erfcx<T: Real>(x: T) -> T {
    if x.is_nan() {
        return T::NAN;
    }
    if x < T::zero() {
        let e = exp_sq(x);
        return e + e - erfcx_nonneg(-x);
    }
    erfcx_nonneg(x)
}

/// `erfcx(x)` for `x >= 0`: the piecewise polynomial of [`erfcx_table`](crate::erfcx_table)
/// below [`Real::ERFCX_ASYMPTOTIC`] (no exponential and no `erfc`: about a quarter of the cost
/// of `exp(x^2) erfc(x)`, which it replaced), the asymptotic series above.
#[inline]
pub(crate) fn erfcx_nonneg<T: Real>(x: T) -> T {
    if x < T::ERFCX_ASYMPTOTIC {
        return erfcx_piecewise(x);
    }
    // Asymptotic series; at the switch its tenth term is below 1e-13 (f32) / 1e-22 (f64).
    let y = (T::cst(2.0) * x * x).recip();
    let mut term = T::one();
    let mut sum = T::one();
    let mut k = 1.0;
    while k <= 10.0 {
        term *= -T::cst(2.0 * k - 1.0) * y;
        sum += term;
        k += 1.0;
    }
    sum * T::cst(FRAC_1_SQRT_PI) / x
}

/// The width of a piece of the erfcx table in `t`.
const PIECE_WIDTH: f64 = (1.0 - crate::erfcx_table::T0) / crate::erfcx_table::INTERVALS as f64;

/// The centre of every piece of the erfcx table in `t`, `T0 + (i + 1/2) width`, evaluated at
/// compile time with the same IEEE operations the kernel used to evaluate per call.
// evaluated at compile time: an index out of range fails the build, nothing can panic at
// run time
#[allow(clippy::indexing_slicing)]
const PIECE_CENTRES: [f64; crate::erfcx_table::INTERVALS] = {
    let mut c = [0.0; crate::erfcx_table::INTERVALS];
    let mut i = 0;
    while i < c.len() {
        c[i] = crate::erfcx_table::T0 + (i as f64 + 0.5) * PIECE_WIDTH;
        i += 1;
    }
    c
};

/// The erfcx table rounded to `f32` at compile time (what `T::cst` gave per call), with the
/// piece centre as a seventh entry, and only the terms that matter in `f32`: the terms of
/// degree 6 to 8 sum to below `1.4e-10` relative on every piece (the sum of their coefficients'
/// magnitudes over the polynomial's least value on `|s| <= 1`; test
/// `f32_erfcx_drops_only_negligible_terms`), about 1/900 of `f32`'s epsilon.
// evaluated at compile time: an index out of range fails the build, nothing can panic at
// run time
#[allow(clippy::indexing_slicing)]
const PIECES_F32: [[f32; 7]; crate::erfcx_table::INTERVALS] = {
    let mut out = [[0.0_f32; 7]; crate::erfcx_table::INTERVALS];
    let mut i = 0;
    while i < out.len() {
        let mut k = 0;
        while k < 6 {
            out[i][k] = crate::erfcx_table::COEFFS[i][k] as f32;
            k += 1;
        }
        out[i][6] = PIECE_CENTRES[i] as f32;
        i += 1;
    }
    out
};

/// The `f64` table with the piece centre as a tenth entry.
// evaluated at compile time: an index out of range fails the build, nothing can panic at
// run time
#[allow(clippy::indexing_slicing)]
const PIECES_F64: [[f64; 10]; crate::erfcx_table::INTERVALS] = {
    let mut out = [[0.0; 10]; crate::erfcx_table::INTERVALS];
    let mut i = 0;
    while i < out.len() {
        let mut k = 0;
        while k < 9 {
            out[i][k] = crate::erfcx_table::COEFFS[i][k];
            k += 1;
        }
        out[i][9] = PIECE_CENTRES[i];
        i += 1;
    }
    out
};

/// The table of `scripts/gen_erfcx_table.py`: with `t = 4 / (4 + y)`, the piece holding `t` and
/// its polynomial in `s = (t - centre) / half_width`, by Estrin's scheme. For `0 <= y <= 26`
/// (3.6 ulp in f64 on the script's grid; `docs/accuracy.md` has the test vectors' worst).
///
/// No `f64` arithmetic in the `f32` path (on the Cortex-M4F, whose FPU is single precision,
/// every `f64` operation is a software routine of 20 to 60 instructions, and this function
/// made 18 such calls, 717 instructions a call in all; now 45): the piece index is found in
/// `f32` (`floor` through [`Real::round_small`]), the coefficients and centres come from tables
/// rounded at compile time, and `f32` sums degree 5 (see [`PIECES_F32`]). The `f64` path
/// computes what it did, bit for bit.
#[inline]
pub(crate) fn erfcx_piecewise<T: Real>(y: T) -> T {
    use crate::erfcx_table::{INTERVALS, T0, Y_MAX};
    const {
        assert!(f64::ERFCX_ASYMPTOTIC <= Y_MAX);
        assert!((f32::ERFCX_ASYMPTOTIC as f64) <= Y_MAX);
    }
    let t = T::cst(4.0) / (T::cst(4.0) + y);
    let pos = (t - T::cst(T0)) * T::cst(1.0 / PIECE_WIDTH);
    // floor(pos) for 0 <= pos < 2^22 (t is in [0, 1] for y >= 0); NaN and out-of-range values
    // give some index, clamped into the table, where the polynomial carries the NaN on (or is
    // never asked: the callers pass 0 <= y <= ERFCX_ASYMPTOTIC)
    let scale = T::cst(2.0 / PIECE_WIDTH);
    let s2_of = |s: T| s * s;
    if T::EPS > T::cst(1e-10) {
        let (kf, k) = pos.round_small();
        let k = if kf > pos { k.wrapping_sub(1) } else { k };
        let i = usize::try_from(k).unwrap_or(0).min(INTERVALS - 1);
        // f32: `T::cst(f64::from(c))` is the identity on an f32 `c` (folded by the compiler)
        let Some(p) = PIECES_F32.get(i) else {
            return T::NAN;
        };
        let [c0, c1, c2, c3, c4, c5, centre] = p.map(|c| T::cst(f64::from(c)));
        let s = (t - centre) * scale;
        let s2 = s2_of(s);
        let q0 = (c0 + c1 * s) + (c2 + c3 * s) * s2;
        return q0 + (c4 + c5 * s) * (s2 * s2);
    }
    // f64: the saturating conversion (one instruction on the 64-bit hosts; `to_f64` is the
    // identity here)
    let i = (pos.to_f64() as usize).min(INTERVALS - 1);
    let Some(p) = PIECES_F64.get(i) else {
        return T::NAN;
    };
    let [c0, c1, c2, c3, c4, c5, c6, c7, c8, centre] = p.map(T::cst);
    let s = (t - centre) * scale;
    // Estrin's scheme: a dependency chain of 4 multiply-adds instead of Horner's 8
    let s2 = s2_of(s);
    let s4 = s2 * s2;
    let q0 = (c0 + c1 * s) + (c2 + c3 * s) * s2;
    let q1 = (c4 + c5 * s) + (c6 + c7 * s) * s2;
    q0 + (q1 + c8 * s4) * s4
}

/// `ln Phi(x)` split as `r - q` with `q = x^2/2` in the lower tail (`x < -1`) and `q = 0`
/// elsewhere, so callers can cancel the quadratic parts of two logs exactly.
#[inline]
pub(crate) fn ln_ndtr_split<T: Real>(x: T) -> (T, T) {
    let half = T::cst(0.5);
    if x > T::zero() {
        // ln(1 - Q(x)) with Q(x) = erfcx(x/sqrt2) exp(-x^2/2) / 2: erfcx is well conditioned
        // (relative condition number <= 1), where erfc(x/sqrt2) would turn the rounding of
        // x/sqrt2 into a relative error of x^2 ulp (1e-13 at x = 37).
        let q = half * erfcx_nonneg(x * T::cst(FRAC_1_SQRT_2)) * exp_neg_half_sq(x);
        ((-q).ln_1p(), T::zero())
    } else if x >= -T::one() {
        ((half * (-x * T::cst(FRAC_1_SQRT_2)).erfc()).ln(), T::zero())
    } else {
        ((half * erfcx_nonneg(-x * T::cst(FRAC_1_SQRT_2))).ln(), half * x * x)
    }
}

/// `ln Phi(x)`, the log of the standard normal CDF, accurate in the far lower tail
/// (`ln Phi(-1e3) = -500006.9...` with full relative precision). NaN in, NaN out.
#[inline]
pub fn ln_ndtr<T: Real>(x: T) -> T {
    if x.is_nan() {
        return T::NAN;
    }
    let (r, q) = ln_ndtr_split(x);
    r - q
}

/// `ln(1 - exp(x))` for `x <= 0` (`-inf` at 0, NaN above 0 or for NaN).
#[inline]
pub fn log1mexp<T: Real>(x: T) -> T {
    if x > -T::ln_2() { (-x.exp_m1()).ln() } else { (-x.exp()).ln_1p() }
}

/// `ln phi(x)`, the log of the standard normal density.
#[inline]
pub fn ln_npdf<T: Real>(x: T) -> T {
    -T::cst(0.5) * x * x - T::cst(LN_SQRT_2PI)
}

/// Moments of `t` on `[-1, 1]` under the weight `exp(-alpha t - w^2 t^2 / 2)`, by the 8-node
/// Gauss-Legendre rule: returns `(ln I, mean, central 2nd, 3rd, 4th moments)`, where `I` is the
/// integral of the weight. Used where `w` is small and `|alpha| <= ~1`.
pub(crate) fn narrow_moments<T: Real>(alpha: T, w: T) -> (T, T, T, T, T) {
    let hw2 = T::cst(0.5) * w * w;
    // Weights relative to exp(|alpha|) keep every term <= 1 in magnitude.
    let shift = alpha.abs();
    let mut s0 = T::zero();
    let mut s1 = T::zero();
    let mut nodes = [(T::zero(), T::zero()); 8];
    for (pair, &(t, wt)) in nodes.chunks_exact_mut(2).zip(GL8.iter()) {
        let t = T::cst(t);
        let wt = T::cst(wt);
        let g = (-hw2 * t * t - shift).exp();
        let ep = (-alpha * t).exp();
        let em = (alpha * t).exp();
        let fp = wt * g * ep;
        let fm = wt * g * em;
        if let [a, b] = pair {
            *a = (t, fp);
            *b = (-t, fm);
        }
        s0 += fp + fm;
        s1 += t * (fp - fm);
    }
    let mean = s1 / s0;
    let mut c2 = T::zero();
    let mut c3 = T::zero();
    let mut c4 = T::zero();
    for &(t, f) in &nodes {
        let d = t - mean;
        let d2 = d * d;
        c2 += f * d2;
        c3 += f * d2 * d;
        c4 += f * d2 * d2;
    }
    (s0.ln() + shift, mean, c2 / s0, c3 / s0, c4 / s0)
}

/// `ln(Phi(b) - Phi(a))`, the log of the standard normal mass of `[a, b]`, for `a < b`.
///
/// Returns `-inf` when `a == b` (or both are infinite on the same side) and NaN when `a > b`
/// or either is NaN. Accurate in both tails and for narrow intervals (see the module doc).
pub fn ln_gauss_mass<T: Real>(a: T, b: T) -> T {
    if a.is_nan() || b.is_nan() || a > b {
        return T::NAN;
    }
    if a == b {
        return -T::INF;
    }
    // Reflect so the centre is <= 0: the interval sits in the lower half, where ln Phi is
    // accurate and Phi(b) is the larger term.
    let (a, b) = if a + b > T::zero() { (-b, -a) } else { (a, b) };
    let half = T::cst(0.5);
    let w = half * (b - a);
    let c = half * a + half * b;
    if w.finite() && w < T::cst(0.1) && (c * w).abs() < T::one() {
        let (ln_i, ..) = narrow_moments(c * w, w);
        return ln_npdf(c) + w.ln() + ln_i;
    }
    let (ra, qa) = ln_ndtr_split(a);
    let (rb, qb) = ln_ndtr_split(b);
    // q_a - q_b = (a - b)(a + b)/2 when both are in the lower tail: no cancellation.
    let dq = if qa > T::zero() && qb > T::zero() { half * (a - b) * (a + b) } else { qa - qb };
    let delta = (ra - rb) - dq;
    rb - qb + log1mexp(delta)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erfcx_matches_direct_product_where_that_is_accurate() {
        for &x in &[0.0, 0.3, 1.0, 2.5, 5.0] {
            let direct = libm::exp(x * x) * libm::erfc(x);
            assert!((erfcx(x) - direct).abs() <= 1e-14 * direct, "x={x}");
        }
    }

    #[test]
    fn f32_erfcx_drops_only_negligible_terms() {
        // the bound of PIECES_F32's doc: the dropped terms (degree 6 to 8, |s| <= 1) over the
        // least value of the whole polynomial on the piece
        let mut worst: f64 = 0.0;
        for c in &crate::erfcx_table::COEFFS {
            let least = c[0] - c[1..].iter().map(|x| x.abs()).sum::<f64>();
            assert!(least > 0.0);
            worst = worst.max(c[6..].iter().map(|x| x.abs()).sum::<f64>() / least);
        }
        assert!(worst < 1.4e-10, "{worst:e}");
        // and the f32 evaluation against the f64 one over the table's range in f32 (0 to 9),
        // beside the old f32 evaluation (all nine terms, the same f32-rounded coefficients): the
        // dropped terms move the result by at most 1 ulp (a rounding flipped) and do not make
        // the worst error against f64 worse by more than that
        let old = |y: f32| -> f32 {
            let t = 4.0 / (4.0 + y);
            let t0 = crate::erfcx_table::T0 as f32;
            let i = (((t - t0) * (1.0 / PIECE_WIDTH) as f32) as usize).min(31);
            let c = crate::erfcx_table::COEFFS[i].map(|v| v as f32);
            let s = (t - PIECE_CENTRES[i] as f32) * (2.0 / PIECE_WIDTH) as f32;
            let (s2, s4) = (s * s, s * s * (s * s));
            let q0 = (c[0] + c[1] * s) + (c[2] + c[3] * s) * s2;
            let q1 = (c[4] + c[5] * s) + (c[6] + c[7] * s) * s2;
            q0 + (q1 + c[8] * s4) * s4
        };
        let ulps = |a: f32, b: f64| ((f64::from(a) - b) / b).abs() / f64::from(f32::EPSILON);
        let (mut worst_new, mut worst_old, mut worst_step): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for i in 0..=90_000 {
            let y = (f64::from(i) / 10_000.0) as f32;
            let reference = erfcx_piecewise(f64::from(y));
            let (new, before) = (erfcx_piecewise(y), old(y));
            worst_new = worst_new.max(ulps(new, reference));
            worst_old = worst_old.max(ulps(before, reference));
            worst_step = worst_step.max(ulps(new, f64::from(before)));
        }
        assert!(worst_step <= 1.0, "new vs old f32: {worst_step} ulp");
        assert!(worst_new <= worst_old + 1.0, "f32 {worst_new} ulp, before {worst_old} ulp");
        std::eprintln!("erfcx f32 vs f64: {worst_new:.2} ulp (nine terms: {worst_old:.2})");
    }

    #[test]
    fn erfcx_piece_index_is_the_floor() {
        // floor through round_small, checked at and around every piece boundary in t: the
        // value there matches the f64 table's evaluation to 1e-15 relative (either adjacent
        // piece is valid at a boundary, so this tests that no far piece is taken)
        let width = PIECE_WIDTH;
        for i in 0..=crate::erfcx_table::INTERVALS {
            let t = crate::erfcx_table::T0 + i as f64 * width;
            for dt in [-1e-12, 0.0, 1e-12] {
                let tt = (t + dt).clamp(crate::erfcx_table::T0, 1.0);
                let y = 4.0 / tt - 4.0;
                let direct = libm::exp(y * y) * libm::erfc(y);
                if y < 5.0 {
                    assert!((erfcx_piecewise(y) - direct).abs() <= 1e-14 * direct, "y={y}");
                }
            }
        }
        assert!(erfcx_piecewise(f64::NAN).is_nan());
        assert!(erfcx_piecewise(f32::NAN).is_nan());
    }

    #[test]
    fn erfcx_is_continuous_at_the_asymptotic_switch() {
        let below = erfcx(26.0_f64 - 1e-12);
        let above = erfcx(26.0_f64);
        assert!(((below - above) / above).abs() < 1e-13);
        let below = erfcx(9.0_f32 - 1e-6);
        let above = erfcx(9.0_f32);
        assert!(((below - above) / above).abs() < 1e-5);
    }

    #[test]
    fn exact_square_exponentials_saturate_instead_of_nan() {
        // exp(hi^2) overflowed while exp(lo part) underflowed: inf * 0 = NaN before the guard
        for x in [-30.0_f64, -1e5, -1.2345e8, -9.9e8, -1e9, -1e12] {
            assert_eq!(erfcx(x), f64::INFINITY, "x={x}");
        }
        for x in [-12.0_f32, -1e5, -1.2345e8] {
            assert_eq!(erfcx(x), f32::INFINITY, "x={x}");
        }
        for x in [40.0_f64, 1e6, 1.2345e8, 1e300] {
            assert_eq!(ln_ndtr(x), 0.0, "x={x}");
            assert_eq!(ln_gauss_mass(-x, x), 0.0, "x={x}");
        }
        assert_eq!(ln_gauss_mass(-1e6_f32, 1e6), 0.0);
    }

    #[test]
    fn ln_ndtr_upper_tail_keeps_relative_precision() {
        // ln Phi(37) = -Q(37) = -5.725571222524577e-300 (mpmath); through erfc(37/sqrt2) the
        // rounding of the argument alone cost ~1e-13 relative
        let want = -5.725571222524577e-300_f64;
        assert!(((ln_ndtr(37.0_f64) - want) / want).abs() < 4.0 * f64::EPSILON);
    }

    #[test]
    fn ln_ndtr_far_tail_is_finite_and_matches_asymptote() {
        // ln Phi(x) ~ -x^2/2 - ln(-x sqrt(2 pi)) - 1/x^2 for x -> -inf
        let x = -1.0e3_f64;
        let asym = -0.5 * x * x - (-x).ln() - LN_SQRT_2PI - 1.0 / (x * x);
        assert!((ln_ndtr(x) - asym).abs() < 1e-9);
        assert!(ln_ndtr(-1.0e30_f64).is_finite());
        assert_eq!(ln_ndtr(f64::INFINITY), 0.0);
    }

    #[test]
    fn log1mexp_branches_agree_at_the_switch() {
        let x = -core::f64::consts::LN_2;
        let a = (-(x.exp_m1())).ln();
        let b = (-(x.exp())).ln_1p();
        assert!((log1mexp(x) - a).abs() < 1e-15 && (a - b).abs() < 1e-15);
        assert_eq!(log1mexp(0.0_f64), f64::NEG_INFINITY);
        assert!(log1mexp(1.0_f64).is_nan());
    }

    #[test]
    fn gauss_mass_is_symmetric_and_handles_degenerate_intervals() {
        let m1 = ln_gauss_mass(-0.3_f64, 2.0);
        let m2 = ln_gauss_mass(-2.0_f64, 0.3);
        assert!((m1 - m2).abs() < 1e-15);
        assert_eq!(ln_gauss_mass(1.0_f64, 1.0), f64::NEG_INFINITY);
        assert!(ln_gauss_mass(2.0_f64, 1.0).is_nan());
        assert!((ln_gauss_mass(f64::NEG_INFINITY, f64::INFINITY)).abs() < 1e-16);
    }
}
