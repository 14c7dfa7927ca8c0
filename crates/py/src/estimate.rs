//! Results with their uncertainty (`RateEstimate`, `FusedEstimate`) and the inverse-variance
//! fusion with systematic budgets.

use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyString, PyTuple};
use ratefuse_core::estimate::{Flags, VarianceSource};
use ratefuse_core::fusion::{self, Candidate, Systematic as CoreSystematic};
use ratefuse_core::special::ln_ndtr;

use crate::convert::{Need, check_scalar, core_err, core_msg};
use crate::pickle::{self, FlagsState};

/// Most estimates [`fuse`] takes at once (the core's const-generic capacity).
pub(crate) const MAX_SENSORS: usize = 16;

/// The upper quantile `z` with `P(Z > z) = tail` of the standard normal, `0 < tail <= 1/2`,
/// by bisection on `ln Phi(-z)` (monotone; accurate far into the tail, where `1 - Phi` would
/// round to 0).
pub(crate) fn upper_normal_quantile(tail: f64) -> f64 {
    if !(tail > 0.0 && tail <= 0.5) {
        return f64::NAN;
    }
    let target = tail.ln();
    let (mut lo, mut hi) = (0.0_f64, 40.0_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if ln_ndtr(-mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `(rate - z se, rate + z se)` for a two-sided confidence level.
fn interval(rate: f64, std_err: f64, level: f64) -> PyResult<(f64, f64)> {
    if !(level > 0.0 && level < 1.0) {
        return Err(PyValueError::new_err(format!("level must be in (0, 1), got {level}")));
    }
    let z = upper_normal_quantile(0.5 * (1.0 - level));
    Ok((rate - z * std_err, rate + z * std_err))
}

pub(crate) fn py_bool(b: bool) -> &'static str {
    if b { "True" } else { "False" }
}

/// The Python name of a variance source.
pub(crate) fn source_name(v: VarianceSource) -> &'static str {
    match v {
        VarianceSource::Observed => "observed",
        VarianceSource::Expected => "expected",
        VarianceSource::ClosedForm => "closed_form",
        // the enum is non-exhaustive; every variant of this core version is named above
        _ => "unknown",
    }
}

/// A rate estimate with its standard error (from the observed Fisher information), the fitted
/// noise scale, the log-likelihood and the solver's report, and how it was obtained: the
/// core's fallback flags and the source of its variance.
#[pyclass(frozen, subclass, module = "ratefuse._native")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct RateEstimate {
    pub(crate) rate: f64,
    pub(crate) std_err: f64,
    pub(crate) sigma: f64,
    pub(crate) loglike: f64,
    pub(crate) converged: bool,
    pub(crate) iterations: usize,
    pub(crate) flags: Flags,
    pub(crate) variance_source: VarianceSource,
}

