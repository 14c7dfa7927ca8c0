"""ratefuse: maximum-likelihood angular rate of a precision rotary table, fused.

The numerical work happens in the Rust core (``ratefuse-core``); this package re-exports its
bindings (``ratefuse._native``) with numpy arrays in and out. Plots are in
:mod:`ratefuse.plotting` (needs the ``plot`` extra: ``pip install 'ratefuse[plot]'``).

The stand simulator, calibration and the study are bound from ``ratefuse-sim``:
:func:`simulate` and :func:`read_recording` give a :class:`Recording` (numpy arrays per sensor;
:meth:`Recording.to_csv` writes the CSV format of ``crates/sim/RECORDING.md``);
:func:`calibrate` gives a :class:`Calibration`; :func:`estimate` runs every estimator and method
over consecutive windows of a recording (with no calibration, :func:`study_calibration` of the
scenario the recording's metadata names, ``with_systematic`` when it names none);
:func:`reproduce` redoes the paper's study and gives a :class:`Study` whose tables
:func:`ratefuse.plotting.fig2` and :func:`ratefuse.plotting.fig3` draw. Units: rates passed in
are rad/s (the simulator is SI); the tables that come out have the columns of the command
line's CSV files, in deg/s as their names say (``rate_deg_s``, ...).

Every result and model class pickles (and ``copy.deepcopy``-s) to an equal object, numpy
arrays and NaN included, so results can be sent between processes.

Stand design sweeps: :func:`sweep` runs the study for every candidate stand of a grid of
stand-profile fields (here, or on a Dask cluster with ``client=``, the same table either way)
and gives a :class:`SweepResult` (a tidy table, the candidates that meet a specification).

Wide logs (a stand logger's row per tick and column per sensor, in its own units) are read
through a column map (``crates/sim/RECORDING.md``, "Wide logs"): ``read_recording(path,
columns=...)`` from a CSV file, :func:`recording_from_columns` from a dict of arrays and
:func:`recording_from_dataframe` from a pandas DataFrame.

Errors: ``ValueError`` (naming the argument) for values outside a function's domain — NaN or
infinite data, empty arrays, mismatched lengths, non-positive scales, or (naming the file, the
line and the field) a malformed recording, stand profile or calibration; ``TypeError`` for what
cannot be converted to real numbers (strings, objects, complex or boolean arrays); ``OSError``
for a file that cannot be read or written.
"""

from ratefuse._frames import recording_from_dataframe
from ratefuse._native import (
    MAX_COMPONENTS,
    MAX_SENSORS,
    AllanDeviation,
    AllanReadout,
    BatchEstimate,
    Calibration,
    CentripetalEstimate,
    EncoderCalibration,
    EncoderEstimate,
    FusedEstimate,
    GaussMixture,
    KalmanCV,
    MixtureFit,
    RateEstimate,
    Recording,
    ScaleFit,
    SensorCalibration,
    Stream,
    StreamTick,
    Study,
    SweepCalibration,
    SweepPlan,
    SweepTable,
    Systematic,
    UniformGauss,
    Verdict,
    __version__,
    allan_deviation,
    allan_readout,
    calibrate,
    estimate,
    fit_centripetal,
    fit_encoder,
    fit_encoder_batch,
    fit_gyro,
    fit_gyro_batch,
    fit_mixture,
    fit_scale_factor,
    fit_tangential,
    fuse,
    ls_slope,
    read_recording,
    recording_from_columns,
    reproduce,
    sample_mean_rate,
    scale_asymmetry,
    simulate,
    study_calibration,
)
from ratefuse._sweep import SweepResult, sweep

__all__ = [
    "MAX_COMPONENTS",
    "MAX_SENSORS",
    "AllanDeviation",
    "AllanReadout",
    "BatchEstimate",
    "Calibration",
    "CentripetalEstimate",
    "EncoderCalibration",
    "EncoderEstimate",
    "FusedEstimate",
    "GaussMixture",
    "KalmanCV",
    "MixtureFit",
    "RateEstimate",
    "Recording",
    "ScaleFit",
    "SensorCalibration",
    "Stream",
    "StreamTick",
    "Study",
    "SweepCalibration",
    "SweepPlan",
    "SweepResult",
    "SweepTable",
    "Systematic",
    "UniformGauss",
    "Verdict",
    "__version__",
    "allan_deviation",
    "allan_readout",
    "calibrate",
    "estimate",
    "fit_centripetal",
    "fit_encoder",
    "fit_encoder_batch",
    "fit_gyro",
    "fit_gyro_batch",
    "fit_mixture",
    "fit_scale_factor",
    "fit_tangential",
    "fuse",
    "ls_slope",
    "read_recording",
    "recording_from_columns",
    "recording_from_dataframe",
    "reproduce",
    "sample_mean_rate",
    "scale_asymmetry",
    "simulate",
    "study_calibration",
    "sweep",
]
