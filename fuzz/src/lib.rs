//! Shared pieces of the fuzz targets: numbers from arbitrary bytes in both precisions, and the
//! checks of the contracts the core documents.
//!
//! A [`Num`] is decoded either from a raw bit pattern (every NaN payload, subnormal, infinity
//! and huge value the format has) or from a decimal `m * 10^e` spanning the whole exponent
//! range, or from a small table of edge values: raw bits alone would almost never hit the
//! moderate values where the estimators actually iterate, decimals alone never a NaN payload.

use arbitrary::Arbitrary;
use ratefuse_core::{Estimate, Real};

/// A scalar the fuzz targets can make from arbitrary bits: `f32` or `f64`.
pub trait FuzzReal: Real {
    /// The value whose bit pattern is the low bits of `bits`.
    fn from_bits64(bits: u64) -> Self;
    /// Smallest and largest scales over which the kernel's finiteness is documented
    /// (`crates/core/tests/kernel_properties.rs`: 1e-20..1e20 in f64, 1e-15..1e15 in f32).
    const DOC_RANGE: (f64, f64);
    /// Name for messages.
    const NAME: &'static str;
}

impl FuzzReal for f64 {
    fn from_bits64(bits: u64) -> Self {
        f64::from_bits(bits)
    }
    const DOC_RANGE: (f64, f64) = (1e-20, 1e20);
    const NAME: &'static str = "f64";
}

impl FuzzReal for f32 {
    fn from_bits64(bits: u64) -> Self {
        f32::from_bits(bits as u32)
    }
    const DOC_RANGE: (f64, f64) = (1e-15, 1e15);
    const NAME: &'static str = "f32";
}

/// Edge values worth trying on purpose.
const SPECIALS: [f64; 16] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    -f64::MAX,
    f64::MIN_POSITIVE,
    5e-324, // the smallest subnormal
    1e-300,
    1e300,
    f32::MAX as f64,
    f32::MIN_POSITIVE as f64,
];

/// A number from arbitrary bytes (see the module doc).
#[derive(Arbitrary, Clone, Copy, Debug)]
pub enum Num {
    /// Any bit pattern of the precision (the low 32 bits for `f32`).
    Bits(u64),
    /// `mantissa / 1000 * 10^exponent`, the exponent wrapped into -330..=330.
    Sci { mantissa: i16, exponent: i16 },
    /// `v / 64`: small values, exact in both precisions.
    Small(i16),
    /// One of [`SPECIALS`].
    Special(u8),
}

impl Num {
    /// The value in `T` (decimals are formed in f64 and rounded to `T`).
    pub fn get<T: FuzzReal>(self) -> T {
        match self {
            Num::Bits(b) => T::from_bits64(b),
            Num::Sci { mantissa, exponent } => {
                let e = i32::from(exponent).rem_euclid(661) - 330;
                T::cst(f64::from(mantissa) / 1000.0 * 10f64.powi(e))
            }
            Num::Small(v) => T::cst(f64::from(v) / 64.0),
            Num::Special(i) => T::cst(SPECIALS[usize::from(i) % SPECIALS.len()]),
        }
    }
}

/// `true` when `x` is finite, positive and within `T`'s documented kernel range.
pub fn in_doc_range<T: FuzzReal>(x: T) -> bool {
    let v = x.to_f64();
    v >= T::DOC_RANGE.0 && v <= T::DOC_RANGE.1
}

/// Bit-equal, or both NaN: what "exactly even / odd" means for floats that may be NaN.
pub fn same<T: Real>(a: T, b: T) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

/// The documented contract of an `Ok` estimate (`Estimate::checked`, the core README): a
/// finite value and a finite, positive variance.
///
/// # Panics
/// When the estimate breaks it (that is the finding).
pub fn assert_ok_estimate<T: Real>(what: &str, e: &Estimate<T>) {
    assert!(e.value.finite(), "{what}: Ok estimate with a non-finite value: {e:?}");
    assert!(
        e.variance.finite() && e.variance > T::zero(),
        "{what}: Ok estimate whose variance is not finite and positive: {e:?}"
    );
}

/// Whether the open finding `id` (see docs/fuzzing.md, "Findings") is to be skipped: listed in
/// the environment variable `RATEFUSE_FUZZ_SKIP` (comma-separated ids, or `all`). By default
/// nothing is skipped, so a committed regression input keeps failing until its bug is fixed;
/// a long campaign can skip the known ones to look for others.
pub fn skip_known(id: &str) -> bool {
    use std::sync::OnceLock;
    static SKIP: OnceLock<Vec<String>> = OnceLock::new();
    let list = SKIP.get_or_init(|| {
        std::env::var("RATEFUSE_FUZZ_SKIP")
            .unwrap_or_default()
            .split(',')
            .map(|s| s.trim().to_owned())
            .filter(|s| !s.is_empty())
            .collect()
    });
    list.iter().any(|s| s == id || s == "all")
}
