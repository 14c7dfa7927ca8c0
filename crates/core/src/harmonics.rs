//! Compensation of an encoder's calibrated periodic angle errors (METHOD.md section 7).
//!
//! A precision encoder's reading carries errors that are a smooth periodic function of the scale
//! angle: eccentricity and ellipticity of the disc (once and twice per revolution), the
//! interpolation error of the read head (once per line). A calibration run measures them as
//! harmonics of the scale angle `theta`,
//!
//! ```text
//! h(theta) = sum_k a_k sin(n_k theta) + b_k cos(n_k theta)        (rad)
//! ```
//!
//! and [`Compensation`] subtracts `K h(theta_c)` from each count `c` before the line is fitted,
//! with `theta_c = 2 pi ((c - c_0) mod C) / C` the scale angle the count reads (`C` counts per
//! revolution, `c_0` the count at zero angle). The phase `n_k theta_c` is formed from the count in
//! integer arithmetic, `(n_k (c - c_0)) mod C`, so it is exact for any count and any order (an
//! interpolation error has `n_k` = the number of lines), in `f32` as in `f64`. The error is
//! evaluated at the read angle rather than the true one: they differ by the error itself, whose
//! effect is `h'(theta) h(theta)`, below `1e-4` counts for the default stand's harmonics.
//!
//! What the calibration could not measure, the standard errors of `(a_k, b_k)`, stays in the
//! encoder's systematic budget as periodic terms of amplitude `(se_a^2 + se_b^2)^(1/2)`
//! ([`crate::budget::EncoderBudget`]): a residual `da sin + db cos` with independent errors of
//! those variances has that mean-square amplitude.

use crate::Real;
use crate::error::{Error, Reason, finite};
use crate::trig::sin_cos_turn;

/// `sin` and `cos` of the phase `order theta_c` of the scale angle that `count` reads on an
/// encoder of `counts_per_revolution` counts whose count at zero angle is `count_offset`: of
/// `2 pi m / C` with `m = (order (count - count_offset)) mod C`, the product and the remainders
/// in integers, so exact for any count and order, and the turn reduced exactly
/// (`trig::sin_cos_turn`). What the compensation subtracts at and what a harmonic calibration
/// regresses on (`ratefuse_sim::harmonic_cal`). `(0, 1)` for a non-positive `C`.
pub fn sin_cos<T: Real>(
    count: i64,
    order: u64,
    counts_per_revolution: i64,
    count_offset: i64,
) -> (T, T) {
    match phase_count(count, order, counts_per_revolution, count_offset) {
        Some(m) => sin_cos_turn(T::from_int(m) / T::from_int(counts_per_revolution)),
        None => (T::zero(), T::one()),
    }
}

/// `(order (count - count_offset)) mod C` (in `[0, C)`), `None` for `C <= 0`. In 64-bit
/// integers for any count, offset and order: both remainders are taken before the difference,
/// the order is reduced modulo `C` first, and a product that would overflow is formed by
/// doubling and adding modulo `C` (every operand below `C`, so every sum below `2 C`). The same
/// integer as the 128-bit arithmetic (test `phase_count_is_the_wide_one`); an MCU has no
/// 128-bit division, and its software one was 1.8 kB of the firmware's flash
/// (crates/firmware/README.md).
#[inline]
fn phase_count(
    count: i64,
    order: u64,
    counts_per_revolution: i64,
    count_offset: i64,
) -> Option<i64> {
    let c = counts_per_revolution;
    if c <= 0 {
        return None;
    }
    // both in [0, C), so their difference is in (-C, C)
    let mut p = count.checked_rem_euclid(c)? - count_offset.checked_rem_euclid(c)?;
    if p < 0 {
        p += c;
    }
    let cu = c.unsigned_abs();
    let o = order.checked_rem(cu)?;
    let pu = p.unsigned_abs();
    let m = match o.checked_mul(pu) {
        Some(prod) => prod.checked_rem(cu)?,
        None => mul_mod(o, pu, cu),
    };
    i64::try_from(m).ok()
}

/// `a b mod c` for `a, b < c <= 2^63` by doubling and adding: no sum reaches `2^64`.
fn mul_mod(a: u64, mut b: u64, c: u64) -> u64 {
    let add = |x: u64, y: u64| if x >= c - y { x - (c - y) } else { x + y };
    let mut acc = 0;
    let mut a = a;
    while b > 0 {
        if b & 1 == 1 {
            acc = add(acc, a);
        }
        a = add(a, a);
        b >>= 1;
    }
    acc
}

