//! Wide logs from Python: `read_recording(path, columns=..., units=..., ...)` and
//! `recording_from_columns(data, columns=..., ...)` (a mapping of column name to 1-D array;
//! `ratefuse.recording_from_dataframe` hands it a pandas DataFrame's columns). The column map
//! is `ratefuse_sim::wide::ColumnMap`, given as the path of its TOML file or as dicts with the
//! TOML's keys; the conversions and checks are the simulator's.

// pyo3 hands path arguments over as owned `PathBuf`s
#![allow(clippy::needless_pass_by_value)]

use std::collections::BTreeMap;
use std::path::PathBuf;

use numpy::{PyArrayDescrMethods, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyMapping};
use ratefuse_sim::wide::{Column, ColumnMap, Spec};
use serde::de::DeserializeOwned;

use crate::convert::check_fits_i64;
use crate::sim::{Recording, config_err, non_negative_int, recording_err, to_json, type_name};

/// The column map's keys other than its three tables (`read_recording`'s keyword arguments).
pub(crate) struct MapKeys<'a, 'py> {
    pub(crate) units: Option<&'a Bound<'py, PyAny>>,
    pub(crate) steps: Option<&'a Bound<'py, PyAny>>,
    pub(crate) counts_per_revolution: Option<&'a Bound<'py, PyAny>>,
    pub(crate) radius_m: Option<f64>,
    pub(crate) profile: Option<String>,
    pub(crate) gravity_m_s2: Option<f64>,
    pub(crate) delimiter: Option<String>,
    pub(crate) decimal: Option<String>,
    pub(crate) header_line: Option<u64>,
    pub(crate) skip_after_header: Option<u64>,
    pub(crate) encoder_wrap: Option<f64>,
    pub(crate) missing: Option<Vec<String>>,
    pub(crate) metadata: Option<BTreeMap<String, String>>,
}

impl MapKeys<'_, '_> {
    /// The name of the first argument given, if any.
    fn first_given(&self) -> Option<&'static str> {
        [
            ("units", self.units.is_some()),
            ("steps", self.steps.is_some()),
            ("counts_per_revolution", self.counts_per_revolution.is_some()),
            ("radius_m", self.radius_m.is_some()),
            ("profile", self.profile.is_some()),
            ("gravity_m_s2", self.gravity_m_s2.is_some()),
            ("delimiter", self.delimiter.is_some()),
            ("decimal", self.decimal.is_some()),
            ("header_line", self.header_line.is_some()),
            ("skip_after_header", self.skip_after_header.is_some()),
            ("encoder_wrap", self.encoder_wrap.is_some()),
            ("missing", self.missing.is_some()),
            ("metadata", self.metadata.is_some()),
        ]
        .into_iter()
        .find_map(|(name, given)| given.then_some(name))
    }
}

/// One of the map's tables from a dict.
fn table<T: DeserializeOwned + Default>(ob: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<T> {
    let Some(ob) = ob.filter(|o| !o.is_none()) else { return Ok(T::default()) };
    if ob.cast::<PyMapping>().is_err() {
        return Err(PyTypeError::new_err(format!("{name} must be a dict, not {}", type_name(ob))));
    }
    serde_json::from_value(to_json(ob, name)?)
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))
}

