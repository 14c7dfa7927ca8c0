//! The stand simulator: recordings (`Recording`, its CSV format), `simulate`, and the argument
//! conversions the simulator, calibration and experiment bindings share (stand profiles, motions
//! given as dicts, seeds, and the mapping of the simulator's located errors to exceptions).
//!
//! Units are the simulator's, SI: rad, rad/s, m, m/s^2, s; encoder values are integer counts.

// pyo3 hands path arguments over as owned `PathBuf`s
#![allow(clippy::needless_pass_by_value)]

use std::io;
use std::path::{Path, PathBuf};

use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{
    PyFileNotFoundError, PyIsADirectoryError, PyOSError, PyPermissionError, PyTypeError,
    PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyFloat, PyInt, PyList, PyMapping, PyString, PyTuple};
use ratefuse_sim::config::{ConfigError, ConfigErrorKind};
use ratefuse_sim::recording::RecordingError;
use ratefuse_sim::{Motion, Recording as SimRecording, Samples, Scenario, StandProfile};
use serde_json::{Map, Number, Value};

use crate::convert::{Floats, Need, check, check_scalar, floats, integers, shape_str};

/// Most samples (all sensors together) one `simulate` call makes: 10^8, 1.6 GB of times and
/// values. Beyond it the call is refused instead of exhausting memory.
pub(crate) const MAX_SAMPLES: f64 = 1e8;

/// An `OSError` of the subclass Python uses for `kind` (`FileNotFoundError`, ...).
pub(crate) fn os_error(kind: io::ErrorKind, message: String) -> PyErr {
    match kind {
        io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
        io::ErrorKind::IsADirectory => PyIsADirectoryError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

/// The I/O error behind an error, if there is one.
fn io_kind(e: &(dyn std::error::Error + 'static)) -> Option<io::ErrorKind> {
    e.source().and_then(|s| s.downcast_ref::<io::Error>()).map(io::Error::kind)
}

/// A recording that could not be read or written: an `OSError` for I/O, else a `ValueError`;
/// the message names the file, the line and the field.
pub(crate) fn recording_err(e: &RecordingError) -> PyErr {
    match io_kind(e) {
        Some(kind) => os_error(kind, e.to_string()),
        None => PyValueError::new_err(e.to_string()),
    }
}

/// A TOML file (stand profile, motion, calibration) that could not be loaded: an `OSError`
/// when it could not be read, else a `ValueError` naming the file, the line and the field.
pub(crate) fn config_err(e: &ConfigError) -> PyErr {
    match (e.kind, io_kind(e)) {
        (ConfigErrorKind::Io, Some(kind)) => os_error(kind, e.to_string()),
        (ConfigErrorKind::Io, None) => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// The stand profile at `path`, or the built-in default (`stands/default.toml`).
pub(crate) fn load_stand(path: Option<&Path>) -> PyResult<StandProfile> {
    match path {
        None => Ok(StandProfile::default()),
        Some(p) => StandProfile::load(p).map_err(|e| config_err(&e)),
    }
}

/// A scenario by name.
pub(crate) fn scenario_arg(name: &str) -> PyResult<Scenario> {
    name.parse().map_err(|e: String| PyValueError::new_err(format!("scenario: {e}")))
}

pub(crate) fn type_name(ob: &Bound<'_, PyAny>) -> String {
    ob.get_type().name().map_or_else(|_| "object".to_owned(), |n| n.to_string())
}

/// A non-negative integer argument (a seed, a count): `TypeError` for what is not an integer,
/// `ValueError` for a negative one or one beyond 2**64 - 1.
pub(crate) fn non_negative_int(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<u64> {
    if ob.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(format!("{name} must be an integer, not bool")));
    }
    if let Ok(v) = ob.extract::<u64>() {
        return Ok(v);
    }
    match ob.extract::<i64>() {
        Ok(v) => Err(PyValueError::new_err(format!("{name} must not be negative, got {v}"))),
        Err(_) if ob.is_instance_of::<PyInt>() || ob.hasattr("__index__").unwrap_or(false) => {
            Err(PyValueError::new_err(format!("{name} must be an integer in [0, 2**64), got {ob}")))
        }
        Err(_) => {
            Err(PyTypeError::new_err(format!("{name} must be an integer, not {}", type_name(ob))))
        }
    }
}

/// A Python value as JSON for serde (mappings with string keys, lists, tuples, strings, finite
/// numbers, booleans, None); `at` is its path in errors, e.g. `motion["segments"][0]`.
pub(crate) fn to_json(ob: &Bound<'_, PyAny>, at: &str) -> PyResult<Value> {
    if ob.is_none() {
        return Ok(Value::Null);
    }
    if ob.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(ob.extract()?));
    }
    if let Ok(s) = ob.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_owned()));
    }
    if let Ok(d) = ob.cast::<PyMapping>() {
        let mut map = Map::new();
        for item in d.items()?.iter() {
            let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
            let key = k.cast::<PyString>().map_err(|_| {
                PyTypeError::new_err(format!(
                    "{at} has a key {} of type {}: keys must be strings",
                    k.repr().map_or_else(|_| "?".to_owned(), |r| r.to_string()),
                    type_name(&k)
                ))
            })?;
            let key = key.to_str()?.to_owned();
            let value = to_json(&v, &format!("{at}[{key:?}]"))?;
            map.insert(key, value);
        }
        return Ok(Value::Object(map));
    }
    if ob.is_instance_of::<PyList>() || ob.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for (i, v) in ob.try_iter()?.enumerate() {
            items.push(to_json(&v?, &format!("{at}[{i}]"))?);
        }
        return Ok(Value::Array(items));
    }
    if !ob.is_instance_of::<PyFloat>() {
        if let Ok(i) = ob.extract::<i64>() {
            return Ok(Value::Number(i.into()));
        }
        if let Ok(u) = ob.extract::<u64>() {
            return Ok(Value::Number(u.into()));
        }
    }
    if ob.is_instance_of::<PyBytes>() {
        return Err(PyTypeError::new_err(format!("{at} must not be bytes")));
    }
    if let Ok(x) = ob.extract::<f64>() {
        return Number::from_f64(x).map(Value::Number).ok_or_else(|| {
            PyValueError::new_err(format!("{at} must be finite, got {}", PyFloat::new(ob.py(), x)))
        });
    }
    Err(PyTypeError::new_err(format!(
        "{at} must be a dict, list, str, number or bool, not {}",
        type_name(ob)
    )))
}

