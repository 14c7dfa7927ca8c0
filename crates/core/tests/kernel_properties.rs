//! Properties of the kernel over many decades of its inputs, in f64 and f32 (proptest, fixed
//! seed, so every run draws the same cases).
//!
//! - Finite: `ln f` and all five derivatives of both laws are finite for any finite `e` and
//!   `d`, `sigma` (`lambda`, mixture scales) over 1e-20..1e20 in f64 and 1e-15..1e15 in f32,
//!   except where the true value itself is not representable. That is decided from bounds on
//!   the true magnitudes (below), and only those cases are skipped: with `u = |e|/sigma`,
//!   `h = d/sigma`, `B = u + h + 2`, the uniform + Gaussian values are bounded by
//!   `|ln f| <= B^2/2 + |ln 2d|`, `|d_s|, |d_ss| <= 6 B^2`, `|d_e|, |d_es| <= 4 B / sigma`,
//!   `|d_ee| <= 1/sigma^2`; a case is skipped when one of these exceeds `HUGE / 8`. The same
//!   for mixtures with `B = max_j (|x| + |mu_j|) / sigma_j + 2` and `c = lambda min sigma_j`:
//!   `B^2`, `B / c` and `(|x| / min sigma_j) B^2` (for `d_ll` and `c d_el`) against `HUGE / 8`.
//! - Shape: `ln f` is even in `e` and `d ln f / de` odd (exactly), and `d2 ln f / de2 <= 0`
//!   (the law is log-concave: the truncated normal has variance below 1).
//! - Derivatives: each analytic first derivative against a 5-point central difference of
//!   `ln f` (in `e` and in `ln sigma` / `ln lambda`), each second derivative against one of the
//!   analytic first derivatives, in the normalised units of `tests/common/mod.rs`. The
//!   difference has truncation error `O(step^4)` and rounding error about
//!   `eps |value| / step`; the tolerance is `rel max(1, |analytic|)` plus that rounding bound
//!   (`rel` = 1e-7 in f64, 1e-3 in f32), plus, for mixtures, the conditioning allowance
//!   `eps K` of `common::competition`.

use crate::common;

use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed};
use ratefuse_core::{GaussMixture, Real, UniformGauss};

/// A fixed seed (the same cases every run), failures saved to
/// `crates/core/proptest-regressions/kernel_properties.txt` and replayed first.
fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x7261_7465_6675_7365),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/kernel_properties.txt",
        ))),
        ..Config::default()
    }
}

/// `10^p` for `p` uniform in `[lo, hi]`.
fn decades(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..=hi).prop_map(|p| 10f64.powf(p))
}

fn signed(s: impl Strategy<Value = f64>) -> impl Strategy<Value = f64> {
    (s, any::<bool>()).prop_map(|(x, neg)| if neg { -x } else { x })
}

/// A standardised residual `z = e / sigma` for half-width `h`: inside, near an edge, in the
/// tail out to `h + 10^tail_decades`, tiny, around `|z| h = 1`, or 0.
fn z_for(h: f64, tail_decades: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        signed((0.0..1.0).prop_map(move |f: f64| f * h)),
        signed((-6.0..6.0).prop_map(move |o: f64| (h + o).max(0.0))),
        signed(decades(-1.0, tail_decades).prop_map(move |o| h + o)),
        signed(decades(-12.0, 0.0)),
        // around u h = 1, where the narrow branch (h < 0.1) ends
        signed(decades(-0.5, 0.5).prop_map(move |f| f / h)),
        Just(0.0),
    ]
}

// ---------------------------------------------------------------------------------------------
// uniform + Gaussian

/// Bound-based test that every true value is representable in `T` (see the crate doc above).
fn ug_representable<T: Real>(e: f64, d: f64, s: f64) -> bool {
    let lim = T::HUGE.to_f64() / 8.0;
    let b = e.abs() / s + d / s + 2.0;
    b.is_finite() && b * b < lim && 4.0 * b / s < lim && 1.0 / (s * s) < lim
}

