//! A constant-velocity Kalman filter on `[angle, rate]`: the baseline most engineers would
//! build (METHOD.md section 5), fed by encoder angles and gyro rates.
//!
//! State `x = [theta, omega]`, transition over `dt`: `F = [[1, dt], [0, 1]]`, process noise of
//! a white angular acceleration with power spectral density `q` (rad^2/s^3):
//! `Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]]`. Measurements are scalar: an angle
//! (`H = [1, 0]`) or a rate (`H = [0, 1]`), each with its variance `r`. The covariance update is
//! Joseph's form `P = (I - K H) P (I - K H)^T + K r K^T`, which keeps `P` symmetric positive
//! semi-definite under rounding (filterpy's `KalmanFilter.update` computes the same).
//!
//! Angles should be given relative to a reference near the window (an encoder's absolute count
//! is large; in `f32` subtract the first count in integer arithmetic first).

use nalgebra::{Matrix2, RowVector2, Vector2};

use crate::Real;
use crate::error::{Error, Reason, finite, positive};

/// The filter's state, covariance and tuning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KalmanCv<T: Real> {
    x: Vector2<T>,
    p: Matrix2<T>,
    q: T,
}

impl<T: Real> KalmanCv<T> {
    /// A filter starting at `[theta0, omega0]` with covariance `p0` and acceleration PSD `q`.
    ///
    /// # Errors
    /// `InvalidParameter` for a non-finite state, a `p0` that is not symmetric with
    /// non-negative diagonal, or a `q` that is negative or not finite.
    pub fn new(theta0: T, omega0: T, p0: Matrix2<T>, q: T) -> Result<Self, Error> {
        finite("theta0", theta0)?;
        finite("omega0", omega0)?;
        if p0.iter().any(|v| !v.finite()) {
            return Err(Error::invalid("p0", Reason::NotFinite));
        }
        if p0.m11 < T::zero() || p0.m22 < T::zero() || p0.m12 != p0.m21 {
            return Err(Error::invalid("p0", Reason::OutOfRange));
        }
        finite("q", q)?;
        if q < T::zero() {
            return Err(Error::invalid("q", Reason::Negative));
        }
        Ok(Self { x: Vector2::new(theta0, omega0), p: p0, q })
    }

    /// A filter in the state `x` with covariance `p` and acceleration PSD `q`, as
    /// [`state`](Self::state), [`covariance`](Self::covariance) and [`q`](Self::q) report them
    /// (to restore a filter saved mid-run: `p` is then symmetric up to rounding only, which
    /// [`new`](Self::new) refuses).
    ///
    /// # Errors
    /// `InvalidParameter` for a non-finite state or covariance, a negative diagonal of `p`,
    /// or a `q` that is negative or not finite.
    pub fn from_parts(x: Vector2<T>, p: Matrix2<T>, q: T) -> Result<Self, Error> {
        finite("theta0", x.x)?;
        finite("omega0", x.y)?;
        if p.iter().any(|v| !v.finite()) {
            return Err(Error::invalid("p0", Reason::NotFinite));
        }
        if p.m11 < T::zero() || p.m22 < T::zero() {
            return Err(Error::invalid("p0", Reason::OutOfRange));
        }
        finite("q", q)?;
        if q < T::zero() {
            return Err(Error::invalid("q", Reason::Negative));
        }
        Ok(Self { x, p, q })
    }

    /// The acceleration PSD `q`.
    pub fn q(&self) -> T {
        self.q
    }

    /// The angle estimate.
    pub fn angle(&self) -> T {
        self.x.x
    }

    /// The rate estimate.
    pub fn rate(&self) -> T {
        self.x.y
    }

    /// The state `[theta, omega]`.
    pub fn state(&self) -> Vector2<T> {
        self.x
    }

    /// The covariance of the state.
    pub fn covariance(&self) -> Matrix2<T> {
        self.p
    }

    /// The variance of the rate estimate.
    pub fn rate_variance(&self) -> T {
        self.p.m22
    }