/// A motion from a dict (any mapping) in the serde form of `ratefuse_sim::Motion` (`{"kind":
/// "constant", "rate": 0.1, "duration": 1.0}`) or from a TOML file at a path, validated.
pub(crate) fn motion_arg(ob: &Bound<'_, PyAny>) -> PyResult<Motion> {
    if ob.cast::<PyMapping>().is_ok() {
        let value = to_json(ob, "motion")?;
        let motion: Motion = serde_json::from_value(value)
            .map_err(|e| PyValueError::new_err(format!("motion: {e}")))?;
        motion.validate().map_err(|e| PyValueError::new_err(e.to_string()))?;
        return Ok(motion);
    }
    let path: PathBuf = ob.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "motion must be a dict (e.g. {{'kind': 'constant', 'rate': 0.1, 'duration': 1.0}}) \
             or the path of a motion TOML file, not {}",
            type_name(ob)
        ))
    })?;
    let name = path.display().to_string();
    let text =
        std::fs::read_to_string(&path).map_err(|e| os_error(e.kind(), format!("{name}: {e}")))?;
    Motion::from_toml_str(&text, &name).map_err(|e| config_err(&e))
}

/// Per-sensor sample streams of the stand with their metadata: what `simulate` makes and
/// `read_recording` reads (the CSV format of crates/sim/RECORDING.md).
///
/// Units: times in s; encoder values in integer counts (angle = count * 2 pi /
/// counts_per_revolution plus an unknown offset); the gyro in rad/s; the accelerometers in
/// m/s^2 (centripetal: towards the axis, omega^2 R; tangential: along the motion, R domega/dt).
///
/// The constructor takes a real stand's log as arrays: every sensor is optional (a stand
/// without accelerometers), times must be finite and non-decreasing per sensor.
#[pyclass(frozen, eq, module = "ratefuse._native")]
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Recording {
    pub(crate) inner: SimRecording,
}

/// One sensor's stream from two optional arrays.
fn float_stream(
    times: Option<&Bound<'_, PyAny>>,
    values: Option<&Bound<'_, PyAny>>,
    t_name: &'static str,
    v_name: &'static str,
) -> PyResult<Samples<f64>> {
    let (t, v) = match (times, values) {
        (None, None) => return Ok(Samples::new()),
        (Some(t), Some(v)) => (stream_times(t, t_name)?, floats(v, v_name)?),
        (Some(_), None) => {
            return Err(PyValueError::new_err(format!("{t_name} is given without {v_name}")));
        }
        (None, Some(_)) => {
            return Err(PyValueError::new_err(format!("{v_name} is given without {t_name}")));
        }
    };
    one_d(&v)?;
    check(&v, Need::Finite)?;
    if t.len() != v.len() {
        return Err(PyValueError::new_err(format!(
            "{v_name} has {} entries but {t_name} has {}: the lengths must match",
            v.len(),
            t.len()
        )));
    }
    Samples::from_parts(t, v.slice()?.to_vec())
        .ok_or_else(|| PyValueError::new_err(format!("{t_name} and {v_name} differ in length")))
}

