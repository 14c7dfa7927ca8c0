"""Every public class of ratefuse pickles and deep-copies to an equal object: the same public
attributes (numpy arrays equal in dtype, shape and value, floats exactly, NaN where NaN), the
same repr, and the same results from its methods."""

import copy
import inspect
import math
import pickle
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import ratefuse as rf
from ratefuse import _native

DEG = 180.0 / math.pi
MIX = rf.GaussMixture([0.3, 0.7], [-0.5, 0.2143], [0.4, 0.3])
MIX_RAD = rf.GaussMixture(MIX.weights, MIX.means / 2.0e4, MIX.sigmas / 2.0e4)


def encoder_window(n: int = 200, rate: float = 1.3, k: float = 2.0e4) -> tuple[Any, Any]:
    rng = np.random.default_rng(11)
    t = np.sort(rng.uniform(0.0, 0.1, n))
    comp = rng.choice(2, n, p=MIX.weights)
    e = rng.normal(MIX.means[comp], MIX.sigmas[comp])
    return t, np.round(2**31 + k * rate * t + e).astype(np.int64)


def kalman() -> rf.KalmanCV:
    kf = rf.KalmanCV(0.0, 0.1, np.diag([1e-4, 1e-2]), 1e-3)
    rng = np.random.default_rng(3)
    z = 0.1 * np.arange(1, 21) * 0.01 + 1e-4 * rng.standard_normal(20)
    kf.filter(np.full(20, 0.01), z, 1e-8, np.arange(20) % 3 == 0)
    return kf


def calibrated() -> rf.Calibration:
    rest = rf.simulate(duration=2.0, scenario="random_only", seed=5)
    rotations = [
        (rf.simulate(rate=deg / DEG, duration=1.0, scenario="random_only", seed=10 + i), deg / DEG)
        for i, deg in enumerate([-20.0, -5.0, 5.0, 20.0])
    ]
    return rf.calibrate(rest, rotations)


def study() -> rf.Study:
    return rf.reproduce(trials=1, seed=3, quick=True)


def sweep_plan() -> rf.SweepPlan:
    # a spec with a window of no limit (NaN) and a tuple-valued field
    return rf.SweepPlan(
        {
            "gyro.sigma": [1e-5, 2e-5],
            "encoder.harmonics": [[], [{"order": 1, "amplitude_arcsec": 0.3}]],
        },
        spec=[[1e-3, float("nan")]],
        windows_s=[0.1],
        rates_deg_s=[0.01, 10.0],
        scenarios=["with_systematic"],
        trials=8,
        seed=3,
    )


def encoder_batch() -> rf.BatchEstimate:
    t, c = encoder_window(150)
    rows = np.stack([c, c + 5, 2 * c[0] - c])
    return rf.fit_encoder_batch(t, rows, MIX, 2.0e4, warm_start=True)


def gyro_window() -> Any:
    rng = np.random.default_rng(2)
    return 0.3 + rng.uniform(-0.5, 0.5, 400) + 0.2 * rng.standard_normal(400)


t_enc, c_enc = encoder_window()
y_gyro = gyro_window()

