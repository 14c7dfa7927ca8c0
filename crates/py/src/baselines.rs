//! The methods ratefuse is compared with and the calibration arithmetic: the constant-velocity
//! Kalman filter, the overlapping Allan deviation, the classical per-sensor estimators, and the
//! scale-factor fits.

use nalgebra::Matrix2;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use ratefuse_core::allan::{self, AllanReadout as CoreReadout};
use ratefuse_core::calibration::{self, ScaleFit as CoreScaleFit};
use ratefuse_core::{KalmanCv, baselines};

use crate::convert::{
    Floats, Need, check, check_scalar, core_err, core_msg, floats, integers, mask, same_len,
    shaped, vector,
};
use crate::estimate::RateEstimate;
use crate::pickle;

/// A constant-velocity Kalman filter on `[angle, rate]`: transition `F = [[1, dt], [0, 1]]`,
/// process noise of a white angular acceleration of PSD `q`,
/// `Q = q [[dt^3/3, dt^2/2], [dt^2/2, dt]]`, scalar angle (`H = [1, 0]`) or rate
/// (`H = [0, 1]`) measurements with variance `r`, Joseph-form covariance update.
#[pyclass(module = "ratefuse._native")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct KalmanCV {
    inner: KalmanCv<f64>,
}

/// `r` as one value per step: a scalar repeated, or a 1-D array of `n`.
fn per_step(r: &Floats<'_>, n: usize, like: &Floats<'_>) -> PyResult<Vec<f64>> {
    let v = r.slice()?;
    if r.shape().is_empty() {
        return Ok(vec![v[0]; n]);
    }
    if r.shape().len() != 1 {
        return Err(PyValueError::new_err(format!("{} must be a float or 1-D", r.name())));
    }
    same_len(like, r)?;
    Ok(v.to_vec())
}

#[pymethods]
impl KalmanCV {
    #[new]
    fn new(theta0: f64, omega0: f64, p0: &Bound<'_, PyAny>, q: f64) -> PyResult<Self> {
        let p = floats(p0, "p0")?;
        if p.shape() != [2, 2] {
            return Err(PyValueError::new_err(format!(
                "p0 must have shape (2, 2), got {}",
                crate::convert::shape_str(p.shape())
            )));
        }
        check(&p, Need::Finite)?;
        let v = p.slice()?;
        let m = Matrix2::new(v[0], v[1], v[2], v[3]);
        let inner = KalmanCv::new(theta0, omega0, m, q).map_err(|e| core_err(e, "", &[]))?;
        Ok(Self { inner })
    }

    /// The angle estimate.
    #[getter]
    fn angle(&self) -> f64 {
        self.inner.angle()
    }

    /// The rate estimate.
    #[getter]
    fn rate(&self) -> f64 {
        self.inner.rate()
    }

    /// The variance of the rate estimate.
    #[getter]
    fn rate_variance(&self) -> f64 {
        self.inner.rate_variance()
    }