fn ug_finite<T: Real>(e: f64, d: f64, s: f64) -> Result<(), TestCaseError> {
    let (et, dt, st) = (T::cst(e), T::cst(d), T::cst(s));
    let (e, d, s) = (et.to_f64(), dt.to_f64(), st.to_f64());
    if !(d > 0.0) || !(s > 0.0) || !ug_representable::<T>(e, d, s) {
        return Ok(());
    }
    let ug = UniformGauss::new(dt).unwrap();
    let r = ug.derivs(et, st);
    let lp = ug.ln_pdf(et, st);
    let all = [lp, r.ln_f, r.d_e, r.d_s, r.d_ee, r.d_es, r.d_ss];
    prop_assert!(all.iter().all(|v| v.finite()), "e={e:e} d={d:e} sigma={s:e}: {r:?} {lp}");
    // shape: even, odd, log-concave
    let m = ug.derivs(-et, st);
    prop_assert!(m.ln_f == r.ln_f && m.d_e == -r.d_e && m.d_s == r.d_s, "{r:?} {m:?}");
    prop_assert!(m.d_ee == r.d_ee && m.d_es == -r.d_es && m.d_ss == r.d_ss, "{r:?} {m:?}");
    prop_assert!(r.d_ee <= T::zero(), "d_ee > 0: e={e:e} d={d:e} sigma={s:e}: {r:?}");
    Ok(())
}

/// The derivative at `x[0]` of the polynomial through the five points `(x[i], v[i])`, as
/// weights on `v` (Lagrange; O(step^4) like the 5-point central difference, but exact for the
/// nodes as they are after rounding the inputs to `T`, which in f32 are not evenly spaced).
fn lagrange_weights(x: &[f64; 5]) -> [f64; 5] {
    let mut w = [0.0; 5];
    for i in 0..5 {
        let mut den = 1.0;
        for j in 0..5 {
            if j != i {
                den *= x[i] - x[j];
            }
        }
        let mut num = 0.0;
        for m in (0..5).filter(|&m| m != i) {
            let mut p = 1.0;
            for j in (0..5).filter(|&j| j != i && j != m) {
                p *= x[0] - x[j];
            }
            num += p;
        }
        w[i] = num / den;
    }
    w
}

/// Five nodes `x0, x0 +- k, x0 +- 2k` as `T` numbers (in f64), or `None` if rounding merged two.
fn nodes<T: Real>(x0: f64, k: f64) -> Option<[f64; 5]> {
    let r = |x: f64| T::cst(x).to_f64();
    let n = [r(x0), r(x0 - 2.0 * k), r(x0 - k), r(x0 + k), r(x0 + 2.0 * k)];
    (n[1] < n[2] && n[2] < n[0] && n[0] < n[3] && n[3] < n[4]).then_some(n)
}

/// `sum w_i v_i` over the values' component `c`, and the rounding noise bound
/// `20 eps max(1, |v|) sum |w_i|` of the differenced component `m`.
fn apply(w: &[f64; 5], v: &[[f64; 6]; 5], c: usize, eps: f64) -> (f64, f64) {
    let d = (0..5).map(|i| w[i] * v[i][c]).sum();
    let mag = v.iter().map(|r| r[c].abs()).fold(1.0, f64::max);
    let wsum: f64 = w.iter().map(|x| x.abs()).sum();
    (d, 20.0 * eps * mag * wsum)
}

/// Normalised values: `[ln f, sigma d_e, d_s, sigma^2 d_ee, sigma d_es, d_ss]`.
fn ug_norm<T: Real>(ug: &UniformGauss<T>, e: f64, s: f64) -> [f64; 6] {
    let r = ug.derivs(T::cst(e), T::cst(s));
    [
        r.ln_f.to_f64(),
        s * r.d_e.to_f64(),
        r.d_s.to_f64(),
        s * s * r.d_ee.to_f64(),
        s * r.d_es.to_f64(),
        r.d_ss.to_f64(),
    ]
}