#[pymethods]
impl RateEstimate {
    #[new]
    #[pyo3(signature = (
        rate,
        std_err,
        sigma = None,
        loglike = None,
        converged = true,
        iterations = 0,
        *,
        variance_source = "observed",
        scale_collapsed = false,
        not_identifiable = false,
        scale_fixed = false,
        uninformative = false,
        not_steady = false,
    ))]
    #[allow(clippy::too_many_arguments, clippy::fn_params_excessive_bools)]
    fn new(
        rate: f64,
        std_err: f64,
        sigma: Option<f64>,
        loglike: Option<f64>,
        converged: bool,
        iterations: i64,
        variance_source: &str,
        scale_collapsed: bool,
        not_identifiable: bool,
        scale_fixed: bool,
        uninformative: bool,
        not_steady: bool,
    ) -> PyResult<Self> {
        check_scalar("rate", rate, Need::Finite)?;
        check_scalar("std_err", std_err, Need::Positive)?;
        let sigma = sigma.map(|s| check_scalar("sigma", s, Need::Positive)).transpose()?;
        if let Some(l) = loglike
            && l.is_nan()
        {
            return Err(PyValueError::new_err("loglike must not be NaN (pass None if unknown)"));
        }
        let iterations = usize::try_from(iterations).map_err(|_| {
            PyValueError::new_err(format!("iterations must not be negative, got {iterations}"))
        })?;
        let variance_source = match variance_source {
            "observed" => VarianceSource::Observed,
            "expected" => VarianceSource::Expected,
            "closed_form" => VarianceSource::ClosedForm,
            other => {
                return Err(PyValueError::new_err(format!(
                    "variance_source must be 'observed', 'expected' or 'closed_form', got {other:?}"
                )));
            }
        };
        let flags = Flags {
            scale_collapsed,
            not_identifiable,
            scale_fixed,
            uninformative,
            not_steady,
            ..Flags::default()
        };
        Ok(Self {
            rate,
            std_err,
            sigma: sigma.unwrap_or(f64::NAN),
            loglike: loglike.unwrap_or(f64::NAN),
            converged,
            iterations,
            flags,
            variance_source,
        })
    }

    /// The rate (the units of the data, usually rad/s).
    #[getter]
    fn rate(&self) -> f64 {
        self.rate
    }

    /// Its standard error.
    #[getter]
    fn std_err(&self) -> f64 {
        self.std_err
    }

    /// Its variance, `std_err ** 2`.
    #[getter]
    fn variance(&self) -> f64 {
        self.std_err * self.std_err
    }

    /// The fitted noise scale (NaN when unknown).
    #[getter]
    fn sigma(&self) -> f64 {
        self.sigma
    }

    /// The log-likelihood at the estimate (NaN when unknown).
    #[getter]
    fn loglike(&self) -> f64 {
        self.loglike
    }

    /// Whether the solver met its tolerance.
    #[getter]
    fn converged(&self) -> bool {
        self.converged
    }

    /// Solver iterations.
    #[getter]
    fn iterations(&self) -> usize {
        self.iterations
    }

    /// True when a fallback produced the estimate (`scale_collapsed` or `not_identifiable`):
    /// a closed form, or a fit with the noise scale fixed at its calibrated value, in place of
    /// the joint fit.
    #[getter]
    fn fallback(&self) -> bool {
        self.flags.fallback()
    }

    /// The joint fit drove the noise scale to zero (a window inside one quantisation step):
    /// the likelihood is flat in the rate over an interval.
    #[getter]
    fn scale_collapsed(&self) -> bool {
        self.flags.scale_collapsed
    }

    /// The window determines only a ridge of (rate, scale): one or two output levels (a
    /// stuck or saturated sensor), or a near-singular information.
    #[getter]
    fn not_identifiable(&self) -> bool {
        self.flags.not_identifiable
    }

    /// The rate was fitted with the noise scale fixed (known, or calibrated after a fallback).
    #[getter]
    fn scale_fixed(&self) -> bool {
        self.flags.scale_fixed
    }

    /// The estimate carries (almost) no information about the rate: the centripetal sensor's
    /// acceleration at the pilot rate is within three standard errors of zero (near rest).
    /// False for the other sensors.
    #[getter]
    fn uninformative(&self) -> bool {
        self.flags.uninformative
    }

    /// The window is not a constant rate (its trend fired the steady-window gate: a ramp), and
    /// the estimate is the closed form: the mean, or the encoder's least-squares line, with
    /// its variance under the calibrated law or, where larger, the window's scatter about its
    /// fitted trend.
    #[getter]
    fn not_steady(&self) -> bool {
        self.flags.not_steady
    }

    /// Where the variance came from: `"observed"` (the observed Fisher information),
    /// `"expected"` (the calibrated, expected information: small windows) or `"closed_form"`
    /// (the law of a fallback, or a classical estimator's formula).
    #[getter]
    fn variance_source(&self) -> &'static str {
        source_name(self.variance_source)
    }

    /// The two-sided normal confidence interval `(low, high)` at `level`.
    #[pyo3(signature = (level = 0.95))]
    fn conf_int(&self, level: f64) -> PyResult<(f64, f64)> {
        interval(self.rate, self.std_err, level)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let state = slf.get().state().into_pyobject(slf.py())?.into_any();
        pickle::reduce(slf.as_any(), state)
    }

    #[staticmethod]
    #[allow(clippy::needless_pass_by_value)] // pyo3 hands the state over by value
    fn _from_state(state: RateState) -> PyResult<Self> {
        Self::of_state(&state)
    }

    fn __repr__(&self) -> String {
        let mut s = format!(
            "RateEstimate(rate={:?}, std_err={:?}, sigma={:?}, loglike={:?}, converged={}, iterations={}",
            self.rate,
            self.std_err,
            self.sigma,
            self.loglike,
            py_bool(self.converged),
            self.iterations
        );
        // how it was obtained, when not the plain joint fit
        if self.variance_source != VarianceSource::Observed {
            s.push_str(", variance_source='");
            s.push_str(source_name(self.variance_source));
            s.push('\'');
        }
        let f = &self.flags;
        for (name, set) in [
            ("scale_collapsed", f.scale_collapsed),
            ("not_identifiable", f.not_identifiable),
            ("scale_fixed", f.scale_fixed),
            ("uninformative", f.uninformative),
            ("not_steady", f.not_steady),
        ] {
            if set {
                s.push_str(", ");
                s.push_str(name);
                s.push_str("=True");
            }
        }
        s.push(')');
        s
    }
}