    /// The state `[theta, omega]`.
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let x = self.inner.state();
        vec![x.x, x.y].into_pyarray(py)
    }

    /// The state's covariance, 2 x 2.
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let p = self.inner.covariance();
        Array2::from_shape_fn((2, 2), |(i, j)| p[(i, j)]).into_pyarray(py)
    }

    /// Propagates the state over `dt >= 0` seconds.
    fn predict(&mut self, dt: f64) -> PyResult<()> {
        check_scalar("dt", dt, Need::NonNegative)?;
        self.inner.predict(dt).map_err(|e| core_err(e, "", &[]))
    }

    /// Folds in an angle measurement `theta` with variance `r`.
    fn update_angle(&mut self, theta: f64, r: f64) -> PyResult<()> {
        check_scalar("theta", theta, Need::Finite)?;
        check_scalar("r", r, Need::Positive)?;
        self.inner.update_angle(theta, r).map_err(|e| core_err(e, "", &[]))
    }

    /// Folds in a rate measurement `omega` with variance `r`.
    fn update_rate(&mut self, omega: f64, r: f64) -> PyResult<()> {
        check_scalar("omega", omega, Need::Finite)?;
        check_scalar("r", r, Need::Positive)?;
        self.inner.update_rate(omega, r).map_err(|e| core_err(e, "", &[]))
    }

    /// Runs the filter over a sequence of steps, each `predict(dt[i])` then an update with
    /// `z[i]` (a rate where `is_rate[i]`, else an angle) of variance `r[i]` (or `r` for all).
    /// Returns the states `(n, 2)` and covariances `(n, 2, 2)` after each update, and leaves
    /// the filter at the last one (unchanged if an input is rejected).
    fn filter<'py>(
        &mut self,
        py: Python<'py>,
        dt: &Bound<'py, PyAny>,
        z: &Bound<'py, PyAny>,
        r: &Bound<'py, PyAny>,
        is_rate: &Bound<'py, PyAny>,
    ) -> PyResult<(Py<PyAny>, Py<PyAny>)> {
        let dts = vector(dt, "dt")?;
        let zs = vector(z, "z")?;
        same_len(&dts, &zs)?;
        let rs = floats(r, "r")?;
        check(&dts, Need::NonNegative)?;
        check(&zs, Need::Finite)?;
        check(&rs, Need::Positive)?;
        let n = dts.len();
        let rv = per_step(&rs, n, &dts)?;
        let kinds = mask(is_rate, "is_rate")?;
        if kinds.len() != n {
            return Err(PyValueError::new_err(format!(
                "is_rate has {} entries but dt has {n}: the lengths must match",
                kinds.len()
            )));
        }
        let (dtv, zv) = (dts.slice()?, zs.slice()?);
        let start = self.inner;
        let run = py.detach(|| {
            let mut kf = start;
            let mut xs = Vec::with_capacity(2 * n);
            let mut ps = Vec::with_capacity(4 * n);
            for i in 0..n {
                kf.predict(dtv[i]).map_err(|e| (i, e))?;
                if kinds[i] {
                    kf.update_rate(zv[i], rv[i]).map_err(|e| (i, e))?;
                } else {
                    kf.update_angle(zv[i], rv[i]).map_err(|e| (i, e))?;
                }
                let (x, p) = (kf.state(), kf.covariance());
                xs.extend_from_slice(&[x.x, x.y]);
                ps.extend_from_slice(&[p.m11, p.m12, p.m21, p.m22]);
            }
            Ok((kf, xs, ps))
        });
        let (kf, xs, ps) = run.map_err(|(i, e)| {
            PyValueError::new_err(format!("step {i}: {}", core_msg(e, "z", &[])))
        })?;
        self.inner = kf;
        Ok((shaped(py, xs, &[n, 2], true)?, shaped(py, ps, &[n, 2, 2], true)?))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let k = &slf.borrow().inner;
        let (x, p) = (k.state(), k.covariance());
        let state = ((x.x, x.y), (p.m11, p.m12, p.m21, p.m22), k.q()).into_pyobject(py)?;
        pickle::reduce(slf.as_any(), state.into_any())
    }

    #[staticmethod]
    fn _from_state(state: ((f64, f64), (f64, f64, f64, f64), f64)) -> PyResult<Self> {
        let ((theta, omega), (p11, p12, p21, p22), q) = state;
        let p = Matrix2::new(p11, p12, p21, p22);
        let inner = KalmanCv::from_parts(nalgebra::Vector2::new(theta, omega), p, q)
            .map_err(|e| core_err(e, "", &[]))?;
        Ok(Self { inner })
    }

    fn __repr__(&self) -> String {
        let p = self.inner.covariance();
        format!(
            "KalmanCV(theta={:?}, omega={:?}, p=[[{:?}, {:?}], [{:?}, {:?}]])",
            self.inner.angle(),
            self.inner.rate(),
            p.m11,
            p.m12,
            p.m21,
            p.m22
        )
    }
}

/// Read-outs of an Allan-deviation curve.
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct AllanReadout {
    inner: CoreReadout<f64>,
}

#[pymethods]
impl AllanReadout {
    /// Angle random walk `N = sigma(tau) sqrt(tau)` from the slope -1/2 region (NaN if none).
    #[getter]
    fn arw(&self) -> f64 {
        self.inner.arw
    }

