//! `ratefuse.Stream`: the stand MCU's streaming fusion (`ratefuse_core::StreamingFusion`) from
//! Python, through `ratefuse_sim::replay::DynStream` (window length and precision chosen at run
//! time), sample by sample or a whole recording at a time.

use std::path::PathBuf;

use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use ratefuse_core::{Error as CoreError, PerSensor, Sensor};
use ratefuse_sim::replay::{DynStream, Precision, Tick, Timing, replay};

use crate::convert::{Need, check_scalar, core_err, floats, integers};
use crate::sim::Recording;
use crate::study::resolve_calibration;

/// The names of a tick's values, in the order of [`values`]: the keys of `Stream.replay`'s
/// dict (after `t_s`) and the attributes of a `StreamTick`.
const FIELDS: [&str; 22] = [
    "rate",
    "variance",
    "used",
    "chi2",
    "pilot",
    "w_gyro",
    "w_encoder",
    "w_centripetal",
    "w_tangential",
    "gyro_rate",
    "gyro_variance",
    "encoder_rate",
    "encoder_variance",
    "centripetal_rate",
    "centripetal_variance",
    "tangential_rate",
    "tangential_variance",
    "solved_gyro",
    "solved_encoder",
    "solved_centripetal",
    "solved_tangential",
    "ok",
];

/// A tick's values as floats in the order of [`FIELDS`] (NaN where absent; `used`, the
/// `solved_*` flags and `ok` as 0/1); all NaN (and `ok` 0) for a tick without an estimate.
fn values(r: &Result<Tick, CoreError>) -> [f64; 22] {
    let mut v = [f64::NAN; 22];
    v[21] = 0.0;
    let Ok(t) = r else { return v };
    let pair = |p: Option<(f64, f64)>| p.unwrap_or((f64::NAN, f64::NAN));
    let s: PerSensor<(f64, f64)> = t.sensors.map(pair);
    let w = t.weights;
    let b = |x: bool| f64::from(u8::from(x));
    v = [
        t.rate,
        t.variance,
        t.used as f64,
        t.chi2,
        t.pilot,
        w.gyro,
        w.encoder,
        w.centripetal,
        w.tangential,
        s.gyro.0,
        s.gyro.1,
        s.encoder.0,
        s.encoder.1,
        s.centripetal.0,
        s.centripetal.1,
        s.tangential.0,
        s.tangential.1,
        b(t.solved.gyro),
        b(t.solved.encoder),
        b(t.solved.centripetal),
        b(t.solved.tangential),
        1.0,
    ];
    v
}

fn precision(dtype: &str) -> PyResult<Precision> {
    match dtype {
        "float32" | "f32" => Ok(Precision::F32),
        "float64" | "f64" => Ok(Precision::F64),
        other => Err(PyValueError::new_err(format!(
            "dtype must be \"float32\" or \"float64\", got {other:?}"
        ))),
    }
}

fn stream_err(e: CoreError, what: &str) -> PyErr {
    core_err(e, what, &[])
}

/// One tick of a `Stream`: the fused rate (rad/s) and variance, the sensors used, the
/// consistency statistic, the pilot, the weights, each sensor's rate and variance (NaN when it
/// has none) and which estimators solved on this tick.
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Debug)]
pub(crate) struct StreamTick {
    v: [f64; 22],
}

#[pymethods]
impl StreamTick {
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let state = PyList::new(slf.py(), slf.get().v)?;
        crate::pickle::reduce(slf.as_any(), state.into_any())
    }

    #[staticmethod]
    fn _from_state(state: Vec<f64>) -> PyResult<Self> {
        let v: [f64; 22] = state.try_into().map_err(|_| crate::pickle::bad_state("StreamTick"))?;
        Ok(Self { v })
    }

    /// The tick as a dict of floats (the keys of `Stream.replay`'s columns).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, &x) in FIELDS.iter().zip(&self.v).take(21) {
            d.set_item(k, x)?;
        }
        Ok(d)
    }

    /// Fused rate, rad/s.
    #[getter]
    fn rate(&self) -> f64 {
        self.v[0]
    }

    /// Its variance, (rad/s)^2.
    #[getter]
    fn variance(&self) -> f64 {
        self.v[1]
    }

    /// Its standard error, rad/s.
    #[getter]
    fn std_err(&self) -> f64 {
        self.v[1].sqrt()
    }

    /// Sensors used.
    #[getter]
    fn used(&self) -> usize {
        self.v[2] as usize
    }

    /// Consistency statistic `sum p_k (omega_k - omega)^2`.
    #[getter]
    fn chi2(&self) -> f64 {
        self.v[3]
    }

    /// The gyro + encoder pilot, rad/s (NaN without one).
    #[getter]
    fn pilot(&self) -> f64 {
        self.v[4]
    }

    /// Normalised weights by sensor name.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, &w) in Sensor::ALL.map(Sensor::name).iter().zip(&self.v[5..9]) {
            d.set_item(name, w)?;
        }
        Ok(d)
    }

    /// Each sensor's `(rate, variance)`, rad/s and (rad/s)^2, or `None`.
    #[getter]
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (i, name) in Sensor::ALL.map(Sensor::name).iter().enumerate() {
            let (r, v) = (self.v[9 + 2 * i], self.v[10 + 2 * i]);
            if r.is_nan() {
                d.set_item(name, py.None())?;
            } else {
                d.set_item(name, (r, v))?;
            }
        }
        Ok(d)
    }

    /// Which estimators ran a solve on this tick, by sensor name.
    #[getter]
    fn solved<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, &s) in Sensor::ALL.map(Sensor::name).iter().zip(&self.v[17..21]) {
            d.set_item(name, s > 0.0)?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "StreamTick(rate={:?}, std_err={:?}, used={})",
            self.v[0],
            self.v[1].sqrt(),
            self.v[2] as usize
        )
    }
}

