//! Inverse-variance fusion of per-sensor rate estimates (paper eq. 10, METHOD.md section 5).
//!
//! Each sensor `k` offers a rate `omega_k` with the variance of its random error `v_k` (from the
//! observed or calibrated Fisher information) and a systematic error budget from calibration.
//! The budget's variance at a rate `omega` is
//!
//! ```text
//! s_k(omega) = bias_k^2 + (scale_k omega)^2 + (inv_rate_k / omega)^2
//! ```
//!
//! (`bias_k`: residual bias in rate units; `scale_k`: relative scale-factor uncertainty;
//! `inv_rate_k`: a term that grows at low rates, as a centripetal accelerometer's residual
//! bias `b` does: `inv_rate = b / (2 R)`). The weights are
//! `p_k = 1 / (v_k + s_k(omega_pilot))`, the fused rate `sum p_k omega_k / sum p_k` and its
//! variance `1 / sum p_k`. The pilot is the fusion itself: first with each budget at the
//! sensor's own rate, then twice more at the fused rate (a fixed number of passes).
//!
//! The sums are formed with the weights relative to the smallest total variance `v_min`:
//! `p'_k = S / v_k <= 1` with `S` the largest power of two not above `v_min`, the rate
//! `sum p'_k omega_k / sum p'_k` and the variance `S / sum p'_k`. Nothing overflows however
//! small a variance is (a subnormal one included), and since scaling by a power of two is
//! exact the results are bit for bit those of the unscaled sums wherever `1 / v_k` is
//! representable. A result that is still not finite (rates near `T::MAX`) is an error.
//!
//! `chi2 = sum p_k (omega_k - omega)^2` is the consistency statistic of the used sensors
//! (chi-square with `used - 1` degrees of freedom when the variances are right).

use crate::Real;
pub use crate::budget::Systematic;
use crate::error::{Error, Reason, finite};

/// One sensor's offer to the fusion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate<T> {
    /// Its rate estimate, rad/s.
    pub rate: T,
    /// The variance of its random error, (rad/s)^2.
    pub variance: T,
    /// Its systematic error budget.
    pub systematic: Systematic<T>,
}

impl<T: Real> Candidate<T> {
    /// A candidate, validated.
    ///
    /// # Errors
    /// `InvalidParameter` for a non-finite rate or a variance that is not positive and finite.
    pub fn new(rate: T, variance: T, systematic: Systematic<T>) -> Result<Self, Error> {
        finite("rate", rate)?;
        crate::error::positive("variance", variance)?;
        Ok(Self { rate, variance, systematic })
    }

    /// The variance a single sensor states for its own rate: the random variance plus the
    /// systematic budget at that rate, `v + s(rate)` (`None` when it is not finite and positive,
    /// as for a centripetal rate at rest). The fusion takes the budget at its pilot instead.
    pub fn stated_variance(&self) -> Option<T> {
        total_variance(self, self.rate)
    }
}

/// The fused rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fused<T, const K: usize> {
    /// Fused rate, rad/s.
    pub rate: T,
    /// Its variance `1 / sum p_k`, (rad/s)^2.
    pub variance: T,
    /// Normalised weights `p_k / sum p`, in the order of the candidates (0 for absent ones).
    pub weights: [T; K],
    /// Number of candidates used.
    pub used: usize,
    /// Consistency statistic `sum p_k (omega_k - omega)^2`.
    pub chi2: T,
}

impl<T: Real, const K: usize> Fused<T, K> {
    /// Standard error of the fused rate.
    pub fn std_err(&self) -> T {
        self.variance.sqrt()
    }
}

/// Number of re-weighting passes at the fused rate after the first pass.
const PASSES: usize = 2;

/// The error of a fusion whose rate or variance overflows (or whose variance underflows to 0).
const NOT_REPRESENTABLE: Error = Error::Degenerate { what: "the fused rate is not representable" };

/// The error of a fusion whose candidates disagree by more than `chi2` can hold.
const CHI2_NOT_REPRESENTABLE: Error =
    Error::Degenerate { what: "the consistency statistic is not representable" };

/// A candidate's total variance `v + s(at)`, when the candidate is usable: a finite rate, a
/// finite positive variance and a finite positive total. A candidate built with its public
/// fields (skipping [`Candidate::new`]) that fails this is treated as absent.
fn total_variance<T: Real>(c: &Candidate<T>, at: T) -> Option<T> {
    if !(c.rate.finite() && c.variance.finite() && c.variance > T::zero()) {
        return None;
    }
    let v = c.variance + c.systematic.variance_at(at);
    (v.finite() && v > T::zero()).then_some(v)
}