/// A `RateEstimate`'s pickled state: its fields in order.
pub(crate) type RateState = (f64, f64, f64, f64, bool, usize, FlagsState, String);

impl RateEstimate {
    pub(crate) fn state(&self) -> RateState {
        (
            self.rate,
            self.std_err,
            self.sigma,
            self.loglike,
            self.converged,
            self.iterations,
            pickle::flags_state(self.flags),
            source_name(self.variance_source).to_owned(),
        )
    }

    pub(crate) fn of_state(s: &RateState) -> PyResult<Self> {
        Ok(Self {
            rate: s.0,
            std_err: s.1,
            sigma: s.2,
            loglike: s.3,
            converged: s.4,
            iterations: s.5,
            flags: pickle::flags_of(s.6),
            variance_source: pickle::source_of(&s.7)?,
        })
    }
}

/// A sensor's systematic error budget in rate units: at a rate `omega` its variance is
/// `bias**2 + (scale * omega)**2 + (inv_rate / omega)**2`.
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Systematic {
    inner: CoreSystematic<f64>,
}

#[pymethods]
impl Systematic {
    #[new]
    #[pyo3(signature = (bias = 0.0, scale = 0.0, inv_rate = 0.0))]
    fn new(bias: f64, scale: f64, inv_rate: f64) -> PyResult<Self> {
        let inner = CoreSystematic::with_inv_rate(bias, scale, inv_rate)
            .map_err(|e| core_err(e, "", &[]))?;
        Ok(Self { inner })
    }

    /// Standard deviation of the residual bias (rate units).
    #[getter]
    fn bias(&self) -> f64 {
        self.inner.bias
    }

    /// Relative standard deviation of the scale factor.
    #[getter]
    fn scale(&self) -> f64 {
        self.inner.scale
    }

    /// Coefficient of the `1/omega` term (rate units squared).
    #[getter]
    fn inv_rate(&self) -> f64 {
        self.inner.inv_rate
    }

    /// The systematic variance at `rate`.
    fn variance_at(&self, rate: f64) -> PyResult<f64> {
        check_scalar("rate", rate, Need::Finite)?;
        Ok(self.inner.variance_at(rate))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let i = &slf.get().inner;
        let state = (i.bias, i.scale, i.inv_rate).into_pyobject(slf.py())?.into_any();
        pickle::reduce(slf.as_any(), state)
    }

