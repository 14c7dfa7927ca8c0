//! Stand design sweeps, over `ratefuse_sim::sweep`: the plan (grid, settings, specification),
//! one task's points, the local executor (rayon) and the assembled table.
//!
//! Every object that crosses processes pickles: `SweepPlan` as its grid file (TOML, the stand
//! inline, floats exact), `SweepCalibration` as its calibration TOML, a task's results as plain
//! tuples, `SweepTable` as its plan and points. The Python package's `ratefuse.sweep` builds a
//! plan here and runs it locally (`sweep_local`) or as tasks on a Dask cluster
//! (`sweep_calibration`, `sweep_points`, then `SweepTable.from_points`).

// pyo3 hands path arguments over as owned `PathBuf`s
#![allow(clippy::needless_pass_by_value)]

use std::path::{Path, PathBuf};
use std::time::Instant;

use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict, PyList, PyMapping, PyTuple};
use ratefuse_sim::calibration::Calibration as SimCalibration;
use ratefuse_sim::experiment::scenario_name;
use ratefuse_sim::sweep::{
    Axis, PointResult, SweepPlan as SimPlan, SweepResult, SweepSettings, candidate_calibration,
    run_local, run_points, value_text,
};

use crate::pickle::{self, bad_state};
use crate::sim::{config_err, load_stand, non_negative_int, scenario_arg, to_json};

fn field_err(e: &ratefuse_sim::FieldError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Runs `f` on a pool of `threads` threads, or on rayon's global pool.
fn on_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> PyResult<T> {
    match threads {
        None => Ok(f()),
        Some(0) => Err(PyValueError::new_err("threads must be at least 1, got 0")),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| PyOSError::new_err(format!("cannot start {n} threads: {e}")))?;
            Ok(pool.install(f))
        }
    }
}

/// A validated sweep: the candidates (the product of the grid's value lists, each applied to
/// the base stand profile and validated), the scenarios, windows and rates, the trials and
/// seed, and the specification (allowed fused RMS error, deg/s, per window and rate).
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Debug)]
pub(crate) struct SweepPlan {
    pub(crate) inner: SimPlan,
}

