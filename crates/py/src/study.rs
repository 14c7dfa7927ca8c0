//! Calibration, windowed estimation and the study of the paper's Fig. 2 and Fig. 3, over
//! `ratefuse_sim::{calibrate, pipeline, experiment, report, summary}`.
//!
//! Rates given to these functions are in rad/s (the simulator's SI units). The tables they
//! return (`estimate`, `Study.per_sensor`, `Study.methods`) are dicts of numpy arrays with the
//! columns and units of the CSV files the `ratefuse` command line writes, in deg/s as their
//! names say (`rate_deg_s`, `rms_error_deg_s`, ...).

// pyo3 hands path arguments over as owned `PathBuf`s
#![allow(clippy::needless_pass_by_value)]

use std::path::PathBuf;
use std::time::Instant;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict, PyList, PyString, PyTuple};
use ratefuse_sim::Recording as SimRecording;
use ratefuse_sim::calibrate::{Rotation, calibrate as sim_calibrate};
use ratefuse_sim::calibration::{Calibration as SimCalibration, UgSensor};
use ratefuse_sim::defaults::{self, study_config};
use ratefuse_sim::experiment::{Study as SimStudy, run_study, scenario_name};
use ratefuse_sim::pipeline::Pipeline;
use ratefuse_sim::report::write_all;
use ratefuse_sim::summary::{Verdict as SimVerdict, summary_md, verdicts};
use ratefuse_sim::table::{ESTIMATE_COLUMNS, estimate_row};

use crate::convert::{Need, check_scalar};
use crate::laws::GaussMixture;
use crate::pickle::{self, bad_state, floats_of, intern_name};
use crate::sim::{Recording, config_err, load_stand, non_negative_int, scenario_arg};

/// A gyro's or accelerometer's calibration, in the sensor's output units (rad/s for the gyro,
/// m/s^2 for the accelerometers).
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Debug)]
pub(crate) struct SensorCalibration {
    inner: UgSensor,
}

#[pymethods]
impl SensorCalibration {
    /// Half the output step `d`, output units.
    #[getter]
    fn half_width(&self) -> f64 {
        self.inner.half_width
    }

    /// Noise `sigma` of the Gaussian part, output units.
    #[getter]
    fn sigma(&self) -> f64 {
        self.inner.sigma
    }

    /// Scale factor `M` (output units per measured unit).
    #[getter]
    fn scale_factor(&self) -> f64 {
        self.inner.scale_factor
    }

    /// Standard error of the scale factor (0 if not measured).
    #[getter]
    fn scale_factor_se(&self) -> f64 {
        self.inner.scale_factor_se
    }

    /// Bias `b`, output units.
    #[getter]
    fn bias(&self) -> f64 {
        self.inner.bias
    }

    /// Standard error of the bias (0 if not measured).
    #[getter]
    fn bias_se(&self) -> f64 {
        self.inner.bias_se
    }

    /// Residual bias budget (1-sigma), output units.
    #[getter]
    fn bias_budget(&self) -> f64 {
        self.inner.bias_budget
    }

    /// Residual scale-factor budget (1-sigma), relative.
    #[getter]
    fn scale_budget(&self) -> f64 {
        self.inner.scale_budget
    }

    /// Scale-factor nonlinearity (IEEE 952), ppm of full scale.
    #[getter]
    fn nonlinearity_ppm(&self) -> f64 {
        self.inner.nonlinearity_ppm
    }

    /// Scale-factor asymmetry CW/CCW (IEEE 952), ppm.
    #[getter]
    fn asymmetry_ppm(&self) -> f64 {
        self.inner.asymmetry_ppm
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let state = ug_state(&slf.get().inner).into_pyobject(slf.py())?;
        pickle::reduce(slf.as_any(), state.into_any())
    }

    #[staticmethod]
    fn _from_state(state: UgState) -> Self {
        Self { inner: ug_of(state) }
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "SensorCalibration(half_width={:?}, sigma={:?}, scale_factor={:?}, scale_factor_se={:?}, bias={:?}, bias_se={:?}, bias_budget={:?}, scale_budget={:?})",
            s.half_width,
            s.sigma,
            s.scale_factor,
            s.scale_factor_se,
            s.bias,
            s.bias_se,
            s.bias_budget,
            s.scale_budget
        )
    }
}

/// The encoder's calibration: its error mixture in counts and its periodic errors.
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Debug)]
pub(crate) struct EncoderCalibration {
    inner: ratefuse_sim::calibration::EncoderCal,
}

#[pymethods]
impl EncoderCalibration {
    /// Counts per revolution.
    #[getter]
    fn counts_per_revolution(&self) -> u64 {
        self.inner.counts_per_revolution
    }

    /// Graduation lines per revolution.
    #[getter]
    fn lines(&self) -> u64 {
        self.inner.lines
    }

