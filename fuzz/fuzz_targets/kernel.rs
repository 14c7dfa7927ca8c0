//! The kernel from arbitrary bit patterns, in f32 and f64: the special functions
//! (`special.rs`), the uniform + Gaussian law (`uniform_gauss.rs`), the Gaussian mixture
//! (`mixture.rs`) and the Fisher informations (`fisher.rs`).
//!
//! Every input runs through both precisions. Nothing may panic, and each function must keep
//! what its doc promises, no more:
//! - NaN in, NaN out where the doc says so; the documented NaN / -inf cases exactly;
//! - a log-density (`ln f`, `ln g`, a log-probability) of finite, valid arguments may be `-inf`
//!   (underflow) but never NaN, and never above its bound;
//! - `ln f` is exactly even and `d ln f / de` exactly odd, and the uniform + Gaussian law is
//!   log-concave (`d2 ln f / de2 <= 0`);
//! - ln f and all five derivatives are finite where `crates/core/tests/kernel_properties.rs`
//!   documents it: scales in 1e-20..1e20 (f64) or 1e-15..1e15 (f32) and true values
//!   representable by the bounds given there;
//! - constructors accept exactly the parameters their `# Errors` sections allow.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use ratefuse_core::{GaussMixture, UniformGauss, fisher, special};
use ratefuse_fuzz::{FuzzReal, Num, in_doc_range, same};

#[derive(Arbitrary, Debug)]
struct Input {
    /// The argument: `x` of the special functions, the error `e` of the laws, `a` of a mass.
    x: Num,
    /// The second argument: `b` of `ln_gauss_mass`, `sigma` or `lambda` of the laws.
    y: Num,
    /// The half-width `d` of the uniform + Gaussian law.
    d: Num,
    /// Mixture components `(weight, mean, sigma)`; more than 5 tests the capacity check.
    comps: Vec<(Num, Num, Num)>,
    /// Normalise the weights (`|w| / sum |w|`) first, so that most mixtures are valid.
    normalise: bool,
}

fuzz_target!(|input: Input| {
    run::<f64>(&input);
    run::<f32>(&input);
});

fn run<T: FuzzReal>(input: &Input) {
    let (x, y, d) = (input.x.get::<T>(), input.y.get::<T>(), input.d.get::<T>());
    special_functions(x, y);
    uniform_gauss(x, y, d);
    mixture(input, x, y);
}