    /// Bias instability `min sigma(tau) / 0.664`.
    #[getter]
    fn bias_instability(&self) -> f64 {
        self.inner.bias_instability
    }

    /// The `tau` of the minimum.
    #[getter]
    fn tau_min(&self) -> f64 {
        self.inner.tau_min
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let r = &slf.get().inner;
        let state = (r.arw, r.bias_instability, r.tau_min).into_pyobject(slf.py())?;
        pickle::reduce(slf.as_any(), state.into_any())
    }

    #[staticmethod]
    fn _from_state(state: (f64, f64, f64)) -> Self {
        let (arw, bias_instability, tau_min) = state;
        Self { inner: CoreReadout { arw, bias_instability, tau_min } }
    }

    fn __repr__(&self) -> String {
        format!(
            "AllanReadout(arw={:?}, bias_instability={:?}, tau_min={:?})",
            self.inner.arw, self.inner.bias_instability, self.inner.tau_min
        )
    }
}

/// Overlapping Allan deviations at `tau = m * tau0`.
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Debug)]
pub(crate) struct AllanDeviation {
    tau: Vec<f64>,
    adev: Vec<f64>,
    terms: Vec<i64>,
}

#[pymethods]
impl AllanDeviation {
    /// The averaging times `m * tau0`.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.tau.clone().into_pyarray(py)
    }

    /// The overlapping Allan deviations.
    #[getter]
    fn adev<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.adev.clone().into_pyarray(py)
    }

    /// The number of terms averaged at each `tau`.
    #[getter]
    fn terms<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.terms.clone().into_pyarray(py)
    }

    /// Angle random walk and bias instability read from this curve.
    fn readout(&self) -> PyResult<AllanReadout> {
        let inner =
            allan::allan_readout(&self.tau, &self.adev).map_err(|e| core_err(e, "adev", &[]))?;
        Ok(AllanReadout { inner })
    }

    fn __len__(&self) -> usize {
        self.tau.len()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let a = slf.get();
        let state = (
            a.tau.clone().into_pyarray(py),
            a.adev.clone().into_pyarray(py),
            a.terms.clone().into_pyarray(py),
        );
        pickle::reduce(slf.as_any(), state.into_pyobject(py)?.into_any())
    }

    #[staticmethod]
    fn _from_state(
        state: (Bound<'_, PyAny>, Bound<'_, PyAny>, Bound<'_, PyAny>),
    ) -> PyResult<Self> {
        let (tau, adev, terms) = state;
        Ok(Self {
            tau: pickle::floats_of(&tau)?,
            adev: pickle::floats_of(&adev)?,
            terms: pickle::ints_of(&terms)?,
        })
    }

    fn __repr__(&self) -> String {
        format!("AllanDeviation(tau={:?}, adev={:?}, terms={:?})", self.tau, self.adev, self.terms)
    }
}

/// The overlapping Allan deviation (IEEE Std 952) of rate samples `y` taken every `tau0`
/// seconds, at averaging factors `m` (an int or a sequence of ints; by default the octaves
/// 1, 2, 4, ... up to half the record).
#[pyfunction]
#[pyo3(signature = (y, tau0, m = None))]
pub(crate) fn allan_deviation(
    py: Python<'_>,
    y: &Bound<'_, PyAny>,
    tau0: f64,
    m: Option<&Bound<'_, PyAny>>,
) -> PyResult<AllanDeviation> {
    let ys = vector(y, "y")?;
    check(&ys, Need::Finite)?;
    check_scalar("tau0", tau0, Need::Positive)?;
    let n = ys.len();
    let ms: Vec<usize> = match m {
        None => core::iter::successors(Some(1_usize), |&k| k.checked_mul(2))
            .take_while(|&k| 2 * k <= n)
            .collect(),
        Some(m) => {
            let (v, _) = integers(m, "m")?;
            let mut out = Vec::with_capacity(v.len());
            for (i, &k) in v.iter().enumerate() {
                let name = if v.len() == 1 { "m".to_owned() } else { format!("m[{i}]") };
                let k = usize::try_from(k).ok().filter(|&k| k > 0).ok_or_else(|| {
                    PyValueError::new_err(format!("{name} must be positive, got {k}"))
                })?;
                if k > n / 2 {
                    return Err(PyValueError::new_err(format!(
                        "{name} = {k} needs at least {} samples in y, got {n}",
                        2 * k
                    )));
                }
                out.push(k);
            }
            out
        }
    };
    if ms.is_empty() {
        return Err(PyValueError::new_err(format!("y has {n} samples: at least 2 are needed")));
    }
    let yv = ys.slice()?;
    let res =
        py.detach(|| ms.iter().map(|&k| allan::oadev(yv, tau0, k)).collect::<Result<Vec<_>, _>>());
    let res = res.map_err(|e| core_err(e, "y", &[]))?;
    Ok(AllanDeviation {
        tau: ms.iter().map(|&k| k as f64 * tau0).collect(),
        adev: res.iter().map(|r| r.0).collect(),
        terms: res.iter().map(|r| r.1 as i64).collect(),
    })
}