fn ug_differences<T: Real>(e: f64, d: f64, s: f64) -> Result<(), TestCaseError> {
    let eps = T::EPS.to_f64();
    let (step, rel) = if common::single::<T>() { (1e-2, 1e-3) } else { (1e-3, 1e-7) };
    let (e, d, s) = (T::cst(e).to_f64(), T::cst(d).to_f64(), T::cst(s).to_f64());
    let ug = UniformGauss::new(T::cst(d)).unwrap();
    // nodes in z = e / sigma (sigma fixed) and in ln sigma, as they are after rounding to T
    let (Some(ne), Some(ns)) = (nodes::<T>(e, step * s), nodes::<T>(s, step * s)) else {
        return Ok(());
    };
    let ve = ne.map(|x| ug_norm(&ug, x, s));
    let vs = ns.map(|x| ug_norm(&ug, e, x));
    let we = lagrange_weights(&ne.map(|x| x / s));
    let ws = lagrange_weights(&ns.map(f64::ln));
    let c = ve[0];
    // d/dz of ln f is sigma d_e, of sigma d_e it is sigma^2 d_ee, of d_s it is sigma d_es;
    // d/ds of ln f is d_s, of d_s it is d_ss, and of sigma d_e it is sigma d_es + sigma d_e
    let (sde, n0) = apply(&we, &ve, 0, eps);
    let (ds, n1) = apply(&ws, &vs, 0, eps);
    let (sdee, n2) = apply(&we, &ve, 1, eps);
    let (sdes_a, n3) = apply(&ws, &vs, 1, eps);
    let (sdes_b, n4) = apply(&we, &ve, 2, eps);
    let (dss, n5) = apply(&ws, &vs, 2, eps);
    let cases = [
        ("sigma d_e", c[1], sde, n0),
        ("d_s", c[2], ds, n1),
        ("sigma^2 d_ee", c[3], sdee, n2),
        ("sigma d_es (sigma d_e in s)", c[4], sdes_a - c[1], n3),
        ("sigma d_es (d_s in e)", c[4], sdes_b, n4),
        ("d_ss", c[5], dss, n5),
    ];
    for (name, an, fd, noise) in cases {
        let tol = rel * an.abs().max(1.0) + noise;
        prop_assert!(
            (an - fd).abs() <= tol,
            "{name}: analytic {an:e}, difference {fd:e} (tol {tol:.2e}) at e={e:e} d={d:e} sigma={s:e} (h={:e}, z={:e})",
            d / s,
            e / s
        );
    }
    Ok(())
}

fn ug_case(
    h_dec: (f64, f64),
    s_dec: (f64, f64),
    tail: f64,
) -> impl Strategy<Value = (f64, f64, f64)> {
    (decades(h_dec.0, h_dec.1), decades(s_dec.0, s_dec.1))
        .prop_flat_map(move |(h, s)| (z_for(h, tail), Just(h), Just(s)))
        .prop_map(|(z, h, s)| (z * s, h * s, s))
}

/// Any finite e: structured residuals, or raw values over the whole range.
fn ug_any(d_dec: f64, e_dec: f64) -> impl Strategy<Value = (f64, f64, f64)> {
    prop_oneof![
        ug_case((-d_dec, d_dec), (-d_dec / 2.0, d_dec / 2.0), 200.0),
        (signed(decades(-e_dec, e_dec)), decades(-d_dec, d_dec), decades(-d_dec, d_dec)),
        (signed(decades(-e_dec, e_dec)), decades(-d_dec, d_dec), decades(-d_dec, d_dec))
            .prop_map(|(e, d, s)| (e.signum() * (d + (e.abs() % (10.0 * s))), d, s)),
    ]
}

proptest! {
    #![proptest_config(config(3000))]

    #[test]
    fn uniform_gauss_finite_f64((e, d, s) in ug_any(20.0, 300.0)) {
        ug_finite::<f64>(e, d, s)?;
    }

    #[test]
    fn uniform_gauss_finite_f32((e, d, s) in ug_any(15.0, 38.0)) {
        ug_finite::<f32>(e, d, s)?;
    }
}

proptest! {
    #![proptest_config(config(1500))]

    #[test]
    fn uniform_gauss_derivatives_f64((e, d, s) in ug_case((-6.0, 4.0), (-6.0, 6.0), 3.0)) {
        ug_differences::<f64>(e, d, s)?;
    }

    #[test]
    fn uniform_gauss_derivatives_f32((e, d, s) in ug_case((-3.0, 3.0), (-3.0, 3.0), 2.0)) {
        ug_differences::<f32>(e, d, s)?;
    }
}

// ---------------------------------------------------------------------------------------------
// mixtures

type Def = (Vec<f64>, Vec<f64>, Vec<f64>);

