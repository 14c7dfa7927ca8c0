//! The error laws: `UniformGauss` (gyro, accelerometers) and `GaussMixture` (encoder), with the
//! mixture's identification by EM and BIC.

use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use ratefuse_core::em::{self, EmFit, EmOptions};
use ratefuse_core::{GaussMixture as CoreMixture, UniformGauss as CoreUg};

use crate::convert::{
    Floats, Need, broadcast, check, check_scalar, core_err, floats, same_len, shaped, vector,
};
use crate::pickle;

/// Most components a mixture holds (the core's const-generic capacity).
pub(crate) const MAX_COMPONENTS: usize = 5;

type Mixture = CoreMixture<f64, MAX_COMPONENTS>;

/// Evaluates `f(x, s)` elementwise over two broadcast arguments, the first checked finite and the
/// second positive, with the GIL released.
fn elementwise2(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    x_name: &'static str,
    s: &Bound<'_, PyAny>,
    s_name: &'static str,
    f: impl Fn(f64, f64) -> f64 + Send + Sync,
) -> PyResult<Py<PyAny>> {
    let xs = floats(x, x_name)?;
    let ss = floats(s, s_name)?;
    check(&xs, Need::Finite)?;
    check(&ss, Need::Positive)?;
    let (xs, ss) = broadcast(xs, ss)?;
    let (a, b) = (xs.slice()?, ss.slice()?);
    let out: Vec<f64> = py.detach(|| a.iter().zip(b).map(|(&x, &s)| f(x, s)).collect());
    shaped(py, out, xs.shape(), xs.is_array || ss.is_array)
}

/// Evaluates `f(s)` elementwise over a positive argument, with the GIL released.
fn elementwise1(
    py: Python<'_>,
    s: &Bound<'_, PyAny>,
    s_name: &'static str,
    f: impl Fn(f64) -> f64 + Send + Sync,
) -> PyResult<Py<PyAny>> {
    let ss = floats(s, s_name)?;
    check(&ss, Need::Positive)?;
    let a = ss.slice()?;
    let out: Vec<f64> = py.detach(|| a.iter().map(|&s| f(s)).collect());
    shaped(py, out, ss.shape(), ss.is_array)
}

/// The uniform(+-half_width) + Gaussian(sigma) error law of a digital gyro or accelerometer:
/// `f(e; sigma) = [Phi((e + d)/sigma) - Phi((e - d)/sigma)] / (2 d)` with `d` the half-width
/// (half the output step).
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct UniformGauss {
    inner: CoreUg<f64>,
}

#[pymethods]
impl UniformGauss {
    #[new]
    fn new(half_width: f64) -> PyResult<Self> {
        let inner = CoreUg::new(half_width).map_err(|e| core_err(e, "half_width", &[]))?;
        Ok(Self { inner })
    }

    /// The half-width `d` (half the quantisation step).
    #[getter]
    fn half_width(&self) -> f64 {
        self.inner.half_width()
    }

    /// `ln f(e; sigma)`, elementwise over `e` and `sigma` broadcast together: a float for
    /// scalars, an ndarray of the broadcast shape otherwise.
    fn logpdf(
        &self,
        py: Python<'_>,
        e: &Bound<'_, PyAny>,
        sigma: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyAny>> {
        let ug = self.inner;
        elementwise2(py, e, "e", sigma, "sigma", move |e, s| ug.ln_pdf(e, s))
    }

    /// Fisher information per sample for the location, `J(d/sigma)/sigma^2`, elementwise over
    /// `sigma`.
    fn fisher_information(&self, py: Python<'_>, sigma: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let ug = self.inner;
        elementwise1(py, sigma, "sigma", move |s| ug.fisher_information(s))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let state = (slf.get().inner.half_width(),).into_pyobject(slf.py())?;
        pickle::reduce(slf.as_any(), state.into_any())
    }

    #[staticmethod]
    fn _from_state(state: (f64,)) -> PyResult<Self> {
        Self::new(state.0)
    }

    fn __repr__(&self) -> String {
        format!("UniformGauss(half_width={:?})", self.inner.half_width())
    }
}

/// A Gaussian mixture `g(x) = sum_j w_j N(x; mu_j, sigma_j^2)` of 1 to 5 components (the encoder's
/// error law); `f(e; scale) = g(e / scale) / scale`.
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct GaussMixture {
    pub(crate) inner: Mixture,
}

fn component_arrays<'py>(
    weights: &Bound<'py, PyAny>,
    means: &Bound<'py, PyAny>,
    sigmas: &Bound<'py, PyAny>,
) -> PyResult<(Floats<'py>, Floats<'py>, Floats<'py>)> {
    let w = vector(weights, "weights")?;
    let m = vector(means, "means")?;
    let s = vector(sigmas, "sigmas")?;
    same_len(&w, &m)?;
    same_len(&w, &s)?;
    if w.len() > MAX_COMPONENTS {
        return Err(PyValueError::new_err(format!(
            "weights has {} entries: a mixture holds at most {MAX_COMPONENTS} components",
            w.len()
        )));
    }
    check(&w, Need::Positive)?;
    check(&m, Need::Finite)?;
    check(&s, Need::Positive)?;
    // the core refuses a sigma whose reciprocal overflows (subnormal) without an index
    if let Some(i) = s.slice()?.iter().position(|&x| !x.recip().is_finite()) {
        return Err(PyValueError::new_err(format!(
            "sigmas[{i}] is too small (subnormal: 1 / sigma overflows), got {:e}",
            s.slice()?[i]
        )));
    }
    Ok((w, m, s))
}