/// The column map of `columns` (a dict, the `[columns]` table, with `keys`; or the path of a
/// map TOML file, alone); `None` without one (the long format).
pub(crate) fn column_map(
    columns: Option<&Bound<'_, PyAny>>,
    keys: &MapKeys<'_, '_>,
) -> PyResult<Option<ColumnMap>> {
    let Some(columns) = columns.filter(|c| !c.is_none()) else {
        return match keys.first_given() {
            None => Ok(None),
            Some(name) => Err(PyValueError::new_err(format!(
                "{name} is given without columns: a wide log needs its column map (columns=)"
            ))),
        };
    };
    if columns.cast::<PyMapping>().is_err() {
        let path: PathBuf = columns.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "columns must be a dict (e.g. {{'time': 't_ms', 'gyro': 'rate'}}) or the path of \
                 a column map TOML file, not {}",
                type_name(columns)
            ))
        })?;
        if let Some(name) = keys.first_given() {
            return Err(PyValueError::new_err(format!(
                "{name} is given with a column map file ({}): put it in the file, or give \
                 columns as a dict",
                path.display()
            )));
        }
        return ColumnMap::load(&path).map(Some).map_err(|e| config_err(&e));
    }
    let counts_per_revolution = match keys.counts_per_revolution {
        Some(c) => non_negative_int(c, "counts_per_revolution")?,
        None => {
            return Err(PyValueError::new_err(
                "counts_per_revolution is required with a column map (the encoder's counts per \
                 revolution)",
            ));
        }
    };
    let radius_m = keys.radius_m.ok_or_else(|| {
        PyValueError::new_err(
            "radius_m is required with a column map (the accelerometers' radius, m)",
        )
    })?;
    let spec = Spec {
        columns: table(Some(columns), "columns")?,
        units: table(keys.units, "units")?,
        steps: table(keys.steps, "steps")?,
        counts_per_revolution,
        radius_m,
        profile: keys.profile.clone().unwrap_or_default(),
        gravity_m_s2: keys.gravity_m_s2,
        delimiter: keys.delimiter.clone(),
        decimal: keys.decimal.clone(),
        header_line: keys.header_line,
        skip_after_header: keys.skip_after_header,
        encoder_wrap: keys.encoder_wrap,
        missing: keys.missing.clone().unwrap_or_default(),
        metadata: keys.metadata.clone().unwrap_or_default(),
    };
    ColumnMap::from_spec(&spec, "the column map")
        .map(Some)
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// A column as numbers: integers (int64) or floats (NaN: no sample).
enum Owned {
    Ints(Vec<i64>),
    Floats(Vec<f64>),
    /// numpy's datetime64, as ns since the epoch (NaT: `i64::MIN`).
    DateTimes(Vec<i64>),
}

fn column_values(ob: &Bound<'_, PyAny>, name: &str) -> PyResult<Owned> {
    let py = ob.py();
    let np = py.import("numpy")?;
    let a = np.call_method1("asarray", (ob,))?;
    let a = a.cast::<numpy::PyUntypedArray>().map_err(|_| {
        PyTypeError::new_err(format!("column {name:?} cannot be converted to an array"))
    })?;
    if a.ndim() != 1 {
        return Err(PyValueError::new_err(format!(
            "column {name:?} must be 1-D, got {} dimensions",
            a.ndim()
        )));
    }
    let kind = a.dtype().kind();
    match kind {
        b'i' | b'u' => {
            check_fits_i64(a.as_any(), name, a.shape())?;
            let v = a.call_method1("astype", ("int64",))?;
            let v = v.cast::<numpy::PyArray1<i64>>()?.readonly();
            Ok(Owned::Ints(v.as_slice()?.to_vec()))
        }
        b'f' => {
            let v = a.call_method1("astype", ("float64",))?;
            let v = v.cast::<numpy::PyArray1<f64>>()?.readonly();
            Ok(Owned::Floats(v.as_slice()?.to_vec()))
        }
        b'M' => {
            // any unit to ns, then its integers (NaT is i64::MIN in every unit)
            let v =
                a.call_method1("astype", ("datetime64[ns]",))?.call_method1("view", ("int64",))?;
            let v = v.cast::<numpy::PyArray1<i64>>()?.readonly();
            Ok(Owned::DateTimes(v.as_slice()?.to_vec()))
        }
        _ => Err(PyTypeError::new_err(format!(
            "column {name:?} must hold numbers (integers, or floats with NaN for no sample) or \
             datetime64 (for units.time = \"datetime\"), got an array of dtype {}",
            a.dtype().str().map_or_else(|_| "?".to_owned(), |s| s.to_string())
        ))),
    }
}

