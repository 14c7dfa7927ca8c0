//! Systematic error budgets, in rate units: one formula per sensor (METHOD.md sections 5 and 7).
//!
//! A budget is the variance of the error that calibration leaves and no window averages out,
//! at the rate `omega`:
//!
//! ```text
//! gyro         s(omega) = b^2 + (m omega)^2                    b = b_out / |M|, m = sf_res
//! centripetal  s(omega) = (m omega)^2 + (c / omega)^2          m = sf_res / 2, c = b_out / (|M| 2 R)
//! tangential   s(omega) = (b_alpha t_int)^2 + (m omega)^2      b_alpha = b_out / (|M| R), m = sf_res
//! encoder      s(omega) = sum_i (omega A_i k_i F(x_i))^2 / 2,   F(x) = 3 (sin x - x cos x) / x^3
//!              k_i = 2 pi / period_i,  x_i = k_i |omega| T_w / 2
//! ```
//!
//! (`b_out`: the residual bias in the sensor's output units, `M` its scale factor (output units
//! per measured unit), `sf_res` the relative scale-factor uncertainty, `R` the accelerometers'
//! radius, `t_int` the time the tangential rate has been integrated, `T_w` the encoder window's
//! duration, `(period_i, A_i)` the encoder's periodic angle errors, rad.) The centripetal rate
//! is `sqrt(a / R)`, so its relative scale error is half the accelerometer's and its bias
//! enters as `b / (2 R omega)`. The encoder's term is the least-squares slope error of
//! `A sin(k theta + phi)` over a window spanning `omega T_w`, its rms over the phase, with the
//! exact response [`slope_response`] of a least-squares line over a continuous window.
//!
//! The host's calibration (`ratefuse_sim::calibration::Calibration::budgets`) builds a
//! [`Budgets`] with the constructors here; the stream (`StreamingFusion`) and the host's
//! per-window pipeline both evaluate it through the [`policy`](crate::policy).

use crate::Real;
use crate::affine::nonzero;
use crate::error::{Error, Reason, non_negative, positive};

/// A sensor's systematic error budget, in rate units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Systematic<T> {
    /// Standard deviation of the residual bias, rad/s.
    pub bias: T,
    /// Relative standard deviation of the scale factor (dimensionless).
    pub scale: T,
    /// Coefficient of a `1/omega` term, rad^2/s^2 (a centripetal sensor's residual bias
    /// `b` at radius `R` gives `b / (2R)`).
    pub inv_rate: T,
}

impl<T: Real> Systematic<T> {
    /// No systematic error: fusion weighted by random noise alone.
    pub fn none() -> Self {
        Self { bias: T::zero(), scale: T::zero(), inv_rate: T::zero() }
    }

    /// A budget of a residual bias (rad/s) and a relative scale-factor uncertainty.
    ///
    /// # Errors
    /// `InvalidParameter` for negative or non-finite values.
    pub fn new(bias: T, scale: T) -> Result<Self, Error> {
        Self::with_inv_rate(bias, scale, T::zero())
    }

    /// A budget with all three terms.
    ///
    /// # Errors
    /// `InvalidParameter` for negative or non-finite values.
    pub fn with_inv_rate(bias: T, scale: T, inv_rate: T) -> Result<Self, Error> {
        Ok(Self {
            bias: non_negative("bias", bias)?,
            scale: non_negative("scale", scale)?,
            inv_rate: non_negative("inv_rate", inv_rate)?,
        })
    }

    /// The budget of a rate sensor (a gyro) from its residual bias `bias` in output units,
    /// its relative scale-factor uncertainty `scale` and its scale factor `scale_factor`
    /// (output units per rad/s): `b = bias / |M|`, `m = scale`.
    ///
    /// # Errors
    /// `InvalidParameter` for a negative or non-finite `bias` or `scale`, a zero or non-finite
    /// `scale_factor`.
    pub fn rate_sensor(bias: T, scale: T, scale_factor: T) -> Result<Self, Error> {
        let m = nonzero("scale_factor", scale_factor)?;
        Self::new(non_negative("bias", bias)? / m.abs(), scale)
    }