#[pymethods]
impl SweepPlan {
    /// `grid`: stand-profile field paths (`"gyro.sigma"`, `"encoder.interpolation"`,
    /// `"encoder.harmonics[0].amplitude_arcsec"`, ...) mapped to lists of values; `stand`: the
    /// base profile's path (the built-in default if None); `spec`: allowed fused RMS error,
    /// deg/s, shape `(windows, rates)`, NaN for no limit; the rest as `ratefuse reproduce`
    /// (defaults: both scenarios, windows 1, 0.1, 0.01 s, 13 rates from 1e-3 to 1e3 deg/s).
    /// Every candidate is built and validated here: a bad grid raises `ValueError` naming the
    /// field before anything runs.
    #[new]
    #[pyo3(signature = (grid, stand = None, spec = None, windows_s = None, rates_deg_s = None, scenarios = None, trials = None, seed = None, runup_s = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        grid: &Bound<'_, PyAny>,
        stand: Option<PathBuf>,
        spec: Option<Vec<Vec<f64>>>,
        windows_s: Option<Vec<f64>>,
        rates_deg_s: Option<Vec<f64>>,
        scenarios: Option<Vec<String>>,
        trials: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        runup_s: Option<f64>,
    ) -> PyResult<Self> {
        let map = grid.cast::<PyMapping>().map_err(|_| {
            PyTypeError::new_err(format!(
                "grid must be a mapping of field paths to lists of values, not {}",
                crate::sim::type_name(grid)
            ))
        })?;
        let mut axes = Vec::new();
        for item in map.items()?.iter() {
            let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
            let path: String = k.extract().map_err(|_| {
                PyTypeError::new_err("grid keys must be field paths (str)".to_owned())
            })?;
            if !(v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>()) {
                return Err(PyValueError::new_err(format!(
                    "grid.{path}: must be a list of values, got {}",
                    v.repr().map_or_else(|_| "?".to_owned(), |r| r.to_string())
                )));
            }
            let mut values = Vec::new();
            for (i, x) in v.try_iter()?.enumerate() {
                let at = format!("grid[{path:?}][{i}]");
                let json = to_json(&x?, &at)?;
                let value = toml::Value::try_from(&json)
                    .map_err(|e| PyValueError::new_err(format!("{at}: {e}")))?;
                values.push(value);
            }
            axes.push(Axis { path, values });
        }
        let mut settings = SweepSettings::default();
        if let Some(w) = windows_s {
            settings.windows_s = w;
        }
        if let Some(r) = rates_deg_s {
            settings.rates_deg_s = r;
        }
        if let Some(names) = scenarios {
            settings.scenarios = names.iter().map(|n| scenario_arg(n)).collect::<PyResult<_>>()?;
        }
        if let Some(t) = trials.filter(|t| !t.is_none()) {
            let n = non_negative_int(t, "trials")?;
            settings.trials = usize::try_from(n)
                .map_err(|_| PyValueError::new_err(format!("trials = {n} is too many")))?;
        }
        if let Some(s) = seed.filter(|s| !s.is_none()) {
            settings.seed = non_negative_int(s, "seed")?;
        }
        if let Some(r) = runup_s {
            settings.runup_s = r;
        }
        let base = load_stand(stand.as_deref())?;
        let inner = SimPlan::new(base, axes, settings, spec).map_err(|e| field_err(&e))?;
        Ok(Self { inner })
    }

    /// Loads a grid file (what `ratefuse sweep GRID.toml` reads); errors name the file, the
    /// line and the field.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let inner = py.detach(|| SimPlan::load(&path)).map_err(|e| config_err(&e))?;
        Ok(Self { inner })
    }

    /// Parses a grid file's text; a `stand` path in it is taken relative to `dir` (default the
    /// working directory).
    #[staticmethod]
    #[pyo3(signature = (text, source = "<string>", dir = None))]
    fn from_toml(text: &str, source: &str, dir: Option<PathBuf>) -> PyResult<Self> {
        let dir = dir.unwrap_or_else(|| PathBuf::from("."));
        let inner = SimPlan::from_toml_str(text, source, &dir).map_err(|e| config_err(&e))?;
        Ok(Self { inner })
    }

    /// The plan as a grid file (the stand inline); `SweepPlan.from_toml` reads it back equal.
    fn to_toml(&self) -> PyResult<String> {
        self.inner.to_toml_string().map_err(PyValueError::new_err)
    }

    /// The same plan with another trial count or seed.
    #[pyo3(signature = (trials = None, seed = None))]
    fn replace(
        &self,
        trials: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut inner = self.inner.clone();
        if let Some(t) = trials.filter(|t| !t.is_none()) {
            let n = non_negative_int(t, "trials")?;
            if n == 0 {
                return Err(PyValueError::new_err("trials must be at least 1, got 0"));
            }
            inner.settings.trials = usize::try_from(n)
                .map_err(|_| PyValueError::new_err(format!("trials = {n} is too many")))?;
        }
        if let Some(s) = seed.filter(|s| !s.is_none()) {
            inner.settings.seed = non_negative_int(s, "seed")?;
        }
        Ok(Self { inner })
    }

    /// Number of candidate stands.
    #[getter]
    fn candidates(&self) -> usize {
        self.inner.candidates.len()
    }

    /// The grid's field paths, in axis order (sorted).
    #[getter]
    fn paths(&self) -> Vec<String> {
        self.inner.axes.iter().map(|a| a.path.clone()).collect()
    }

    /// The scenarios, by name.
    #[getter]
    fn scenarios(&self) -> Vec<&'static str> {
        self.inner.settings.scenarios.iter().map(|&s| scenario_name(s)).collect()
    }

    /// The window lengths, s.
    #[getter]
    fn windows_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.settings.windows_s.clone().into_pyarray(py)
    }

    /// The rates, deg/s.
    #[getter]
    fn rates_deg_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.settings.rates_deg_s.clone().into_pyarray(py)
    }

    /// Windows per point.
    #[getter]
    fn trials(&self) -> usize {
        self.inner.settings.trials
    }

    /// The run seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.settings.seed
    }

    /// The specification, shape `(windows, rates)`, deg/s (NaN: no limit), or None.
    #[getter]
    fn spec<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        let s = self.inner.spec.as_ref()?;
        let (w, r) = (s.len(), s.first().map_or(0, Vec::len));
        let a = numpy::ndarray::Array2::from_shape_fn((w, r), |(i, j)| s[i][j]);
        Some(a.into_pyarray(py))
    }

    /// Number of points (candidates x scenarios x windows x rates).
    #[getter]
    fn points(&self) -> usize {
        self.inner.points().len()
    }

    /// `"path = value, ..."` of a candidate.
    fn label(&self, candidate: usize) -> PyResult<String> {
        self.check_candidate(candidate)?;
        Ok(self.inner.label(candidate))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let text = slf.get().inner.to_toml_string().map_err(PyValueError::new_err)?;
        pickle::reduce(slf.as_any(), text.into_pyobject(slf.py())?.into_any())
    }

    #[staticmethod]
    fn _from_state(state: &str) -> PyResult<Self> {
        let inner = SimPlan::from_toml_str(state, "<pickle>", Path::new("."))
            .map_err(|_| bad_state("SweepPlan"))?;
        Ok(Self { inner })
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        let s = &self.inner.settings;
        format!(
            "SweepPlan(candidates={}, paths={:?}, scenarios={:?}, windows_s={:?}, rates={}, trials={}, seed={}, spec={})",
            self.inner.candidates.len(),
            self.paths(),
            self.scenarios(),
            s.windows_s,
            s.rates_deg_s.len(),
            s.trials,
            s.seed,
            if self.inner.spec.is_some() { "yes" } else { "None" },
        )
    }
}

