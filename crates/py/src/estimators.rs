//! The per-sensor maximum-likelihood estimators: gyro, encoder, centripetal and tangential
//! accelerometers, one window at a time or one window per row of a 2-D array (looping in Rust
//! with the GIL released).

use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyTuple};
use pyo3::{PyClassInitializer, intern};
use ratefuse_core::estimate::{Estimate, FitOptions, NoiseScale};
use ratefuse_core::solver::Termination;
use ratefuse_core::{
    Centripetal, Encoder, EncoderEstimate as CoreEncoderEstimate, Error as CoreError,
    GaussMixture as CoreMixture, Gyro, Tangential,
};
use std::sync::Mutex;

use crate::convert::{
    Floats, Need, check, check_fits_i64, check_scalar, core_msg, floats, shape_str, vector,
};
use crate::estimate::{RateEstimate, RateState, source_name};
use crate::laws::{GaussMixture, MAX_COMPONENTS};
use crate::pickle::{self, EstimateState};

/// How the noise scale is treated: estimated (`None`), estimated with a calibrated fallback
/// (`Some(s)`), or known (`Some(s)` with `fixed`).
fn noise(value: Option<f64>, fixed: bool, name: &str, flag: &str) -> PyResult<NoiseScale<f64>> {
    match (value, fixed) {
        (None, false) => Ok(NoiseScale::Estimated),
        (None, true) => Err(PyValueError::new_err(format!("{flag}=True needs a value for {name}"))),
        (Some(s), fixed) => {
            check_scalar(name, s, Need::Positive)?;
            Ok(if fixed { NoiseScale::Known(s) } else { NoiseScale::Calibrated(s) })
        }
    }
}

/// The gyro for the Python arguments; `sigma_rel_err` (the calibrated `sigma`'s relative
/// standard error) turns on the calibration prior on `ln sigma`.
fn gyro_for(
    half_width: f64,
    scale: f64,
    bias: f64,
    sigma: Option<f64>,
    fix_sigma: bool,
    sigma_rel_err: Option<f64>,
) -> PyResult<Gyro<f64>> {
    let nz = noise(sigma, fix_sigma, "sigma", "fix_sigma")?;
    let mut options = FitOptions::new();
    if let Some(sd) = sigma_rel_err {
        check_scalar("sigma_rel_err", sd, Need::Positive)?;
        if sigma.is_none() || fix_sigma {
            return Err(PyValueError::new_err(
                "sigma_rel_err needs a calibrated sigma (sigma=..., fix_sigma=False)",
            ));
        }
        options = options.with_scale_prior(sd).map_err(|e| err(e, "sigma_rel_err"))?;
    }
    Gyro::new(half_width, scale, bias)
        .and_then(|g| g.with_noise(nz))
        .map(|g| g.with_options(options))
        .map_err(|e| err(e, "samples"))
}

fn converged(e: &Estimate<f64>) -> bool {
    // a closed-form answer (an estimator's documented fallback) needs no iterations
    matches!(e.report.termination, Termination::Converged | Termination::NotRun)
}

fn to_rate(e: &Estimate<f64>) -> RateEstimate {
    RateEstimate {
        rate: e.value,
        std_err: e.std_error(),
        sigma: e.noise_scale,
        loglike: e.log_likelihood,
        converged: converged(e),
        iterations: e.report.iterations,
        flags: e.flags,
        variance_source: e.variance_source,
    }
}

/// The names the core uses for the estimators' parameters, and the Python ones.
const RENAME: &[(&str, &str)] = &[("scale_factor", "scale"), ("lambda", "scale")];

fn err(e: ratefuse_core::Error, data: &str) -> PyErr {
    PyValueError::new_err(core_msg(e, data, RENAME))
}

/// Rows of a 2-D float argument: `(data, rows, cols)`.
fn matrix<'py>(
    ob: &Bound<'py, PyAny>,
    name: &'static str,
) -> PyResult<(Floats<'py>, usize, usize)> {
    let f = floats(ob, name)?;
    let &[rows, cols] = f.shape() else {
        return Err(PyValueError::new_err(format!(
            "{name} must be 2-D (one window per row), got shape {}",
            shape_str(f.shape())
        )));
    };
    if rows == 0 || cols == 0 {
        return Err(PyValueError::new_err(format!(
            "{name} must not be empty, got shape {}",
            shape_str(f.shape())
        )));
    }
    check(&f, Need::Finite)?;
    Ok((f, rows, cols))
}