/// Angle random walk and bias instability from an Allan-deviation curve (`tau` ascending).
#[pyfunction]
pub(crate) fn allan_readout(
    tau: &Bound<'_, PyAny>,
    adev: &Bound<'_, PyAny>,
) -> PyResult<AllanReadout> {
    let t = vector(tau, "tau")?;
    let a = vector(adev, "adev")?;
    same_len(&t, &a)?;
    check(&t, Need::Positive)?;
    check(&a, Need::Positive)?;
    let inner =
        allan::allan_readout(t.slice()?, a.slice()?).map_err(|e| core_err(e, "tau", &[]))?;
    Ok(AllanReadout { inner })
}

/// The classical gyro estimate: the sample mean of the outputs corrected for `bias` and `scale`,
/// `(mean(samples) - bias) / scale`, with the standard error `s / (sqrt(N) |scale|)`.
#[pyfunction]
#[pyo3(signature = (samples, scale = 1.0, bias = 0.0))]
pub(crate) fn sample_mean_rate(
    samples: &Bound<'_, PyAny>,
    scale: f64,
    bias: f64,
) -> PyResult<RateEstimate> {
    let y = vector(samples, "samples")?;
    check(&y, Need::Finite)?;
    check_scalar("scale", scale, Need::Finite)?;
    check_scalar("bias", bias, Need::Finite)?;
    let (rate, var) = baselines::sample_mean_rate(y.slice()?, scale, bias)
        .map_err(|e| core_err(e, "samples", &[]))?;
    Ok(classical(rate, var))
}

/// The classical encoder estimate: the least-squares slope of `angles` on `times`, with the
/// standard error from the residual variance on `N - 2` degrees of freedom.
#[pyfunction]
pub(crate) fn ls_slope(
    times: &Bound<'_, PyAny>,
    angles: &Bound<'_, PyAny>,
) -> PyResult<RateEstimate> {
    let t = vector(times, "times")?;
    let a = vector(angles, "angles")?;
    same_len(&t, &a)?;
    check(&t, Need::Finite)?;
    check(&a, Need::Finite)?;
    let (rate, var, _, _) =
        baselines::ls_slope(t.slice()?, a.slice()?).map_err(|e| core_err(e, "times", &[]))?;
    Ok(classical(rate, var))
}

fn classical(rate: f64, var: f64) -> RateEstimate {
    RateEstimate {
        rate,
        std_err: var.sqrt(),
        sigma: f64::NAN,
        loglike: f64::NAN,
        converged: true,
        iterations: 0,
        flags: ratefuse_core::Flags::default(),
        // the classical estimator's own formula
        variance_source: ratefuse_core::VarianceSource::ClosedForm,
    }
}

/// A weighted least-squares scale-factor fit `y = bias + scale * g`.
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct ScaleFit {
    inner: CoreScaleFit<f64>,
}

#[pymethods]
impl ScaleFit {
    /// Scale factor `M`.
    #[getter]
    fn scale(&self) -> f64 {
        self.inner.scale
    }