/// A recording from a table of 1-D arrays through a column map (crates/sim/RECORDING.md,
/// "Wide logs"): `data` maps column names to arrays of one entry per row (integers, or floats
/// with NaN where a row has no sample of that sensor); only the columns the map names are read.
/// `columns`, `units`, `steps` and the keyword arguments are the map's keys, as for
/// `read_recording`. `name` names the table in errors (`data: gyro_code[17]: must be finite,
/// got inf`).
#[pyfunction]
#[pyo3(signature = (
    data,
    columns,
    units = None,
    steps = None,
    *,
    counts_per_revolution = None,
    radius_m = None,
    profile = None,
    gravity_m_s2 = None,
    delimiter = None,
    encoder_wrap = None,
    metadata = None,
    name = "data",
))]
pub(crate) fn recording_from_columns(
    py: Python<'_>,
    data: &Bound<'_, PyAny>,
    columns: &Bound<'_, PyAny>,
    units: Option<&Bound<'_, PyAny>>,
    steps: Option<&Bound<'_, PyAny>>,
    counts_per_revolution: Option<&Bound<'_, PyAny>>,
    radius_m: Option<f64>,
    profile: Option<String>,
    gravity_m_s2: Option<f64>,
    delimiter: Option<String>,
    encoder_wrap: Option<f64>,
    metadata: Option<BTreeMap<String, String>>,
    name: &str,
) -> PyResult<Recording> {
    let keys = MapKeys {
        units,
        steps,
        counts_per_revolution,
        radius_m,
        profile,
        gravity_m_s2,
        delimiter,
        decimal: None,
        header_line: None,
        skip_after_header: None,
        encoder_wrap,
        missing: None,
        metadata,
    };
    let Some(map) = column_map(Some(columns), &keys)? else {
        return Err(PyValueError::new_err("columns is required: the column map"));
    };
    let data = data.cast::<PyMapping>().map_err(|_| {
        PyTypeError::new_err(format!(
            "data must be a mapping of column names to arrays (a dict), not {}",
            type_name(data)
        ))
    })?;
    let wanted = map.column_names();
    let mut names = Vec::new();
    let mut values = Vec::new();
    for key in data.keys()?.iter() {
        if key.is_instance_of::<PyBool>() {
            continue;
        }
        let key_name = key.str()?.to_string();
        let value = if wanted.contains(&key_name.as_str()) {
            Some(column_values(&data.get_item(&key)?, &key_name)?)
        } else {
            None
        };
        names.push(key_name);
        values.push(value);
    }
    let table: Vec<(&str, Column<'_>)> = names
        .iter()
        .zip(&values)
        .map(|(n, v)| {
            let column = match v {
                Some(Owned::Ints(v)) => Column::Ints(v),
                Some(Owned::Floats(v)) => Column::Floats(v),
                Some(Owned::DateTimes(v)) => Column::DateTimes(v),
                None => Column::Floats(&[]),
            };
            (n.as_str(), column)
        })
        .collect();
    let inner = py.detach(|| map.from_columns(&table, name)).map_err(|e| recording_err(&e))?;
    warn_log_grid(py, &inner)?;
    Ok(Recording { inner })
}

/// `read_recording`'s wide path: the log at `path` through the map.
pub(crate) fn read_wide(py: Python<'_>, map: &ColumnMap, path: PathBuf) -> PyResult<Recording> {
    let inner = py.detach(|| map.read_csv(&path)).map_err(|e| recording_err(&e))?;
    warn_log_grid(py, &inner)?;
    Ok(Recording { inner })
}

/// A `UserWarning` where the log's encoder angle is coarser than a count
/// ([`ratefuse_sim::pipeline::log_grid_warning`]), as the CLI prints it.
pub(crate) fn warn_log_grid(py: Python<'_>, rec: &ratefuse_sim::Recording) -> PyResult<()> {
    if let Some(message) = ratefuse_sim::pipeline::log_grid_warning(rec) {
        let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
        py.import("warnings")?.call_method1("warn", (message, category, 3))?;
    }
    Ok(())
}