/// The encoder's angles: whole counts (fitted exactly, as `i64`) or real values in any unit.
enum Angles {
    Counts(Vec<i64>),
    Real(Vec<f64>),
}

impl Angles {
    fn len(&self) -> usize {
        match self {
            Self::Counts(c) => c.len(),
            Self::Real(a) => a.len(),
        }
    }
}

/// An array of integer encoder counts (any integer dtype) or of real angles (any floating
/// dtype, finite), in C order, with its shape.
fn angles(ob: &Bound<'_, PyAny>, name: &'static str) -> PyResult<(Angles, Vec<usize>)> {
    let py = ob.py();
    let np = py.import(intern!(py, "numpy"))?;
    let a = np.call_method1(intern!(py, "asarray"), (ob,)).map_err(|_| {
        PyTypeError::new_err(format!("{name} must be an array of encoder counts or angles"))
    })?;
    let kind: String = a.getattr(intern!(py, "dtype"))?.getattr(intern!(py, "kind"))?.extract()?;
    if kind == "f" {
        let f = floats(&a, name)?;
        check(&f, Need::Finite)?;
        return Ok((Angles::Real(f.slice()?.to_vec()), f.shape().to_vec()));
    }
    if kind != "i" && kind != "u" {
        return Err(PyTypeError::new_err(format!(
            "{name} must hold integer encoder counts or real angles, got an array of dtype {}",
            a.getattr(intern!(py, "dtype"))?.str()?
        )));
    }
    let shape: Vec<usize> = a.getattr(intern!(py, "shape"))?.extract()?;
    check_fits_i64(&a, name, &shape)?;
    let kw =
        [(intern!(py, "dtype"), intern!(py, "int64")), (intern!(py, "order"), intern!(py, "C"))]
            .into_py_dict(py)?;
    let c = np.call_method(intern!(py, "asarray"), (a,), Some(&kw))?;
    let c = c
        .cast_into::<numpy::PyArrayDyn<i64>>()
        .map_err(|_| PyTypeError::new_err(format!("{name} cannot be converted to int64")))?;
    let r = c.readonly();
    let shape = r.shape().to_vec();
    let v = r.as_slice().map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?.to_vec();
    Ok((Angles::Counts(v), shape))
}

/// Per-window results of a batched fit, as arrays (one entry per row).
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Debug)]
pub(crate) struct BatchEstimate {
    rate: Vec<f64>,
    std_err: Vec<f64>,
    sigma: Vec<f64>,
    loglike: Vec<f64>,
    converged: Vec<bool>,
    iterations: Vec<i64>,
    scale_collapsed: Vec<bool>,
    not_identifiable: Vec<bool>,
    scale_fixed: Vec<bool>,
    variance_source: Vec<&'static str>,
    offset: Option<Vec<f64>>,
}

impl BatchEstimate {
    fn with_capacity(n: usize, encoder: bool) -> Self {
        Self {
            rate: Vec::with_capacity(n),
            std_err: Vec::with_capacity(n),
            sigma: Vec::with_capacity(n),
            loglike: Vec::with_capacity(n),
            converged: Vec::with_capacity(n),
            iterations: Vec::with_capacity(n),
            scale_collapsed: Vec::with_capacity(n),
            not_identifiable: Vec::with_capacity(n),
            scale_fixed: Vec::with_capacity(n),
            variance_source: Vec::with_capacity(n),
            offset: encoder.then(|| Vec::with_capacity(n)),
        }
    }

    fn push(&mut self, e: &Estimate<f64>) {
        self.rate.push(e.value);
        self.std_err.push(e.std_error());
        self.sigma.push(e.noise_scale);
        self.loglike.push(e.log_likelihood);
        self.converged.push(converged(e));
        self.iterations.push(e.report.iterations as i64);
        self.scale_collapsed.push(e.flags.scale_collapsed);
        self.not_identifiable.push(e.flags.not_identifiable);
        self.scale_fixed.push(e.flags.scale_fixed);
        self.variance_source.push(source_name(e.variance_source));
    }
}