/// The streaming fusion a stand's MCU runs every control tick (`ratefuse_core::
/// StreamingFusion`): one window of `window` samples per sensor (8, 16, ..., 1024), every
/// solve warm-started from the previous tick, the encoder sliding, the fusion policy of the
/// host's pipeline, in `float64` or in `float32` as an MCU with a single-precision FPU runs it
/// (samples are rounded to float32 as the MCU receives them).
///
/// `calibration`: a `Calibration`, the path of a calibration TOML file, or `None` for the
/// study calibration of `stand` (the default stand when `None`) in the `with_systematic`
/// scenario (`Stream.replay` reads the scenario from the recording's metadata, as
/// `ratefuse.estimate` does). Encoder timestamps are in ticks of `encoder_tick_period`
/// seconds; the tangential accelerometer's samples are `tangential_period` seconds apart. A
/// stream is live state (its windows and its solvers' warm starts) and is not picklable: build
/// one from its calibration.
#[pyclass(module = "ratefuse._native")]
pub(crate) struct Stream {
    inner: DynStream,
    dtype: &'static str,
}

#[pymethods]
impl Stream {
    #[new]
    #[pyo3(signature = (calibration = None, window = 128, dtype = "float64", encoder_tick_period = 1e-8, tangential_period = 2e-3, stand = None))]
    fn new(
        py: Python<'_>,
        calibration: Option<&Bound<'_, PyAny>>,
        window: usize,
        dtype: &str,
        encoder_tick_period: f64,
        tangential_period: f64,
        stand: Option<PathBuf>,
    ) -> PyResult<Self> {
        let p = precision(dtype)?;
        check_scalar("encoder_tick_period", encoder_tick_period, Need::Positive)?;
        check_scalar("tangential_period", tangential_period, Need::Positive)?;
        let cal = resolve_calibration(py, calibration, stand, None)?;
        let inner = DynStream::new(&cal, window, p, encoder_tick_period, tangential_period)
            .map_err(PyValueError::new_err)?;
        let dtype = if p == Precision::F32 { "float32" } else { "float64" };
        Ok(Self { inner, dtype })
    }

    /// Samples per window.
    #[getter]
    fn window(&self) -> usize {
        self.inner.window()
    }