    /// The budget of the rate `sqrt(a / R)` of a centripetal accelerometer at radius `radius`
    /// (m) from its residual bias `bias` (output units), relative scale-factor uncertainty
    /// `scale` and scale factor `scale_factor` (output units per m/s^2): `m = scale / 2`,
    /// `c = bias / (|M| 2 R)`.
    ///
    /// # Errors
    /// `InvalidParameter` as [`rate_sensor`](Self::rate_sensor), and for a radius that is not
    /// finite and positive.
    pub fn centripetal(bias: T, scale: T, scale_factor: T, radius: T) -> Result<Self, Error> {
        let m = nonzero("scale_factor", scale_factor)?;
        let r = positive("radius", radius)?;
        let two = T::cst(2.0);
        Self::with_inv_rate(
            T::zero(),
            non_negative("scale", scale)? / two,
            non_negative("bias", bias)? / m.abs() / (two * r),
        )
    }

    /// The systematic variance at `rate` (`+inf` at rest when `inv_rate > 0`).
    pub fn variance_at(&self, rate: T) -> T {
        let s = self.scale * rate;
        let mut v = self.bias * self.bias + s * s;
        if self.inv_rate > T::zero() {
            let r = self.inv_rate / rate.abs();
            v += r * r;
        }
        v
    }

    /// The same budget in another precision.
    pub fn cast<U: Real>(&self) -> Systematic<U> {
        let c = |x: T| U::cst(x.to_f64());
        Systematic { bias: c(self.bias), scale: c(self.scale), inv_rate: c(self.inv_rate) }
    }
}

/// The least-squares slope's response to a sinusoid over a window: the slope error of
/// `sin(k theta + phi)` fitted over a window of angular span `2 x / k`, relative to its
/// derivative `k cos(k theta_c + phi)` at the window's centre,
///
/// ```text
/// F(x) = 3 (sin x - x cos x) / x^3
/// ```
///
/// (`F(0) = 1`: a short span sees the error's local slope, a scale-factor-like error; `|F|`
/// falls like `3 / x^2` for long ones, which average it out). Near 0 the difference cancels:
/// there the series `1 - x^2/10 + x^4/280 - x^6/15120 + x^8/1330560` (its first omitted term
/// below `4e-15` for `|x| < 0.25`, within an `f64` ulp of 1; for `f32` the same cut is far
/// inside its precision). Even in `x`; 0 for a non-finite `x`. `sin` and `cos` from
/// `crate::trig` (no `f64` argument reduction in `f32`).
pub fn slope_response<T: Real>(x: T) -> T {
    let x = x.abs();
    if !x.finite() {
        return T::zero();
    }
    if x < T::cst(0.25) {
        let x2 = x * x;
        return T::one()
            - x2 * (T::cst(0.1)
                - x2 * (T::cst(1.0 / 280.0)
                    - x2 * (T::cst(1.0 / 15_120.0) - x2 * T::cst(1.0 / 1_330_560.0))));
    }
    let (sin, cos) = crate::trig::sin_cos(x);
    T::cst(3.0) * (sin - x * cos) / (x * x * x)
}

/// Most periodic terms an [`EncoderBudget`] holds.
pub const MAX_PERIODIC: usize = 4;

/// The encoder's systematic budget: periodic angle errors (graduation harmonics, interpolation
/// error) whose least-squares slope error over a window depends on the rate and the window.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EncoderBudget<T> {
    /// `(period, amplitude)` of each periodic error, rad; terms with a non-positive period or
    /// amplitude are ignored.
    pub periodic: [(T, T); MAX_PERIODIC],
}

impl<T: Real> EncoderBudget<T> {
    /// No systematic encoder error.
    pub fn none() -> Self {
        Self { periodic: [(T::zero(), T::zero()); MAX_PERIODIC] }
    }

    /// A budget from up to [`MAX_PERIODIC`] `(period, amplitude)` terms (rad).
    ///
    /// # Errors
    /// `InvalidParameter { name: "periodic" }` for more than [`MAX_PERIODIC`] terms, a term
    /// that is not finite, or a negative one.
    pub fn new(terms: &[(T, T)]) -> Result<Self, Error> {
        if terms.len() > MAX_PERIODIC {
            return Err(Error::invalid("periodic", Reason::TooMany));
        }
        let mut b = Self::none();
        for (slot, &(p, a)) in b.periodic.iter_mut().zip(terms) {
            *slot = (non_negative("periodic", p)?, non_negative("periodic", a)?);
        }
        Ok(b)
    }

