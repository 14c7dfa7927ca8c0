"""Type stubs of the extension module ``ratefuse._native`` (checked by mypy's stubtest)."""

import os
from collections.abc import Mapping, Sequence
from typing import Any, ClassVar, Literal, final, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray
from typing_extensions import Self, TypeAlias, disjoint_base

# pyo3 classes are final except RateEstimate, a disjoint base (PEP 800) that estimators extend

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
    "reproduce",
    "sample_mean_rate",
    "scale_asymmetry",
    "simulate",
    "study_calibration",
    "sweep_calibration",
    "sweep_local",
    "sweep_points",
]

__version__: str
MAX_COMPONENTS: int
MAX_SENSORS: int

_Path: TypeAlias = str | os.PathLike[str]
_Estimate: TypeAlias = RateEstimate | tuple[float, float] | None
_Budget: TypeAlias = Systematic | tuple[float, float] | tuple[float, float, float] | None
_VarianceSource: TypeAlias = Literal["observed", "expected", "closed_form"]

@final
class UniformGauss:
    """The uniform(+-half_width) + Gaussian(sigma) error law of a digital gyro or accelerometer."""

    def __new__(cls, half_width: float) -> UniformGauss: ...
    @property
    def half_width(self) -> float: ...
    @overload
    def logpdf(self, e: float, sigma: float) -> float: ...  # type: ignore[overload-overlap, unused-ignore]
    @overload
    def logpdf(self, e: ArrayLike, sigma: ArrayLike) -> NDArray[np.float64]: ...
    @overload
    def fisher_information(self, sigma: float) -> float: ...  # type: ignore[overload-overlap, unused-ignore]
    @overload
    def fisher_information(self, sigma: ArrayLike) -> NDArray[np.float64]: ...

@final
class GaussMixture:
    """A Gaussian mixture of 1 to MAX_COMPONENTS components (the encoder's error law)."""

    def __new__(cls, weights: ArrayLike, means: ArrayLike, sigmas: ArrayLike) -> GaussMixture: ...
    @staticmethod
    def fit(
        samples: ArrayLike,
        max_components: int = 5,
        weights: ArrayLike | None = None,
        *,
        max_iter: int = 500,
        tol: float = 1e-10,
    ) -> GaussMixture: ...
    @property
    def weights(self) -> NDArray[np.float64]: ...
    @property
    def means(self) -> NDArray[np.float64]: ...
    @property
    def sigmas(self) -> NDArray[np.float64]: ...
    @property
    def n_components(self) -> int: ...
    @property
    def mean(self) -> float: ...
    @property
    def variance(self) -> float: ...
    def __len__(self) -> int: ...
    @overload
    def logpdf(self, e: float, scale: float = 1.0) -> float: ...  # type: ignore[overload-overlap, unused-ignore]
    @overload
    def logpdf(self, e: ArrayLike, scale: ArrayLike = 1.0) -> NDArray[np.float64]: ...
    @overload
    def fisher_information(self, scale: float = 1.0) -> float: ...  # type: ignore[overload-overlap, unused-ignore]
    @overload
    def fisher_information(self, scale: ArrayLike = 1.0) -> NDArray[np.float64]: ...

