//! Pickling (and `copy.deepcopy`) of the result and model classes.
//!
//! Every class reduces to `(type(obj)._from_state, (state,))`: `__reduce__` gives its state as
//! a tuple of plain Python values (floats, ints, bools, strings, tuples, lists, dicts) and
//! numpy arrays, and the static method `_from_state` builds the object back from it, every
//! field exactly (floats bit for bit, NaN included). The classes are `frozen`, so
//! `__setstate__` (which mutates) is not an option, and most have no public constructor that
//! takes all their fields: `_from_state` is that constructor, private to pickling.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Mutex;

use numpy::{IntoPyArray, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use ratefuse_core::estimate::{Estimate, Flags, VarianceSource};
use ratefuse_core::solver::{Report, Termination};

use crate::estimate::source_name;

/// `(type(obj)._from_state, (state,))`, what `__reduce__` returns.
pub(crate) fn reduce<'py>(
    obj: &Bound<'py, PyAny>,
    state: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyTuple>> {
    let py = obj.py();
    let f = obj.get_type().getattr(intern!(py, "_from_state"))?;
    PyTuple::new(py, [f, PyTuple::new(py, [state])?.into_any()])
}

/// The error for a state that `__reduce__` did not make.
pub(crate) fn bad_state(class: &str) -> PyErr {
    PyTypeError::new_err(format!("not a pickled {class} state"))
}

/// A float64 array of a state, as a vector.
pub(crate) fn floats_of(ob: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let a: PyReadonlyArray1<'_, f64> = ob.extract()?;
    Ok(a.as_slice().map_or_else(|_| a.as_array().to_vec(), <[f64]>::to_vec))
}

/// An int64 array of a state, as a vector.
pub(crate) fn ints_of(ob: &Bound<'_, PyAny>) -> PyResult<Vec<i64>> {
    let a: PyReadonlyArray1<'_, i64> = ob.extract()?;
    Ok(a.as_slice().map_or_else(|_| a.as_array().to_vec(), <[i64]>::to_vec))
}

/// A bool array of a state, as a vector.
pub(crate) fn bools_of(ob: &Bound<'_, PyAny>) -> PyResult<Vec<bool>> {
    let a: PyReadonlyArray1<'_, bool> = ob.extract()?;
    if a.len() == 0 {
        return Ok(Vec::new());
    }
    Ok(a.as_array().to_vec())
}

/// The variance source of its Python name.
pub(crate) fn source_of(name: &str) -> PyResult<VarianceSource> {
    match name {
        "observed" => Ok(VarianceSource::Observed),
        "expected" => Ok(VarianceSource::Expected),
        "closed_form" => Ok(VarianceSource::ClosedForm),
        other => Err(PyValueError::new_err(format!("unknown variance source {other:?}"))),
    }
}

/// The static name of a variance source given by name (what `BatchEstimate` holds).
pub(crate) fn source_static(name: &str) -> PyResult<&'static str> {
    source_of(name).map(source_name)
}

/// The flags as a tuple of bools.
pub(crate) type FlagsState = (bool, bool, bool, bool, bool, bool);

pub(crate) fn flags_state(f: Flags) -> FlagsState {
    (
        f.scale_collapsed,
        f.not_identifiable,
        f.scale_fixed,
        f.uninformative,
        f.warm_start,
        f.not_steady,
    )
}

pub(crate) fn flags_of(s: FlagsState) -> Flags {
    Flags {
        scale_collapsed: s.0,
        not_identifiable: s.1,
        scale_fixed: s.2,
        uninformative: s.3,
        warm_start: s.4,
        not_steady: s.5,
    }
}

fn termination_name(t: Termination) -> &'static str {
    match t {
        Termination::Converged => "converged",
        Termination::MaxIterations => "max_iterations",
        Termination::LineSearchFailed => "line_search_failed",
        Termination::NonFinite => "non_finite",
        Termination::NotRun => "not_run",
        // the enum is non-exhaustive; every variant of this core version is named above
        _ => "unknown",
    }
}

fn termination_of(name: &str) -> PyResult<Termination> {
    Ok(match name {
        "converged" => Termination::Converged,
        "max_iterations" => Termination::MaxIterations,
        "line_search_failed" => Termination::LineSearchFailed,
        "non_finite" => Termination::NonFinite,
        "not_run" => Termination::NotRun,
        other => return Err(PyValueError::new_err(format!("unknown termination {other:?}"))),
    })
}