    /// The budget at `rate` (rad/s) for a window of `window` seconds, as an equivalent bias
    /// (its variance does not depend on the rate it is evaluated at afterwards).
    pub fn systematic(&self, rate: T, window: T) -> Systematic<T> {
        let w = rate.abs();
        let span = w * window;
        let mut var = T::zero();
        for &(period, amp) in &self.periodic {
            if !(period > T::zero() && amp > T::zero()) {
                continue;
            }
            let k = T::two_pi() / period;
            let x = T::cst(0.5) * k * span;
            let s =
                w * amp * k * slope_response(x).abs() * T::cst(core::f64::consts::FRAC_1_SQRT_2);
            var += s * s;
        }
        let bias = var.sqrt();
        Systematic { bias: if bias.finite() { bias } else { T::HUGE }, ..Systematic::none() }
    }

    /// The same budget in another precision.
    pub fn cast<U: Real>(&self) -> EncoderBudget<U> {
        let c = |x: T| U::cst(x.to_f64());
        let mut out = EncoderBudget::none();
        for (o, &(p, a)) in out.periodic.iter_mut().zip(&self.periodic) {
            *o = (c(p), c(a));
        }
        out
    }
}

/// The tangential accelerometer's systematic budget, for a rate integrated over `t` seconds:
/// `s(omega) = (alpha_bias t)^2 + (scale omega)^2`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TangentialBudget<T> {
    /// Residual bias of the angular acceleration, rad/s^2 (`b_res / (|M| R)`).
    pub alpha_bias: T,
    /// Relative scale-factor uncertainty.
    pub scale: T,
}

impl<T: Real> TangentialBudget<T> {
    /// No systematic error.
    pub fn none() -> Self {
        Self { alpha_bias: T::zero(), scale: T::zero() }
    }

    /// The budget of a tangential accelerometer at radius `radius` (m) from its residual bias
    /// `bias` (output units), relative scale-factor uncertainty `scale` and scale factor
    /// `scale_factor` (output units per m/s^2).
    ///
    /// # Errors
    /// `InvalidParameter` for a negative or non-finite `bias` or `scale`, a zero or non-finite
    /// `scale_factor`, a radius that is not finite and positive.
    pub fn new(bias: T, scale: T, scale_factor: T, radius: T) -> Result<Self, Error> {
        let m = nonzero("scale_factor", scale_factor)?;
        let r = positive("radius", radius)?;
        Ok(Self {
            alpha_bias: non_negative("bias", bias)? / m.abs() / r,
            scale: non_negative("scale", scale)?,
        })
    }

    /// The budget of a rate integrated over `elapsed` seconds.
    pub fn systematic(&self, elapsed: T) -> Systematic<T> {
        Systematic { bias: self.alpha_bias * elapsed, scale: self.scale, inv_rate: T::zero() }
    }

    /// The same budget in another precision.
    pub fn cast<U: Real>(&self) -> TangentialBudget<U> {
        let c = |x: T| U::cst(x.to_f64());
        TangentialBudget { alpha_bias: c(self.alpha_bias), scale: c(self.scale) }
    }
}

/// The systematic budgets of the four sensors, in rate units.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Budgets<T> {
    /// Gyro.
    pub gyro: Systematic<T>,
    /// Encoder.
    pub encoder: EncoderBudget<T>,
    /// Centripetal accelerometer (its `inv_rate` term carries the residual bias).
    pub centripetal: Systematic<T>,
    /// Tangential accelerometer.
    pub tangential: TangentialBudget<T>,
}

impl<T: Real> Budgets<T> {
    /// No systematic errors: fusion weighted by the random variances alone.
    pub fn none() -> Self {
        Self {
            gyro: Systematic::none(),
            encoder: EncoderBudget::none(),
            centripetal: Systematic::none(),
            tangential: TangentialBudget::none(),
        }
    }