    /// Error mixture weights.
    #[getter]
    fn weights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.weights.clone().into_pyarray(py)
    }

    /// Error mixture means, counts.
    #[getter]
    fn means<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.means.clone().into_pyarray(py)
    }

    /// Error mixture standard deviations, counts.
    #[getter]
    fn sigmas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.sigmas.clone().into_pyarray(py)
    }

    /// The error mixture (counts) as a `GaussMixture`, for `fit_encoder`.
    #[getter]
    fn mixture(&self) -> PyResult<GaussMixture> {
        let e = &self.inner;
        let inner = ratefuse_core::GaussMixture::new(&e.weights, &e.means, &e.sigmas)
            .map_err(|err| PyValueError::new_err(format!("encoder mixture: {err}")))?;
        Ok(GaussMixture { inner })
    }

    /// White angle noise, rad (1-sigma).
    #[getter]
    fn noise_rad(&self) -> f64 {
        self.inner.noise_rad
    }

    /// Periodic angle errors, one `(period, amplitude)` row each, rad; shape `(n, 2)`: the
    /// budget of what is not compensated.
    #[getter]
    fn periodic<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let p = &self.inner.periodic;
        Array2::from_shape_fn((p.len(), 2), |(i, j)| p[i][j]).into_pyarray(py)
    }

    /// Whether the counts are fitted under the exact count law (the mixture is the continuous
    /// error, the count its rounding).
    #[getter]
    fn counting(&self) -> bool {
        self.inner.counting
    }

    /// The compensated harmonics of the angle error, `sin * sin(order theta) + cos *
    /// cos(order theta)` (rad), with their standard errors: a dict of 1-D arrays `order`,
    /// `sin_rad`, `cos_rad`, `sin_se_rad`, `cos_se_rad` (empty when nothing is compensated).
    #[getter]
    fn harmonics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let h = &self.inner.harmonics;
        let d = PyDict::new(py);
        d.set_item("order", h.iter().map(|x| x.order as i64).collect::<Vec<_>>().into_pyarray(py))?;
        for (name, f) in [
            ("sin_rad", (|x| x.sin_rad) as fn(&ratefuse_sim::harmonic_cal::HarmonicCal) -> f64),
            ("cos_rad", |x| x.cos_rad),
            ("sin_se_rad", |x| x.sin_se_rad),
            ("cos_se_rad", |x| x.cos_se_rad),
        ] {
            d.set_item(name, h.iter().map(f).collect::<Vec<_>>().into_pyarray(py))?;
        }
        Ok(d)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let state = encoder_cal_state(slf.py(), &slf.get().inner)?;
        pickle::reduce(slf.as_any(), state)
    }

    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self { inner: encoder_cal_of(state)? })
    }

    fn __repr__(&self) -> String {
        let e = &self.inner;
        format!(
            "EncoderCalibration(counts_per_revolution={}, lines={}, weights={:?}, means={:?}, sigmas={:?})",
            e.counts_per_revolution, e.lines, e.weights, e.means, e.sigmas
        )
    }
}

/// A calibration of the whole stand: what the estimators are told about each sensor and its
/// systematic error budget (the TOML file of `ratefuse calibrate`).
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Debug)]
pub(crate) struct Calibration {
    pub(crate) inner: SimCalibration,
    report: Option<String>,
}

#[pymethods]
impl Calibration {
    /// Parses and validates a calibration from TOML text; errors (`ValueError`) name `source`,
    /// the line and the field.
    #[staticmethod]
    #[pyo3(signature = (text, source = "<string>"))]
    fn from_toml(text: &str, source: &str) -> PyResult<Self> {
        let inner = SimCalibration::from_toml_str(text, source).map_err(|e| config_err(&e))?;
        Ok(Self { inner, report: None })
    }

    /// Loads a calibration file (TOML); errors name the file, the line and the field.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let inner = py.detach(|| SimCalibration::load(&path)).map_err(|e| config_err(&e))?;
        Ok(Self { inner, report: None })
    }

    /// The calibration as TOML text (what `ratefuse calibrate` writes; `Calibration.from_toml`
    /// reads it back).
    fn to_toml(&self) -> PyResult<String> {
        self.inner.to_toml_string().map_err(PyValueError::new_err)
    }

    /// The calibration report in Markdown (None for a calibration that was loaded, not made).
    #[getter]
    fn report(&self) -> Option<&str> {
        self.report.as_deref()
    }

    /// The stand (profile) the calibration belongs to.
    #[getter]
    fn stand(&self) -> &str {
        &self.inner.stand
    }

    /// Radius of the accelerometers, m.
    #[getter]
    fn radius(&self) -> f64 {
        self.inner.radius
    }

    /// The gyro (rad/s).
    #[getter]
    fn gyro(&self) -> SensorCalibration {
        SensorCalibration { inner: self.inner.gyro.clone() }
    }

    /// The centripetal accelerometer (m/s^2).
    #[getter]
    fn centripetal(&self) -> SensorCalibration {
        SensorCalibration { inner: self.inner.centripetal.clone() }
    }

    /// The tangential accelerometer (m/s^2).
    #[getter]
    fn tangential(&self) -> SensorCalibration {
        SensorCalibration { inner: self.inner.tangential.clone() }
    }

    /// The encoder.
    #[getter]
    fn encoder(&self) -> EncoderCalibration {
        EncoderCalibration { inner: self.inner.encoder.clone() }
    }

    /// This calibration with the encoder's harmonics measured from `recording`, a
    /// constant-rate rotation of the same stand covering at least one revolution, and
    /// compensated: every estimate made with it subtracts them, and its budget keeps only their
    /// standard errors. The harmonics are those of the periodic budget terms whose period is a
    /// whole fraction of a revolution. `ValueError` for a recording that cannot give them (less
    /// than a revolution, too few samples).
    fn calibrate_harmonics(
        &self,
        py: Python<'_>,
        recording: &Bound<'_, Recording>,
    ) -> PyResult<Self> {
        let rec = &recording.get().inner;
        let mut inner = self.inner.clone();
        py.detach(|| inner.calibrate_harmonics(rec))
            .map_err(|e| PyValueError::new_err(format!("harmonic calibration: {e}")))?;
        Ok(Self { inner, report: self.report.clone() })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let c = slf.get();
        let state = (calibration_state(py, &c.inner)?, c.report.clone()).into_pyobject(py)?;
        pickle::reduce(slf.as_any(), state.into_any())
    }

    #[staticmethod]
    fn _from_state(state: (Bound<'_, PyAny>, Option<String>)) -> PyResult<Self> {
        Ok(Self { inner: calibration_of(&state.0)?, report: state.1 })
    }

    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!(
            "Calibration(stand={:?}, radius={:?}, gyro scale_factor={:?} bias={:?}, encoder mixture of {})",
            c.stand,
            c.radius,
            c.gyro.scale_factor,
            c.gyro.bias,
            c.encoder.weights.len()
        )
    }
}