impl SweepPlan {
    fn check_candidate(&self, c: usize) -> PyResult<()> {
        if c < self.inner.candidates.len() {
            Ok(())
        } else {
            Err(PyValueError::new_err(format!(
                "candidate {c} is outside the sweep ({} candidates)",
                self.inner.candidates.len()
            )))
        }
    }
}

/// A candidate's calibration in one scenario, as a sweep task hands it to the tasks of its
/// points (it pickles as its calibration TOML, floats exact).
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Debug)]
pub(crate) struct SweepCalibration {
    inner: SimCalibration,
    candidate: usize,
    scenario: usize,
}

#[pymethods]
impl SweepCalibration {
    /// The candidate's index.
    #[getter]
    fn candidate(&self) -> usize {
        self.candidate
    }

    /// The scenario's index in the plan.
    #[getter]
    fn scenario(&self) -> usize {
        self.scenario
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let c = slf.get();
        let text = c.inner.to_toml_string().map_err(PyValueError::new_err)?;
        let state = (text, c.candidate, c.scenario).into_pyobject(slf.py())?;
        pickle::reduce(slf.as_any(), state.into_any())
    }

    #[staticmethod]
    fn _from_state(state: (String, usize, usize)) -> PyResult<Self> {
        let inner = SimCalibration::from_toml_str(&state.0, "<pickle>")
            .map_err(|_| bad_state("SweepCalibration"))?;
        Ok(Self { inner, candidate: state.1, scenario: state.2 })
    }

    fn __repr__(&self) -> String {
        format!("SweepCalibration(candidate={}, scenario={})", self.candidate, self.scenario)
    }
}

