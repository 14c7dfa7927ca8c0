//! Conversions between Python objects and the core's slices, and the mapping of the core's
//! errors to Python exceptions.
//!
//! Inputs are taken as numpy arrays of real numbers: Python floats and ints, sequences of them,
//! and arrays of integer or floating dtype are converted to contiguous `float64`; strings,
//! bytes, booleans, complex numbers, objects and ragged sequences are a `TypeError` that names
//! the argument. Values outside a function's domain (NaN, inf, empty, mismatched lengths,
//! non-positive scales) are a `ValueError` that names the argument, and, for arrays, the index.

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{
    IntoPyArray, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyBool, PyBytes, PyFloat, PyString};
use pyo3::{PyErr, intern};
use ratefuse_core::Error;

/// A `float64` array converted from a Python argument, contiguous, with the argument's name.
pub(crate) struct Floats<'py> {
    arr: PyReadonlyArrayDyn<'py, f64>,
    /// Whether the caller passed an ndarray (a 0-d result is then returned as an array too).
    pub(crate) is_array: bool,
    name: &'static str,
}

impl<'py> Floats<'py> {
    /// The values in C order.
    pub(crate) fn slice(&self) -> PyResult<&[f64]> {
        self.arr.as_slice().map_err(|e| PyValueError::new_err(format!("{}: {e}", self.name)))
    }

    /// The shape.
    pub(crate) fn shape(&self) -> &[usize] {
        self.arr.shape()
    }

    /// Number of elements.
    pub(crate) fn len(&self) -> usize {
        self.arr.len()
    }

    /// The argument's name.
    pub(crate) fn name(&self) -> &'static str {
        self.name
    }

    /// The array itself.
    pub(crate) fn array(&self) -> &Bound<'py, PyArrayDyn<f64>> {
        &self.arr
    }
}

/// `numpy.asarray(ob)` for anything that is not already an array; strings and bytes are refused
/// before numpy turns them into a string array, booleans because they are not measurements.
fn as_untyped<'py>(ob: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyUntypedArray>> {
    let py = ob.py();
    if ob.is_instance_of::<PyString>() || ob.is_instance_of::<PyBytes>() {
        return Err(PyTypeError::new_err(format!(
            "{name} must be a real number or an array of real numbers, not {}",
            type_name(ob)
        )));
    }
    if let Ok(a) = ob.cast::<PyUntypedArray>() {
        return Ok(a.clone());
    }
    let np = py.import(intern!(py, "numpy"))?;
    let a = np.call_method1(intern!(py, "asarray"), (ob,)).map_err(|e| {
        PyTypeError::new_err(format!(
            "{name} cannot be converted to an array of real numbers ({})",
            e.value(py)
        ))
    })?;
    a.cast_into::<PyUntypedArray>().map_err(|_| {
        PyTypeError::new_err(format!("{name} cannot be converted to an array of real numbers"))
    })
}

fn type_name(ob: &Bound<'_, PyAny>) -> String {
    ob.get_type().name().map_or_else(|_| "object".to_owned(), |n| n.to_string())
}

/// Converts an argument to a contiguous `float64` array of any shape.
///
/// # Errors
/// `TypeError` unless the argument is a real number, a (nested) sequence of them, or an array
/// of integer or floating dtype.
pub(crate) fn floats<'py>(ob: &Bound<'py, PyAny>, name: &'static str) -> PyResult<Floats<'py>> {
    let py = ob.py();
    if ob.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(format!("{name} must be a real number, not bool")));
    }
    let is_array = ob.cast::<PyUntypedArray>().is_ok();
    let a = as_untyped(ob, name)?;
    let dtype = a.dtype();
    if !matches!(dtype.kind(), b'i' | b'u' | b'f') {
        return Err(PyTypeError::new_err(format!(
            "{name} must hold real numbers, got an array of dtype {}",
            dtype.str().map_or_else(|_| "?".to_owned(), |s| s.to_string())
        )));
    }
    let np = py.import(intern!(py, "numpy"))?;
    // not `ascontiguousarray`, which turns a 0-d array into a 1-d one
    let kw =
        [(intern!(py, "dtype"), intern!(py, "float64")), (intern!(py, "order"), intern!(py, "C"))]
            .into_py_dict(py)?;
    let c = np.call_method(intern!(py, "asarray"), (a,), Some(&kw))?;
    let c = c.cast_into::<PyArrayDyn<f64>>().map_err(|_| {
        PyTypeError::new_err(format!("{name} cannot be converted to a float64 array"))
    })?;
    Ok(Floats { arr: c.readonly(), is_array, name })
}

/// Converts an argument to a 1-D `float64` array, refusing empty ones.
///
/// # Errors
/// As [`floats`]; `ValueError` for a shape that is not 1-D or for no elements.
pub(crate) fn vector<'py>(ob: &Bound<'py, PyAny>, name: &'static str) -> PyResult<Floats<'py>> {
    let f = floats(ob, name)?;
    if f.shape().len() != 1 {
        return Err(PyValueError::new_err(format!(
            "{name} must be 1-D, got an array of shape {}",
            shape_str(f.shape())
        )));
    }
    if f.len() == 0 {
        return Err(PyValueError::new_err(format!("{name} must not be empty")));
    }
    Ok(f)
}