/// A verdict's pickled state: scenario, window, the four gains, the two claims.
type VerdictState = (String, f64, (f64, f64, f64, f64), (bool, bool));

/// A sensor calibration's pickled state: its fields in order.
type UgState = (f64, f64, f64, f64, f64, f64, f64, f64, f64, f64);

fn ug_state(u: &UgSensor) -> UgState {
    (
        u.half_width,
        u.sigma,
        u.scale_factor,
        u.scale_factor_se,
        u.bias,
        u.bias_se,
        u.bias_budget,
        u.scale_budget,
        u.nonlinearity_ppm,
        u.asymmetry_ppm,
    )
}

fn ug_of(s: UgState) -> UgSensor {
    UgSensor {
        half_width: s.0,
        sigma: s.1,
        scale_factor: s.2,
        scale_factor_se: s.3,
        bias: s.4,
        bias_se: s.5,
        bias_budget: s.6,
        scale_budget: s.7,
        nonlinearity_ppm: s.8,
        asymmetry_ppm: s.9,
    }
}

/// A calibrated harmonic in a pickle: order, sin and cos coefficients, their standard errors.
type HarmonicState = (u64, f64, f64, f64, f64);

fn encoder_cal_state<'py>(
    py: Python<'py>,
    e: &ratefuse_sim::calibration::EncoderCal,
) -> PyResult<Bound<'py, PyAny>> {
    let periodic: Vec<(f64, f64)> = e.periodic.iter().map(|p| (p[0], p[1])).collect();
    let harmonics: Vec<HarmonicState> = e
        .harmonics
        .iter()
        .map(|h| (h.order, h.sin_rad, h.cos_rad, h.sin_se_rad, h.cos_se_rad))
        .collect();
    let state = (
        e.counts_per_revolution,
        e.lines,
        e.weights.clone().into_pyarray(py),
        e.means.clone().into_pyarray(py),
        e.sigmas.clone().into_pyarray(py),
        e.noise_rad,
        periodic,
        e.counting,
        e.count_offset,
        harmonics,
    );
    Ok(state.into_pyobject(py)?.into_any())
}

fn encoder_cal_of(state: &Bound<'_, PyAny>) -> PyResult<ratefuse_sim::calibration::EncoderCal> {
    #[allow(clippy::type_complexity)]
    let (counts_per_revolution, lines, w, m, s, noise_rad, periodic, counting, count_offset, harm): (
        u64,
        u64,
        Bound<'_, PyAny>,
        Bound<'_, PyAny>,
        Bound<'_, PyAny>,
        f64,
        Vec<(f64, f64)>,
        bool,
        i64,
        Vec<HarmonicState>,
    ) = state.extract()?;
    Ok(ratefuse_sim::calibration::EncoderCal {
        counts_per_revolution,
        lines,
        weights: floats_of(&w)?,
        means: floats_of(&m)?,
        sigmas: floats_of(&s)?,
        noise_rad,
        periodic: periodic.into_iter().map(|(a, b)| [a, b]).collect(),
        counting,
        count_offset,
        harmonics: harm
            .into_iter()
            .map(|(order, sin_rad, cos_rad, sin_se_rad, cos_se_rad)| {
                ratefuse_sim::harmonic_cal::HarmonicCal {
                    order,
                    sin_rad,
                    cos_rad,
                    sin_se_rad,
                    cos_se_rad,
                }
            })
            .collect(),
    })
}

fn calibration_state<'py>(py: Python<'py>, c: &SimCalibration) -> PyResult<Bound<'py, PyAny>> {
    let state = (
        c.format.clone(),
        c.version,
        c.stand.clone(),
        c.radius,
        (ug_state(&c.gyro), ug_state(&c.centripetal), ug_state(&c.tangential)),
        encoder_cal_state(py, &c.encoder)?,
    );
    Ok(state.into_pyobject(py)?.into_any())
}