/// Most harmonics a [`Compensation`] holds.
pub const MAX_HARMONICS: usize = 4;

/// One calibrated harmonic of the angle error: `sin * sin(order theta) + cos * cos(order theta)`,
/// rad.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Harmonic<T> {
    /// Cycles per revolution (1 and 2 for eccentricity and ellipticity; the number of lines for
    /// the interpolation error).
    pub order: u64,
    /// Coefficient of `sin(order theta)`, rad.
    pub sin: T,
    /// Coefficient of `cos(order theta)`, rad.
    pub cos: T,
}

/// The periodic angle errors an encoder subtracts from its counts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Compensation<T> {
    terms: [Harmonic<T>; MAX_HARMONICS],
    len: usize,
    counts_per_revolution: i64,
    count_offset: i64,
    counts_per_rad: T,
}

impl<T: Real> Compensation<T> {
    /// No compensation.
    pub fn none() -> Self {
        Self {
            terms: [Harmonic { order: 0, sin: T::zero(), cos: T::zero() }; MAX_HARMONICS],
            len: 0,
            counts_per_revolution: 1,
            count_offset: 0,
            counts_per_rad: T::one(),
        }
    }

    /// Harmonics of an encoder with `counts_per_revolution` counts per revolution whose count
    /// at zero scale angle is `count_offset`.
    ///
    /// # Errors
    /// `InvalidParameter` with `name` `"harmonics"` (`TooMany`: more than [`MAX_HARMONICS`];
    /// `NotFinite`; `NotPositive`: an order of 0) or `"counts_per_revolution"` (`NotPositive`,
    /// or `OutOfRange` above `2^62`).
    pub fn new(
        terms: &[Harmonic<T>],
        counts_per_revolution: u64,
        count_offset: i64,
    ) -> Result<Self, Error> {
        if terms.len() > MAX_HARMONICS {
            return Err(Error::invalid("harmonics", Reason::TooMany));
        }
        if counts_per_revolution == 0 {
            return Err(Error::invalid("counts_per_revolution", Reason::NotPositive));
        }
        let c = i64::try_from(counts_per_revolution)
            .ok()
            .filter(|&c| c <= 1 << 62)
            .ok_or(Error::invalid("counts_per_revolution", Reason::OutOfRange))?;
        let mut out = Self::none();
        for (slot, h) in out.terms.iter_mut().zip(terms) {
            if h.order == 0 {
                return Err(Error::invalid("harmonics", Reason::NotPositive));
            }
            finite("harmonics", h.sin)?;
            finite("harmonics", h.cos)?;
            *slot = *h;
        }
        out.len = terms.len();
        out.counts_per_revolution = c;
        out.count_offset = count_offset;
        out.counts_per_rad = T::cst(counts_per_revolution as f64) / T::two_pi();
        Ok(out)
    }

    /// The harmonics.
    pub fn terms(&self) -> &[Harmonic<T>] {
        self.terms.get(..self.len).unwrap_or(&[])
    }

    /// Whether there is nothing to subtract.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The angle error `h` at the scale angle count `count` reads, rad.
    pub fn error_at(&self, count: i64) -> T {
        let mut h = T::zero();
        for t in self.terms() {
            let (sin, cos): (T, T) =
                sin_cos(count, t.order, self.counts_per_revolution, self.count_offset);
            h += t.sin * sin + t.cos * cos;
        }
        h
    }

    /// The correction in counts, `K h(theta_c)`, to subtract from `count`.
    #[inline]
    pub fn counts_at(&self, count: i64) -> T {
        if self.len == 0 { T::zero() } else { self.error_at(count) * self.counts_per_rad }
    }