    /// Its standard error.
    #[getter]
    fn scale_se(&self) -> f64 {
        self.inner.scale_se
    }

    /// Bias `b` (the fixed value for a fit through the origin).
    #[getter]
    fn bias(&self) -> f64 {
        self.inner.bias
    }

    /// Its standard error (0 when fixed).
    #[getter]
    fn bias_se(&self) -> f64 {
        self.inner.bias_se
    }

    /// Covariance of `(bias, scale)`.
    #[getter]
    fn cov_bias_scale(&self) -> f64 {
        self.inner.cov_bias_scale
    }

    /// `sum w_i r_i**2` of the residuals.
    #[getter]
    fn chi2(&self) -> f64 {
        self.inner.chi2
    }

    /// Degrees of freedom of `chi2`.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof
    }

    /// Largest residual over the full-scale output, in ppm (IEEE Std 952 nonlinearity).
    #[getter]
    fn nonlinearity_ppm(&self) -> f64 {
        self.inner.nonlinearity_ppm
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let f = &slf.get().inner;
        let state = (
            f.scale,
            f.scale_se,
            f.bias,
            f.bias_se,
            f.cov_bias_scale,
            f.chi2,
            f.dof,
            f.nonlinearity_ppm,
        );
        pickle::reduce(slf.as_any(), state.into_pyobject(slf.py())?.into_any())
    }

    #[staticmethod]
    fn _from_state(state: (f64, f64, f64, f64, f64, f64, usize, f64)) -> Self {
        let (scale, scale_se, bias, bias_se, cov_bias_scale, chi2, dof, nonlinearity_ppm) = state;
        Self {
            inner: CoreScaleFit {
                scale,
                scale_se,
                bias,
                bias_se,
                cov_bias_scale,
                chi2,
                dof,
                nonlinearity_ppm,
            },
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "ScaleFit(scale={:?}, scale_se={:?}, bias={:?}, bias_se={:?}, chi2={:?}, dof={}, nonlinearity_ppm={:?})",
            self.inner.scale,
            self.inner.scale_se,
            self.inner.bias,
            self.inner.bias_se,
            self.inner.chi2,
            self.inner.dof,
            self.inner.nonlinearity_ppm
        )
    }
}

/// Fits the scale factor (and the bias, unless `bias` is given) to readings `y` with variances
/// `variance` at known transfer-function values `g` (`omega` for a gyro, `omega**2 R` for a
/// centripetal accelerometer).
#[pyfunction]
#[pyo3(signature = (g, y, variance, bias = None))]
pub(crate) fn fit_scale_factor(
    g: &Bound<'_, PyAny>,
    y: &Bound<'_, PyAny>,
    variance: &Bound<'_, PyAny>,
    bias: Option<f64>,
) -> PyResult<ScaleFit> {
    let gs = vector(g, "g")?;
    let ys = vector(y, "y")?;
    let vs = vector(variance, "variance")?;
    same_len(&gs, &ys)?;
    same_len(&gs, &vs)?;
    check(&gs, Need::Finite)?;
    check(&ys, Need::Finite)?;
    check(&vs, Need::Positive)?;
    let (gv, yv, vv) = (gs.slice()?, ys.slice()?, vs.slice()?);
    let inner = match bias {
        Some(b) => {
            check_scalar("bias", b, Need::Finite)?;
            calibration::fit_scale_through_origin(gv, yv, vv, b)
        }
        None => calibration::fit_scale_and_bias(gv, yv, vv),
    }
    .map_err(|e| core_err(e, "g", &[]))?;
    Ok(ScaleFit { inner })
}

/// Scale-factor asymmetry (IEEE Std 952) in ppm with its standard error, from fits to the
/// positive-rate (`cw`) and negative-rate (`ccw`) points.
#[pyfunction]
pub(crate) fn scale_asymmetry(cw: &ScaleFit, ccw: &ScaleFit) -> PyResult<(f64, f64)> {
    calibration::asymmetry_ppm(&cw.inner, &ccw.inner).map_err(|e| core_err(e, "", &[]))
}