fn calibration_of(state: &Bound<'_, PyAny>) -> PyResult<SimCalibration> {
    let (format, version, stand, radius, (g, ce, ta), enc): (
        String,
        u32,
        String,
        f64,
        (UgState, UgState, UgState),
        Bound<'_, PyAny>,
    ) = state.extract()?;
    Ok(SimCalibration {
        format,
        version,
        stand,
        radius,
        gyro: ug_of(g),
        centripetal: ug_of(ce),
        tangential: ug_of(ta),
        encoder: encoder_cal_of(&enc)?,
    })
}

/// `(recording, rate)` or `(recording, rate, name)`.
fn rotation(ob: &Bound<'_, PyAny>, i: usize) -> PyResult<Rotation> {
    let bad = || {
        PyTypeError::new_err(format!(
            "rotations[{i}] must be a (Recording, rate_rad_s) pair or a (Recording, rate_rad_s, \
             name) triple"
        ))
    };
    let t = if let Ok(t) = ob.cast::<PyTuple>() {
        t.clone()
    } else if let Ok(l) = ob.cast::<PyList>() {
        l.to_tuple()
    } else {
        return Err(bad());
    };
    if !(t.len() == 2 || t.len() == 3) {
        return Err(bad());
    }
    let rec = t.get_item(0)?;
    let rec = rec.cast::<Recording>().map_err(|_| bad())?;
    let rate: f64 = t.get_item(1)?.extract().map_err(|_| bad())?;
    check_scalar(&format!("rotations[{i}] rate"), rate, Need::Finite)?;
    let name = if t.len() == 3 {
        t.get_item(2)?.extract::<String>().map_err(|_| bad())?
    } else {
        format!("rotations[{i}]")
    };
    Ok(Rotation { recording: rec.get().inner.clone(), rate, name })
}

/// Calibrates the stand from a recording at rest and rotations at known constant rates
/// (paper section 3): biases and noise at rest by ML, the gyro's Allan deviation, scale
/// factors by weighted least squares with nonlinearity and CW/CCW asymmetry, the encoder's
/// error mixture by EM with BIC, and the systematic budgets.
///
/// `rest`: a `Recording` of the table at rest; `rotations`: `(Recording, rate)` pairs (or
/// `(Recording, rate, name)` triples, the name for the report), the commanded `rate` in
/// **rad/s**, at least 3, both directions; `stand`: the stand profile's path (its budgets, and
/// output steps where the data show none), by default the built-in one. The GIL is released
/// during the fits.
#[pyfunction]
#[pyo3(signature = (rest, rotations, stand = None))]
pub(crate) fn calibrate(
    py: Python<'_>,
    rest: &Bound<'_, Recording>,
    rotations: &Bound<'_, PyAny>,
    stand: Option<PathBuf>,
) -> PyResult<Calibration> {
    if rotations.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(
            "rotations must be a sequence of (Recording, rate) pairs",
        ));
    }
    let items = rotations.try_iter().map_err(|_| {
        PyTypeError::new_err("rotations must be a sequence of (Recording, rate) pairs")
    })?;
    let mut rots = Vec::new();
    for (i, item) in items.enumerate() {
        rots.push(rotation(&item?, i)?);
    }
    let profile = load_stand(stand.as_deref())?;
    let rest = rest.get().inner.clone();
    let result = py.detach(|| sim_calibrate(&profile, &rest, &rots)).map_err(|e| {
        let e = if e.starts_with("need at least") {
            format!("rotations: {e}")
        } else if e.starts_with("static recording") {
            format!("rest: {e}")
        } else {
            e
        };
        PyValueError::new_err(e)
    })?;
    Ok(Calibration { inner: result.calibration, report: Some(result.markdown) })
}

/// The calibration the study (and `estimate`, when given none, in the scenario the
/// recording's metadata names) uses: the stand profile's nominal values and budgets (zero in
/// the `random_only` scenario), and the encoder's error mixture identified by EM from a
/// simulated 4 s rotation of the `seed`.
#[pyfunction]
#[pyo3(
    signature = (stand = None, scenario = "with_systematic", seed = None),
    text_signature = "(stand=None, scenario=\"with_systematic\", seed=1)"
)]
pub(crate) fn study_calibration(
    py: Python<'_>,
    stand: Option<PathBuf>,
    scenario: &str,
    seed: Option<&Bound<'_, PyAny>>,
) -> PyResult<Calibration> {
    let scenario = scenario_arg(scenario)?;
    let seed = seed.map_or(Ok(1), |s| non_negative_int(s, "seed"))?;
    let profile = load_stand(stand.as_deref())?;
    let inner = py
        .detach(|| ratefuse_sim::experiment::study_calibration(&profile, scenario, seed))
        .map_err(PyValueError::new_err)?;
    Ok(Calibration { inner, report: None })
}

/// The per-window table of the CLI's `estimate_table` (src/commands.rs), as columns: both
/// step the windows with `Pipeline::run_windows` and take the cells of
/// `ratefuse_sim::table::estimate_row`.
fn estimate_columns(rec: &SimRecording, pipe: &Pipeline, window: f64) -> Vec<Vec<f64>> {
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); ESTIMATE_COLUMNS.len()];
    for (t0, t1, r) in pipe.run_windows(rec, window) {
        for (c, cell) in cols.iter_mut().zip(estimate_row(t0, t1, &r)) {
            c.push(cell.value());
        }
    }
    cols
}