#[pymethods]
impl BatchEstimate {
    /// The rates.
    #[getter]
    fn rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.rate.clone().into_pyarray(py)
    }

    /// Their standard errors.
    #[getter]
    fn std_err<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.std_err.clone().into_pyarray(py)
    }

    /// The fitted noise scales (`sigma`, or the encoder's `lambda`).
    #[getter]
    fn sigma<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.sigma.clone().into_pyarray(py)
    }

    /// The log-likelihoods.
    #[getter]
    fn loglike<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.loglike.clone().into_pyarray(py)
    }

    /// Whether each solve met its tolerance (or needed none).
    #[getter]
    fn converged<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.converged.clone().into_pyarray(py)
    }

    /// Solver iterations per window.
    #[getter]
    fn iterations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.iterations.clone().into_pyarray(py)
    }

    /// Per window, whether a fallback produced the estimate (`scale_collapsed` or
    /// `not_identifiable`), as `RateEstimate.fallback`.
    #[getter]
    fn fallback<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let v: Vec<bool> = self
            .scale_collapsed
            .iter()
            .zip(&self.not_identifiable)
            .map(|(a, b)| *a || *b)
            .collect();
        v.into_pyarray(py)
    }

    /// Per window, `RateEstimate.scale_collapsed`.
    #[getter]
    fn scale_collapsed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.scale_collapsed.clone().into_pyarray(py)
    }

    /// Per window, `RateEstimate.not_identifiable`.
    #[getter]
    fn not_identifiable<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.not_identifiable.clone().into_pyarray(py)
    }

    /// Per window, `RateEstimate.scale_fixed`.
    #[getter]
    fn scale_fixed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.scale_fixed.clone().into_pyarray(py)
    }

    /// Per window, `RateEstimate.variance_source` (`"observed"`, `"expected"` or
    /// `"closed_form"`).
    #[getter]
    fn variance_source(&self) -> Vec<&'static str> {
        self.variance_source.clone()
    }

    /// The encoder's angle at each window's mean time (rad from the window's first count or
    /// angle);
    /// `None` for the other sensors.
    #[getter]
    fn offset<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.offset.clone().map(|v| v.into_pyarray(py))
    }

    fn __len__(&self) -> usize {
        self.rate.len()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let b = slf.get();
        let state = (
            b.rate.clone().into_pyarray(py),
            b.std_err.clone().into_pyarray(py),
            b.sigma.clone().into_pyarray(py),
            b.loglike.clone().into_pyarray(py),
            b.converged.clone().into_pyarray(py),
            b.iterations.clone().into_pyarray(py),
            b.scale_collapsed.clone().into_pyarray(py),
            b.not_identifiable.clone().into_pyarray(py),
            b.scale_fixed.clone().into_pyarray(py),
            b.variance_source.clone(),
            b.offset.clone().map(|v| v.into_pyarray(py)),
        );
        pickle::reduce(slf.as_any(), state.into_pyobject(py)?.into_any())
    }

    #[staticmethod]
    #[allow(clippy::type_complexity)]
    fn _from_state(
        state: (
            Bound<'_, PyAny>,
            Bound<'_, PyAny>,
            Bound<'_, PyAny>,
            Bound<'_, PyAny>,
            Bound<'_, PyAny>,
            Bound<'_, PyAny>,
            Bound<'_, PyAny>,
            Bound<'_, PyAny>,
            Bound<'_, PyAny>,
            Vec<String>,
            Option<Bound<'_, PyAny>>,
        ),
    ) -> PyResult<Self> {
        let (rate, std_err, sigma, loglike, conv, iters, collapsed, not_id, fixed, sources, off) =
            state;
        Ok(Self {
            rate: pickle::floats_of(&rate)?,
            std_err: pickle::floats_of(&std_err)?,
            sigma: pickle::floats_of(&sigma)?,
            loglike: pickle::floats_of(&loglike)?,
            converged: pickle::bools_of(&conv)?,
            iterations: pickle::ints_of(&iters)?,
            scale_collapsed: pickle::bools_of(&collapsed)?,
            not_identifiable: pickle::bools_of(&not_id)?,
            scale_fixed: pickle::bools_of(&fixed)?,
            variance_source: sources
                .iter()
                .map(|s| pickle::source_static(s))
                .collect::<PyResult<_>>()?,
            offset: off.map(|o| pickle::floats_of(&o)).transpose()?,
        })
    }

    fn __repr__(&self) -> String {
        format!("BatchEstimate(windows={})", self.rate.len())
    }
}