/// 1 to 5 components at a common scale: weights normalised, means within 10 scales, sigmas
/// 0.03..10 scales.
fn mixture_def(scale_dec: f64) -> impl Strategy<Value = Def> {
    (1usize..=5, decades(-scale_dec, scale_dec)).prop_flat_map(|(n, scale)| {
        (
            prop::collection::vec(0.05..1.0_f64, n),
            prop::collection::vec(-10.0..10.0_f64, n),
            prop::collection::vec(-1.5..1.0_f64, n),
        )
            .prop_map(move |(w, m, ls)| {
                let tot: f64 = w.iter().sum();
                let w = w.iter().map(|x| x / tot).collect();
                let m = m.iter().map(|x| x * scale).collect();
                let s = ls.iter().map(|p| 10f64.powf(*p) * scale).collect();
                (w, m, s)
            })
    })
}

/// The definition as T numbers (what the kernel sees), and the mixture.
fn mix_build<T: Real>(def: &Def) -> (Def, GaussMixture<T, 5>) {
    let r = |v: &Vec<f64>| v.iter().map(|&x| T::cst(x).to_f64()).collect::<Vec<f64>>();
    let d = (r(&def.0), r(&def.1), r(&def.2));
    let m = common::build::<T>(&d);
    (d, m)
}

/// A point of the unscaled mixture: near a component, between, or far out.
fn mix_x(def: &Def) -> impl Strategy<Value = f64> + use<> {
    let (m, s) = (def.1.clone(), def.2.clone());
    let lo = m.iter().zip(&s).map(|(a, b)| a - 10.0 * b).fold(f64::INFINITY, f64::min);
    let hi = m.iter().zip(&s).map(|(a, b)| a + 10.0 * b).fold(f64::NEG_INFINITY, f64::max);
    let smax = s.iter().copied().fold(0.0, f64::max);
    let n = m.len();
    prop_oneof![
        (0..n, -10.0..10.0_f64).prop_map(move |(j, t)| m[j] + t * s[j]),
        (0.0..1.0_f64).prop_map(move |f| lo + f * (hi - lo)),
        signed(decades(1.0, 6.0)).prop_map(move |o| if o < 0.0 {
            lo + o * smax
        } else {
            hi + o * smax
        }),
    ]
}

fn mix_representable<T: Real>(def: &Def, x: f64, lambda: f64) -> bool {
    let lim = T::HUGE.to_f64() / 8.0;
    let smin = def.2.iter().copied().fold(f64::INFINITY, f64::min);
    let b =
        def.1.iter().zip(&def.2).map(|(m, s)| (x.abs() + m.abs()) / s).fold(0.0, f64::max) + 2.0;
    let c = lambda * smin;
    b.is_finite()
        && b * b < lim
        && b / c < lim
        && x.abs() / smin * b * b < lim
        && 1.0 / (c * c) < lim
}

fn mix_finite<T: Real>(def: &Def, e: f64, lambda: f64) -> Result<(), TestCaseError> {
    let (def, m) = mix_build::<T>(def);
    let (et, lt) = (T::cst(e), T::cst(lambda));
    let (e, lambda) = (et.to_f64(), lt.to_f64());
    if !(lambda > 0.0) || !mix_representable::<T>(&def, e / lambda, lambda) {
        return Ok(());
    }
    let r = m.derivs(et, lt);
    let lp = m.ln_pdf(et, lt);
    let all = [lp, r.ln_f, r.d_e, r.d_l, r.d_ee, r.d_el, r.d_ll];
    prop_assert!(all.iter().all(|v| v.finite()), "{def:?} e={e:e} lambda={lambda:e}: {r:?} {lp}");
    Ok(())
}

/// Normalised values `[ln f, c d_e, d_l, c^2 d_ee, c d_el, d_ll]`, `c = lambda min sigma_j`.
fn mix_norm<T: Real>(m: &GaussMixture<T, 5>, smin: f64, e: f64, lambda: f64) -> [f64; 6] {
    let r = m.derivs(T::cst(e), T::cst(lambda));
    let c = lambda * smin;
    [
        r.ln_f.to_f64(),
        c * r.d_e.to_f64(),
        r.d_l.to_f64(),
        c * c * r.d_ee.to_f64(),
        c * r.d_el.to_f64(),
        r.d_ll.to_f64(),
    ]
}