@final
class MixtureFit:
    """A mixture fitted by EM, with its diagnostics."""

    @property
    def mixture(self) -> GaussMixture: ...
    @property
    def loglike(self) -> float: ...
    @property
    def bic(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def converged(self) -> bool: ...
    @property
    def n_components(self) -> int: ...

def fit_mixture(
    samples: ArrayLike,
    max_components: int = 5,
    weights: ArrayLike | None = None,
    *,
    components: int | None = None,
    max_iter: int = 500,
    tol: float = 1e-10,
) -> MixtureFit: ...

@disjoint_base
class RateEstimate:
    """A rate estimate with its standard error, the solver's diagnostics and how it was obtained."""

    def __new__(
        cls,
        rate: float,
        std_err: float,
        sigma: float | None = None,
        loglike: float | None = None,
        converged: bool = True,
        iterations: int = 0,
        *,
        variance_source: _VarianceSource = "observed",
        scale_collapsed: bool = False,
        not_identifiable: bool = False,
        scale_fixed: bool = False,
        uninformative: bool = False,
        not_steady: bool = False,
    ) -> Self: ...
    @property
    def rate(self) -> float: ...
    @property
    def std_err(self) -> float: ...
    @property
    def variance(self) -> float: ...
    @property
    def sigma(self) -> float: ...
    @property
    def loglike(self) -> float: ...
    @property
    def converged(self) -> bool: ...
    @property
    def iterations(self) -> int: ...
    @property
    def fallback(self) -> bool: ...
    @property
    def scale_collapsed(self) -> bool: ...
    @property
    def not_identifiable(self) -> bool: ...
    @property
    def scale_fixed(self) -> bool: ...
    @property
    def uninformative(self) -> bool: ...
    @property
    def not_steady(self) -> bool: ...
    @property
    def variance_source(self) -> _VarianceSource: ...
    def conf_int(self, level: float = 0.95) -> tuple[float, float]: ...

@final
class Systematic:
    """A sensor's systematic error budget in rate units."""

    def __new__(
        cls, bias: float = 0.0, scale: float = 0.0, inv_rate: float = 0.0
    ) -> Systematic: ...
    @property
    def bias(self) -> float: ...
    @property
    def scale(self) -> float: ...
    @property
    def inv_rate(self) -> float: ...
    def variance_at(self, rate: float) -> float: ...

@final
class FusedEstimate:
    """The inverse-variance fusion of per-sensor estimates."""

    @property
    def rate(self) -> float: ...
    @property
    def variance(self) -> float: ...
    @property
    def std_err(self) -> float: ...
    @property
    def weights(self) -> NDArray[np.float64]: ...
    @property
    def used(self) -> int: ...
    @property
    def chi2(self) -> float: ...
    def conf_int(self, level: float = 0.95) -> tuple[float, float]: ...

def fuse(
    estimates: list[_Estimate] | tuple[_Estimate, ...],
    systematic: list[_Budget] | tuple[_Budget, ...] | None = None,
) -> FusedEstimate: ...

@final
class KalmanCV:
    """A constant-velocity Kalman filter on [angle, rate]."""

    def __new__(cls, theta0: float, omega0: float, p0: ArrayLike, q: float) -> KalmanCV: ...
    @property
    def angle(self) -> float: ...
    @property
    def rate(self) -> float: ...
    @property
    def rate_variance(self) -> float: ...
    @property
    def state(self) -> NDArray[np.float64]: ...
    @property
    def covariance(self) -> NDArray[np.float64]: ...
    def predict(self, dt: float) -> None: ...
    def update_angle(self, theta: float, r: float) -> None: ...
    def update_rate(self, omega: float, r: float) -> None: ...
    def filter(
        self, dt: ArrayLike, z: ArrayLike, r: ArrayLike, is_rate: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...

@final
class AllanReadout:
    """Read-outs of an Allan-deviation curve."""

    @property
    def arw(self) -> float: ...
    @property
    def bias_instability(self) -> float: ...
    @property
    def tau_min(self) -> float: ...

@final
class AllanDeviation:
    """Overlapping Allan deviations at tau = m * tau0."""

    @property
    def tau(self) -> NDArray[np.float64]: ...
    @property
    def adev(self) -> NDArray[np.float64]: ...
    @property
    def terms(self) -> NDArray[np.int64]: ...
    def readout(self) -> AllanReadout: ...
    def __len__(self) -> int: ...

def allan_deviation(y: ArrayLike, tau0: float, m: ArrayLike | None = None) -> AllanDeviation: ...
def allan_readout(tau: ArrayLike, adev: ArrayLike) -> AllanReadout: ...
def sample_mean_rate(samples: ArrayLike, scale: float = 1.0, bias: float = 0.0) -> RateEstimate: ...
def ls_slope(times: ArrayLike, angles: ArrayLike) -> RateEstimate: ...

@final
class ScaleFit:
    """A weighted least-squares scale-factor fit y = bias + scale * g."""

    @property
    def scale(self) -> float: ...
    @property
    def scale_se(self) -> float: ...
    @property
    def bias(self) -> float: ...
    @property
    def bias_se(self) -> float: ...
    @property
    def cov_bias_scale(self) -> float: ...
    @property
    def chi2(self) -> float: ...
    @property
    def dof(self) -> int: ...
    @property
    def nonlinearity_ppm(self) -> float: ...

def fit_scale_factor(
    g: ArrayLike, y: ArrayLike, variance: ArrayLike, bias: float | None = None
) -> ScaleFit: ...
def scale_asymmetry(cw: ScaleFit, ccw: ScaleFit) -> tuple[float, float]: ...

# The per-sensor ML estimators.

@final
class EncoderEstimate(RateEstimate):
    """The encoder's estimate: the rate (``sigma`` is the mixture scale lambda) and the angle."""

    @property
    def offset(self) -> float: ...
    @property
    def offset_std_err(self) -> float: ...
    @property
    def scale(self) -> float: ...
    @property
    def time(self) -> float: ...
    @property
    def first_count(self) -> int: ...
    @property
    def ls_rate(self) -> float: ...

@final
class CentripetalEstimate(RateEstimate):
    """The centripetal accelerometer's rate and the acceleration it came from."""

    @property
    def acceleration(self) -> float: ...
    @property
    def acceleration_std_err(self) -> float: ...

@final
class BatchEstimate:
    """Per-window results of a batched fit, one entry per row."""

    @property
    def rate(self) -> NDArray[np.float64]: ...
    @property
    def std_err(self) -> NDArray[np.float64]: ...
    @property
    def sigma(self) -> NDArray[np.float64]: ...
    @property
    def loglike(self) -> NDArray[np.float64]: ...
    @property
    def converged(self) -> NDArray[np.bool_]: ...
    @property
    def iterations(self) -> NDArray[np.int64]: ...
    @property
    def fallback(self) -> NDArray[np.bool_]: ...
    @property
    def scale_collapsed(self) -> NDArray[np.bool_]: ...
    @property
    def not_identifiable(self) -> NDArray[np.bool_]: ...
    @property
    def scale_fixed(self) -> NDArray[np.bool_]: ...
    @property
    def variance_source(self) -> list[_VarianceSource]: ...
    @property
    def offset(self) -> NDArray[np.float64] | None: ...
    def __len__(self) -> int: ...

def fit_gyro(
    samples: ArrayLike,
    half_width: float,
    scale: float = 1.0,
    bias: float = 0.0,
    *,
    sigma: float | None = None,
    fix_sigma: bool = False,
    sigma_rel_err: float | None = None,
) -> RateEstimate: ...
def fit_gyro_batch(
    samples: ArrayLike,
    half_width: float,
    scale: float = 1.0,
    bias: float = 0.0,
    *,
    sigma: float | None = None,
    fix_sigma: bool = False,
    warm_start: bool = False,
    sigma_rel_err: float | None = None,
) -> BatchEstimate: ...
def fit_encoder(
    times: ArrayLike,
    angles: ArrayLike,
    mixture: GaussMixture,
    counts_per_rad: float = 1.0,
    *,
    scale: float | None = 1.0,
    fix_scale: bool = False,
) -> EncoderEstimate:
    """The encoder's rate (rad/s) by ML. `angles`: integer counts (any integer dtype, fitted
    exactly) or float angles in any unit (any float dtype; `mixture` in that unit too);
    `counts_per_rad`: the angles' units per radian (default 1: float angles in radians;
    180/pi for degrees). Float angles are taken relative to the first before any scaling;
    whole numbers as floats give the integer path's answer. NaN or infinite angles are a
    ValueError, other dtypes (bool, complex, str, object) a TypeError."""

def fit_encoder_batch(
    times: ArrayLike,
    angles: ArrayLike,
    mixture: GaussMixture,
    counts_per_rad: float = 1.0,
    *,
    scale: float | None = 1.0,
    fix_scale: bool = False,
    warm_start: bool = False,
) -> BatchEstimate:
    """`fit_encoder` over one window per row of the 2-D `angles` (integer counts or float
    angles)."""

def fit_centripetal(
    samples: ArrayLike,
    half_width: float,
    radius: float,
    scale: float = 1.0,
    bias: float = 0.0,
    *,
    pilot_rate: float | None = None,
    sigma: float | None = None,
    fix_sigma: bool = False,
) -> CentripetalEstimate: ...
def fit_tangential(
    samples: ArrayLike,
    half_width: float,
    radius: float,
    scale: float = 1.0,
    bias: float = 0.0,
    *,
    sigma: float | None = None,
    fix_sigma: bool = False,
) -> RateEstimate: ...

# The simulator, calibration and the study (over ratefuse-sim). Rates given to these are in
# rad/s; the tables they return are in deg/s, as their column names say.

_Motion: TypeAlias = Mapping[str, object]

@final
class Recording:
    """Per-sensor sample streams of the stand with their metadata (times in s, encoder counts,
    gyro in rad/s, accelerometers in m/s^2)."""

    def __new__(
        cls,
        counts_per_revolution: int,
        radius: float,
        *,
        encoder_times: ArrayLike | None = None,
        encoder_counts: ArrayLike | None = None,
        gyro_times: ArrayLike | None = None,
        gyro: ArrayLike | None = None,
        centripetal_times: ArrayLike | None = None,
        centripetal: ArrayLike | None = None,
        tangential_times: ArrayLike | None = None,
        tangential: ArrayLike | None = None,
        profile: str = "",
        metadata: dict[str, str] | None = None,
    ) -> Recording: ...
    @property
    def encoder_times(self) -> NDArray[np.float64]: ...
    @property
    def encoder_counts(self) -> NDArray[np.int64]: ...
    @property
    def encoder_angles(self) -> NDArray[np.float64]: ...
    @property
    def gyro_times(self) -> NDArray[np.float64]: ...
    @property
    def gyro(self) -> NDArray[np.float64]: ...
    @property
    def centripetal_times(self) -> NDArray[np.float64]: ...
    @property
    def centripetal(self) -> NDArray[np.float64]: ...
    @property
    def tangential_times(self) -> NDArray[np.float64]: ...
    @property
    def tangential(self) -> NDArray[np.float64]: ...
    @property
    def counts_per_revolution(self) -> int: ...
    @property
    def radius(self) -> float: ...
    @property
    def profile(self) -> str: ...
    @property
    def metadata(self) -> dict[str, str]: ...
    def to_csv(self, path: _Path) -> None: ...
    def __eq__(self, value: object, /) -> bool: ...
    def __ne__(self, value: object, /) -> bool: ...
    __hash__: ClassVar[None]  # type: ignore[assignment]

_ColumnMap: TypeAlias = Mapping[str, str] | _Path

def read_recording(
    path: _Path,
    columns: _ColumnMap | None = None,
    units: Mapping[str, str] | None = None,
    steps: Mapping[str, float | str] | None = None,
    *,
    counts_per_revolution: int | None = None,
    radius_m: float | None = None,
    profile: str | None = None,
    gravity_m_s2: float | None = None,
    delimiter: str | None = None,
    decimal: str | None = None,
    header_line: int | None = None,
    skip_after_header: int | None = None,
    encoder_wrap: float | None = None,
    missing: Sequence[str] | None = None,
    metadata: Mapping[str, str] | None = None,
) -> Recording: ...
def recording_from_columns(
    data: Mapping[str, ArrayLike],
    columns: _ColumnMap,
    units: Mapping[str, str] | None = None,
    steps: Mapping[str, float | str] | None = None,
    *,
    counts_per_revolution: int | None = None,
    radius_m: float | None = None,
    profile: str | None = None,
    gravity_m_s2: float | None = None,
    delimiter: str | None = None,
    encoder_wrap: float | None = None,
    metadata: Mapping[str, str] | None = None,
    name: str = "data",
) -> Recording: ...
def simulate(
    rate: float | None = None,
    duration: float | None = None,
    motion: _Motion | _Path | None = None,
    scenario: str = "with_systematic",
    seed: int = 1,
    stand: _Path | None = None,
) -> Recording: ...

@final
class SensorCalibration:
    """A gyro's or accelerometer's calibration, in the sensor's output units."""

    @property
    def half_width(self) -> float: ...
    @property
    def sigma(self) -> float: ...
    @property
    def scale_factor(self) -> float: ...
    @property
    def scale_factor_se(self) -> float: ...
    @property
    def bias(self) -> float: ...
    @property
    def bias_se(self) -> float: ...
    @property
    def bias_budget(self) -> float: ...
    @property
    def scale_budget(self) -> float: ...
    @property
    def nonlinearity_ppm(self) -> float: ...
    @property
    def asymmetry_ppm(self) -> float: ...

@final
class EncoderCalibration:
    """The encoder's calibration: its error mixture in counts and its periodic errors."""

    @property
    def counts_per_revolution(self) -> int: ...
    @property
    def lines(self) -> int: ...
    @property
    def weights(self) -> NDArray[np.float64]: ...
    @property
    def means(self) -> NDArray[np.float64]: ...
    @property
    def sigmas(self) -> NDArray[np.float64]: ...
    @property
    def mixture(self) -> GaussMixture: ...
    @property
    def noise_rad(self) -> float: ...
    @property
    def periodic(self) -> NDArray[np.float64]: ...
    @property
    def counting(self) -> bool: ...
    @property
    def harmonics(self) -> dict[str, NDArray[Any]]: ...

@final
class Calibration:
    """A calibration of the whole stand (the TOML file of ``ratefuse calibrate``)."""

    @staticmethod
    def from_toml(text: str, source: str = "<string>") -> Calibration: ...
    @staticmethod
    def load(path: _Path) -> Calibration: ...
    def to_toml(self) -> str: ...
    @property
    def report(self) -> str | None: ...
    @property
    def stand(self) -> str: ...
    @property
    def radius(self) -> float: ...
    @property
    def gyro(self) -> SensorCalibration: ...
    @property
    def centripetal(self) -> SensorCalibration: ...
    @property
    def tangential(self) -> SensorCalibration: ...
    @property
    def encoder(self) -> EncoderCalibration: ...
    def calibrate_harmonics(self, recording: Recording) -> Calibration: ...

_Rotation: TypeAlias = tuple[Recording, float] | tuple[Recording, float, str]

def calibrate(
    rest: Recording,
    rotations: Sequence[_Rotation],
    stand: _Path | None = None,
) -> Calibration: ...
def study_calibration(
    stand: _Path | None = None, scenario: str = "with_systematic", seed: int = 1
) -> Calibration: ...
def estimate(
    recording: Recording,
    window: float = 0.1,
    calibration: Calibration | _Path | None = None,
    *,
    stand: _Path | None = None,
) -> dict[str, NDArray[np.float64]]:
    """Every estimator and method over consecutive windows of ``recording``.

    ``calibration=None``: ``study_calibration(stand, scenario)`` in the scenario that
    ``recording.metadata["scenario"]`` names (``"random_only"`` or ``"with_systematic"``, as
    :func:`simulate` records it), else ``"with_systematic"``; nothing is printed.
    """

@final
class Verdict:
    """The paper's two claims against a study at one scenario and window length."""

    @property
    def scenario(self) -> str: ...
    @property
    def window_s(self) -> float: ...
    @property
    def low_vs_switching(self) -> float: ...
    @property
    def low_vs_best_single(self) -> float: ...
    @property
    def high_vs_switching(self) -> float: ...
    @property
    def high_vs_best_single(self) -> float: ...
    @property
    def low_claim_met(self) -> bool: ...
    @property
    def high_claim_met(self) -> bool: ...

@final
class StreamTick:
    """One control tick of a ``Stream``."""

    def to_dict(self) -> dict[str, float]: ...
    @property
    def rate(self) -> float: ...
    @property
    def variance(self) -> float: ...
    @property
    def std_err(self) -> float: ...
    @property
    def used(self) -> int: ...
    @property
    def chi2(self) -> float: ...
    @property
    def pilot(self) -> float: ...
    @property
    def weights(self) -> dict[str, float]: ...
    @property
    def sensors(self) -> dict[str, tuple[float, float] | None]: ...
    @property
    def solved(self) -> dict[str, bool]: ...

@final
class Stream:
    """The streaming fusion a stand's MCU runs every control tick."""

    def __new__(
        cls,
        calibration: Calibration | _Path | None = None,
        window: int = 128,
        dtype: str = "float64",
        encoder_tick_period: float = 1e-08,
        tangential_period: float = 0.002,
        stand: _Path | None = None,
    ) -> Stream: ...
    @property
    def window(self) -> int: ...
    @property
    def dtype(self) -> str: ...
    def push_gyro(self, y: ArrayLike) -> None: ...
    def push_encoder(self, tick: ArrayLike, count: ArrayLike) -> None: ...
    def push_centripetal(self, y: ArrayLike) -> None: ...
    def push_tangential(self, y: ArrayLike) -> None: ...
    def start_integration(self, rate: float = 0.0, variance: float = 0.0) -> None: ...
    def stop_integration(self) -> None: ...
    def reset(self) -> None: ...
    def update(self) -> StreamTick | None: ...
    @staticmethod
    def replay(
        recording: Recording,
        calibration: Calibration | _Path | None = None,
        window: int = 128,
        dtype: str = "float64",
        control_hz: float = 1000.0,
        encoder_tick_period: float = 1e-08,
        tangential_period: float | None = None,
        start_at_rest: bool = False,
        stand: _Path | None = None,
    ) -> dict[str, NDArray[np.float64]]:
        """Every control tick of a new stream over ``recording``; ``calibration=None`` as
        :func:`estimate` takes it (the scenario from the recording's metadata)."""

@final
class Study:
    """The results of ``reproduce``: the tables of Fig. 2 and Fig. 3 and the summary."""

    @property
    def per_sensor(self) -> dict[str, NDArray[Any]]: ...
    @property
    def methods(self) -> dict[str, NDArray[Any]]: ...
    @property
    def summary(self) -> str: ...
    @property
    def verdicts(self) -> list[Verdict]: ...
    @property
    def trials(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def rates_deg_s(self) -> NDArray[np.float64]: ...
    @property
    def windows_s(self) -> NDArray[np.float64]: ...
    @property
    def scenarios(self) -> list[str]: ...
    @property
    def calibrations(self) -> dict[str, Calibration]: ...
    @property
    def elapsed(self) -> float: ...
    def write(self, out: _Path) -> None: ...

def reproduce(
    trials: int | None = None,
    seed: int = 20190301,
    quick: bool = False,
    stand: _Path | None = None,
    out: _Path | None = None,
) -> Study: ...

# (candidate, scenario, window, rate), seed, (fused RMS, fused coverage, bound, gyro, encoder,
# centripetal, tangential RMS), n
_PointState: TypeAlias = tuple[
    tuple[int, int, int, int], int, tuple[float, float, float, float, float, float, float], int
]

@final
class SweepPlan:
    """A validated sweep: candidates, scenarios, windows, rates, trials, seed, specification."""

    def __new__(
        cls,
        grid: Mapping[str, Sequence[Any]],
        stand: _Path | None = None,
        spec: Sequence[Sequence[float]] | None = None,
        windows_s: Sequence[float] | None = None,
        rates_deg_s: Sequence[float] | None = None,
        scenarios: Sequence[str] | None = None,
        trials: int | None = None,
        seed: int | None = None,
        runup_s: float | None = None,
    ) -> Self: ...
    @staticmethod
    def load(path: _Path) -> SweepPlan: ...
    @staticmethod
    def from_toml(text: str, source: str = "<string>", dir: _Path | None = None) -> SweepPlan: ...
    def to_toml(self) -> str: ...
    def replace(self, trials: int | None = None, seed: int | None = None) -> SweepPlan: ...
    @property
    def candidates(self) -> int: ...
    @property
    def paths(self) -> list[str]: ...
    @property
    def scenarios(self) -> list[str]: ...
    @property
    def windows_s(self) -> NDArray[np.float64]: ...
    @property
    def rates_deg_s(self) -> NDArray[np.float64]: ...
    @property
    def trials(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def spec(self) -> NDArray[np.float64] | None: ...
    @property
    def points(self) -> int: ...
    def label(self, candidate: int) -> str: ...
    def __eq__(self, value: object, /) -> bool: ...

@final
class SweepCalibration:
    """A candidate's calibration in one scenario, handed from a sweep task to its points."""

    @property
    def candidate(self) -> int: ...
    @property
    def scenario(self) -> int: ...

@final
class SweepTable:
    """A finished sweep: the plan and one row per (candidate, scenario, window, rate)."""

    @staticmethod
    def from_points(
        plan: SweepPlan,
        points: Sequence[_PointState],
        elapsed: float = ...,
        command: str | None = None,
    ) -> SweepTable: ...
    @property
    def plan(self) -> SweepPlan: ...
    @property
    def table(self) -> dict[str, NDArray[Any]]: ...
    @property
    def passing(self) -> list[int]: ...
    @property
    def worst_margin(self) -> NDArray[np.float64]: ...
    @property
    def summary(self) -> str: ...
    @property
    def elapsed(self) -> float: ...
    def csv(self) -> str: ...
    def write(self, out: _Path) -> None: ...
    def __eq__(self, value: object, /) -> bool: ...

def sweep_calibration(plan: SweepPlan, candidate: int, scenario: int) -> SweepCalibration: ...
def sweep_points(
    plan: SweepPlan,
    candidate: int,
    scenario: int,
    points: Sequence[tuple[int, int]],
    calibration: SweepCalibration | None = None,
    threads: int | None = None,
) -> list[_PointState]: ...
def sweep_local(
    plan: SweepPlan, threads: int | None = None, command: str | None = None
) -> SweepTable: ...