fn one_d(f: &Floats<'_>) -> PyResult<()> {
    if f.shape().len() == 1 {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "{} must be 1-D, got shape {}",
            f.name(),
            shape_str(f.shape())
        )))
    }
}

/// Finite, non-decreasing timestamps.
fn stream_times(ob: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Vec<f64>> {
    let t = floats(ob, name)?;
    one_d(&t)?;
    check(&t, Need::Finite)?;
    let v = t.slice()?;
    if let Some(i) = v.windows(2).position(|w| w[1] < w[0]) {
        return Err(PyValueError::new_err(format!(
            "{name}[{}] = {} is before {name}[{i}] = {}: times must not decrease",
            i + 1,
            v[i + 1],
            v[i]
        )));
    }
    Ok(v.to_vec())
}

#[pymethods]
impl Recording {
    #[new]
    #[pyo3(signature = (
        counts_per_revolution,
        radius,
        *,
        encoder_times = None,
        encoder_counts = None,
        gyro_times = None,
        gyro = None,
        centripetal_times = None,
        centripetal = None,
        tangential_times = None,
        tangential = None,
        profile = "",
        metadata = None,
    ))]
    fn new(
        counts_per_revolution: &Bound<'_, PyAny>,
        radius: f64,
        encoder_times: Option<&Bound<'_, PyAny>>,
        encoder_counts: Option<&Bound<'_, PyAny>>,
        gyro_times: Option<&Bound<'_, PyAny>>,
        gyro: Option<&Bound<'_, PyAny>>,
        centripetal_times: Option<&Bound<'_, PyAny>>,
        centripetal: Option<&Bound<'_, PyAny>>,
        tangential_times: Option<&Bound<'_, PyAny>>,
        tangential: Option<&Bound<'_, PyAny>>,
        profile: &str,
        metadata: Option<std::collections::BTreeMap<String, String>>,
    ) -> PyResult<Self> {
        let cpr = non_negative_int(counts_per_revolution, "counts_per_revolution")?;
        if cpr == 0 {
            return Err(PyValueError::new_err("counts_per_revolution must be positive, got 0"));
        }
        check_scalar("radius", radius, Need::Positive)?;
        let mut rec = SimRecording::new(profile.to_owned(), cpr, radius);
        rec.metadata = metadata.unwrap_or_default();
        rec.encoder = match (encoder_times, encoder_counts) {
            (None, None) => Samples::new(),
            (Some(t), Some(c)) => {
                let t = stream_times(t, "encoder_times")?;
                let (c, _) = integers(c, "encoder_counts")?;
                if t.len() != c.len() {
                    return Err(PyValueError::new_err(format!(
                        "encoder_counts has {} entries but encoder_times has {}: the lengths \
                         must match",
                        c.len(),
                        t.len()
                    )));
                }
                Samples::from_parts(t, c).unwrap_or_default()
            }
            (Some(_), None) => {
                return Err(PyValueError::new_err("encoder_times is given without encoder_counts"));
            }
            (None, Some(_)) => {
                return Err(PyValueError::new_err("encoder_counts is given without encoder_times"));
            }
        };
        rec.gyro = float_stream(gyro_times, gyro, "gyro_times", "gyro")?;
        rec.centripetal =
            float_stream(centripetal_times, centripetal, "centripetal_times", "centripetal")?;
        rec.tangential =
            float_stream(tangential_times, tangential, "tangential_times", "tangential")?;
        if rec.profile.contains(['\n', '\r']) {
            return Err(PyValueError::new_err("profile must be one line"));
        }
        // what is left to check is the metadata (keys and values on one line, none reserved)
        rec.check("metadata").map_err(|e| recording_err(&e))?;
        Ok(Self { inner: rec })
    }

    /// Encoder timestamps, s.
    #[getter]
    fn encoder_times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.encoder.times().to_vec().into_pyarray(py)
    }

    /// Encoder readings, integer counts (int64).
    #[getter]
    fn encoder_counts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.inner.encoder.values().to_vec().into_pyarray(py)
    }

    /// Encoder readings as angles, rad, relative to the first count (exact integer differences
    /// first, then `* 2 pi / counts_per_revolution`).
    #[getter]
    fn encoder_angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.encoder_angles().into_pyarray(py)
    }

    /// Gyro timestamps, s.
    #[getter]
    fn gyro_times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.gyro.times().to_vec().into_pyarray(py)
    }

    /// Gyro readings, rad/s (after the nominal scale factor).
    #[getter]
    fn gyro<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.gyro.values().to_vec().into_pyarray(py)
    }

    /// Centripetal accelerometer timestamps, s.
    #[getter]
    fn centripetal_times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.centripetal.times().to_vec().into_pyarray(py)
    }

    /// Centripetal accelerometer readings, m/s^2 (towards the axis, omega^2 R).
    #[getter]
    fn centripetal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.centripetal.values().to_vec().into_pyarray(py)
    }

    /// Tangential accelerometer timestamps, s.
    #[getter]
    fn tangential_times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.tangential.times().to_vec().into_pyarray(py)
    }

    /// Tangential accelerometer readings, m/s^2 (along the motion, R domega/dt).
    #[getter]
    fn tangential<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.tangential.values().to_vec().into_pyarray(py)
    }

    /// Encoder counts per revolution.
    #[getter]
    fn counts_per_revolution(&self) -> u64 {
        self.inner.counts_per_revolution
    }

    /// Radius of the accelerometers from the axis, m.
    #[getter]
    fn radius(&self) -> f64 {
        self.inner.radius
    }

    /// Name of the stand profile ('' if unknown).
    #[getter]
    fn profile(&self) -> &str {
        &self.inner.profile
    }

    /// Further metadata (`# key = value` lines of the CSV), e.g. `seed` and `scenario` of a
    /// simulated run; a copy.
    #[getter]
    fn metadata(&self) -> std::collections::BTreeMap<String, String> {
        self.inner.metadata.clone()
    }

    /// Writes the recording as CSV (crates/sim/RECORDING.md), atomically: on any error the
    /// file is left as it was. Floats are written so that `read_recording` gives them back
    /// bit for bit.
    fn to_csv(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let rec = &self.inner;
        py.detach(|| rec.write_csv(&path)).map_err(|e| recording_err(&e))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        crate::pickle::reduce(
            slf.as_any(),
            crate::pickle::recording_state(slf.py(), &slf.get().inner)?,
        )
    }

    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self { inner: crate::pickle::recording_of(state)? })
    }

    fn __repr__(&self) -> String {
        let r = &self.inner;
        format!(
            "Recording(profile={:?}, counts_per_revolution={}, radius={:?}, samples: encoder={}, gyro={}, centripetal={}, tangential={})",
            r.profile,
            r.counts_per_revolution,
            r.radius,
            r.encoder.len(),
            r.gyro.len(),
            r.centripetal.len(),
            r.tangential.len()
        )
    }
}