/// Runs every estimator and method of the pipeline over consecutive windows of `window`
/// seconds of `recording`, as the CLI's `ratefuse estimate` does, with the GIL released.
///
/// Returns a dict of 1-D float arrays, one entry per window, with the CLI's columns:
/// `t_start_s`, `t_end_s` (s); per sensor `gyro_ml_deg_s`, `encoder_ml_deg_s`,
/// `centripetal_ml_deg_s` and their standard errors `*_ml_se` (deg/s); `ml_fusion_deg_s`,
/// `ml_fusion_se`, its weights `w_gyro`, `w_encoder`, `w_centripetal`; the baselines
/// `switching_deg_s`, `mean_deg_s`, `ivw_classical_deg_s`, `kalman_deg_s`; the fusion with its
/// consistency check `checked_deg_s`, `checked_se`, the posterior probability that each sensor
/// failed `p_fail_gyro`, `p_fail_encoder`, `p_fail_centripetal`, `conflict` (1 when the data
/// cannot say which of two disagreeing sensors failed), and `dropped_samples` (samples out of
/// time order, such as a repeated encoder timestamp, non-finite ones, gross outliers and stuck
/// repeats, screened out). Rates are in
/// **deg/s** as the names say; NaN where a method gave no estimate (the CLI's empty cells).
///
/// `calibration`: a `Calibration` or the path of a calibration TOML file; by default
/// `study_calibration(stand, scenario)` (the stand profile's own values with an encoder
/// mixture identified on a simulated rotation) in the scenario the recording's metadata names
/// (`recording.metadata["scenario"]`, `"random_only"` or `"with_systematic"`, as `simulate`
/// records it), and `"with_systematic"` when it names none, the rule of the CLI's `ratefuse
/// estimate` (which says on stderr which one it used; this function says nothing: pass
/// `calibration=` to choose). A `recording` with no samples (or only tangential ones), or one
/// that `window` would cut into more than 1e7 windows, is a `ValueError`; one shorter than
/// `window` has no full window (empty arrays).
#[pyfunction]
#[pyo3(signature = (recording, window = 0.1, calibration = None, *, stand = None))]
pub(crate) fn estimate<'py>(
    py: Python<'py>,
    recording: &Bound<'py, Recording>,
    window: f64,
    calibration: Option<&Bound<'py, PyAny>>,
    stand: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    check_scalar("window", window, Need::Positive)?;
    let rec = &recording.get().inner;
    ratefuse_sim::pipeline::check_samples(rec)
        .map_err(|why| PyValueError::new_err(format!("recording {why}")))?;
    // a recording shorter than one window gives an empty table, as the CLI's
    ratefuse_sim::pipeline::check_window(rec, window)
        .map_err(|why| PyValueError::new_err(format!("recording {why}")))?;
    let cal = resolve_calibration(py, calibration, stand, Some(rec))?;
    ratefuse_sim::pipeline::check_stand(rec, &cal)
        .map_err(|why| PyValueError::new_err(format!("recording {why}")))?;
    // an angle logged coarser than a count: the encoder on the log's own steps
    let grid = ratefuse_sim::pipeline::on_log_grid(rec, &cal)
        .map_err(|why| PyValueError::new_err(format!("recording: {why}")))?;
    let (rec, cal) = grid.as_ref().map_or((rec, &cal), |(r, c)| (r, c));
    let pipe =
        Pipeline::new(cal).map_err(|e| PyValueError::new_err(format!("calibration: {e}")))?;
    let cols = py.detach(|| estimate_columns(rec, &pipe, window));
    let out = PyDict::new(py);
    for (name, col) in ESTIMATE_COLUMNS.iter().zip(cols) {
        out.set_item(name, col.into_pyarray(py))?;
    }
    Ok(out)
}

/// The calibration a `calibration=` argument names: a `Calibration`, the path of a calibration
/// TOML file, or `None` for the default of `ratefuse_sim::defaults::default_calibration`: the
/// study calibration of `stand` (the default stand when `None`) in the scenario the metadata of
/// `recording` names, or the systematic scenario (no recording, or none named).
pub(crate) fn resolve_calibration(
    py: Python<'_>,
    calibration: Option<&Bound<'_, PyAny>>,
    stand: Option<PathBuf>,
    recording: Option<&SimRecording>,
) -> PyResult<SimCalibration> {
    if let Some(c) = calibration.filter(|c| !c.is_none()) {
        if let Ok(c) = c.cast::<Calibration>() {
            return Ok(c.get().inner.clone());
        }
        let path: PathBuf = c.extract().map_err(|_| {
            PyTypeError::new_err(
                "calibration must be a Calibration or the path of a calibration TOML file",
            )
        })?;
        return py.detach(|| SimCalibration::load(&path)).map_err(|e| config_err(&e));
    }
    let profile = load_stand(stand.as_deref())?;
    py.detach(|| ratefuse_sim::defaults::default_calibration(&profile, recording))
        .map(|d| d.calibration)
        .map_err(PyValueError::new_err)
}