fn run_em(
    py: Python<'_>,
    samples: &Bound<'_, PyAny>,
    max_components: i64,
    weights: Option<&Bound<'_, PyAny>>,
    components: Option<i64>,
    max_iter: i64,
    tol: f64,
) -> PyResult<EmFit<f64, MAX_COMPONENTS>> {
    let x = vector(samples, "samples")?;
    check(&x, Need::Finite)?;
    let c = weights.map(|w| vector(w, "weights")).transpose()?;
    if let Some(c) = &c {
        same_len(&x, c)?;
        check(c, Need::NonNegative)?;
    }
    let cap = MAX_COMPONENTS as i64;
    let (k, fixed) = match components {
        Some(k) if (1..=cap).contains(&k) => (k as usize, true),
        Some(k) => {
            return Err(PyValueError::new_err(format!(
                "components must be between 1 and {MAX_COMPONENTS}, got {k}"
            )));
        }
        None if (1..=cap).contains(&max_components) => (max_components as usize, false),
        None => {
            return Err(PyValueError::new_err(format!(
                "max_components must be between 1 and {MAX_COMPONENTS}, got {max_components}"
            )));
        }
    };
    if max_iter < 1 {
        return Err(PyValueError::new_err(format!("max_iter must be positive, got {max_iter}")));
    }
    let tol = check_scalar("tol", tol, Need::Positive)?;
    let opts = EmOptions { max_iter: max_iter as usize, tol };
    let xs = x.slice()?;
    let cs = c.as_ref().map(Floats::slice).transpose()?;
    let rename: &[(&str, &str)] =
        &[("components", if fixed { "components" } else { "max_components" })];
    py.detach(|| {
        if fixed {
            em::fit_mixture::<f64, MAX_COMPONENTS>(xs, cs, k, &opts)
        } else {
            em::fit_mixture_bic::<f64, MAX_COMPONENTS>(xs, cs, k, &opts)
        }
    })
    .map_err(|e| core_err(e, "samples", rename))
}

#[pymethods]
impl GaussMixture {
    #[new]
    fn new(
        weights: &Bound<'_, PyAny>,
        means: &Bound<'_, PyAny>,
        sigmas: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let (w, m, s) = component_arrays(weights, means, sigmas)?;
        let inner =
            Mixture::new(w.slice()?, m.slice()?, s.slice()?).map_err(|e| core_err(e, "", &[]))?;
        Ok(Self { inner })
    }

    /// A mixture fitted to `samples` by EM, with 1 to `max_components` components chosen by BIC
    /// (`weights`: optional non-negative frequency weights of the samples).
    #[staticmethod]
    #[pyo3(signature = (samples, max_components = 5, weights = None, *, max_iter = 500, tol = 1e-10))]
    fn fit(
        py: Python<'_>,
        samples: &Bound<'_, PyAny>,
        max_components: i64,
        weights: Option<&Bound<'_, PyAny>>,
        max_iter: i64,
        tol: f64,
    ) -> PyResult<Self> {
        let f = run_em(py, samples, max_components, weights, None, max_iter, tol)?;
        Ok(Self { inner: f.mixture })
    }