/// `special.rs`: each check quotes the function's doc.
fn special_functions<T: FuzzReal>(x: T, y: T) {
    let p = T::NAME;
    // erf, erfc (libm): the error function and its complement, bounded by [-1, 1] and [0, 2]
    let r = special::erf(x);
    if x.is_nan() {
        assert!(r.is_nan(), "{p} erf({x:?}) = {r:?}");
    } else {
        assert!(r >= -T::one() && r <= T::one(), "{p} erf({x:?}) = {r:?}");
    }
    let r = special::erfc(x);
    if !x.is_nan() {
        assert!(r >= T::zero() && r <= T::cst(2.0), "{p} erfc({x:?}) = {r:?}");
    }
    // erfcx: "NaN in, NaN out"; accurate (so finite, and positive) for x >= 0; for x < 0 it
    // is 2 exp(x^2) - erfcx(-x) >= 1, which "overflows to +inf" (not NaN)
    let r = special::erfcx(x);
    if x.is_nan() {
        assert!(r.is_nan(), "{p} erfcx({x:?}) = {r:?}");
    } else if x >= T::zero() {
        assert!(r >= T::zero() && (r.finite() || !x.finite()), "{p} erfcx({x:?}) = {r:?}");
    } else {
        assert!(r >= T::one(), "{p} erfcx({x:?}) = {r:?}");
    }
    // ln_ndtr: "NaN in, NaN out"; ln of a probability (<= 0); the module doc: "no underflow
    // down to -1e150" (f64: x^2/2 is representable there)
    let r = special::ln_ndtr(x);
    if x.is_nan() {
        assert!(r.is_nan(), "{p} ln_ndtr({x:?}) = {r:?}");
    } else {
        assert!(r <= T::zero(), "{p} ln_ndtr({x:?}) = {r:?}");
        if p == "f64" && x.to_f64() >= -1e150 {
            assert!(r.finite(), "{p} ln_ndtr({x:?}) = {r:?}");
        }
    }
    // log1mexp: ln(1 - e^x) for x <= 0, "-inf at 0, NaN above 0 or for NaN"; below 0 it is
    // the log of a number in (0, 1], finite
    let r = special::log1mexp(x);
    if x.is_nan() || x > T::zero() {
        assert!(r.is_nan(), "{p} log1mexp({x:?}) = {r:?}");
    } else if x == T::zero() {
        assert!(r == -T::INF, "{p} log1mexp({x:?}) = {r:?}");
    } else {
        assert!(r.finite() && r <= T::zero(), "{p} log1mexp({x:?}) = {r:?}");
    }
    // ln_npdf: -x^2/2 - ln sqrt(2 pi), below zero for every non-NaN x (-inf at +-inf)
    let r = special::ln_npdf(x);
    if !x.is_nan() {
        assert!(r < T::zero(), "{p} ln_npdf({x:?}) = {r:?}");
    }
    // ln_gauss_mass(a, b): "-inf when a == b, NaN when a > b or either is NaN"; otherwise the
    // log of a probability: never NaN, at most 0 (a few ulp of rounding allowed)
    let (a, b) = (x, y);
    let r = special::ln_gauss_mass(a, b);
    if a.is_nan() || b.is_nan() || a > b {
        assert!(r.is_nan(), "{p} ln_gauss_mass({a:?}, {b:?}) = {r:?}");
    } else if a == b {
        assert!(r == -T::INF, "{p} ln_gauss_mass({a:?}, {b:?}) = {r:?}");
    } else {
        assert!(!r.is_nan(), "{p} ln_gauss_mass({a:?}, {b:?}) = {r:?}");
        assert!(r <= T::cst(4.0) * T::EPS, "{p} ln_gauss_mass({a:?}, {b:?}) = {r:?}");
    }
}

/// The representability bound of `kernel_properties.rs` (`ug_representable`): with
/// `u = |e|/sigma`, `h = d/sigma`, `B = u + h + 2`, every true value is below `HUGE / 8` when
/// `B^2`, `4 B / sigma` and `1 / sigma^2` are.
fn ug_representable<T: FuzzReal>(e: T, d: T, s: T) -> bool {
    let (e, d, s) = (e.to_f64(), d.to_f64(), s.to_f64());
    let lim = T::HUGE.to_f64() / 8.0;
    let b = e.abs() / s + d / s + 2.0;
    b.is_finite() && b * b < lim && 4.0 * b / s < lim && 1.0 / (s * s) < lim
}