/// A numpy array of strings.
fn str_array<'py>(py: Python<'py>, values: Vec<&str>) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import(intern!(py, "numpy"))?;
    let kw = [(intern!(py, "dtype"), intern!(py, "str"))].into_py_dict(py)?;
    np.call_method(intern!(py, "asarray"), (PyList::new(py, values)?,), Some(&kw))
}

/// The paper's two claims against a study at one scenario and window length: the gains of ML
/// fusion (RMS error of the baseline / RMS error of ML fusion, geometric mean over the low
/// rates, <= 0.01 deg/s, or the high rates, >= 100 deg/s) over switching and over the best
/// single ML sensor. `str()` gives the summary's line.
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Verdict {
    inner: SimVerdict,
}

#[pymethods]
impl Verdict {
    /// `random_only` or `with_systematic`.
    #[getter]
    fn scenario(&self) -> &'static str {
        self.inner.scenario
    }

    /// Window length, s.
    #[getter]
    fn window_s(&self) -> f64 {
        self.inner.window_s
    }

    /// Gain over switching at the low rates.
    #[getter]
    fn low_vs_switching(&self) -> f64 {
        self.inner.low_vs_switching
    }

    /// Gain over the best single ML sensor at the low rates.
    #[getter]
    fn low_vs_best_single(&self) -> f64 {
        self.inner.low_vs_best_single
    }

    /// Gain over switching at the high rates.
    #[getter]
    fn high_vs_switching(&self) -> f64 {
        self.inner.high_vs_switching
    }

    /// Gain over the best single ML sensor at the high rates.
    #[getter]
    fn high_vs_best_single(&self) -> f64 {
        self.inner.high_vs_best_single
    }

    /// The paper's low-rate claim (25-30 % lower error than switching: a gain of at least
    /// 1.25) holds.
    #[getter]
    fn low_claim_met(&self) -> bool {
        self.inner.low_claim_met
    }

    /// The paper's high-rate claim (more than 10x over switching) holds.
    #[getter]
    fn high_claim_met(&self) -> bool {
        self.inner.high_claim_met
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let v = &slf.get().inner;
        let state = (
            v.scenario,
            v.window_s,
            (v.low_vs_switching, v.low_vs_best_single, v.high_vs_switching, v.high_vs_best_single),
            (v.low_claim_met, v.high_claim_met),
        );
        pickle::reduce(slf.as_any(), state.into_pyobject(slf.py())?.into_any())
    }

    #[staticmethod]
    fn _from_state(state: VerdictState) -> Self {
        let (scenario, window_s, g, (low_claim_met, high_claim_met)) = state;
        Self {
            inner: SimVerdict {
                scenario: intern_name(&scenario),
                window_s,
                low_vs_switching: g.0,
                low_vs_best_single: g.1,
                high_vs_switching: g.2,
                high_vs_best_single: g.3,
                low_claim_met,
                high_claim_met,
            },
        }
    }

    fn __str__(&self) -> String {
        self.inner.to_string()
    }

    fn __repr__(&self) -> String {
        let v = &self.inner;
        format!(
            "Verdict(scenario={:?}, window_s={:?}, low_vs_switching={:?}, low_vs_best_single={:?}, high_vs_switching={:?}, high_vs_best_single={:?}, low_claim_met={}, high_claim_met={})",
            v.scenario,
            v.window_s,
            v.low_vs_switching,
            v.low_vs_best_single,
            v.high_vs_switching,
            v.high_vs_best_single,
            crate::estimate::py_bool(v.low_claim_met),
            crate::estimate::py_bool(v.high_claim_met),
        )
    }
}

/// The results of `reproduce`: the per-sensor table (Fig. 2) and the methods table (Fig. 3),
/// the summary, the configuration and the calibrations used.
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Debug)]
pub(crate) struct Study {
    inner: SimStudy,
    summary: String,
    elapsed: f64,
}