fn mix_differences<T: Real>(def: &Def, x: f64, lambda: f64) -> Result<(), TestCaseError> {
    let eps = T::EPS.to_f64();
    let (step, rel) = if common::single::<T>() { (1e-2, 1e-3) } else { (1e-3, 1e-7) };
    let (def, m) = mix_build::<T>(def);
    let smin = def.2.iter().copied().fold(f64::INFINITY, f64::min);
    let lambda = T::cst(lambda).to_f64();
    let e = T::cst(x * lambda).to_f64();
    let c = lambda * smin;
    // normalised with the unperturbed c, so that each difference is of one function:
    // d/d(e/c) of ln f is c d_e, of c d_e it is c^2 d_ee, of d_l it is c d_el; d/dl of ln f
    // is d_l, of d_l it is d_ll, and of c d_e it is c d_el
    let at = |e: f64, l: f64| {
        let v = mix_norm(&m, smin, e, l);
        let k = c / (l * smin);
        [v[0], v[1] * k, v[2], v[3] * k * k, v[4] * k, v[5]]
    };
    // Both steps move x = e / lambda by the same dx = step min sigma_j / (1 + sqrt K): where
    // components compete the responsibilities switch over about sigma / sqrt(K), and a minor
    // component's tail (responsibility 1e-9, say, 8 sigma out) still bends ln g on the scale
    // of its own sigma. A step in l moves x by |x| dl.
    let kc = common::competition(&def, e / lambda);
    let step_e = step / (1.0 + kc.sqrt());
    let step_l = step_e / (e / lambda / smin).abs().max(1.0);
    let (Some(ne), Some(nl)) = (nodes::<T>(e, step_e * c), nodes::<T>(lambda, step_l * lambda))
    else {
        return Ok(());
    };
    let ve = ne.map(|x| at(x, lambda));
    let vl = nl.map(|l| at(e, l));
    let we = lagrange_weights(&ne.map(|x| x / c));
    let wl = lagrange_weights(&nl.map(f64::ln));
    let v0 = ve[0];
    let (cde, n0) = apply(&we, &ve, 0, eps);
    let (dl, n1) = apply(&wl, &vl, 0, eps);
    let (cdee, n2) = apply(&we, &ve, 1, eps);
    let (cdel_a, n3) = apply(&wl, &vl, 1, eps);
    let (cdel_b, n4) = apply(&we, &ve, 2, eps);
    let (dll, n5) = apply(&wl, &vl, 2, eps);
    let cases = [
        ("c d_e", v0[1], cde, n0),
        ("d_l", v0[2], dl, n1),
        ("c^2 d_ee", v0[3], cdee, n2),
        ("c d_el (c d_e in l)", v0[4], cdel_a, n3),
        ("c d_el (d_l in e)", v0[4], cdel_b, n4),
        ("d_ll", v0[5], dll, n5),
    ];
    for (name, an, fd, noise) in cases {
        // the differenced values carry the conditioning error eps K too
        let tol = (rel + 16.0 * eps * kc) * an.abs().max(1.0) + noise * (1.0 + 16.0 * kc);
        prop_assert!(
            (an - fd).abs() <= tol,
            "{name}: analytic {an:e}, difference {fd:e} (tol {tol:.2e}) at {def:?} e={e:e} lambda={lambda:e}"
        );
    }
    Ok(())
}

fn mix_case(scale_dec: f64) -> impl Strategy<Value = (Def, f64, f64)> {
    mixture_def(scale_dec)
        .prop_flat_map(|def| (mix_x(&def), Just(def)))
        .prop_flat_map(|(x, def)| (Just(def), Just(x), decades(-3.0, 3.0)))
}

fn mix_any(scale_dec: f64, e_dec: f64) -> impl Strategy<Value = (Def, f64, f64)> {
    prop_oneof![
        mix_case(scale_dec).prop_map(|(d, x, l)| (d, x * l, l)),
        (mixture_def(scale_dec), signed(decades(-e_dec, e_dec)), decades(-scale_dec, scale_dec)),
    ]
}

proptest! {
    #![proptest_config(config(2000))]

    #[test]
    fn mixture_finite_f64((def, e, l) in mix_any(20.0, 300.0)) {
        mix_finite::<f64>(&def, e, l)?;
    }

    #[test]
    fn mixture_finite_f32((def, e, l) in mix_any(12.0, 38.0)) {
        mix_finite::<f32>(&def, e, l)?;
    }

    #[test]
    fn mixture_derivatives_f64((def, x, l) in mix_case(6.0)) {
        mix_differences::<f64>(&def, x, l)?;
    }

    #[test]
    fn mixture_derivatives_f32((def, x, l) in mix_case(3.0)) {
        mix_differences::<f32>(&def, x, l)?;
    }
}