# one or more instances of every public class, each built through the public API
INSTANCES: list[tuple[str, Callable[[], Any]]] = [
    ("UniformGauss", lambda: rf.UniformGauss(0.5)),
    # weights whose sum is 1 + 2**-52: the mixture holds them divided once by that sum
    ("GaussMixture", lambda: rf.GaussMixture([0.1, 0.2, 0.7], [-1.0, 0.0, 0.5], [0.3, 0.2, 0.4])),
    ("MixtureFit", lambda: rf.fit_mixture(np.random.default_rng(4).normal(0.0, 1.0, 300), 3)),
    ("RateEstimate", lambda: rf.fit_gyro(y_gyro, 0.5)),
    (
        "RateEstimate",
        lambda: rf.RateEstimate(
            1.0, 0.1, variance_source="expected", scale_fixed=True, not_identifiable=True
        ),
    ),
    ("RateEstimate", lambda: rf.sample_mean_rate(y_gyro)),  # NaN sigma and loglike
    ("Systematic", lambda: rf.Systematic(1e-5, 2e-4, 3e-9)),
    ("FusedEstimate", lambda: rf.fuse([rf.fit_gyro(y_gyro, 0.5), (0.31, 1e-3), None])),
    ("BatchEstimate", lambda: rf.fit_gyro_batch(np.stack([y_gyro, y_gyro + 1.0]), 0.5)),
    ("BatchEstimate", encoder_batch),
    ("EncoderEstimate", lambda: rf.fit_encoder(t_enc, c_enc, MIX, 2.0e4)),
    # float angles in radians: first_count 0, solved in a power-of-two unit
    ("EncoderEstimate", lambda: rf.fit_encoder(t_enc, (c_enc - c_enc[0]) / 2.0e4, MIX_RAD)),
    (
        "CentripetalEstimate",
        lambda: rf.fit_centripetal(1.0 + 1e-3 * np.sin(np.arange(300.0)), 1e-3, 0.25),
    ),
    ("KalmanCV", kalman),
    ("AllanDeviation", lambda: rf.allan_deviation(y_gyro, 0.01)),
    ("AllanReadout", lambda: rf.allan_deviation(y_gyro, 0.01).readout()),
    (
        "ScaleFit",
        lambda: rf.fit_scale_factor([-2.0, -1.0, 1.0, 2.5], [-2.1, -0.9, 1.05, 2.6], [0.01] * 4),
    ),
    ("Recording", lambda: rf.simulate(rate=0.1, duration=0.2, seed=3)),
    ("Calibration", rf.study_calibration),
    ("Calibration", calibrated),  # with its report
    ("SensorCalibration", lambda: rf.study_calibration().gyro),
    ("EncoderCalibration", lambda: rf.study_calibration().encoder),
    ("Study", study),
    ("Verdict", lambda: study().verdicts[0]),
    ("StreamTick", lambda: stream_tick()),
    ("SweepPlan", sweep_plan),
    ("SweepCalibration", lambda: rf._native.sweep_calibration(sweep_plan(), 3, 0)),
    ("SweepTable", lambda: rf.sweep(sweep_plan()).native),
]

# live state, not a result: a Stream's windows and warm starts (build one from its calibration)
NOT_PICKLED = {"Stream"}


def stream_tick() -> Any:
    rec = rf.simulate(rate=0.2, duration=0.1, seed=4)
    s = rf.Stream(window=16)
    k = np.floor(rec.gyro_times * 1000.0 + 1e-9)
    ke = np.floor(rec.encoder_times * 1000.0 + 1e-9)
    kc = np.floor(rec.centripetal_times * 1000.0 + 1e-9)
    ticks = np.round(rec.encoder_times / 1e-8).astype(np.int64)
    tick = None
    for i in range(60):
        s.push_gyro(rec.gyro[k == i])
        s.push_encoder(ticks[ke == i], rec.encoder_counts[ke == i])
        s.push_centripetal(rec.centripetal[kc == i])
        tick = s.update() or tick
    assert tick is not None
    return tick


def public_classes() -> set[str]:
    return {
        name
        for name, obj in vars(_native).items()
        if inspect.isclass(obj) and not name.startswith("_")
    }


def test_every_public_class_is_covered() -> None:
    assert {name for name, _ in INSTANCES} | NOT_PICKLED == public_classes()
    assert public_classes() <= set(rf.__all__)


def assert_same(a: Any, b: Any, path: str) -> None:
    """`a` and `b` equal: arrays in dtype, shape and value (NaN where NaN), floats exactly
    (NaN where NaN), containers item by item, ratefuse objects attribute by attribute."""
    assert type(a) is type(b), f"{path}: {type(a)} != {type(b)}"
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype, path
        assert a.shape == b.shape, path
        nan = a.dtype.kind in "fc"
        assert np.array_equal(a, b, equal_nan=nan), path
        if a.dtype.kind == "f":  # the same bits: -0.0 stays -0.0
            assert np.array_equal(np.signbit(a), np.signbit(b)), path
    elif isinstance(a, float):
        assert (math.isnan(a) and math.isnan(b)) or (
            a == b and math.copysign(1.0, a) == math.copysign(1.0, b)
        ), f"{path}: {a!r} != {b!r}"
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, dict):
        assert list(a) == list(b), path
        for k in a:
            assert_same(a[k], b[k], f"{path}[{k!r}]")
    elif type(a).__module__ == "ratefuse._native":
        assert_same_object(a, b, path)
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def attributes(x: Any) -> list[str]:
    names = []
    for name in dir(type(x)):
        if name.startswith("_"):
            continue
        if isinstance(inspect.getattr_static(type(x), name), property) or inspect.isdatadescriptor(
            inspect.getattr_static(type(x), name)
        ):
            names.append(name)
    return names


