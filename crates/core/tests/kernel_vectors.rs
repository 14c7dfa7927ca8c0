//! The numerical kernel against 50-digit mpmath references.
//!
//! The vectors in `tests/data` (`special.csv`, `uniform_gauss.csv`, `mixtures.csv`,
//! `mixture.csv`, `fisher.csv`) are made by `python3 scripts/gen_kernel_vectors.py`; the
//! loading, the error measures and the tolerances are in `tests/common/mod.rs` (shared with
//! `examples/accuracy_table.rs`, which prints the worst errors as `docs/accuracy.md`):
//!
//! | what | f64 | f32 |
//! |---|---|---|
//! | erf, erfc, log1mexp (relative) | 4 eps | 4 eps |
//! | erfcx, ln_ndtr, ln_npdf (relative) | 8 eps | 8 eps |
//! | ln_gauss_mass (relative) | 16 eps | 16 eps |
//! | ln f, both laws (relative to max(1, \|ln f\|)) | 1e-13 | 2e-5 |
//! | first derivatives (normalised, relative to max(1, \|ref\|)) | 1e-10 | 1e-5 |
//! | second derivatives (same) | 1e-7 | 1e-4 |
//! | J(h), mixture location information (relative) | 1e-10 | 1e-5 |
//!
//! Relative errors use the floor TINY (the smallest normal number), so results in the
//! subnormal range are held to an absolute `tol * TINY`. In f32, special-function rows whose
//! inputs lie outside the f32 range or whose reference overflows f32 are skipped; the
//! uniform + Gaussian and mixture inputs are all f32 numbers. Mixture rows where two
//! components compete far from both are held to a bound in units of their condition number
//! instead (see `common::competition`).

use crate::common;

use common::assert_all;

#[test]
fn special_functions_f64() {
    assert_all(&common::special::<f64>());
}

#[test]
fn special_functions_f32() {
    assert_all(&common::special::<f32>());
}

#[test]
fn uniform_gauss_f64() {
    assert_all(&common::uniform_gauss::<f64>());
}

#[test]
fn uniform_gauss_f32() {
    assert_all(&common::uniform_gauss::<f32>());
}

#[test]
fn mixture_f64() {
    assert_all(&common::mixture::<f64>());
}

#[test]
fn mixture_f32() {
    assert_all(&common::mixture::<f32>());
}

/// J(h) against mpmath over h = 1e-6..1e4, METHOD.md's five values to their 5 significant
/// digits, `h J(h) -> 0.903197`, and the location information of the test mixtures.
#[test]
fn fisher_information_reference() {
    let mut checks = common::fisher::<f64>();
    checks.extend(common::fisher::<f32>());
    assert_all(&checks);
}

/// The vectors cover what the generator says they cover (a guard against an emptied file).
#[test]
fn vectors_cover_the_grid() {
    let ug = common::load("uniform_gauss.csv");
    let (cd, cs, ce) = (ug.col("d"), ug.col("sigma"), ug.col("e"));
    let (mut hmin, mut hmax, mut zmax) = (f64::INFINITY, 0.0_f64, 0.0_f64);
    for row in &ug.rows {
        let (d, s, e) = (common::num(&row[cd]), common::num(&row[cs]), common::num(&row[ce]));
        hmin = hmin.min(d / s);
        hmax = hmax.max(d / s);
        zmax = zmax.max((e.abs() / s) - d / s);
    }
    assert!(hmin < 1.01e-6 && hmax > 0.99e4 && zmax > 49.0, "{hmin} {hmax} {zmax}");
    let defs = common::mixture_defs();
    assert!(defs.iter().any(|d| d.0.len() == 1) && defs.iter().any(|d| d.0.len() == 5));
}