/// `ValueError` for the first value of the integer array `a` (of `shape`) beyond `i64::MAX`:
/// only an unsigned dtype of 8 bytes has one (uint64, which numpy also picks for Python ints
/// from 2**63 to 2**64 - 1), and converting it to int64 would wrap it silently (2**64 - 1 is
/// read as -1).
pub(crate) fn check_fits_i64(a: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<()> {
    let py = a.py();
    let dtype = a.getattr(intern!(py, "dtype"))?;
    let kind: String = dtype.getattr(intern!(py, "kind"))?.extract()?;
    let size: usize = dtype.getattr(intern!(py, "itemsize"))?.extract()?;
    if kind != "u" || size < 8 {
        return Ok(());
    }
    let flat = a.call_method0(intern!(py, "ravel"))?;
    let values: Vec<u64> = flat.call_method0(intern!(py, "tolist"))?.extract()?;
    match values.iter().position(|&v| i64::try_from(v).is_err()) {
        None => Ok(()),
        Some(i) => Err(PyValueError::new_err(format!(
            "{} must fit in int64 (at most 2**63 - 1), got {}",
            at(name, shape, i),
            values[i]
        ))),
    }
}

/// Converts an argument to an array of integers (any integer dtype; floats are refused;
/// values beyond int64 are a `ValueError` naming the index).
pub(crate) fn integers(ob: &Bound<'_, PyAny>, name: &'static str) -> PyResult<(Vec<i64>, bool)> {
    if ob.is_instance_of::<PyBool>() || ob.is_instance_of::<PyFloat>() {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an integer or an array of integers, not {}",
            type_name(ob)
        )));
    }
    let is_array = ob.cast::<PyUntypedArray>().is_ok();
    let a = as_untyped(ob, name)?;
    let dtype = a.dtype();
    if !matches!(dtype.kind(), b'i' | b'u') {
        return Err(PyTypeError::new_err(format!(
            "{name} must hold integers, got an array of dtype {}",
            dtype.str().map_or_else(|_| "?".to_owned(), |s| s.to_string())
        )));
    }
    if a.ndim() > 1 {
        return Err(PyValueError::new_err(format!(
            "{name} must be an integer or a 1-D array of integers, got shape {}",
            shape_str(a.shape())
        )));
    }
    check_fits_i64(a.as_any(), name, a.shape())?;
    let v: Vec<i64> = a
        .call_method1(intern!(ob.py(), "astype"), (intern!(ob.py(), "int64"),))?
        .call_method0(intern!(ob.py(), "ravel"))?
        .call_method0(intern!(ob.py(), "tolist"))?
        .extract()?;
    Ok((v, is_array || a.ndim() == 1))
}

/// Converts an argument to a boolean mask: an array of bool or integer dtype (non-zero is true).
pub(crate) fn mask(ob: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Vec<bool>> {
    let a = as_untyped(ob, name)?;
    let dtype = a.dtype();
    if !matches!(dtype.kind(), b'b' | b'i' | b'u') {
        return Err(PyTypeError::new_err(format!(
            "{name} must hold booleans, got an array of dtype {}",
            dtype.str().map_or_else(|_| "?".to_owned(), |s| s.to_string())
        )));
    }
    if a.ndim() != 1 {
        return Err(PyValueError::new_err(format!(
            "{name} must be 1-D, got shape {}",
            shape_str(a.shape())
        )));
    }
    a.call_method1(intern!(ob.py(), "astype"), (intern!(ob.py(), "bool"),))?
        .call_method0(intern!(ob.py(), "tolist"))?
        .extract()
}

/// Broadcasts two converted arrays against each other (numpy's rules).
///
/// # Errors
/// `ValueError` naming both arguments when their shapes do not broadcast.
pub(crate) fn broadcast<'py>(
    a: Floats<'py>,
    b: Floats<'py>,
) -> PyResult<(Floats<'py>, Floats<'py>)> {
    if a.shape() == b.shape() {
        return Ok((a, b));
    }
    let py = a.array().py();
    let np = py.import(intern!(py, "numpy"))?;
    let pair =
        np.call_method1(intern!(py, "broadcast_arrays"), (a.array(), b.array())).map_err(|_| {
            PyValueError::new_err(format!(
                "{} (shape {}) and {} (shape {}) cannot be broadcast together",
                a.name,
                shape_str(a.shape()),
                b.name,
                shape_str(b.shape())
            ))
        })?;
    let ba = floats(&pair.get_item(0)?, a.name)?;
    let bb = floats(&pair.get_item(1)?, b.name)?;
    let (ia, ib) = (a.is_array, b.is_array);
    Ok((Floats { is_array: ia, ..ba }, Floats { is_array: ib, ..bb }))
}

/// `(2, 3)` for a shape.
pub(crate) fn shape_str(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        s => format!("({})", s.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ")),
    }
}