#[pymethods]
impl Study {
    /// Fig. 2's table, the CLI's per_sensor.csv: a dict of 1-D arrays `scenario`, `window_s`
    /// (s), `rate_deg_s` (deg/s), `sensor`, `estimator`, `rms_error_deg_s` (deg/s), `n` (trials
    /// that gave an estimate), `coverage95` (fraction of trials inside the 95 % interval the
    /// estimator states alone, its sensor's systematic budget included; NaN for the two-point
    /// difference and the tangential run-up).
    #[getter]
    fn per_sensor<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let rows = &self.inner.sensors;
        let d = PyDict::new(py);
        d.set_item("scenario", str_array(py, rows.iter().map(|r| r.scenario).collect())?)?;
        d.set_item(
            "window_s",
            rows.iter().map(|r| r.window_s).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item(
            "rate_deg_s",
            rows.iter().map(|r| r.rate_deg_s).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item("sensor", str_array(py, rows.iter().map(|r| r.sensor).collect())?)?;
        d.set_item("estimator", str_array(py, rows.iter().map(|r| r.estimator).collect())?)?;
        d.set_item(
            "rms_error_deg_s",
            rows.iter().map(|r| r.rms_error_deg_s).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item("n", rows.iter().map(|r| r.n as i64).collect::<Vec<_>>().into_pyarray(py))?;
        d.set_item(
            "coverage95",
            rows.iter().map(|r| r.coverage95).collect::<Vec<_>>().into_pyarray(py),
        )?;
        Ok(d)
    }

    /// Fig. 3's table, the CLI's methods.csv: a dict of 1-D arrays `scenario`, `window_s` (s),
    /// `rate_deg_s` (deg/s), `method`, `rms_error_deg_s` (deg/s; for `crlb` the root of the
    /// mean bound), `n`, `coverage95` (fraction of trials whose error lay inside the reported
    /// 95 % interval; NaN where a method reports no variance).
    #[getter]
    fn methods<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let rows = &self.inner.methods;
        let d = PyDict::new(py);
        d.set_item("scenario", str_array(py, rows.iter().map(|r| r.scenario).collect())?)?;
        d.set_item(
            "window_s",
            rows.iter().map(|r| r.window_s).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item(
            "rate_deg_s",
            rows.iter().map(|r| r.rate_deg_s).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item("method", str_array(py, rows.iter().map(|r| r.method).collect())?)?;
        d.set_item(
            "rms_error_deg_s",
            rows.iter().map(|r| r.rms_error_deg_s).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item("n", rows.iter().map(|r| r.n as i64).collect::<Vec<_>>().into_pyarray(py))?;
        d.set_item(
            "coverage95",
            rows.iter().map(|r| r.coverage95).collect::<Vec<_>>().into_pyarray(py),
        )?;
        Ok(d)
    }

    /// The summary (Markdown): the paper's claims beside the study's numbers, and the physics
    /// checks (the CLI's summary.md).
    #[getter]
    fn summary(&self) -> &str {
        &self.summary
    }

    /// The paper's claims against the study, one `Verdict` per scenario and window length (the
    /// lines of the summary's "Verdicts").
    #[getter]
    fn verdicts(&self) -> Vec<Verdict> {
        verdicts(&self.inner).into_iter().map(|inner| Verdict { inner }).collect()
    }

    /// Windows per point.
    #[getter]
    fn trials(&self) -> usize {
        self.inner.config.trials
    }

    /// The run seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.config.seed
    }

    /// The rates of the sweep, deg/s.
    #[getter]
    fn rates_deg_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.config.rates_deg_s.clone().into_pyarray(py)
    }

    /// The window lengths, s.
    #[getter]
    fn windows_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.config.windows_s.clone().into_pyarray(py)
    }

    /// The scenarios, by name.
    #[getter]
    fn scenarios(&self) -> Vec<&'static str> {
        self.inner.config.scenarios.iter().map(|&s| scenario_name(s)).collect()
    }

    /// The calibration used in each scenario, by scenario name.
    #[getter]
    fn calibrations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (s, c) in &self.inner.calibrations {
            d.set_item(scenario_name(*s), Calibration { inner: c.clone(), report: None })?;
        }
        Ok(d)
    }

    /// Wall-clock time of the run, s.
    #[getter]
    fn elapsed(&self) -> f64 {
        self.elapsed
    }

    /// Writes the CLI's five files into the directory `out` (created if missing):
    /// per_sensor.csv, methods.csv, fig2.png, fig3.png, summary.md; nothing is left there if
    /// any of them fails (`OSError`).
    fn write(&self, py: Python<'_>, out: PathBuf) -> PyResult<()> {
        py.detach(|| write_all(&self.inner, &self.summary, &out)).map_err(PyOSError::new_err)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let st = slf.get();
        let s = &st.inner;
        let c = &s.config;
        let config = (
            c.trials,
            c.seed,
            c.rates_deg_s.clone().into_pyarray(py),
            c.windows_s.clone().into_pyarray(py),
            c.runup_s,
            c.scenarios.iter().map(|&x| scenario_name(x)).collect::<Vec<_>>(),
        );
        let sensors: Vec<_> = s
            .sensors
            .iter()
            .map(|r| {
                (
                    r.scenario,
                    r.window_s,
                    r.rate_deg_s,
                    r.sensor,
                    r.estimator,
                    r.rms_error_deg_s,
                    r.n,
                    r.coverage95,
                )
            })
            .collect();
        let methods: Vec<_> = s
            .methods
            .iter()
            .map(|r| {
                (
                    r.scenario,
                    r.window_s,
                    r.rate_deg_s,
                    r.method,
                    r.rms_error_deg_s,
                    r.n,
                    r.coverage95,
                )
            })
            .collect();
        let mut cals = Vec::with_capacity(s.calibrations.len());
        for (sc, cal) in &s.calibrations {
            cals.push((scenario_name(*sc), calibration_state(py, cal)?));
        }
        let state = (config, sensors, methods, cals, st.summary.clone(), st.elapsed);
        pickle::reduce(slf.as_any(), state.into_pyobject(py)?.into_any())
    }

    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyAny>) -> PyResult<Self> {
        study_of(state)
    }

    fn __repr__(&self) -> String {
        let c = &self.inner.config;
        format!(
            "Study(trials={}, seed={}, rates={}, windows_s={:?}, scenarios={:?}, elapsed={:.1})",
            c.trials,
            c.seed,
            c.rates_deg_s.len(),
            c.windows_s,
            c.scenarios.iter().map(|&s| scenario_name(s)).collect::<Vec<_>>(),
            self.elapsed
        )
    }
}