/// One weighting pass. The weights are taken relative to `scale`, the largest power of two not
/// above the smallest total variance `v_min`: `p'_k = scale / v_k <= 1`, so that neither a
/// weight nor a weighted sum overflows however small the variances are (a subnormal variance
/// has a weight of about 1, not an infinite `1 / v`). Scaling by a power of two is exact, so
/// wherever `1 / v_k` is representable these are the plain weights `1 / v_k` times `scale` bit
/// for bit, and the rate, the variance `scale / sum p'` and the normalised weights are those of
/// the unscaled sums.
#[derive(Clone, Copy)]
struct Pass<T, const K: usize> {
    /// `sum p'_k omega_k / sum p'_k` (may overflow: checked by the caller).
    rate: T,
    /// `sum p'_k`, in `(1/2, K]`.
    sp: T,
    scale: T,
    /// `p'_k`, 0 for a candidate not used.
    p: [T; K],
    /// The total variances `v_k` (`+inf` for a candidate not used).
    v: [T; K],
}

fn weighted<T: Real, const K: usize>(
    cands: &[Option<Candidate<T>>; K],
    pilot: Option<T>,
) -> Option<Pass<T, K>> {
    let mut v = [T::INF; K];
    let mut v_min = T::INF;
    // The weighted mean is taken about the most precise candidate's rate: the sums hold the
    // (small) differences, so f32 rounds the rate itself once (about a whole rate it lost up
    // to 3 ulp near 2 rad/s, 0.08 of the fused standard error, the firmware's check against
    // f64); a candidate of weight 0 (an infinite budget at a rate of 1e300) is never the origin
    let mut origin = T::zero();
    for (vk, c) in v.iter_mut().zip(cands) {
        if let Some(c) = c
            && let Some(x) = total_variance(c, pilot.unwrap_or(c.rate))
        {
            *vk = x;
            if x < v_min {
                v_min = x;
                origin = c.rate;
            }
        }
    }
    if !v_min.finite() {
        return None;
    }
    let scale = v_min.pow2_floor();
    let mut p = [T::zero(); K];
    let mut sp = T::zero();
    let mut spw = T::zero();
    for ((pk, &vk), c) in p.iter_mut().zip(&v).zip(cands) {
        if let Some(c) = c
            && vk.finite()
        {
            *pk = scale / vk;
            sp += *pk;
            spw += *pk * (c.rate - origin);
        }
    }
    Some(Pass { rate: origin + spw / sp, sp, scale, p, v })
}

/// [`fuse`] without the check that `chi2` is finite.
fn fuse_raw<T: Real, const K: usize>(
    cands: &[Option<Candidate<T>>; K],
) -> Result<Fused<T, K>, Error> {
    let mut cur = weighted(cands, None);
    for _ in 0..PASSES {
        match cur {
            Some(pass) if pass.rate.finite() => {
                cur = weighted(cands, Some(pass.rate)).or(cur);
            }
            _ => break,
        }
    }
    let Some(pass) = cur else {
        return Err(Error::Degenerate { what: "no usable sensor" });
    };
    let rate = pass.rate;
    let variance = pass.scale / pass.sp;
    if !(rate.finite() && variance.finite() && variance > T::zero()) {
        return Err(NOT_REPRESENTABLE);
    }
    let mut weights = [T::zero(); K];
    let mut chi2 = T::zero();
    let mut used = 0;
    for (((w, &pk), &vk), c) in weights.iter_mut().zip(&pass.p).zip(&pass.v).zip(cands) {
        if let Some(c) = c
            && pk > T::zero()
        {
            *w = pk / pass.sp;
            let r = c.rate - rate;
            // p_k (omega_k - omega)^2 with p_k = 1 / v_k, unless 1 / v_k overflows
            let inv = vk.recip();
            chi2 += if inv.finite() { inv * r * r } else { r * r / vk };
            used += 1;
        }
    }
    Ok(Fused { rate, variance, weights, used, chi2 })
}