/// The encoder's estimate: a `RateEstimate` (with `sigma` the fitted mixture scale `lambda`)
/// and the fitted line's angle.
#[pyclass(frozen, extends = RateEstimate, module = "ratefuse._native")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct EncoderEstimate {
    inner: CoreEncoderEstimate<f64>,
}

#[pymethods]
impl EncoderEstimate {
    /// The angle (rad, from the window's first count or float angle) at the window's mean time
    /// `time`.
    #[getter]
    fn offset(&self) -> f64 {
        self.inner.angle
    }

    /// Its standard error.
    #[getter]
    fn offset_std_err(&self) -> f64 {
        self.inner.angle_variance.sqrt()
    }

    /// The mixture's fitted scale `lambda` (1 when the calibration holds).
    #[getter]
    fn scale(&self) -> f64 {
        self.inner.rate.noise_scale
    }

    /// The window's mean time, relative to its first sample (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time
    }

    /// The window's first count (0 for float angles, whose `offset` is counted from the first
    /// angle).
    #[getter]
    fn first_count(&self) -> i64 {
        self.inner.first_count
    }

    /// The least-squares slope of the same window (rad/s): the classical estimate.
    #[getter]
    fn ls_rate(&self) -> f64 {
        self.inner.ls_rate
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let e = &slf.get().inner;
        let state = (
            slf.as_super().get().state(),
            pickle::estimate_state(&e.rate),
            (e.angle, e.angle_variance, e.time, e.first_count, e.ls_rate, e.ls_angle),
        );
        pickle::reduce(slf.as_any(), state.into_pyobject(py)?.into_any())
    }

    #[staticmethod]
    fn _from_state(
        py: Python<'_>,
        state: (RateState, EstimateState, (f64, f64, f64, i64, f64, f64)),
    ) -> PyResult<Py<Self>> {
        let (base, rate, (angle, angle_variance, time, first_count, ls_rate, ls_angle)) = state;
        let inner = CoreEncoderEstimate {
            rate: pickle::estimate_of(rate)?,
            angle,
            angle_variance,
            time,
            first_count,
            ls_rate,
            ls_angle,
        };
        let init = PyClassInitializer::from(RateEstimate::of_state(&base)?)
            .add_subclass(EncoderEstimate { inner });
        Py::new(py, init)
    }

    fn __repr__(&self) -> String {
        let r = &self.inner.rate;
        format!(
            "EncoderEstimate(rate={:?}, std_err={:?}, scale={:?}, offset={:?}, converged={}, iterations={})",
            r.value,
            r.std_error(),
            r.noise_scale,
            self.inner.angle,
            if converged(r) { "True" } else { "False" },
            r.report.iterations
        )
    }
}

/// The centripetal accelerometer's estimate: a `RateEstimate` of the rate (its variance taken
/// at the pilot rate) and the centripetal acceleration it came from.
#[pyclass(frozen, extends = RateEstimate, module = "ratefuse._native")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct CentripetalEstimate {
    acceleration: f64,
    acceleration_std_err: f64,
}

#[pymethods]
impl CentripetalEstimate {
    /// The centripetal acceleration `omega**2 R` (m/s^2).
    #[getter]
    fn acceleration(&self) -> f64 {
        self.acceleration
    }

    /// Its standard error.
    #[getter]
    fn acceleration_std_err(&self) -> f64 {
        self.acceleration_std_err
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let c = slf.get();
        let state = (slf.as_super().get().state(), c.acceleration, c.acceleration_std_err)
            .into_pyobject(py)?;
        pickle::reduce(slf.as_any(), state.into_any())
    }

    #[staticmethod]
    fn _from_state(py: Python<'_>, state: (RateState, f64, f64)) -> PyResult<Py<Self>> {
        let (base, acceleration, acceleration_std_err) = state;
        let init = PyClassInitializer::from(RateEstimate::of_state(&base)?)
            .add_subclass(CentripetalEstimate { acceleration, acceleration_std_err });
        Py::new(py, init)
    }
}