/// `name[i, j]` for the flat index `flat` of an array of `shape` (just `name` for a scalar).
pub(crate) fn at(name: &str, shape: &[usize], flat: usize) -> String {
    if shape.is_empty() {
        return name.to_owned();
    }
    let mut idx = vec![0; shape.len()];
    let mut rest = flat;
    for (slot, &n) in idx.iter_mut().zip(shape).rev() {
        let n = n.max(1);
        *slot = rest % n;
        rest /= n;
    }
    format!("{name}[{}]", idx.iter().map(ToString::to_string).collect::<Vec<_>>().join(", "))
}

/// What is wrong with one value, for [`check`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Need {
    /// Finite.
    Finite,
    /// Finite and positive.
    Positive,
    /// Finite and not negative.
    NonNegative,
}

/// The first index whose value fails `need`.
pub(crate) fn first_bad(x: &[f64], need: Need) -> Option<usize> {
    x.iter().position(|&v| match need {
        Need::Finite => !v.is_finite(),
        Need::Positive => !(v.is_finite() && v > 0.0),
        Need::NonNegative => !(v.is_finite() && v >= 0.0),
    })
}

/// The `ValueError` for the value at `flat` of `name` failing `need`.
pub(crate) fn bad_value(name: &str, shape: &[usize], flat: usize, value: f64, need: Need) -> PyErr {
    let what = match need {
        Need::Positive if value.is_finite() => "must be positive",
        Need::NonNegative if value.is_finite() => "must not be negative",
        Need::Finite | Need::Positive | Need::NonNegative => "must be finite",
    };
    PyValueError::new_err(format!("{} {what}, got {value}", at(name, shape, flat)))
}

/// Checks every value of a converted array.
///
/// # Errors
/// `ValueError` naming the argument and the index of the first failing value.
pub(crate) fn check(f: &Floats<'_>, need: Need) -> PyResult<()> {
    let x = f.slice()?;
    match first_bad(x, need) {
        None => Ok(()),
        Some(i) => Err(bad_value(f.name, f.shape(), i, x[i], need)),
    }
}

/// Checks a scalar argument.
///
/// # Errors
/// `ValueError` naming the argument.
pub(crate) fn check_scalar(name: &str, x: f64, need: Need) -> PyResult<f64> {
    match first_bad(&[x], need) {
        None => Ok(x),
        Some(_) => Err(bad_value(name, &[], 0, x, need)),
    }
}

/// `ValueError` unless two lengths agree.
pub(crate) fn same_len(a: &Floats<'_>, b: &Floats<'_>) -> PyResult<()> {
    if a.len() == b.len() {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "{} has {} entries but {} has {}: the lengths must match",
            b.name,
            b.len(),
            a.name,
            a.len()
        )))
    }
}

/// A float for a scalar result of scalar inputs, else an ndarray of `shape`.
pub(crate) fn shaped(
    py: Python<'_>,
    values: Vec<f64>,
    shape: &[usize],
    as_array: bool,
) -> PyResult<Py<PyAny>> {
    if shape.is_empty() && !as_array {
        let v = values.first().copied().unwrap_or(f64::NAN);
        return Ok(PyFloat::new(py, v).into_any().unbind());
    }
    let a = ArrayD::from_shape_vec(IxDyn(shape), values)
        .map_err(|e| PyValueError::new_err(format!("internal shape error: {e}")))?;
    Ok(a.into_pyarray(py).into_any().unbind())
}

/// The core's error as a `ValueError`. `data` names the sample argument that index- and
/// length-related errors refer to; `rename` maps the core's parameter names to the Python ones
/// where they differ.
pub(crate) fn core_err(e: Error, data: &str, rename: &[(&str, &str)]) -> PyErr {
    PyValueError::new_err(core_msg(e, data, rename))
}

/// The message of [`core_err`].
pub(crate) fn core_msg(e: Error, data: &str, rename: &[(&str, &str)]) -> String {
    match e {
        Error::InvalidParameter { name, reason } => {
            let name = rename.iter().find(|(c, _)| *c == name).map_or(name, |(_, p)| *p);
            format!("{name} {reason}")
        }
        Error::NonFiniteSample { index } => format!("{data}[{index}] is NaN or infinite"),
        Error::NonIncreasingTime { index } => {
            format!("{data}[{index}] is not after the previous timestamp")
        }
        other if data.is_empty() => other.to_string(),
        other => format!("{data}: {other}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_names() {
        assert_eq!(at("e", &[], 0), "e");
        assert_eq!(at("e", &[5], 3), "e[3]");
        assert_eq!(at("e", &[2, 3], 4), "e[1, 1]");
        assert_eq!(shape_str(&[4]), "(4,)");
        assert_eq!(shape_str(&[2, 3]), "(2, 3)");
        assert_eq!(shape_str(&[]), "()");
    }

    #[test]
    fn first_bad_values() {
        assert_eq!(first_bad(&[1.0, f64::NAN], Need::Finite), Some(1));
        assert_eq!(first_bad(&[1.0, 0.0], Need::Positive), Some(1));
        assert_eq!(first_bad(&[0.0, f64::INFINITY], Need::NonNegative), Some(1));
        assert_eq!(first_bad(&[0.0, 2.0], Need::NonNegative), None);
    }
}