type ReportState = (String, usize, usize, f64, f64, f64);

/// A core estimate as a tuple: value, variance, variance source, noise scale, log-likelihood,
/// samples, the solver's report, the flags.
pub(crate) type EstimateState = (f64, f64, String, f64, f64, usize, ReportState, FlagsState);

pub(crate) fn estimate_state(e: &Estimate<f64>) -> EstimateState {
    let r = &e.report;
    (
        e.value,
        e.variance,
        source_name(e.variance_source).to_owned(),
        e.noise_scale,
        e.log_likelihood,
        e.samples,
        (
            termination_name(r.termination).to_owned(),
            r.iterations,
            r.evaluations,
            r.value,
            r.gradient_norm,
            r.decrement,
        ),
        flags_state(e.flags),
    )
}

pub(crate) fn estimate_of(s: EstimateState) -> PyResult<Estimate<f64>> {
    let (value, variance, source, noise_scale, log_likelihood, samples, r, flags) = s;
    Ok(Estimate {
        value,
        variance,
        variance_source: source_of(&source)?,
        noise_scale,
        log_likelihood,
        samples,
        report: Report {
            termination: termination_of(&r.0)?,
            iterations: r.1,
            evaluations: r.2,
            value: r.3,
            gradient_norm: r.4,
            decrement: r.5,
        },
        flags: flags_of(flags),
    })
}

/// `name` as a `&'static str`: the simulator's tables hold their names (scenarios, sensors,
/// estimators, methods) as static strings, so an unpickled table's names are interned, each
/// distinct one leaked once.
pub(crate) fn intern_name(name: &str) -> &'static str {
    static NAMES: Mutex<BTreeSet<&'static str>> = Mutex::new(BTreeSet::new());
    // a poisoned lock only means another thread panicked while holding it: the set is whole
    let mut names = NAMES.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some(&n) = names.get(name) {
        return n;
    }
    let n: &'static str = Box::leak(name.to_owned().into_boxed_str());
    names.insert(n);
    n
}

/// A recording's state: profile, counts per revolution, radius, metadata, and each sensor's
/// times and values (encoder, gyro, centripetal, tangential).
pub(crate) fn recording_state<'py>(
    py: Python<'py>,
    r: &ratefuse_sim::Recording,
) -> PyResult<Bound<'py, PyAny>> {
    let t = |v: &[f64]| v.to_vec().into_pyarray(py);
    let state = (
        r.profile.clone(),
        r.counts_per_revolution,
        r.radius,
        r.metadata.clone(),
        (t(r.encoder.times()), r.encoder.values().to_vec().into_pyarray(py)),
        (t(r.gyro.times()), t(r.gyro.values())),
        (t(r.centripetal.times()), t(r.centripetal.values())),
        (t(r.tangential.times()), t(r.tangential.values())),
    );
    Ok(state.into_pyobject(py)?.into_any())
}

type Stream<'py> = (Bound<'py, PyAny>, Bound<'py, PyAny>);

pub(crate) fn recording_of(state: &Bound<'_, PyAny>) -> PyResult<ratefuse_sim::Recording> {
    use ratefuse_sim::Samples;
    #[allow(clippy::type_complexity)]
    let (profile, cpr, radius, metadata, enc, gyro, cen, tan): (
        String,
        u64,
        f64,
        BTreeMap<String, String>,
        Stream<'_>,
        Stream<'_>,
        Stream<'_>,
        Stream<'_>,
    ) = state.extract()?;
    let bad = || bad_state("Recording");
    let floats = |s: &Stream<'_>| -> PyResult<Samples<f64>> {
        Samples::from_parts(floats_of(&s.0)?, floats_of(&s.1)?).ok_or_else(bad)
    };
    let mut r = ratefuse_sim::Recording::new(profile, cpr, radius);
    r.metadata = metadata;
    r.encoder = Samples::from_parts(floats_of(&enc.0)?, ints_of(&enc.1)?).ok_or_else(bad)?;
    r.gyro = floats(&gyro)?;
    r.centripetal = floats(&cen)?;
    r.tangential = floats(&tan)?;
    Ok(r)
}