/// Reads a recording from a CSV file (crates/sim/RECORDING.md). A malformed file is a
/// `ValueError` naming the file, the line and the field (`log.csv:5: value: not a number:
/// `abc``); a file that cannot be read is an `OSError` (`FileNotFoundError`, ...).
///
/// With `columns`, the file is a wide log (a row per tick, a column per sensor; RECORDING.md,
/// "Wide logs") read through a column map: `columns` the path of its TOML file, or the map's
/// keys as arguments (`columns`, `units`, `steps` dicts of its tables, and the top-level keys),
/// so `read_recording(path, **tomllib.load(f))` reads what the file says.
#[pyfunction]
#[pyo3(signature = (
    path,
    columns = None,
    units = None,
    steps = None,
    *,
    counts_per_revolution = None,
    radius_m = None,
    profile = None,
    gravity_m_s2 = None,
    delimiter = None,
    decimal = None,
    header_line = None,
    skip_after_header = None,
    encoder_wrap = None,
    missing = None,
    metadata = None,
))]
pub(crate) fn read_recording(
    py: Python<'_>,
    path: PathBuf,
    columns: Option<&Bound<'_, PyAny>>,
    units: Option<&Bound<'_, PyAny>>,
    steps: Option<&Bound<'_, PyAny>>,
    counts_per_revolution: Option<&Bound<'_, PyAny>>,
    radius_m: Option<f64>,
    profile: Option<String>,
    gravity_m_s2: Option<f64>,
    delimiter: Option<String>,
    decimal: Option<String>,
    header_line: Option<&Bound<'_, PyAny>>,
    skip_after_header: Option<&Bound<'_, PyAny>>,
    encoder_wrap: Option<f64>,
    missing: Option<Vec<String>>,
    metadata: Option<std::collections::BTreeMap<String, String>>,
) -> PyResult<Recording> {
    let header_line = header_line
        .filter(|o| !o.is_none())
        .map(|o| non_negative_int(o, "header_line"))
        .transpose()?;
    let skip_after_header = skip_after_header
        .filter(|o| !o.is_none())
        .map(|o| non_negative_int(o, "skip_after_header"))
        .transpose()?;
    let keys = crate::wide::MapKeys {
        units,
        steps,
        counts_per_revolution,
        radius_m,
        profile,
        gravity_m_s2,
        delimiter,
        decimal,
        header_line,
        skip_after_header,
        encoder_wrap,
        missing,
        metadata,
    };
    if let Some(map) = crate::wide::column_map(columns, &keys)? {
        return crate::wide::read_wide(py, &map, path);
    }
    let inner = py.detach(|| SimRecording::read_csv(&path)).map_err(|e| recording_err(&e))?;
    Ok(Recording { inner })
}