/// `uniform_gauss.rs` and its Fisher information.
fn uniform_gauss<T: FuzzReal>(e: T, sigma: T, d: T) {
    let p = T::NAME;
    // new: "InvalidParameter unless d is finite and positive"
    let valid_d = d.finite() && d > T::zero();
    let ug = UniformGauss::new(d);
    assert_eq!(ug.is_ok(), valid_d, "{p} UniformGauss::new({d:?}) = {ug:?}");
    let Ok(ug) = ug else { return };

    let lp = ug.ln_pdf(e, sigma);
    let r = ug.derivs(e, sigma);
    let all = [lp, r.ln_f, r.d_e, r.d_s, r.d_ee, r.d_es, r.d_ss];
    let valid_sigma = sigma > T::zero() && sigma.finite();
    if e.is_nan() || !valid_sigma {
        // "NaN for NaN e or a sigma that is not positive and finite" (all fields, for derivs)
        assert!(all.iter().all(|v| v.is_nan()), "{p} d={d:?} e={e:?} sigma={sigma:?}: {all:?}");
    } else if e.finite() {
        // a log-density: -inf on underflow at worst, never NaN; at most ln(1 / 2d) (the law is
        // a Gaussian-smoothed uniform of height 1 / 2d), rounding allowed
        // (ln 2 + ln d, not ln(2d): 2d overflows for d > HUGE / 2)
        let top = -(T::ln_2() + d.ln());
        let tol = T::cst(1e-3) * top.abs().max(T::one());
        // (F1, fixed: NaN once |e| / sigma or d / sigma overflowed T)
        for v in [lp, r.ln_f] {
            assert!(!v.is_nan() && v <= top + tol, "{p} d={d:?} e={e:?} sigma={sigma:?}: ln f {v:?}");
        }
        // exactly even / odd in e (both branches take |e| and apply the sign afterwards)
        let m = ug.derivs(-e, sigma);
        assert!(
            same(m.ln_f, r.ln_f) && same(m.d_s, r.d_s) && same(m.d_ee, r.d_ee),
            "{p} {r:?} {m:?}"
        );
        assert!(
            same(m.d_ss, r.d_ss) && same(m.d_e, -r.d_e) && same(m.d_es, -r.d_es),
            "{p} {r:?} {m:?}"
        );
        // log-concave: the truncated normal's variance is below 1 (NaN is not > 0 either)
        assert!(!(r.d_ee > T::zero()), "{p} d={d:?} e={e:?} sigma={sigma:?}: d_ee {r:?}");
        // kernel_properties.rs: finite wherever the scales are in range and the true values
        // are representable
        if in_doc_range(d) && in_doc_range(sigma) && ug_representable(e, d, sigma) {
            assert!(
                all.iter().all(|v| v.finite()),
                "{p} d={d:?} e={e:?} sigma={sigma:?}: not finite where documented: {r:?} {lp:?}"
            );
        }
    }

    // Fisher information: J(h) is "NaN unless h is positive and finite"; an information (a
    // sum of squares times a density, positive quadrature weights) is never negative; inside
    // the documented range it is finite (the integrand is the finite ug law at sigma = 1)
    let h = if valid_sigma { d / sigma } else { sigma };
    let j = fisher::uniform_gauss_location(h);
    if !(h.finite() && h > T::zero()) {
        assert!(j.is_nan(), "{p} J({h:?}) = {j:?}");
    } else {
        assert!(!(j < T::zero()), "{p} J({h:?}) = {j:?}");
        if in_doc_range(h) {
            assert!(j.finite(), "{p} J({h:?}) = {j:?}");
        }
    }
    if valid_sigma {
        let i = ug.fisher_information(sigma);
        assert!(!(i < T::zero()), "{p} I(d={d:?}, sigma={sigma:?}) = {i:?}");
    }
}

/// Capacity of the fuzzed mixtures (the encoder's calibration uses 5).
const R: usize = 5;

/// The representability bound of `kernel_properties.rs` (`mix_representable`), at
/// `x = e / lambda`.
fn mix_representable<T: FuzzReal>(means: &[T], sigmas: &[T], e: T, lambda: T) -> bool {
    let lim = T::HUGE.to_f64() / 8.0;
    let x = e.to_f64() / lambda.to_f64();
    let smin = sigmas.iter().map(|s| s.to_f64()).fold(f64::INFINITY, f64::min);
    let b = means
        .iter()
        .zip(sigmas)
        .map(|(m, s)| (x.abs() + m.to_f64().abs()) / s.to_f64())
        .fold(0.0, f64::max)
        + 2.0;
    let c = lambda.to_f64() * smin;
    b.is_finite()
        && b * b < lim
        && b / c < lim
        && x.abs() / smin * b * b < lim
        && 1.0 / (c * c) < lim
}