/// Candidate `candidate`'s calibration in scenario `scenario` (an index into
/// `plan.scenarios`): the encoder-mixture identification every point of the pair shares, from
/// a seed of its own. The GIL is released.
#[pyfunction]
pub(crate) fn sweep_calibration(
    py: Python<'_>,
    plan: &SweepPlan,
    candidate: usize,
    scenario: usize,
) -> PyResult<SweepCalibration> {
    let inner = py
        .detach(|| candidate_calibration(&plan.inner, candidate, scenario))
        .map_err(PyValueError::new_err)?;
    Ok(SweepCalibration { inner, candidate, scenario })
}

/// One point's result as a tuple: `((candidate, scenario, window, rate), seed, (fused RMS,
/// fused coverage, bound, gyro, encoder, centripetal, tangential RMS), n)`, indices and deg/s.
pub(crate) type PointState =
    ((usize, usize, usize, usize), u64, (f64, f64, f64, f64, f64, f64, f64), usize);

fn point_state(p: &PointResult) -> PointState {
    (
        (p.candidate, p.scenario, p.window, p.rate),
        p.seed,
        (
            p.fused_rms_deg_s,
            p.fused_coverage95,
            p.crlb_deg_s,
            p.gyro_rms_deg_s,
            p.encoder_rms_deg_s,
            p.centripetal_rms_deg_s,
            p.tangential_rms_deg_s,
        ),
        p.n,
    )
}

fn point_of(s: PointState) -> PointResult {
    let ((candidate, scenario, window, rate), seed, m, n) = s;
    PointResult {
        candidate,
        scenario,
        window,
        rate,
        seed,
        fused_rms_deg_s: m.0,
        fused_coverage95: m.1,
        crlb_deg_s: m.2,
        gyro_rms_deg_s: m.3,
        encoder_rms_deg_s: m.4,
        centripetal_rms_deg_s: m.5,
        tangential_rms_deg_s: m.6,
        n,
    }
}

/// Runs points `(window, rate)` (indices) of candidate `candidate` in scenario `scenario`: one
/// sweep task. `calibration`: that pair's `SweepCalibration` (made here if None); `threads`:
/// the task's rayon threads (rayon's global pool if None). Each point's seed comes from its
/// coordinates, so the results do not depend on how points are grouped into tasks. Returns one
/// tuple per point (plain values: they pickle). The GIL is released.
#[pyfunction]
#[pyo3(signature = (plan, candidate, scenario, points, calibration = None, threads = None))]
pub(crate) fn sweep_points(
    py: Python<'_>,
    plan: &SweepPlan,
    candidate: usize,
    scenario: usize,
    points: Vec<(usize, usize)>,
    calibration: Option<&SweepCalibration>,
    threads: Option<usize>,
) -> PyResult<Vec<PointState>> {
    if let Some(c) = calibration
        && (c.candidate, c.scenario) != (candidate, scenario)
    {
        return Err(PyValueError::new_err(format!(
            "calibration is candidate {}'s in scenario {}, not candidate {candidate}'s in \
             scenario {scenario}",
            c.candidate, c.scenario
        )));
    }
    let cal = calibration.map(|c| &c.inner);
    let out = py
        .detach(|| {
            on_threads(threads, || {
                run_points(&plan.inner, candidate, scenario, &points, cal, &|| {})
            })
        })?
        .map_err(PyValueError::new_err)?;
    Ok(out.iter().map(point_state).collect())
}

/// Runs the whole sweep here with rayon (`threads` threads, or all cores) and returns its
/// table. The GIL is released; it cannot be interrupted.
#[pyfunction]
#[pyo3(signature = (plan, threads = None, command = None))]
pub(crate) fn sweep_local(
    py: Python<'_>,
    plan: &SweepPlan,
    threads: Option<usize>,
    command: Option<String>,
) -> PyResult<SweepTable> {
    let (result, elapsed) = py.detach(|| {
        on_threads(threads, || {
            let t0 = Instant::now();
            let r = run_local(&plan.inner, &|| {});
            (r, t0.elapsed().as_secs_f64())
        })
    })?;
    let inner = result.map_err(PyValueError::new_err)?;
    Ok(SweepTable { inner, elapsed, command: command.unwrap_or_else(|| "ratefuse.sweep".into()) })
}