/// Simulates `duration` seconds of the stand (trial 0 of `seed`; the same arguments give the
/// same recording, bit for bit).
///
/// The motion: `rate`, a constant rate in rad/s; or `motion`, a dict in the serde form of
/// `ratefuse_sim::Motion` (`{"kind": "constant", "rate": 0.1, "duration": 1.0}`, `"rest"`,
/// `"ramp"` with `from`/`to`, `"sine"`, `"steps"`, `"sequence"` of `segments`; rates in
/// rad/s, accelerations in rad/s^2, durations in s, frequencies in Hz) or the path of a motion
/// TOML file; neither: the table at rest. Rates are at most 1e4 rad/s in magnitude (a
/// `ValueError` beyond: the simulated outputs would overflow). `duration` (s): the recording's
/// length, by default the motion's (1 s for a constant `rate` or rest). `scenario`:
/// `"with_systematic"` (residual biases and scale factors drawn per stand instance, encoder
/// harmonics, gyro nonlinearity and drift) or `"random_only"`. `stand`: the path of a stand
/// profile (TOML); by default the built-in one (stands/default.toml). The GIL is released while
/// the samples are drawn.
#[pyfunction]
#[pyo3(
    signature = (
        rate = None,
        duration = None,
        motion = None,
        scenario = "with_systematic",
        seed = None,
        stand = None,
    ),
    text_signature = "(rate=None, duration=None, motion=None, scenario=\"with_systematic\", \
                      seed=1, stand=None)"
)]
pub(crate) fn simulate(
    py: Python<'_>,
    rate: Option<f64>,
    duration: Option<f64>,
    motion: Option<&Bound<'_, PyAny>>,
    scenario: &str,
    seed: Option<&Bound<'_, PyAny>>,
    stand: Option<PathBuf>,
) -> PyResult<Recording> {
    let scenario = scenario_arg(scenario)?;
    let seed = seed.map_or(Ok(1), |s| non_negative_int(s, "seed"))?;
    if let Some(d) = duration {
        check_scalar("duration", d, Need::Positive)?;
    }
    let motion = match (rate, motion.filter(|m| !m.is_none())) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err(
                "rate and motion are both given: pass one (a constant rate, or a motion)",
            ));
        }
        (Some(r), None) => {
            check_scalar("rate", r, Need::Finite)?;
            let m = Motion::Constant { rate: r, duration: duration.unwrap_or(1.0) };
            // the motion's bound on the rate (motion::MAX_RATE), naming the argument
            m.validate().map_err(|e| {
                PyValueError::new_err(if e.field == "rate" {
                    format!("rate {}", e.message)
                } else {
                    e.to_string()
                })
            })?;
            m
        }
        (None, Some(m)) => motion_arg(m)?,
        (None, None) => Motion::Rest { duration: duration.unwrap_or(1.0) },
    };
    let duration = duration.unwrap_or_else(|| motion.duration());
    let profile = load_stand(stand.as_deref())?;
    profile.validate().map_err(|e| PyValueError::new_err(format!("stand profile: {e}")))?;
    let per_second = profile.encoder.sample_rate_hz
        + profile.gyro.sample_rate_hz
        + profile.centripetal.sample_rate_hz
        + profile.tangential.sample_rate_hz;
    let samples = duration * per_second;
    if !(samples <= MAX_SAMPLES) {
        return Err(PyValueError::new_err(format!(
            "duration = {duration} s would make {samples:.3e} samples at this stand's sample \
             rates ({per_second} per second): at most {MAX_SAMPLES:.0e} are made at once"
        )));
    }
    let rec = py
        .detach(|| ratefuse_sim::simulate(&profile, &motion, scenario, duration, seed))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(Recording { inner: rec })
}