/// The gyro's rate by maximum likelihood over one window of outputs `samples`
/// (`y = scale * omega + bias + e`, `e` uniform(+-half_width) + Gaussian(sigma)).
///
/// `sigma`: a calibrated noise level, used when the joint fit collapses or is not identifiable
/// (`None`: estimated only); with `fix_sigma=True` it is taken as known. `sigma_rel_err`: the
/// calibrated `sigma`'s relative standard error (e.g. 0.05), which makes the calibration a prior
/// on `ln sigma` in every window (the joint fit then never collapses).
#[pyfunction]
#[pyo3(signature = (samples, half_width, scale = 1.0, bias = 0.0, *, sigma = None, fix_sigma = false, sigma_rel_err = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn fit_gyro(
    py: Python<'_>,
    samples: &Bound<'_, PyAny>,
    half_width: f64,
    scale: f64,
    bias: f64,
    sigma: Option<f64>,
    fix_sigma: bool,
    sigma_rel_err: Option<f64>,
) -> PyResult<RateEstimate> {
    let y = vector(samples, "samples")?;
    check(&y, Need::Finite)?;
    let gyro = gyro_for(half_width, scale, bias, sigma, fix_sigma, sigma_rel_err)?;
    let yv = y.slice()?;
    let e = py.detach(|| gyro.estimate(yv, None)).map_err(|e| err(e, "samples"))?;
    Ok(to_rate(&e))
}

/// `fit_gyro` over one window per row of the 2-D `samples`; with `warm_start` each window
/// starts from the previous one's estimate.
#[pyfunction]
#[pyo3(signature = (samples, half_width, scale = 1.0, bias = 0.0, *, sigma = None, fix_sigma = false, warm_start = false, sigma_rel_err = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn fit_gyro_batch(
    py: Python<'_>,
    samples: &Bound<'_, PyAny>,
    half_width: f64,
    scale: f64,
    bias: f64,
    sigma: Option<f64>,
    fix_sigma: bool,
    warm_start: bool,
    sigma_rel_err: Option<f64>,
) -> PyResult<BatchEstimate> {
    let (y, rows, cols) = matrix(samples, "samples")?;
    let gyro = gyro_for(half_width, scale, bias, sigma, fix_sigma, sigma_rel_err)?;
    let yv = y.slice()?;
    let out = py.detach(|| {
        let mut out = BatchEstimate::with_capacity(rows, false);
        let mut prev: Option<Estimate<f64>> = None;
        for (r, row) in yv.chunks_exact(cols).enumerate() {
            let warm = if warm_start { prev.as_ref() } else { None };
            let e = gyro.estimate(row, warm).map_err(|e| (r, e))?;
            out.push(&e);
            prev = Some(e);
        }
        Ok(out)
    });
    out.map_err(|(r, e)| err(e, &format!("samples[{r}]")))
}

fn encoder(
    mixture: &GaussMixture,
    counts_per_rad: f64,
    scale: Option<f64>,
    fix_scale: bool,
) -> PyResult<Encoder<f64, MAX_COMPONENTS>> {
    let nz = noise(scale, fix_scale, "scale", "fix_scale")?;
    base_encoder(mixture)
        .and_then(|e| e.with_counts_per_rad(counts_per_rad))
        .and_then(|e| e.with_noise(nz))
        .map_err(|e| err(e, "mixture"))
}

/// The encoder of `mixture` at 1 count/rad. `Encoder::new` integrates the mixture's location
/// information by quadrature (about 30 us, more than an N = 128 fit), so the last mixture's
/// encoder is kept: repeated fits with one calibrated mixture build it once.
fn base_encoder(mixture: &GaussMixture) -> Result<Encoder<f64, MAX_COMPONENTS>, CoreError> {
    static LAST: Mutex<Option<(CoreMixture<f64, MAX_COMPONENTS>, Encoder<f64, MAX_COMPONENTS>)>> =
        Mutex::new(None);
    // a poisoned lock only means another thread panicked while holding it: the cache entry is
    // still a complete (mixture, encoder) pair or None
    let mut last = LAST.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some((m, e)) = last.as_ref()
        && *m == mixture.inner
    {
        return Ok(*e);
    }
    let e = Encoder::new(mixture.inner, 1.0)?;
    *last = Some((mixture.inner, e));
    Ok(e)
}

fn encoder_result(py: Python<'_>, e: CoreEncoderEstimate<f64>) -> PyResult<Py<EncoderEstimate>> {
    let init =
        PyClassInitializer::from(to_rate(&e.rate)).add_subclass(EncoderEstimate { inner: e });
    Py::new(py, init)
}