/// Fuses up to `K` candidates (`None` for a sensor that offers nothing this window).
///
/// A candidate that [`Candidate::new`] would refuse (its fields are public: a NaN or infinite
/// rate, a variance that is not finite and positive) or whose total variance at the pilot is
/// not finite and positive (a NaN budget, `inv_rate` at rest) is not usable: it gets weight 0,
/// as `None` does, and is not counted in `used`. The weights are computed relative to the
/// smallest total variance (see the module doc), so extreme but valid candidates (a subnormal
/// variance, a rate near `T::MAX` with a tiny variance) neither overflow nor drop out.
///
/// # Errors
/// `Degenerate { what: "no usable sensor" }` when no candidate is usable;
/// `Degenerate { what: "the fused rate is not representable" }` when the fused rate or its
/// variance is not finite and positive (candidates near `T::MAX` whose weighted sum overflows,
/// a variance below the smallest subnormal); `Degenerate { what: "the consistency statistic
/// is not representable" }` when the candidates disagree by more than `chi2` can hold (a rate
/// of 1e300 beside one of 1 with unit variance): an `Ok` result has a finite `rate`,
/// `variance` and `chi2`.
pub fn fuse<T: Real, const K: usize>(
    cands: &[Option<Candidate<T>>; K],
) -> Result<Fused<T, K>, Error> {
    let f = fuse_raw(cands)?;
    if f.chi2.finite() { Ok(f) } else { Err(CHI2_NOT_REPRESENTABLE) }
}

/// Fusion that survives one failed sensor: how likely a failure is and what a failed sensor
/// reports.
///
/// A failed sensor (stuck, saturated, biased by a jump, swamped by outliers) reports a rate
/// unrelated to the truth; the check treats its reading as uniform over a span of
/// `failure_span` rad/s and gives each sensor a prior probability `failure_prob` of having failed
/// in a window (at most one at a time). The true rate is taken as uniform over the same span,
/// centred on 0 (`|omega| <= failure_span / 2`): set it to the stand's range of rates, so that a
/// sensor whose reading is impossible for the stand (a reset encoder counter) cannot be the one
/// believed. See [`fuse_checked`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Consistency<T> {
    failure_prob: T,
    failure_span: T,
}

impl<T: Real> Default for Consistency<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> Consistency<T> {
    /// The defaults: `failure_prob = 1e-3`, `failure_span = 100` rad/s (rates within +-50 rad/s,
    /// about +-2900 deg/s). A sensor is then set
    /// aside when it sits about 6.5 combined standard errors from the others (at variances near
    /// 1e-10 (rad/s)^2; the threshold grows only like `sqrt(ln(span / (prob sqrt(V))))`).
    pub fn new() -> Self {
        Self { failure_prob: T::cst(1e-3), failure_span: T::cst(100.0) }
    }

    /// The prior probability that a given sensor has failed in a window, in `(0, 1/K)`.
    ///
    /// # Errors
    /// `InvalidParameter { name: "failure_prob" }` outside `(0, 0.5)`.
    pub fn with_failure_prob(mut self, p: T) -> Result<Self, Error> {
        if !(p > T::zero() && p < T::cst(0.5)) {
            return Err(Error::invalid("failure_prob", Reason::OutOfRange));
        }
        self.failure_prob = p;
        Ok(self)
    }

    /// The span of rates (rad/s) over which a failed sensor's reading is taken as uniform.
    ///
    /// # Errors
    /// `InvalidParameter { name: "failure_span" }` unless finite and positive.
    pub fn with_failure_span(mut self, span: T) -> Result<Self, Error> {
        self.failure_span = crate::error::positive("failure_span", span)?;
        Ok(self)
    }
}

/// The fused rate of [`fuse_checked`], with what the check concluded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checked<T, const K: usize> {
    /// Fused rate, rad/s: the posterior mean over the hypotheses.
    pub rate: T,
    /// Its variance (rad/s)^2: within-hypothesis variances plus the spread between hypotheses.
    pub variance: T,
    /// Effective weight of each candidate (posterior-averaged normalised weights).
    pub weights: [T; K],
    /// Posterior probability that each candidate has failed (0 for absent ones).
    pub failed: [T; K],
    /// Posterior probability that none has.
    pub consistent: T,
    /// Candidates judged failed (posterior probability above 1/2): set aside.
    pub excluded: [bool; K],
    /// No hypothesis is clear (none above 0.9): the sensors disagree and the data cannot say
    /// which one failed (two precise sensors and no third to arbitrate); the variance then
    /// spans the candidates in conflict.
    pub conflict: bool,
    /// Number of candidates offered.
    pub offered: usize,
}