    /// The weights.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.weights().to_vec().into_pyarray(py)
    }

    /// The component means.
    #[getter]
    fn means<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.means().to_vec().into_pyarray(py)
    }

    /// The component standard deviations.
    #[getter]
    fn sigmas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.sigmas().to_vec().into_pyarray(py)
    }

    /// Number of components.
    #[getter]
    fn n_components(&self) -> usize {
        self.inner.len()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// The mixture's mean `sum w_j mu_j`.
    #[getter]
    fn mean(&self) -> f64 {
        self.inner.mean()
    }

    /// The mixture's variance.
    #[getter]
    fn variance(&self) -> f64 {
        self.inner.variance()
    }

    /// `ln f(e; scale) = ln g(e / scale) - ln scale`, elementwise over `e` and `scale`
    /// broadcast together.
    #[pyo3(signature = (e, scale = None), text_signature = "($self, e, scale=1.0)")]
    fn logpdf(
        &self,
        py: Python<'_>,
        e: &Bound<'_, PyAny>,
        scale: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        let m = self.inner;
        let one = pyo3::types::PyFloat::new(py, 1.0).into_any();
        let s = scale.unwrap_or(&one);
        elementwise2(py, e, "e", s, "scale", move |e, s| m.ln_pdf(e, s))
    }

    /// Fisher information per sample for the location of the scaled law,
    /// `I_g / scale^2`, elementwise over `scale`.
    #[pyo3(signature = (scale = None), text_signature = "($self, scale=1.0)")]
    fn fisher_information(
        &self,
        py: Python<'_>,
        scale: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<PyAny>> {
        let info = self.inner.location_information();
        match scale {
            Some(s) => elementwise1(py, s, "scale", move |s| info / (s * s)),
            None => Ok(pyo3::types::PyFloat::new(py, info).into_any().unbind()),
        }
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let state = mixture_state(slf.py(), &slf.get().inner).into_pyobject(slf.py())?;
        pickle::reduce(slf.as_any(), state.into_any())
    }

    #[staticmethod]
    #[allow(clippy::needless_pass_by_value)] // pyo3 hands the state over by value
    fn _from_state(state: MixtureState<'_>) -> PyResult<Self> {
        Ok(Self { inner: mixture_of(&state)? })
    }

    fn __repr__(&self) -> String {
        format!(
            "GaussMixture(weights={:?}, means={:?}, sigmas={:?})",
            self.inner.weights(),
            self.inner.means(),
            self.inner.sigmas()
        )
    }
}

/// A mixture's pickled state: its weights, means and standard deviations.
type MixtureState<'py> = (Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>);

type Array<'py> = Bound<'py, PyArray1<f64>>;

fn mixture_state<'py>(py: Python<'py>, m: &Mixture) -> (Array<'py>, Array<'py>, Array<'py>) {
    (
        m.weights().to_vec().into_pyarray(py),
        m.means().to_vec().into_pyarray(py),
        m.sigmas().to_vec().into_pyarray(py),
    )
}

/// The mixture of a state, exactly (its weights as they were, not renormalised once more).
fn mixture_of(state: &MixtureState<'_>) -> PyResult<Mixture> {
    let (w, m, s) = state;
    let (w, m, s) = (pickle::floats_of(w)?, pickle::floats_of(m)?, pickle::floats_of(s)?);
    Mixture::with_exact_weights(&w, &m, &s).map_err(|e| core_err(e, "", &[]))
}

/// A mixture fitted by EM, with its diagnostics.
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct MixtureFit {
    fit: EmFit<f64, MAX_COMPONENTS>,
}

#[pymethods]
impl MixtureFit {
    /// The fitted mixture.
    #[getter]
    fn mixture(&self) -> GaussMixture {
        GaussMixture { inner: self.fit.mixture }
    }

    /// Its log-likelihood `sum c_i ln g(x_i)`.
    #[getter]
    fn loglike(&self) -> f64 {
        self.fit.loglike
    }

    /// `-2 ln L + (3k - 1) ln n`.
    #[getter]
    fn bic(&self) -> f64 {
        self.fit.bic
    }

    /// EM iterations of the start that was kept.
    #[getter]
    fn iterations(&self) -> usize {
        self.fit.iterations
    }

    /// Whether that start met the tolerance before the iteration limit.
    #[getter]
    fn converged(&self) -> bool {
        self.fit.converged
    }

    /// Number of components.
    #[getter]
    fn n_components(&self) -> usize {
        self.fit.mixture.len()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let f = &slf.get().fit;
        let state = (mixture_state(py, &f.mixture), f.loglike, f.bic, f.iterations, f.converged);
        pickle::reduce(slf.as_any(), state.into_pyobject(py)?.into_any())
    }

    #[staticmethod]
    fn _from_state(state: (MixtureState<'_>, f64, f64, usize, bool)) -> PyResult<Self> {
        let (m, loglike, bic, iterations, converged) = state;
        let fit = EmFit { mixture: mixture_of(&m)?, loglike, bic, iterations, converged };
        Ok(Self { fit })
    }

    fn __repr__(&self) -> String {
        format!(
            "MixtureFit(n_components={}, loglike={:?}, bic={:?}, iterations={}, converged={})",
            self.fit.mixture.len(),
            self.fit.loglike,
            self.fit.bic,
            self.fit.iterations,
            if self.fit.converged { "True" } else { "False" }
        )
    }
}

/// Fits a Gaussian mixture to `samples` by EM: `components` of them if given, else 1 to
/// `max_components` chosen by BIC.
#[pyfunction]
#[pyo3(signature = (samples, max_components = 5, weights = None, *, components = None, max_iter = 500, tol = 1e-10))]
pub(crate) fn fit_mixture(
    py: Python<'_>,
    samples: &Bound<'_, PyAny>,
    max_components: i64,
    weights: Option<&Bound<'_, PyAny>>,
    components: Option<i64>,
    max_iter: i64,
    tol: f64,
) -> PyResult<MixtureFit> {
    let fit = run_em(py, samples, max_components, weights, components, max_iter, tol)?;
    Ok(MixtureFit { fit })
}