    /// The same budgets in another precision (a host's `f64` calibration for an `f32` MCU).
    pub fn cast<U: Real>(&self) -> Budgets<U> {
        Budgets {
            gyro: self.gyro.cast(),
            encoder: self.encoder.cast(),
            centripetal: self.centripetal.cast(),
            tangential: self.tangential.cast(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encoder_budget_follows_its_formula() {
        // one term of period 2 pi / 32768 and 0.05" at 0.5 rad/s over 0.128 s
        let amp = 0.05 / 206_264.806;
        let period = core::f64::consts::TAU / 32768.0;
        let b = EncoderBudget::new(&[(period, amp)]).unwrap();
        let s = b.systematic(0.5, 0.128);
        let k = 32768.0;
        let x: f64 = 0.5 * k * 0.5 * 0.128;
        let f = 3.0 * (x.sin() - x * x.cos()) / x.powi(3);
        let expected = 0.5 * amp * k * f.abs() / 2f64.sqrt();
        assert!((s.bias - expected).abs() < 1e-15 + 1e-12 * expected);
        assert_eq!(EncoderBudget::<f64>::none().systematic(1.0, 1.0).bias, 0.0);
        assert!(EncoderBudget::new(&[(1.0_f64, -1.0)]).is_err());
        assert!(EncoderBudget::new(&[(1.0_f64, 1.0); 5]).is_err());
    }

    #[test]
    fn slope_response_is_the_least_squares_slope_of_a_sinusoid() {
        // the slope of a least-squares line through sin(k theta + phi) sampled densely over a
        // span 2x/k, against F(x) k cos(k theta_c + phi), for spans from 1e-3 to 60 radians of
        // phase and several phases
        for &x in &[1e-3, 0.1, 0.2499, 0.25, 0.7, 1.5, 3.0, 4.4934, 7.0, 20.0, 60.0] {
            for &phi in &[0.0, 0.4, 1.3, 2.9] {
                let n = 20_001_u32;
                let (mut st, mut sy, mut stt, mut sty) = (0.0, 0.0, 0.0, 0.0);
                for i in 0..n {
                    // theta in [-x, x] (k = 1, centre 0), midpoint rule
                    let th = -x + 2.0 * x * (f64::from(i) + 0.5) / f64::from(n);
                    let y = (th + phi).sin();
                    st += th;
                    sy += y;
                    stt += th * th;
                    sty += th * y;
                }
                let nf = f64::from(n);
                let slope = (sty - st * sy / nf) / (stt - st * st / nf);
                let want = slope_response(x) * phi.cos();
                assert!((slope - want).abs() < 1e-6, "x {x} phi {phi}: {slope} vs {want}");
            }
        }
        // the series and the closed form meet at 0.25, in f64 and f32
        let below = f64::from_bits(0.25_f64.to_bits() - 1);
        let (a, b) = (slope_response(below), slope_response(0.25_f64));
        // truncation of the series (5e-15) and cancellation in the closed form (3 eps / x^2)
        assert!((a - b).abs() < 3e-14, "{a} {b}");
        assert!(
            (slope_response(f32::from_bits(0.25_f32.to_bits() - 1)) - slope_response(0.25_f32))
                .abs()
                < 1e-6
        );
        assert_eq!(slope_response(0.0_f64), 1.0);
        assert_eq!(slope_response(f64::NAN), 0.0);
        assert_eq!(slope_response(-3.0_f64), slope_response(3.0));
    }

    #[test]
    fn sensor_budgets_convert_output_units_to_rate_units() {
        let g = Systematic::rate_sensor(2e-6, 3e-5, -2.0_f64).unwrap();
        assert_eq!((g.bias, g.scale, g.inv_rate), (1e-6, 3e-5, 0.0));
        let c = Systematic::centripetal(4e-4, 2e-5, 2.0_f64, 0.25).unwrap();
        assert_eq!((c.bias, c.scale, c.inv_rate), (0.0, 1e-5, 4e-4 / 2.0 / 0.5));
        let t = TangentialBudget::new(4e-4, 2e-5, 2.0_f64, 0.25).unwrap();
        assert_eq!((t.alpha_bias, t.scale), (4e-4 / 2.0 / 0.25, 2e-5));
        assert_eq!(t.systematic(2.0).bias, 2.0 * t.alpha_bias);
        assert!(Systematic::rate_sensor(1.0, 0.0, 0.0_f64).is_err());
        assert!(Systematic::centripetal(1.0, 0.0, 1.0, 0.0_f64).is_err());
        assert!(TangentialBudget::new(-1.0, 0.0, 1.0, 1.0_f64).is_err());
        let b = Budgets { gyro: g, centripetal: c, tangential: t, ..Budgets::none() };
        let b32: Budgets<f32> = b.cast();
        assert_eq!(b32.gyro.bias, 1e-6_f32);
        assert_eq!(b32.cast::<f64>().centripetal.scale, f64::from(1e-5_f32));
    }
}
