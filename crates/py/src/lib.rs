//! `ratefuse._native`: the PyO3 bindings of ratefuse.
//!
//! Thin by design: every formula lives in `ratefuse-core` (the estimators) and `ratefuse-sim`
//! (the simulator, calibration and the study, bound in modules `sim` and `study`); this crate
//! converts Python objects to slices and back (module `convert`), releases the GIL around the
//! loops, and maps the core's and the simulator's errors to Python exceptions (`ValueError`
//! naming the argument, or the file, line and field; `TypeError` for what cannot be converted;
//! `OSError` for files that cannot be read or written). The Python package `ratefuse` (under
//! `python/`) re-exports these names.
//!
//! pyo3's `extension-module` feature is switched on by maturin (`pyproject.toml`), never here,
//! so `cargo test -p ratefuse-py` links against libpython and runs the unit tests.

use pyo3::prelude::*;

mod baselines;
mod convert;
mod estimate;
mod estimators;
mod laws;
mod pickle;
mod sim;
mod stream;
mod study;
mod sweep;
mod wide;

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MAX_COMPONENTS", laws::MAX_COMPONENTS)?;
    m.add("MAX_SENSORS", estimate::MAX_SENSORS)?;
    m.add_class::<laws::UniformGauss>()?;
    m.add_class::<laws::GaussMixture>()?;
    m.add_class::<laws::MixtureFit>()?;
    m.add_function(wrap_pyfunction!(laws::fit_mixture, m)?)?;
    m.add_class::<estimate::RateEstimate>()?;
    m.add_class::<estimate::Systematic>()?;
    m.add_class::<estimate::FusedEstimate>()?;
    m.add_function(wrap_pyfunction!(estimate::fuse, m)?)?;
    m.add_class::<estimators::BatchEstimate>()?;
    m.add_class::<estimators::EncoderEstimate>()?;
    m.add_class::<estimators::CentripetalEstimate>()?;
    m.add_function(wrap_pyfunction!(estimators::fit_gyro, m)?)?;
    m.add_function(wrap_pyfunction!(estimators::fit_gyro_batch, m)?)?;
    m.add_function(wrap_pyfunction!(estimators::fit_encoder, m)?)?;
    m.add_function(wrap_pyfunction!(estimators::fit_encoder_batch, m)?)?;
    m.add_function(wrap_pyfunction!(estimators::fit_centripetal, m)?)?;
    m.add_function(wrap_pyfunction!(estimators::fit_tangential, m)?)?;
    m.add_class::<baselines::KalmanCV>()?;
    m.add_class::<baselines::AllanDeviation>()?;
    m.add_class::<baselines::AllanReadout>()?;
    m.add_function(wrap_pyfunction!(baselines::allan_deviation, m)?)?;
    m.add_function(wrap_pyfunction!(baselines::allan_readout, m)?)?;
    m.add_function(wrap_pyfunction!(baselines::sample_mean_rate, m)?)?;
    m.add_function(wrap_pyfunction!(baselines::ls_slope, m)?)?;
    m.add_class::<baselines::ScaleFit>()?;
    m.add_function(wrap_pyfunction!(baselines::fit_scale_factor, m)?)?;
    m.add_function(wrap_pyfunction!(baselines::scale_asymmetry, m)?)?;
    m.add_class::<sim::Recording>()?;
    m.add_function(wrap_pyfunction!(sim::read_recording, m)?)?;
    m.add_function(wrap_pyfunction!(sim::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(wide::recording_from_columns, m)?)?;
    m.add_class::<study::SensorCalibration>()?;
    m.add_class::<study::EncoderCalibration>()?;
    m.add_class::<study::Calibration>()?;
    m.add_function(wrap_pyfunction!(study::calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_calibration, m)?)?;
    m.add_function(wrap_pyfunction!(study::estimate, m)?)?;
    m.add_class::<study::Verdict>()?;
    m.add_class::<study::Study>()?;
    m.add_function(wrap_pyfunction!(study::reproduce, m)?)?;
    m.add_class::<stream::Stream>()?;
    m.add_class::<stream::StreamTick>()?;
    m.add_class::<sweep::SweepPlan>()?;
    m.add_class::<sweep::SweepCalibration>()?;
    m.add_class::<sweep::SweepTable>()?;
    m.add_function(wrap_pyfunction!(sweep::sweep_calibration, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_points, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_local, m)?)?;
    Ok(())
}