    /// The same compensation in another precision.
    pub fn cast<U: Real>(&self) -> Compensation<U> {
        let c = |x: T| U::cst(x.to_f64());
        let mut terms = [Harmonic { order: 0, sin: U::zero(), cos: U::zero() }; MAX_HARMONICS];
        for (o, t) in terms.iter_mut().zip(&self.terms) {
            *o = Harmonic { order: t.order, sin: c(t.sin), cos: c(t.cos) };
        }
        Compensation {
            terms,
            len: self.len,
            counts_per_revolution: self.counts_per_revolution,
            count_offset: self.count_offset,
            counts_per_rad: c(self.counts_per_rad),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference: the same remainder in 128-bit integers.
    fn phase_count_wide(count: i64, order: u64, cpr: i64, offset: i64) -> Option<i64> {
        let c = i128::from(cpr);
        if c <= 0 {
            return None;
        }
        let p = (i128::from(count) - i128::from(offset)).rem_euclid(c);
        i64::try_from((i128::from(order) * p).rem_euclid(c)).ok()
    }

    #[test]
    fn phase_count_is_the_wide_one() {
        // the 64-bit path against 128-bit arithmetic: counts, offsets and orders from small to
        // the extremes of their types (where a direct product would overflow), C up to the
        // 2^62 that `Compensation::new` admits and beyond, and non-positive C (no phase)
        let mut x = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let edges = [0, 1, -1, 1 << 31, -(1 << 40), i64::MAX, i64::MIN, i64::MAX - 3, i64::MIN + 5];
        let cprs = [1, 2, 3, 1 << 20, 1_296_000, (1 << 62) + 7, i64::MAX, -(1 << 20), -7, 0];
        let orders = [0, 1, 2, 32_768, 1 << 40, u64::MAX, u64::MAX / 3];
        for i in 0..20_000 {
            let r = next();
            let count =
                if i % 4 == 0 { edges[(r % 9) as usize] } else { next() as i64 >> (r % 40) };
            let offset =
                if i % 5 == 0 { edges[(r % 7) as usize] } else { next() as i64 >> (r % 50) };
            let cpr = cprs[(next() % 10) as usize];
            let order = if i % 3 == 0 { orders[(r % 7) as usize] } else { next() >> (r % 64) };
            assert_eq!(
                phase_count(count, order, cpr, offset),
                phase_count_wide(count, order, cpr, offset),
                "count {count} order {order} cpr {cpr} offset {offset}"
            );
        }
        assert_eq!(phase_count(5, 1, 0, 0), None);
        assert_eq!(sin_cos::<f64>(5, 1, 0, 0), (0.0, 1.0));
        assert_eq!(mul_mod(u64::MAX / 2, u64::MAX / 2 - 1, u64::MAX / 2 + 1), 2);
    }

    #[test]
    fn subtracts_the_harmonics_at_the_counts_angle() {
        let cpr = 1u64 << 20;
        let h = [
            Harmonic { order: 1, sin: 2.4e-6, cos: -1.0e-6 },
            Harmonic { order: 32768, sin: 1.0e-7, cos: 2.0e-7 },
        ];
        let off = 1i64 << 31;
        let comp = Compensation::new(&h, cpr, off).unwrap();
        for &c in
            &[off, off + 1, off + 123_456, off - 77, off + (5 << 20) + 999, i64::MIN, i64::MAX]
        {
            let p = (i128::from(c) - i128::from(off)).rem_euclid(i128::from(cpr)) as f64;
            let th = core::f64::consts::TAU * p / cpr as f64;
            let want = 2.4e-6 * th.sin() - 1.0e-6 * th.cos()
                + 1.0e-7 * (32768.0 * th).sin()
                + 2.0e-7 * (32768.0 * th).cos();
            let got = comp.error_at(c);
            // the phase of the 32768th harmonic reduced in integers: no loss at large counts
            assert!((got - want).abs() < 1e-15, "{c}: {got} {want}");
            let k = cpr as f64 / core::f64::consts::TAU;
            assert!((comp.counts_at(c) - want * k).abs() < 1e-9);
        }
        let c32 = comp.cast::<f32>();
        assert!(
            (f64::from(c32.counts_at(off + 99_999)) - comp.counts_at(off + 99_999)).abs() < 1e-6
        );
        assert_eq!(Compensation::<f64>::none().counts_at(12345), 0.0);
        assert!(Compensation::new(&[Harmonic { order: 0, sin: 0.0, cos: 0.0 }], cpr, 0).is_err());
        assert!(Compensation::new(&[h[0]; 5], cpr, 0).is_err());
        assert!(
            Compensation::new(&[Harmonic { order: 1, sin: f64::NAN, cos: 0.0 }], cpr, 0).is_err()
        );
        assert!(Compensation::<f64>::new(&[], 0, 0).is_err());
    }
}