/// The encoder's rate (rad/s) by maximum likelihood: a straight line through the window's
/// `angles` against `times` (s, strictly increasing), the errors from the calibrated `mixture`
/// (in the angles' unit) scaled by `lambda`.
///
/// `angles`: integer encoder counts (any integer dtype: fitted exactly, the first count
/// subtracted in integer arithmetic), or real angles (any float dtype) in any unit, such as
/// interpolated or logged angles; the mixture is then in that unit too. `counts_per_rad`: the
/// angles' units per radian (counts per radian for counts; the default 1 reads float angles as
/// radians; 180/pi for degrees). Float angles are taken relative to the first one before any
/// scaling (a large absolute angle costs only that subtraction's rounding) and fitted by the
/// core's real-valued encoder (`Encoder::estimate_real`, solved in a power-of-two unit near
/// the mixture's spread, so their unit does not matter); whole numbers passed as floats give
/// the integer path's answer (bit for bit for a mixture of standard deviation 1/16 to 16, and
/// when no least-squares fallback made the estimate). A NaN or infinite angle is a
/// `ValueError`, an array of another dtype (bool, complex, str, object) a `TypeError`.
///
/// `scale`: the calibrated `lambda` (default 1), used when the joint fit collapses (`None`:
/// estimated only); with `fix_scale=True` it is taken as known.
#[pyfunction]
#[pyo3(
    signature = (times, angles, mixture, counts_per_rad = 1.0, *, scale = Some(1.0), fix_scale = false),
    text_signature = "(times, angles, mixture, counts_per_rad=1.0, *, scale=1.0, fix_scale=False)"
)]
pub(crate) fn fit_encoder(
    py: Python<'_>,
    times: &Bound<'_, PyAny>,
    angles: &Bound<'_, PyAny>,
    mixture: &GaussMixture,
    counts_per_rad: f64,
    scale: Option<f64>,
    fix_scale: bool,
) -> PyResult<Py<EncoderEstimate>> {
    let t = vector(times, "times")?;
    check(&t, Need::Finite)?;
    let (c, shape) = self::angles(angles, "angles")?;
    if shape.len() != 1 {
        return Err(PyValueError::new_err(format!(
            "angles must be 1-D, got shape {}",
            shape_str(&shape)
        )));
    }
    if c.len() != t.len() {
        return Err(PyValueError::new_err(format!(
            "angles has {} entries but times has {}: the lengths must match",
            c.len(),
            t.len()
        )));
    }
    let enc = encoder(mixture, counts_per_rad, scale, fix_scale)?;
    let tv = t.slice()?;
    let e = py
        .detach(|| match &c {
            Angles::Counts(c) => enc.estimate(tv, c, None),
            Angles::Real(a) => enc.estimate_real(tv, a, None),
        })
        .map_err(|e| err(e, encoder_data(&e)))?;
    encoder_result(py, e)
}

/// `fit_encoder` over one window per row of the 2-D `angles` (integer counts or float angles, as
/// `fit_encoder`); `times` is 2-D of the same shape, or 1-D and shared by every row. With `warm_start` each window starts from the previous
/// one's estimate.
#[pyfunction]
#[pyo3(
    signature = (times, angles, mixture, counts_per_rad = 1.0, *, scale = Some(1.0), fix_scale = false, warm_start = false),
    text_signature = "(times, angles, mixture, counts_per_rad=1.0, *, scale=1.0, fix_scale=False, warm_start=False)"
)]
pub(crate) fn fit_encoder_batch(
    py: Python<'_>,
    times: &Bound<'_, PyAny>,
    angles: &Bound<'_, PyAny>,
    mixture: &GaussMixture,
    counts_per_rad: f64,
    scale: Option<f64>,
    fix_scale: bool,
    warm_start: bool,
) -> PyResult<BatchEstimate> {
    let (c, shape) = self::angles(angles, "angles")?;
    let &[rows, cols] = shape.as_slice() else {
        return Err(PyValueError::new_err(format!(
            "angles must be 2-D (one window per row), got shape {}",
            shape_str(&shape)
        )));
    };
    if rows == 0 || cols == 0 {
        return Err(PyValueError::new_err(format!(
            "angles must not be empty, got shape {}",
            shape_str(&shape)
        )));
    }
    let t = floats(times, "times")?;
    check(&t, Need::Finite)?;
    let shared = match t.shape() {
        [n] if *n == cols => true,
        [r, n] if *r == rows && *n == cols => false,
        s => {
            return Err(PyValueError::new_err(format!(
                "times must have shape ({cols},) or {}, got {}",
                shape_str(&shape),
                shape_str(s)
            )));
        }
    };
    let enc = encoder(mixture, counts_per_rad, scale, fix_scale)?;
    let tv = t.slice()?;
    let out = py.detach(|| {
        let mut out = BatchEstimate::with_capacity(rows, true);
        let mut prev: Option<CoreEncoderEstimate<f64>> = None;
        for r in 0..rows {
            let tr = if shared { tv } else { &tv[r * cols..(r + 1) * cols] };
            let warm = if warm_start { prev.as_ref() } else { None };
            let e = match &c {
                Angles::Counts(c) => enc.estimate(tr, &c[r * cols..(r + 1) * cols], warm),
                Angles::Real(a) => enc.estimate_real(tr, &a[r * cols..(r + 1) * cols], warm),
            }
            .map_err(|e| (r, e))?;
            out.push(&e.rate);
            if let Some(o) = out.offset.as_mut() {
                o.push(e.angle);
            }
            prev = Some(e);
        }
        Ok(out)
    });
    out.map_err(|(r, e)| err(e, &format!("{}[{r}]", encoder_data(&e))))
}