    #[staticmethod]
    fn _from_state(state: (f64, f64, f64)) -> PyResult<Self> {
        Self::new(state.0, state.1, state.2)
    }

    fn __repr__(&self) -> String {
        format!(
            "Systematic(bias={:?}, scale={:?}, inv_rate={:?})",
            self.inner.bias, self.inner.scale, self.inner.inv_rate
        )
    }
}

/// The inverse-variance fusion of per-sensor estimates.
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Debug)]
pub(crate) struct FusedEstimate {
    rate: f64,
    variance: f64,
    weights: Vec<f64>,
    used: usize,
    chi2: f64,
}

#[pymethods]
impl FusedEstimate {
    /// The fused rate.
    #[getter]
    fn rate(&self) -> f64 {
        self.rate
    }

    /// Its variance `1 / sum p_k`.
    #[getter]
    fn variance(&self) -> f64 {
        self.variance
    }

    /// Its standard error.
    #[getter]
    fn std_err(&self) -> f64 {
        self.variance.sqrt()
    }

    /// The normalised weights, one per input estimate (0 for absent ones).
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.weights.clone().into_pyarray(py)
    }

    /// Number of estimates used.
    #[getter]
    fn used(&self) -> usize {
        self.used
    }

    /// The consistency statistic `sum p_k (omega_k - omega)**2` (chi-square with `used - 1`
    /// degrees of freedom when the variances are right).
    #[getter]
    fn chi2(&self) -> f64 {
        self.chi2
    }

    /// The two-sided normal confidence interval `(low, high)` at `level`.
    #[pyo3(signature = (level = 0.95))]
    fn conf_int(&self, level: f64) -> PyResult<(f64, f64)> {
        interval(self.rate, self.variance.sqrt(), level)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let f = slf.get();
        let w = f.weights.clone().into_pyarray(py);
        let state = (f.rate, f.variance, w, f.used, f.chi2).into_pyobject(py)?.into_any();
        pickle::reduce(slf.as_any(), state)
    }

    #[staticmethod]
    fn _from_state(state: (f64, f64, Bound<'_, PyAny>, usize, f64)) -> PyResult<Self> {
        let (rate, variance, w, used, chi2) = state;
        Ok(Self { rate, variance, weights: pickle::floats_of(&w)?, used, chi2 })
    }

    fn __repr__(&self) -> String {
        format!(
            "FusedEstimate(rate={:?}, std_err={:?}, weights={:?}, used={}, chi2={:?})",
            self.rate,
            self.variance.sqrt(),
            self.weights,
            self.used,
            self.chi2
        )
    }
}

fn items<'py>(ob: &Bound<'py, PyAny>, name: &str) -> PyResult<Vec<Bound<'py, PyAny>>> {
    if ob.is_instance_of::<PyString>() || ob.is_instance_of::<PyBytes>() {
        return Err(PyTypeError::new_err(format!("{name} must be a sequence, not str")));
    }
    let it =
        ob.try_iter().map_err(|_| PyTypeError::new_err(format!("{name} must be a sequence")))?;
    it.collect()
}

/// `(rate, variance)` of one estimate: a `RateEstimate` or a pair of numbers.
fn rate_and_variance(ob: &Bound<'_, PyAny>, i: usize) -> PyResult<(f64, f64)> {
    if let Ok(r) = ob.cast::<RateEstimate>() {
        let r = r.get();
        return Ok((r.rate, r.std_err * r.std_err));
    }
    let pair: (f64, f64) = ob.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "estimates[{i}] must be a RateEstimate, a (rate, variance) pair or None"
        ))
    })?;
    Ok(pair)
}