    /// `"float32"` or `"float64"`.
    #[getter]
    fn dtype(&self) -> &'static str {
        self.dtype
    }

    /// Appends gyro samples (output units): a number or a 1-D array, in order.
    fn push_gyro(&mut self, y: &Bound<'_, PyAny>) -> PyResult<()> {
        let f = floats(y, "y")?;
        for &x in f.slice()? {
            self.inner.push_gyro(x).map_err(|e| stream_err(e, "y"))?;
        }
        Ok(())
    }

    /// Appends encoder samples: timestamps (integer timer ticks) and absolute counts, numbers
    /// or 1-D integer arrays of one length.
    fn push_encoder(&mut self, tick: &Bound<'_, PyAny>, count: &Bound<'_, PyAny>) -> PyResult<()> {
        let (t, _) = integers(tick, "tick")?;
        let (c, _) = integers(count, "count")?;
        if t.len() != c.len() {
            return Err(PyValueError::new_err(format!(
                "tick has {} entries but count has {}: the lengths must match",
                t.len(),
                c.len()
            )));
        }
        for (&k, &n) in t.iter().zip(&c) {
            self.inner.push_encoder(k, n).map_err(|e| stream_err(e, "tick"))?;
        }
        Ok(())
    }

    /// Appends centripetal accelerometer samples (output units).
    fn push_centripetal(&mut self, y: &Bound<'_, PyAny>) -> PyResult<()> {
        let f = floats(y, "y")?;
        for &x in f.slice()? {
            self.inner.push_centripetal(x).map_err(|e| stream_err(e, "y"))?;
        }
        Ok(())
    }

    /// Appends tangential accelerometer samples (kept while an integration runs; call
    /// `update` at least once per `window` of them).
    fn push_tangential(&mut self, y: &Bound<'_, PyAny>) -> PyResult<()> {
        let f = floats(y, "y")?;
        for &x in f.slice()? {
            self.inner.push_tangential(x).map_err(|e| stream_err(e, "y"))?;
        }
        Ok(())
    }

    /// Starts integrating the tangential accelerometer from a known rate (rad/s) with its
    /// variance (0 for an exactly known start, such as rest).
    #[pyo3(signature = (rate = 0.0, variance = 0.0))]
    fn start_integration(&mut self, rate: f64, variance: f64) -> PyResult<()> {
        self.inner.start_integration(rate, variance).map_err(|e| stream_err(e, "rate"))
    }

    /// Stops the tangential integration.
    fn stop_integration(&mut self) {
        self.inner.stop_integration();
    }

    /// Empties every window (the next solves start cold) and stops the integration.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// One control tick: the per-sensor solves and the fusion. `None` while no window is
    /// full; `ValueError` when no sensor offers a usable rate.
    fn update(&mut self) -> PyResult<Option<StreamTick>> {
        match self.inner.update() {
            Ok(t) => Ok(Some(StreamTick { v: values(&Ok(t)) })),
            Err(CoreError::TooFewSamples { .. }) => Ok(None),
            Err(e) => Err(stream_err(e, "stream")),
        }
    }

    /// Replays `recording` through a new stream, one update per control tick (`control_hz`)
    /// from its first sample to its last, each sample pushed at the tick of its time and the
    /// encoder's time in ticks of `encoder_tick_period`. With `start_at_rest`, the tangential
    /// integration starts at rate 0 at the first tick. Returns a dict of numpy arrays, one
    /// entry per tick: `t_s` (the tick's end), the fused `rate` and `variance`, `used`,
    /// `chi2`, `pilot`, the weights `w_*`, each sensor's `*_rate` and `*_variance` (NaN when
    /// absent), the `solved_*` flags and `ok` (1 where the tick has an estimate).
    /// `calibration=None` is the study calibration of the scenario the recording's metadata
    /// names (`with_systematic` when it names none), as for `ratefuse.estimate`.
    #[staticmethod]
    #[pyo3(signature = (recording, calibration = None, window = 128, dtype = "float64", control_hz = 1000.0, encoder_tick_period = 1e-8, tangential_period = None, start_at_rest = false, stand = None))]
    #[allow(clippy::too_many_arguments)]
    fn replay<'py>(
        py: Python<'py>,
        recording: &Bound<'py, Recording>,
        calibration: Option<&Bound<'py, PyAny>>,
        window: usize,
        dtype: &str,
        control_hz: f64,
        encoder_tick_period: f64,
        tangential_period: Option<f64>,
        start_at_rest: bool,
        stand: Option<PathBuf>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let p = precision(dtype)?;
        check_scalar("control_hz", control_hz, Need::Positive)?;
        check_scalar("encoder_tick_period", encoder_tick_period, Need::Positive)?;
        let rec = &recording.get().inner;
        let tan_period = if let Some(t) = tangential_period {
            check_scalar("tangential_period", t, Need::Positive)?
        } else {
            let t = rec.tangential.times();
            if t.len() >= 2 {
                (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64
            } else {
                1.0 / control_hz
            }
        };
        let cal = resolve_calibration(py, calibration, stand, Some(rec))?;
        ratefuse_sim::pipeline::check_stand(rec, &cal)
            .map_err(|why| PyValueError::new_err(format!("recording {why}")))?;
        let mut s = DynStream::new(&cal, window, p, encoder_tick_period, tan_period)
            .map_err(PyValueError::new_err)?;
        if start_at_rest {
            s.start_integration(0.0, 0.0).map_err(|e| stream_err(e, "stream"))?;
        }
        let timing = Timing { control_hz, encoder_tick_period };
        let ticks = py.detach(|| replay(rec, &mut s, timing)).map_err(PyValueError::new_err)?;
        let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(ticks.len()); FIELDS.len()];
        let mut t_s = Vec::with_capacity(ticks.len());
        for (t, r) in &ticks {
            t_s.push(*t);
            for (c, x) in cols.iter_mut().zip(values(r)) {
                c.push(x);
            }
        }
        let out = PyDict::new(py);
        out.set_item("t_s", t_s.into_pyarray(py))?;
        for (name, col) in FIELDS.iter().zip(cols) {
            out.set_item(name, col.into_pyarray(py))?;
        }
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!("Stream(window={}, dtype={:?})", self.inner.window(), self.dtype)
    }
}