/// `mixture.rs` and `fisher::mixture_location`.
fn mixture<T: FuzzReal>(input: &Input, e: T, lambda: T) {
    let p = T::NAME;
    let mut w: Vec<T> = input.comps.iter().map(|c| c.0.get::<T>()).collect();
    let means: Vec<T> = input.comps.iter().map(|c| c.1.get::<T>()).collect();
    let sigmas: Vec<T> = input.comps.iter().map(|c| c.2.get::<T>()).collect();
    if input.normalise {
        let total = w.iter().fold(T::zero(), |s, v| s + v.abs());
        for v in &mut w {
            *v = v.abs() / total;
        }
    }
    // new: the `# Errors` of GaussMixture::new, evaluated the same way (the weights' sum in T,
    // in order, against 1e-6)
    let positive = |v: &T| v.finite() && *v > T::zero();
    let sum = w.iter().fold(T::zero(), |s, v| s + *v);
    let valid = !w.is_empty()
        && w.len() <= R
        && w.iter().all(positive)
        && !((sum - T::one()).abs() > T::cst(1e-6))
        && means.iter().all(|m| m.finite())
        && sigmas.iter().all(positive)
        // "OutOfRange: so small, subnormal, that 1 / sigma overflows" (was finding F2)
        && sigmas.iter().all(|s| s.recip().finite());
    let m = GaussMixture::<T, R>::new(&w, &means, &sigmas);
    assert_eq!(m.is_ok(), valid, "{p} GaussMixture::new({w:?}, {means:?}, {sigmas:?}) = {m:?}");
    let Ok(m) = m else { return };
    let what = || format!("{p} mixture w={w:?} mu={means:?} sigma={sigmas:?}");
    // F2 (fixed): `new` refuses a sigma whose reciprocal overflows, and ln_pdf / derivs are NaN
    // for such a lambda (documented)

    // ln g: "NaN for NaN x"; a log-density otherwise (may underflow to -inf, never NaN)
    let x = e;
    let lg = m.ln_g(x);
    let (g0, g1, g2) = m.ln_g_derivs(x);
    if x.is_nan() {
        assert!(lg.is_nan() && g0.is_nan() && g1.is_nan() && g2.is_nan(), "{}: x NaN", what());
    } else if x.finite() {
        assert!(!lg.is_nan(), "{}: ln_g({x:?}) = {lg:?}", what());
        assert!(!g0.is_nan(), "{}: ln_g_derivs({x:?}).0 = {g0:?}", what());
    }

    // ln f(e; lambda) and derivs: "NaN for NaN e or a lambda that is not positive and
    // finite"; otherwise a log-density
    let lp = m.ln_pdf(e, lambda);
    let r = m.derivs(e, lambda);
    let all = [lp, r.ln_f, r.d_e, r.d_l, r.d_ee, r.d_el, r.d_ll];
    let valid_lambda = lambda > T::zero() && lambda.finite() && lambda.recip().finite();
    if e.is_nan() || !valid_lambda {
        assert!(all.iter().all(|v| v.is_nan()), "{}: e={e:?} lambda={lambda:?}: {all:?}", what());
    } else if e.finite() {
        assert!(!lp.is_nan() && !r.ln_f.is_nan(), "{}: e={e:?} lambda={lambda:?}: {all:?}", what());
        // kernel_properties.rs: finite for mixture scales in range whose true values are
        // representable
        let scales_ok = in_doc_range(lambda)
            && sigmas.iter().all(|s| in_doc_range(*s))
            && means.iter().all(|mu| mu.to_f64().abs() <= T::DOC_RANGE.1);
        if scales_ok && mix_representable(&means, &sigmas, e, lambda) {
            assert!(
                all.iter().all(|v| v.finite()),
                "{}: e={e:?} lambda={lambda:?}: not finite where documented: {r:?} {lp:?}",
                what()
            );
        }
    }

    // location information: a sum of squares times a density with positive quadrature
    // weights, never negative
    let info = m.location_information();
    assert!(!(info < T::zero()), "{}: information {info:?}", what());
}