def assert_same_object(a: Any, b: Any, path: str) -> None:
    names = attributes(a)
    assert names, f"{path}: no public attributes"
    for name in names:
        assert_same(getattr(a, name), getattr(b, name), f"{path}.{name}")
    assert repr(a) == repr(b), path
    assert str(a) == str(b), path


def methods_agree(a: Any, b: Any) -> None:
    """What the objects compute from their state agrees too."""
    if isinstance(a, (rf.RateEstimate, rf.FusedEstimate)):
        assert a.conf_int(0.9) == b.conf_int(0.9)
    if isinstance(a, rf.Systematic):
        assert a.variance_at(2.0) == b.variance_at(2.0)
    if isinstance(a, (rf.UniformGauss, rf.GaussMixture)):
        e = np.linspace(-2.0, 2.0, 9)
        np.testing.assert_array_equal(a.logpdf(e, 0.7), b.logpdf(e, 0.7))
    if isinstance(a, rf.GaussMixture):
        t, c = encoder_window(60)
        assert rf.fit_encoder(t, c, a, 2.0e4).rate == rf.fit_encoder(t, c, b, 2.0e4).rate
    if isinstance(a, rf.AllanDeviation):
        assert repr(a.readout()) == repr(b.readout())
    if isinstance(a, rf.Calibration):
        assert a.to_toml() == b.to_toml()
    if isinstance(a, (rf.Recording, rf.SweepPlan, rf.SweepTable)):
        assert a == b
    if isinstance(a, rf.SweepCalibration):
        plan = sweep_plan()
        same = [rf._native.sweep_points(plan, 3, 0, [(0, 1)], c, 1) for c in (a, b)]
        assert same[0] == same[1]
    if isinstance(a, rf.KalmanCV):
        # the filter goes on identically from the restored state (its q included)
        for k in (a, b):
            k.predict(0.05)
            k.update_rate(0.2, 1e-6)
        assert_same_object(a, b, "KalmanCV after a step")


@pytest.fixture(scope="module")
def built() -> dict[int, Any]:
    return {}


@pytest.mark.parametrize(
    ("index", "how"),
    [(i, how) for i in range(len(INSTANCES)) for how in ("pickle", "deepcopy")],
    ids=[
        f"{INSTANCES[i][0]}-{i}-{how}"
        for i in range(len(INSTANCES))
        for how in ("pickle", "deepcopy")
    ],
)
def test_round_trip(index: int, how: str, built: dict[int, Any]) -> None:
    name, make = INSTANCES[index]
    if index not in built:
        built[index] = make()
    x = built[index]
    assert type(x).__name__ == name
    if how == "pickle":
        for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
            y = pickle.loads(pickle.dumps(x, protocol=protocol))
            assert type(y) is type(x)
            assert_same_object(x, y, f"{name} (protocol {protocol})")
    else:
        y = copy.deepcopy(x)
        assert y is not x
        assert_same_object(x, y, name)
        y = copy.copy(x)
        assert_same_object(x, y, name)
    methods_agree(x, y)


def test_a_pickled_state_is_checked() -> None:
    with pytest.raises(ValueError, match="variance source"):
        rf.RateEstimate._from_state((1.0, 0.1, 1.0, 0.0, True, 3, (False,) * 6, "guessed"))  # type: ignore[attr-defined]
    with pytest.raises(ValueError, match="weights"):
        rf.GaussMixture._from_state((np.array([0.5]), np.array([0.0]), np.array([1.0])))  # type: ignore[attr-defined]


def test_a_live_stream_is_not_picklable() -> None:
    with pytest.raises(TypeError):
        pickle.dumps(rf.Stream(window=8))