impl<T: Real, const K: usize> Checked<T, K> {
    /// Standard error of the fused rate.
    pub fn std_err(&self) -> T {
        self.variance.sqrt()
    }
}

/// `ln` of the marginal likelihood (rate integrated out under a flat prior) of the candidates in
/// a fused set, `(2 pi)^{-(m-1)/2} prod_k V_k^{-1/2} sqrt(V_fused) exp(-chi2 / 2)`.
/// `-inf` when `chi2` is not finite (the candidates cannot all be consistent).
fn ln_evidence<T: Real, const K: usize>(f: &Fused<T, K>) -> T {
    if !f.chi2.finite() {
        return -T::INF;
    }
    let half = T::cst(0.5);
    let ln_2pi = T::cst(1.837_877_066_409_345_5);
    let mut s = -half * T::count(f.used.saturating_sub(1)) * ln_2pi + half * f.variance.ln()
        - half * f.chi2;
    for &w in &f.weights {
        if w > T::zero() {
            // p_k = w_k / V_fused, ln V_k^{-1/2} = ln(p_k) / 2 (as a difference of logs
            // when p_k overflows: a subnormal variance)
            let p = w / f.variance;
            s += half * if p.finite() { p.ln() } else { w.ln() - f.variance.ln() };
        }
    }
    s
}

/// `ln P(|omega| <= half)` for `omega ~ N(rate, var)`: the share of a hypothesis's evidence
/// inside the stand's range of rates.
fn ln_inside<T: Real>(rate: T, var: T, half: T) -> T {
    let sd = var.sqrt();
    let a = (half - rate) / sd;
    let b = (half + rate) / sd;
    let q = |x: T| T::cst(0.5) * (x * T::cst(core::f64::consts::FRAC_1_SQRT_2)).erfc();
    let mass = if a >= T::zero() && b >= T::zero() {
        T::one() - q(a) - q(b)
    } else if a < T::zero() {
        q(-a) - q(b)
    } else {
        q(-b) - q(a)
    };
    if mass > T::zero() { mass.ln() } else { -T::INF }
}

