"""ratefuse: maximum-likelihood angular rate of a precision rotary table, fused.

The numerical work happens in the Rust core (``ratefuse-core``); this package re-exports its
bindings (``ratefuse._native``) with numpy arrays in and out. Plots are in
:mod:`ratefuse.plotting` (needs the ``plot`` extra: ``pip install 'ratefuse[plot]'``).

Errors: ``ValueError`` (naming the argument) for values outside a function's domain — NaN or
infinite data, empty arrays, mismatched lengths, non-positive scales; ``TypeError`` for what
cannot be converted to real numbers (strings, objects, complex or boolean arrays).
"""

from ratefuse._native import (
    MAX_COMPONENTS,
    MAX_SENSORS,
    AllanDeviation,
    AllanReadout,
    BatchEstimate,
    CentripetalEstimate,
    EncoderEstimate,
    FusedEstimate,
    GaussMixture,
    KalmanCV,
    MixtureFit,
    RateEstimate,
    ScaleFit,
    Systematic,
    UniformGauss,
    __version__,
    allan_deviation,
    allan_readout,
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
    sample_mean_rate,
    scale_asymmetry,
)

__all__ = [
    "MAX_COMPONENTS",
    "MAX_SENSORS",
    "AllanDeviation",
    "AllanReadout",
    "BatchEstimate",
    "CentripetalEstimate",
    "EncoderEstimate",
    "FusedEstimate",
    "GaussMixture",
    "KalmanCV",
    "MixtureFit",
    "RateEstimate",
    "ScaleFit",
    "Systematic",
    "UniformGauss",
    "__version__",
    "allan_deviation",
    "allan_readout",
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
    "sample_mean_rate",
    "scale_asymmetry",
]