type StudyConfigState<'py> = (usize, u64, Bound<'py, PyAny>, Bound<'py, PyAny>, f64, Vec<String>);
type SensorRowState = (String, f64, f64, String, String, f64, usize, f64);
type MethodRowState = (String, f64, f64, String, f64, usize, f64);
type StudyState<'py> = (
    StudyConfigState<'py>,
    Vec<SensorRowState>,
    Vec<MethodRowState>,
    Vec<(String, Bound<'py, PyAny>)>,
    String,
    f64,
);

fn study_of(state: &Bound<'_, PyAny>) -> PyResult<Study> {
    use ratefuse_sim::experiment::{MethodRow, SensorRow, StudyConfig};
    let (config, sensors, methods, cals, summary, elapsed): StudyState<'_> = state.extract()?;
    let (trials, seed, rates, windows, runup_s, scenarios) = config;
    let scenario = |name: &str| scenario_arg(name).map_err(|_| bad_state("Study"));
    let config = StudyConfig {
        trials,
        seed,
        rates_deg_s: floats_of(&rates)?,
        windows_s: floats_of(&windows)?,
        runup_s,
        scenarios: scenarios.iter().map(|n| scenario(n)).collect::<PyResult<_>>()?,
    };
    let sensors = sensors
        .into_iter()
        .map(|(sc, window_s, rate_deg_s, sensor, estimator, rms_error_deg_s, n, coverage95)| {
            SensorRow {
                scenario: intern_name(&sc),
                window_s,
                rate_deg_s,
                sensor: intern_name(&sensor),
                estimator: intern_name(&estimator),
                rms_error_deg_s,
                n,
                coverage95,
            }
        })
        .collect();
    let methods = methods
        .into_iter()
        .map(|(sc, window_s, rate_deg_s, method, rms_error_deg_s, n, coverage95)| MethodRow {
            scenario: intern_name(&sc),
            window_s,
            rate_deg_s,
            method: intern_name(&method),
            rms_error_deg_s,
            n,
            coverage95,
        })
        .collect();
    let mut calibrations = Vec::with_capacity(cals.len());
    for (name, cal) in &cals {
        calibrations.push((scenario(name)?, calibration_of(cal)?));
    }
    let inner = SimStudy { config, sensors, methods, calibrations };
    Ok(Study { inner, summary, elapsed })
}

/// Redoes the paper's study (Fig. 2 and Fig. 3), as `ratefuse reproduce` does: for each
/// scenario (`random_only`, `with_systematic`), window length (1, 0.1, 0.01 s) and rate of a
/// log-spaced sweep from 1e-3 to 1e3 deg/s (13 rates; 7 with `quick=True`), `trials`
/// independent windows (default 1000, or 200 with `quick`) through every estimator and
/// method. Deterministic for a `seed`, whatever the thread count. The GIL is released while it
/// runs (on all cores); it cannot be interrupted.
///
/// Returns a `Study` (its `per_sensor` and `methods` tables in deg/s, its `summary`); with
/// `out`, also writes the CLI's five files into that directory. `stand`: the stand profile's
/// path, by default the built-in one.
// the text signature shows `ratefuse_sim::defaults::SEED`, which the signature cannot (pyo3
// renders a const as `...`); python/tests/test_study.py checks the two agree
#[pyfunction]
#[pyo3(
    signature = (trials = None, seed = None, quick = false, stand = None, out = None),
    text_signature = "(trials=None, seed=20190301, quick=False, stand=None, out=None)"
)]
pub(crate) fn reproduce(
    py: Python<'_>,
    trials: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    quick: bool,
    stand: Option<PathBuf>,
    out: Option<PathBuf>,
) -> PyResult<Study> {
    let n = match trials.filter(|t| !t.is_none()) {
        None => None,
        Some(t) => {
            let n = non_negative_int(t, "trials")?;
            if n == 0 {
                return Err(PyValueError::new_err("trials must be at least 1, got 0"));
            }
            Some(usize::try_from(n).map_err(|_| {
                PyValueError::new_err(format!("trials = {n} is more than this machine can index"))
            })?)
        }
    };
    let seed = seed.map_or(Ok(defaults::SEED), |s| non_negative_int(s, "seed"))?;
    let profile = load_stand(stand.as_deref())?;
    let cfg = study_config(n, seed, quick);
    let mut command = String::from("ratefuse.reproduce(");
    let mut args = Vec::new();
    if let Some(n) = n {
        args.push(format!("trials={n}"));
    }
    args.push(format!("seed={seed}"));
    if quick {
        args.push("quick=True".to_owned());
    }
    if let Some(s) = &stand {
        args.push(format!("stand={:?}", s.display().to_string()));
    }
    command.push_str(&args.join(", "));
    command.push(')');
    let (study, elapsed) = py.detach(|| {
        let t0 = Instant::now();
        let study = run_study(&profile, &cfg, &|| {});
        (study, t0.elapsed().as_secs_f64())
    });
    let study = study.map_err(PyValueError::new_err)?;
    let summary = summary_md(&study, &command, elapsed);
    let result = Study { inner: study, summary, elapsed };
    if let Some(dir) = out {
        result.write(py, dir)?;
    }
    Ok(result)
}