/// The argument an encoder error is about: `angles` for float angles whose differences
/// overflow, else `times` (the window's samples).
fn encoder_data(e: &CoreError) -> &'static str {
    match e {
        CoreError::Degenerate { what } if what.starts_with("angle") => "angles",
        _ => "times",
    }
}

/// The rate from a centripetal accelerometer at `radius` (m): `y = scale * omega**2 R + bias + e`.
/// `pilot_rate` (from the other sensors) gives the sign and the rate at which the variance is
/// taken; without one the sign is `+` and the variance is taken at the estimate itself.
#[pyfunction]
#[pyo3(signature = (samples, half_width, radius, scale = 1.0, bias = 0.0, *, pilot_rate = None, sigma = None, fix_sigma = false))]
pub(crate) fn fit_centripetal(
    py: Python<'_>,
    samples: &Bound<'_, PyAny>,
    half_width: f64,
    radius: f64,
    scale: f64,
    bias: f64,
    pilot_rate: Option<f64>,
    sigma: Option<f64>,
    fix_sigma: bool,
) -> PyResult<Py<CentripetalEstimate>> {
    let y = vector(samples, "samples")?;
    check(&y, Need::Finite)?;
    if let Some(p) = pilot_rate {
        check_scalar("pilot_rate", p, Need::Finite)?;
    }
    let nz = noise(sigma, fix_sigma, "sigma", "fix_sigma")?;
    let sensor = Centripetal::new(half_width, scale, bias, radius)
        .and_then(|s| s.with_noise(nz))
        .map_err(|e| err(e, "samples"))?;
    let yv = y.slice()?;
    let e = py.detach(|| sensor.estimate(yv, pilot_rate, None)).map_err(|e| err(e, "samples"))?;
    let sub = CentripetalEstimate {
        acceleration: e.acceleration.value,
        acceleration_std_err: e.acceleration.std_error(),
    };
    Py::new(py, PyClassInitializer::from(to_rate(&e.rate)).add_subclass(sub))
}

/// The angular acceleration (rad/s^2) from a tangential accelerometer at `radius` (m):
/// `y = scale * R * alpha + bias + e`. The result's `.rate` holds the angular acceleration
/// (this sensor sees no constant rate; integrate the increments from a known start).
#[pyfunction]
#[pyo3(signature = (samples, half_width, radius, scale = 1.0, bias = 0.0, *, sigma = None, fix_sigma = false))]
pub(crate) fn fit_tangential(
    py: Python<'_>,
    samples: &Bound<'_, PyAny>,
    half_width: f64,
    radius: f64,
    scale: f64,
    bias: f64,
    sigma: Option<f64>,
    fix_sigma: bool,
) -> PyResult<RateEstimate> {
    let y = vector(samples, "samples")?;
    check(&y, Need::Finite)?;
    let nz = noise(sigma, fix_sigma, "sigma", "fix_sigma")?;
    let sensor = Tangential::new(half_width, scale, bias, radius)
        .and_then(|s| s.with_noise(nz))
        .map_err(|e| err(e, "samples"))?;
    let yv = y.slice()?;
    let e = py.detach(|| sensor.estimate(yv, None)).map_err(|e| err(e, "samples"))?;
    Ok(to_rate(&e))
}