    /// Propagates the state over `dt >= 0` seconds.
    ///
    /// # Errors
    /// `InvalidParameter { name: "dt" }` for a negative or non-finite step.
    pub fn predict(&mut self, dt: T) -> Result<(), Error> {
        finite("dt", dt)?;
        if dt < T::zero() {
            return Err(Error::invalid("dt", Reason::Negative));
        }
        let f = Matrix2::new(T::one(), dt, T::zero(), T::one());
        let dt2 = dt * dt;
        let q = Matrix2::new(
            self.q * dt2 * dt / T::cst(3.0),
            self.q * dt2 / T::cst(2.0),
            self.q * dt2 / T::cst(2.0),
            self.q * dt,
        );
        self.x = f * self.x;
        self.p = f * self.p * f.transpose() + q;
        Ok(())
    }

    fn update(&mut self, h: RowVector2<T>, z: T, r: T) -> Result<(), Error> {
        finite("measurement", z)?;
        positive("measurement variance", r)?;
        let ph = self.p * h.transpose();
        let s = h.dot(&ph.transpose()) + r;
        let k = ph / s;
        let innov = z - h.transpose().dot(&self.x);
        self.x += k * innov;
        let ikh = Matrix2::identity() - k * h;
        self.p = ikh * self.p * ikh.transpose() + k * k.transpose() * r;
        Ok(())
    }

    /// Folds in an angle measurement `theta` with variance `r`.
    ///
    /// # Errors
    /// `InvalidParameter` for a non-finite measurement or a variance that is not positive.
    pub fn update_angle(&mut self, theta: T, r: T) -> Result<(), Error> {
        self.update(RowVector2::new(T::one(), T::zero()), theta, r)
    }

    /// Folds in a rate measurement `omega` with variance `r`.
    ///
    /// # Errors
    /// `InvalidParameter` for a non-finite measurement or a variance that is not positive.
    pub fn update_rate(&mut self, omega: T, r: T) -> Result<(), Error> {
        self.update(RowVector2::new(T::zero(), T::one()), omega, r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_rate_measurements_average_down() {
        let mut kf = KalmanCv::new(0.0_f64, 0.0, Matrix2::identity() * 1e6, 0.0).unwrap();
        for i in 0..100 {
            kf.predict(0.01).unwrap();
            kf.update_rate(if i % 2 == 0 { 1.1 } else { 0.9 }, 0.01).unwrap();
        }
        // with q = 0 the filter is a recursive least-squares mean: variance r / n
        assert!((kf.rate() - 1.0).abs() < 2e-3);
        assert!((kf.rate_variance() - 0.01 / 100.0).abs() < 1e-6);
    }

    #[test]
    fn rejects_bad_input() {
        assert!(KalmanCv::new(f64::NAN, 0.0, Matrix2::identity(), 0.0).is_err());
        assert!(KalmanCv::new(0.0, 0.0, Matrix2::identity(), -1.0).is_err());
        let mut kf = KalmanCv::new(0.0_f64, 0.0, Matrix2::identity(), 1.0).unwrap();
        assert!(kf.predict(-1.0).is_err());
        assert!(kf.update_angle(f64::INFINITY, 1.0).is_err());
        assert!(kf.update_rate(1.0, 0.0).is_err());
        assert_eq!(kf.rate(), 0.0);
    }

    #[test]
    fn from_parts_restores_a_filter_mid_run() {
        let mut kf = KalmanCv::new(0.0_f64, 0.1, Matrix2::new(1e-4, 0.0, 0.0, 1e-2), 1e-3).unwrap();
        for i in 0..20 {
            kf.predict(0.013).unwrap();
            kf.update_angle(0.0013 * f64::from(i), 1e-8).unwrap();
        }
        let mut back = KalmanCv::from_parts(kf.state(), kf.covariance(), kf.q()).unwrap();
        assert_eq!(back, kf);
        for k in [&mut kf, &mut back] {
            k.predict(0.05).unwrap();
            k.update_rate(0.2, 1e-6).unwrap();
        }
        assert_eq!(back, kf);
        let bad = Matrix2::new(-1.0, 0.0, 0.0, 1.0);
        assert!(KalmanCv::from_parts(kf.state(), bad, 0.0).is_err());
        assert!(KalmanCv::from_parts(kf.state(), kf.covariance(), f64::NAN).is_err());
    }
}