/// Inverse-variance fusion that detects and sets aside one failed sensor.
///
/// The hypotheses are `H0` (every candidate consistent) and `H_k` (candidate `k` failed, the
/// rest consistent). Each is weighted by its prior (`1 - m p` and `p`, `m` candidates, `p` the
/// failure probability) times its marginal likelihood: the Gaussian evidence of the consistent
/// candidates with the rate integrated out (which holds their `chi2`), and for `H_k` the failed
/// candidate's density `1 / span`; the rate's flat prior on `+-span / 2` keeps the share of
/// each hypothesis's evidence inside it. The fused rate and variance are the posterior
/// mixture's:
///
/// ```text
/// omega = sum_h P(h) omega_h,     Var = sum_h P(h) (V_h + (omega_h - omega)^2)
/// ```
///
/// with `(omega_h, V_h)` the fusion ([`fuse`], systematic budgets included) of the candidates
/// `h` keeps. When the sensors agree this is `fuse` (to within `m p` in the weights); when one
/// disagrees and the others can tell, it is the fusion without it, flagged in `excluded`; when
/// two precise sensors disagree and nothing arbitrates, the posterior splits between them and
/// the variance covers both (`conflict`). At most one failure per window is modelled.
///
/// Candidates are usable or not as in [`fuse`]. When the candidates disagree by more than
/// `chi2` can hold, `H0` has no evidence (its `chi2` is infinite) and the hypotheses that set
/// one candidate aside decide: a rate of 1e300 beside two agreeing sensors is set aside.
///
/// # Errors
/// `Degenerate { what: "no usable sensor" }` when no candidate is usable; `Degenerate` as in
/// [`fuse`] when the fusion of all candidates is not representable, or when its `chi2` is not
/// and no hypothesis that sets one candidate aside explains the data.
pub fn fuse_checked<T: Real, const K: usize>(
    cands: &[Option<Candidate<T>>; K],
    consistency: &Consistency<T>,
) -> Result<Checked<T, K>, Error> {
    let all = fuse_raw(cands)?;
    let m = all.used;
    let out = Checked {
        rate: all.rate,
        variance: all.variance,
        weights: all.weights,
        failed: [T::zero(); K],
        consistent: T::one(),
        excluded: [false; K],
        conflict: false,
        offered: m,
    };
    // the answer when the hypotheses cannot be weighed: the plain fusion, if it is one
    let plain = |out| if all.chi2.finite() { Ok(out) } else { Err(CHI2_NOT_REPRESENTABLE) };
    if m < 2 {
        return plain(out);
    }
    let p = consistency.failure_prob;
    let rest = T::one() - T::count(m) * p;
    if !(rest > T::zero()) {
        return plain(out);
    }
    // log posterior weights (unnormalised) and the hypotheses' fusions
    let mut ln_w = [-T::INF; K];
    let mut hyp: [Option<Fused<T, K>>; K] = [None; K];
    let half = T::cst(0.5) * consistency.failure_span;
    let ln_w0 = rest.ln() + ln_evidence(&all) + ln_inside(all.rate, all.variance, half);
    let ln_fail = p.ln() - consistency.failure_span.ln();
    for k in 0..K {
        if all.weights.get(k).is_none_or(|&w| !(w > T::zero())) {
            continue;
        }
        let mut without = *cands;
        if let Some(c) = without.get_mut(k) {
            *c = None;
        }
        if let Ok(f) = fuse_raw(&without) {
            if let Some(slot) = ln_w.get_mut(k) {
                *slot = ln_fail + ln_evidence(&f) + ln_inside(f.rate, f.variance, half);
            }
            if let Some(slot) = hyp.get_mut(k) {
                *slot = Some(f);
            }
        }
    }
    let mut top = ln_w0;
    for &l in &ln_w {
        top = top.max(l);
    }
    let w0 = (ln_w0 - top).exp();
    let mut wk = [T::zero(); K];
    let mut total = w0;
    for (w, &l) in wk.iter_mut().zip(&ln_w) {
        if l.finite() {
            *w = (l - top).exp();
            total += *w;
        }
    }
    if !(total.finite() && total > T::zero()) {
        return plain(out);
    }
    let w0 = w0 / total;
    for w in &mut wk {
        *w /= total;
    }
    // posterior mixture (a hypothesis of weight 0 contributes nothing, however far its rate)
    let mut rate = w0 * all.rate;
    for (w, h) in wk.iter().zip(&hyp) {
        if let Some(f) = h {
            rate += *w * f.rate;
        }
    }
    let mut variance = spread(w0, all.variance, all.rate - rate);
    let mut weights = [T::zero(); K];
    for (e, &a) in weights.iter_mut().zip(&all.weights) {
        *e = w0 * a;
    }
    for (w, h) in wk.iter().zip(&hyp) {
        if let Some(f) = h {
            variance += spread(*w, f.variance, f.rate - rate);
            for (e, &a) in weights.iter_mut().zip(&f.weights) {
                *e += *w * a;
            }
        }
    }
    if !(rate.finite() && variance.finite() && variance > T::zero()) {
        return plain(out);
    }
    let mut best = w0;
    for &w in &wk {
        best = best.max(w);
    }
    let mut out = out;
    out.rate = rate;
    out.variance = variance;
    out.weights = weights;
    out.failed = wk;
    out.consistent = w0;
    for (e, &w) in out.excluded.iter_mut().zip(&wk) {
        *e = w > T::cst(0.5);
    }
    out.conflict = best < T::cst(0.9);
    Ok(out)
}

