//! `sin` and `cos` without `libm`'s `sinf`/`cosf`: those reduce their argument in `f64`,
//! software on a Cortex-M4F (2.6 kB of flash for `rem_pio2f` alone, with the soft-double
//! routines it calls, and about a thousand instructions a call). Here the argument is a fraction
//! of a turn, reduced exactly, and the same code serves `f32` and `f64`:
//!
//! - [`sin_cos_turn`]`(x)` = `(sin 2 pi x, cos 2 pi x)`: what the encoder's harmonic compensation
//!   needs (its phase is an integer fraction of a revolution, `crate::harmonics`);
//! - [`sin_cos`]`(x)` for `x` in radians: `x / (2 pi)` less its integer part, then the same
//!   (the slope response of the encoder's periodic budget, `crate::budget`). The division's
//!   rounding moves the phase by `|x| EPS`, the precision `x` itself carries.

use crate::Real;

/// `(sin x, cos x)` for a finite `x` (rad): the turn `x / (2 pi)` less its integer part (exact),
/// then [`sin_cos_turn`]. Within a few ulp of `libm` for `|x|` up to `1 / EPS` in turns (test
/// below); `(NaN, NaN)` for a non-finite `x`.
pub(crate) fn sin_cos<T: Real>(x: T) -> (T, T) {
    let turns = x * T::cst(1.0 / core::f64::consts::TAU);
    sin_cos_turn(turns - turns.floor())
}

/// `sin` and `cos` of `2 pi x` for a fraction of a turn `x` in `[0, 1]`: reduced to a quarter
/// turn and then to its half nearer zero exactly (`4 x` less an integer, `1 - r` for `r` in
/// `[1/2, 1]`: no rounding), so the series see `t = pi r / 2` with `r <= 1/2`, `t <= pi / 4`.
/// The Taylor series to `t^15` and `t^16` leave below `5e-17` there, under half an ulp of
/// `f64`, and the same code serves `f32`.
pub(crate) fn sin_cos_turn<T: Real>(x: T) -> (T, T) {
    let y = x * T::cst(4.0);
    let q = if y >= T::cst(3.0) {
        3
    } else if y >= T::cst(2.0) {
        2
    } else {
        u8::from(y >= T::one())
    };
    let r = y - T::cst(f64::from(q));
    let half = T::cst(0.5);
    let (s, c) = if r > half {
        let (s, c) = sin_cos_small(T::one() - r);
        (c, s)
    } else {
        sin_cos_small(r)
    };
    match q {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// `sin` and `cos` of `t = pi r / 2`, `|r| <= 1/2`, by their Taylor series in `t^2`
/// (Horner): `sin t = t P(t^2)` to `t^15`, `cos t = Q(t^2)` to `t^16`.
fn sin_cos_small<T: Real>(r: T) -> (T, T) {
    // (-1)^k / (2k+1)! and (-1)^k / (2k)!, highest first
    const SIN: [f64; 8] = [
        -1.0 / 1_307_674_368_000.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 39_916_800.0,
        1.0 / 362_880.0,
        -1.0 / 5_040.0,
        1.0 / 120.0,
        -1.0 / 6.0,
        1.0,
    ];
    const COS: [f64; 9] = [
        1.0 / 20_922_789_888_000.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 479_001_600.0,
        -1.0 / 3_628_800.0,
        1.0 / 40_320.0,
        -1.0 / 720.0,
        1.0 / 24.0,
        -1.0 / 2.0,
        1.0,
    ];
    let t = r * T::cst(core::f64::consts::FRAC_PI_2);
    let u = t * t;
    let s = SIN.iter().fold(T::zero(), |acc, &k| acc * u + T::cst(k));
    let c = COS.iter().fold(T::zero(), |acc, &k| acc * u + T::cst(k));
    (t * s, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_turns_sine_and_cosine_are_libms_to_an_ulp() {
        // every quarter and both halves of each, the reduction's edges, and 200 000 fractions
        // of a turn, against libm (itself within an ulp): f64 within 3.4e-16 (three ulp of
        // values in [1/2, 1); 2.2e-16 seen), f32 within 2.5e-7 (four; 9.4e-8 seen)
        const TAU_LO: f64 = 2.449_293_598_294_706_4e-16;
        let mut x = 0x2545_F491_4F6C_DD1D_u64;
        let mut worst = (0.0f64, 0.0f64);
        let edges = [0.0, 0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0, 1e-300, 1.0 - 1e-16];
        for i in 0..200_011 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let f = edges.get(i).copied().unwrap_or((x >> 11) as f64 / (1u64 << 53) as f64);
            // the reference's angle in two parts (2 pi = TAU + TAU_LO): `TAU * f` alone is off
            // by up to 4.4e-16, more than what is tested
            let hi = core::f64::consts::TAU * f;
            let lo = core::f64::consts::TAU.mul_add(f, -hi) + TAU_LO * f;
            let (rs, rc) = (hi.sin() + hi.cos() * lo, hi.cos() - hi.sin() * lo);
            let (s, c) = sin_cos_turn(f);
            worst.0 = worst.0.max((s - rs).abs()).max((c - rc).abs());
            let (s32, c32) = sin_cos_turn(f as f32);
            let th32 = core::f64::consts::TAU * f64::from(f as f32);
            let e32 = (f64::from(s32) - th32.sin()).abs().max((f64::from(c32) - th32.cos()).abs());
            worst.1 = worst.1.max(e32);
        }
        assert!(worst.0 < 3.4e-16, "f64: {:e}", worst.0);
        assert!(worst.1 < 2.5e-7, "f32: {:e}", worst.1);
        assert_eq!(sin_cos_turn(0.25f64), (1.0, 0.0));
        assert_eq!(sin_cos_turn(0.5f64), (0.0, -1.0));
    }

    #[test]
    fn radians_are_libms_to_the_precision_of_the_argument() {
        // |x| from 1e-3 to 1e6 rad, both signs: the turn's rounding moves the phase by up to
        // |x| EPS, so the tolerance is 4 ulp of 1 plus that
        let mut x = 0x9E37_79B9_7F4A_7C15_u64;
        for _ in 0..100_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let mag = 10f64.powf((x >> 11) as f64 / (1u64 << 53) as f64 * 9.0 - 3.0);
            let v = if x & 1 == 1 { -mag } else { mag };
            let (s, c) = sin_cos(v);
            let tol = 4.0 * f64::EPSILON + 2.0 * v.abs() * f64::EPSILON;
            assert!((s - v.sin()).abs() < tol && (c - v.cos()).abs() < tol, "{v}: {s} {c}");
            let (s32, c32) = sin_cos(v as f32);
            let w = f64::from(v as f32);
            let tol32 = 4.0 * f64::from(f32::EPSILON) + 2.0 * w.abs() * f64::from(f32::EPSILON);
            assert!((f64::from(s32) - w.sin()).abs() < tol32, "{v}: {s32}");
            assert!((f64::from(c32) - w.cos()).abs() < tol32, "{v}: {c32}");
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f32::INFINITY).1.is_nan());
    }
}