fn systematic_of(ob: &Bound<'_, PyAny>, i: usize) -> PyResult<CoreSystematic<f64>> {
    if ob.is_none() {
        return Ok(CoreSystematic::none());
    }
    if let Ok(s) = ob.cast::<Systematic>() {
        return Ok(s.get().inner);
    }
    let bad = || {
        PyTypeError::new_err(format!(
            "systematic[{i}] must be a Systematic, a (bias, scale[, inv_rate]) tuple or None"
        ))
    };
    let v: Vec<f64> = if ob.is_instance_of::<PyString>() {
        return Err(bad());
    } else {
        ob.extract().map_err(|_| bad())?
    };
    let (b, s, r) = match v[..] {
        [b, s] => (b, s, 0.0),
        [b, s, r] => (b, s, r),
        _ => return Err(bad()),
    };
    CoreSystematic::with_inv_rate(b, s, r)
        .map_err(|e| PyValueError::new_err(format!("systematic[{i}]: {}", core_msg(e, "", &[]))))
}

/// Fuses per-sensor rate estimates with inverse-variance weights that include each sensor's
/// systematic budget.
///
/// `estimates`: a sequence of `RateEstimate`, `(rate, variance)` pairs, or `None` for a sensor
/// that offers nothing; `systematic`: `None`, or one budget per estimate (`Systematic`,
/// `(bias, scale)` or `(bias, scale, inv_rate)` tuples, or `None`).
#[pyfunction]
#[pyo3(signature = (estimates, systematic = None))]
pub(crate) fn fuse(
    estimates: &Bound<'_, PyAny>,
    systematic: Option<&Bound<'_, PyAny>>,
) -> PyResult<FusedEstimate> {
    let est = items(estimates, "estimates")?;
    let n = est.len();
    if n == 0 {
        return Err(PyValueError::new_err("estimates must not be empty"));
    }
    if n > MAX_SENSORS {
        return Err(PyValueError::new_err(format!(
            "estimates has {n} entries: fuse takes at most {MAX_SENSORS}"
        )));
    }
    let sys = match systematic {
        None => None,
        Some(s) if s.is_none() => None,
        Some(s) => {
            let v = items(s, "systematic")?;
            if v.len() != n {
                return Err(PyValueError::new_err(format!(
                    "systematic has {} entries but estimates has {n}: the lengths must match",
                    v.len()
                )));
            }
            Some(v)
        }
    };
    let mut cands: [Option<Candidate<f64>>; MAX_SENSORS] = [None; MAX_SENSORS];
    for (i, (slot, e)) in cands.iter_mut().zip(&est).enumerate() {
        if e.is_none() {
            continue;
        }
        let (rate, variance) = rate_and_variance(e, i)?;
        let s = match &sys {
            Some(v) => systematic_of(&v[i], i)?,
            None => CoreSystematic::none(),
        };
        let c = Candidate::new(rate, variance, s).map_err(|err| {
            PyValueError::new_err(format!("estimates[{i}]: {}", core_msg(err, "", &[])))
        })?;
        *slot = Some(c);
    }
    let f = fusion::fuse(&cands).map_err(|e| core_err(e, "estimates", &[]))?;
    Ok(FusedEstimate {
        rate: f.rate,
        variance: f.variance,
        weights: f.weights[..n].to_vec(),
        used: f.used,
        chi2: f.chi2,
    })
}

#[cfg(test)]
mod tests {
    use super::upper_normal_quantile;

    #[test]
    fn normal_quantiles() {
        // scipy.stats.norm.isf
        for (p, z) in [
            (0.025, 1.9599639845400545),
            (0.5, 0.0),
            (0.005, 2.575829303548901),
            (1e-10, 6.361340902404056),
            (1e-300, 37.0470962993612),
        ] {
            let got = upper_normal_quantile(p);
            assert!((got - z).abs() <= 4e-15 * z.max(1.0), "p={p} got={got} want={z}");
        }
        assert!(upper_normal_quantile(0.0).is_nan());
        assert!(upper_normal_quantile(0.7).is_nan());
    }
}