/// A hypothesis's share `w (V + d^2)` of the posterior variance: 0 for `w = 0` (whatever `d`),
/// and `d^2` taken as `(sqrt(w) d)^2` when it alone overflows.
fn spread<T: Real>(w: T, v: T, d: T) -> T {
    if !(w > T::zero()) {
        return T::zero();
    }
    let s = w * (v + d * d);
    if s.finite() {
        s
    } else {
        let e = w.sqrt() * d;
        w * v + e * e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_equal_sensors_halve_the_variance() {
        let c = |r| Some(Candidate::new(r, 4.0_f64, Systematic::none()).unwrap());
        let f = fuse(&[c(1.0), c(3.0)]).unwrap();
        assert_eq!(f.rate, 2.0);
        assert_eq!(f.variance, 2.0);
        assert_eq!(f.weights, [0.5, 0.5]);
        assert_eq!(f.chi2, 0.5);
    }

    #[test]
    fn systematic_scale_error_moves_weight_at_high_rate() {
        let gyro = Candidate::new(100.0_f64, 1e-6, Systematic::new(0.0, 1e-4).unwrap()).unwrap();
        let enc = Candidate::new(100.001, 1e-4, Systematic::none()).unwrap();
        let f = fuse(&[Some(gyro), Some(enc)]).unwrap();
        // gyro's total variance 1e-6 + (1e-4 * 100)^2 = 1.0001e-4 ~ encoder's: about equal
        assert!((f.weights[0] - 0.5).abs() < 0.01, "{:?}", f.weights);
        let f0 =
            fuse(&[Some(Candidate { systematic: Systematic::none(), ..gyro }), Some(enc)]).unwrap();
        assert!(f0.weights[0] > 0.98);
    }

    #[test]
    fn nothing_usable_is_an_error() {
        let none: [Option<Candidate<f64>>; 3] = [None, None, None];
        assert!(fuse(&none).is_err());
        assert!(Candidate::new(f64::NAN, 1.0, Systematic::none()).is_err());
        assert!(Candidate::new(1.0, 0.0, Systematic::none()).is_err());
        assert!(Systematic::new(-1.0_f64, 0.0).is_err());
    }

    #[allow(clippy::unnecessary_wraps)]
    fn cand(r: f64, v: f64) -> Option<Candidate<f64>> {
        Some(Candidate::new(r, v, Systematic::none()).unwrap())
    }

    #[test]
    fn checked_fusion_of_agreeing_sensors_is_plain_fusion() {
        let cs = [cand(1.0, 1e-8), cand(1.0001, 4e-8), cand(0.9999, 1e-6)];
        let f = fuse(&cs).unwrap();
        let c = fuse_checked(&cs, &Consistency::new()).unwrap();
        assert!(c.consistent > 0.999 && !c.conflict && c.excluded == [false; 3]);
        assert!((c.rate - f.rate).abs() < 1e-3 * f.std_err());
        assert!((c.variance / f.variance - 1.0).abs() < 1e-2);
    }

    #[test]
    fn a_failed_sensor_is_set_aside_when_the_others_agree() {
        // the second of three equally good sensors reads 0.1 rad/s off (1000 standard errors)
        let cs = [cand(1.0, 1e-8), cand(1.1, 1e-8), cand(1.00005, 1e-8)];
        let c = fuse_checked(&cs, &Consistency::new()).unwrap();
        assert_eq!(c.excluded, [false, true, false]);
        assert!(!c.conflict && c.failed[1] > 0.999);
        let rest = fuse(&[cs[0], None, cs[2]]).unwrap();
        assert!((c.rate - rest.rate).abs() < 1e-6 * rest.std_err());
        assert!(c.weights[1] < 1e-6);
    }

    #[test]
    fn two_disagreeing_sensors_are_a_conflict_covering_both() {
        let cs = [cand(1.0, 1e-8), cand(1.01, 1e-6), None];
        let c = fuse_checked(&cs, &Consistency::new()).unwrap();
        assert!(c.conflict && c.excluded == [false; 3]);
        assert!((c.failed[0] - 0.5).abs() < 1e-9 && (c.failed[1] - 0.5).abs() < 1e-9);
        // the 95 % interval holds both readings
        let half = 1.96 * c.std_err();
        assert!((c.rate - 1.0).abs() < half && (c.rate - 1.01).abs() < half);
    }

    #[test]
    fn an_impossible_reading_is_not_believed() {
        // a reset encoder counter reads 8000 rad/s, outside the stand's +-50 rad/s: the other
        // (less precise) sensor is believed, with no conflict
        let cs = [cand(0.002, 1e-8), cand(8000.0, 1e-10), None];
        let c = fuse_checked(&cs, &Consistency::new()).unwrap();
        assert_eq!(c.excluded, [false, true, false]);
        assert!(!c.conflict && (c.rate - 0.002).abs() < 1e-9, "{c:?}");
    }

    #[test]
    fn one_sensor_is_passed_through() {
        let c = fuse_checked(&[cand(2.0, 1e-4), None], &Consistency::new()).unwrap();
        assert_eq!((c.rate, c.variance, c.offered), (2.0, 1e-4, 1));
        assert!(fuse_checked::<f64, 2>(&[None, None], &Consistency::new()).is_err());
        assert!(Consistency::<f64>::new().with_failure_prob(0.0).is_err());
        assert!(Consistency::<f64>::new().with_failure_span(f64::NAN).is_err());
    }
}