/// A finished sweep: its plan and one row per (candidate, scenario, window, rate), in that
/// order whatever order the points finished in.
#[pyclass(frozen, module = "ratefuse._native")]
#[derive(Clone, Debug)]
pub(crate) struct SweepTable {
    inner: SweepResult,
    elapsed: f64,
    command: String,
}

fn str_array(py: Python<'_>, values: Vec<String>) -> PyResult<Bound<'_, PyAny>> {
    let np = py.import(intern!(py, "numpy"))?;
    let kw = [(intern!(py, "dtype"), intern!(py, "str"))].into_py_dict(py)?;
    np.call_method(intern!(py, "asarray"), (PyList::new(py, values)?,), Some(&kw))
}

#[pymethods]
impl SweepTable {
    /// Assembles the results of a sweep's tasks (the tuples `sweep_points` returns, in any
    /// order) into its table; `ValueError` if a point is missing, given twice or outside the
    /// plan.
    #[staticmethod]
    #[pyo3(signature = (plan, points, elapsed = f64::NAN, command = None))]
    fn from_points(
        plan: &SweepPlan,
        points: Vec<PointState>,
        elapsed: f64,
        command: Option<String>,
    ) -> PyResult<Self> {
        let points = points.into_iter().map(point_of).collect();
        let inner =
            SweepResult::from_points(plan.inner.clone(), points).map_err(PyValueError::new_err)?;
        Ok(Self { inner, elapsed, command: command.unwrap_or_else(|| "ratefuse.sweep".into()) })
    }

    /// The plan that was run.
    #[getter]
    fn plan(&self) -> SweepPlan {
        SweepPlan { inner: self.inner.plan.clone() }
    }

    /// The tidy table: a dict of 1-D arrays, one row per (candidate, scenario, window, rate):
    /// `candidate`, one column per grid path (float64 where every value is a number, else
    /// str), `scenario`, `window_s`, `rate_deg_s`, `fused_rms_deg_s`, `fused_coverage95`,
    /// `crlb_deg_s`, `gyro_rms_deg_s`, `encoder_rms_deg_s`, `centripetal_rms_deg_s`,
    /// `tangential_rms_deg_s` (deg/s; the sensors' ML estimates, the tangential one after its
    /// run-up), `n`, `spec_deg_s` (NaN: no limit), `meets_spec` (bool), `seed` (uint64).
    #[getter]
    fn table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = &self.inner;
        let plan = &r.plan;
        let st = &plan.settings;
        let pts = &r.points;
        let d = PyDict::new(py);
        let f = |g: &dyn Fn(&PointResult) -> f64| pts.iter().map(g).collect::<Vec<f64>>();
        d.set_item(
            "candidate",
            pts.iter().map(|p| p.candidate as i64).collect::<Vec<_>>().into_pyarray(py),
        )?;
        for (k, a) in plan.axes.iter().enumerate() {
            let numeric =
                a.values.iter().all(|v| v.as_float().is_some() || v.as_integer().is_some());
            if numeric {
                let col = f(&|p| {
                    let v = plan.values(p.candidate)[k];
                    v.as_float().unwrap_or_else(|| v.as_integer().map_or(f64::NAN, |i| i as f64))
                });
                d.set_item(&a.path, col.into_pyarray(py))?;
            } else {
                let col = pts.iter().map(|p| value_text(plan.values(p.candidate)[k])).collect();
                d.set_item(&a.path, str_array(py, col)?)?;
            }
        }
        d.set_item(
            "scenario",
            str_array(
                py,
                pts.iter().map(|p| scenario_name(st.scenarios[p.scenario]).to_owned()).collect(),
            )?,
        )?;
        d.set_item("window_s", f(&|p| st.windows_s[p.window]).into_pyarray(py))?;
        d.set_item("rate_deg_s", f(&|p| st.rates_deg_s[p.rate]).into_pyarray(py))?;
        d.set_item("fused_rms_deg_s", f(&|p| p.fused_rms_deg_s).into_pyarray(py))?;
        d.set_item("fused_coverage95", f(&|p| p.fused_coverage95).into_pyarray(py))?;
        d.set_item("crlb_deg_s", f(&|p| p.crlb_deg_s).into_pyarray(py))?;
        d.set_item("gyro_rms_deg_s", f(&|p| p.gyro_rms_deg_s).into_pyarray(py))?;
        d.set_item("encoder_rms_deg_s", f(&|p| p.encoder_rms_deg_s).into_pyarray(py))?;
        d.set_item("centripetal_rms_deg_s", f(&|p| p.centripetal_rms_deg_s).into_pyarray(py))?;
        d.set_item("tangential_rms_deg_s", f(&|p| p.tangential_rms_deg_s).into_pyarray(py))?;
        d.set_item("n", pts.iter().map(|p| p.n as i64).collect::<Vec<_>>().into_pyarray(py))?;
        d.set_item("spec_deg_s", f(&|p| plan.limit(p.window, p.rate)).into_pyarray(py))?;
        d.set_item(
            "meets_spec",
            pts.iter().map(|p| r.meets(p)).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item("seed", pts.iter().map(|p| p.seed).collect::<Vec<_>>().into_pyarray(py))?;
        Ok(d)
    }

    /// The candidates that meet the specification at every scenario, window and rate (all of
    /// them without a specification).
    #[getter]
    fn passing(&self) -> Vec<usize> {
        self.inner.passing()
    }

    /// Each candidate's largest ratio of fused RMS error to its limit (below 1: it meets the
    /// specification; NaN without one), in candidate order.
    #[getter]
    fn worst_margin<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        (0..self.inner.plan.candidates.len())
            .map(|c| self.inner.worst_margin(c))
            .collect::<Vec<_>>()
            .into_pyarray(py)
    }

    /// The summary (Markdown): what ran, each candidate's values and worst margin, and which
    /// candidates meet the specification.
    #[getter]
    fn summary(&self) -> String {
        self.inner.summary_md(&self.command, self.elapsed)
    }

    /// Wall-clock time of the run, s (NaN if not measured).
    #[getter]
    fn elapsed(&self) -> f64 {
        self.elapsed
    }

    /// The table as CSV text (the CLI's sweep.csv).
    fn csv(&self) -> String {
        self.inner.csv()
    }

    /// Writes the CLI's three files into the directory `out` (created if missing): sweep.csv,
    /// sweep.png, summary.md; nothing is left there if one of them fails (`OSError`).
    fn write(&self, py: Python<'_>, out: PathBuf) -> PyResult<()> {
        let summary = self.summary();
        py.detach(|| self.inner.write_all(&summary, &out)).map_err(PyOSError::new_err)
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let t = slf.get();
        let plan = t.inner.plan.to_toml_string().map_err(PyValueError::new_err)?;
        let points: Vec<PointState> = t.inner.points.iter().map(point_state).collect();
        let state = (plan, points, t.elapsed, t.command.clone()).into_pyobject(slf.py())?;
        pickle::reduce(slf.as_any(), state.into_any())
    }

    #[staticmethod]
    fn _from_state(state: (String, Vec<PointState>, f64, String)) -> PyResult<Self> {
        let plan = SweepPlan::_from_state(&state.0)?;
        let points = state.1.into_iter().map(point_of).collect();
        let inner =
            SweepResult::from_points(plan.inner, points).map_err(|_| bad_state("SweepTable"))?;
        Ok(Self { inner, elapsed: state.2, command: state.3 })
    }

    fn __repr__(&self) -> String {
        format!(
            "SweepTable(candidates={}, points={}, passing={:?}, elapsed={:.1})",
            self.inner.plan.candidates.len(),
            self.inner.points.len(),
            self.inner.passing(),
            self.elapsed
        )
    }
}
