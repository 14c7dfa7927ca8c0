"""Bad input: ValueError naming the argument for values outside the domain, TypeError for what
cannot be converted; never a crash."""

import re
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ratefuse as rf

UG = rf.UniformGauss(1.0)
MIX = rf.GaussMixture([0.4, 0.6], [-1.0, 1.0], [0.5, 0.7])
X = np.linspace(-1.0, 1.0, 50)

VALUE_ERRORS = [
    # (call, the argument the message must name)
    (lambda: rf.UniformGauss(0.0), "half_width"),
    (lambda: rf.UniformGauss(-1.0), "half_width"),
    (lambda: rf.UniformGauss(np.nan), "half_width"),
    (lambda: rf.UniformGauss(np.inf), "half_width"),
    (lambda: UG.logpdf(np.nan, 1.0), "e"),
    (lambda: UG.logpdf([0.0, np.inf], 1.0), "e[1]"),
    (lambda: UG.logpdf(0.0, 0.0), "sigma"),
    (lambda: UG.logpdf(0.0, -1.0), "sigma"),
    (lambda: UG.logpdf(0.0, np.nan), "sigma"),
    (lambda: UG.logpdf([[0.0, 1.0]], [[1.0, -2.0]]), "sigma[0, 1]"),
    (lambda: UG.logpdf([0.0, 1.0], [1.0, 2.0, 3.0]), "sigma"),
    (lambda: UG.fisher_information(0.0), "sigma"),
    (lambda: UG.fisher_information([1.0, -np.inf]), "sigma[1]"),
    (lambda: rf.GaussMixture([], [], []), "weights"),
    (lambda: rf.GaussMixture([0.5, 0.5], [0.0], [1.0, 1.0]), "means"),
    (lambda: rf.GaussMixture([0.5, 0.5], [0.0, 1.0], [1.0]), "sigmas"),
    (lambda: rf.GaussMixture([0.5, 0.6], [0.0, 1.0], [1.0, 1.0]), "weights"),
    (lambda: rf.GaussMixture([1.0, 0.0], [0.0, 1.0], [1.0, 1.0]), "weights[1]"),
    (lambda: rf.GaussMixture([1.0], [np.nan], [1.0]), "means"),
    (lambda: rf.GaussMixture([1.0], [0.0], [0.0]), "sigmas"),
    (lambda: rf.GaussMixture([0.2] * 6, [0.0] * 6, [1.0] * 6), "weights"),
    (lambda: rf.GaussMixture([[1.0]], [0.0], [1.0]), "weights"),
    (lambda: MIX.logpdf(0.0, 0.0), "scale"),
    (lambda: MIX.logpdf([np.nan], 1.0), "e[0]"),
    (lambda: MIX.fisher_information(-1.0), "scale"),
    (lambda: rf.fit_mixture([]), "samples"),
    (lambda: rf.fit_mixture([1.0, np.nan, 2.0, 3.0]), "samples[1]"),
    (lambda: rf.fit_mixture(X, weights=X[:10]), "weights"),
    (lambda: rf.fit_mixture(X, weights=-np.ones_like(X)), "weights[0]"),
    (lambda: rf.fit_mixture(X, max_components=0), "max_components"),
    (lambda: rf.fit_mixture(X, max_components=6), "max_components"),
    (lambda: rf.fit_mixture(X, components=9), "components"),
    (lambda: rf.fit_mixture(X, max_iter=0), "max_iter"),
    (lambda: rf.fit_mixture(X, tol=-1.0), "tol"),
    (lambda: rf.fit_mixture(np.ones(20)), "samples"),
    (lambda: rf.fit_mixture([1.0, 2.0], components=1), "samples"),
    (lambda: rf.GaussMixture.fit([]), "samples"),
    (lambda: rf.KalmanCV(np.nan, 0.0, np.eye(2), 0.0), "theta0"),
    (lambda: rf.KalmanCV(0.0, np.inf, np.eye(2), 0.0), "omega0"),
    (lambda: rf.KalmanCV(0.0, 0.0, np.eye(3), 0.0), "p0"),
    (lambda: rf.KalmanCV(0.0, 0.0, [[1.0, np.nan], [0.0, 1.0]], 0.0), "p0"),
    (lambda: rf.KalmanCV(0.0, 0.0, np.eye(2), -1.0), "q"),
    (lambda: rf.KalmanCV(0.0, 0.0, np.eye(2), 1.0).predict(-1.0), "dt"),
    (lambda: rf.KalmanCV(0.0, 0.0, np.eye(2), 1.0).update_angle(np.nan, 1.0), "theta"),
    (lambda: rf.KalmanCV(0.0, 0.0, np.eye(2), 1.0).update_rate(1.0, 0.0), "r"),
    (lambda: rf.KalmanCV(0.0, 0.0, np.eye(2), 1.0).filter([0.1], [1.0, 2.0], 1.0, [True]), "z"),
    (lambda: rf.KalmanCV(0.0, 0.0, np.eye(2), 1.0).filter([0.1], [1.0], [1.0, 2.0], [True]), "r"),
    (
        lambda: rf.KalmanCV(0.0, 0.0, np.eye(2), 1.0).filter([0.1], [1.0], 1.0, [True, False]),
        "is_rate",
    ),
    (lambda: rf.KalmanCV(0.0, 0.0, np.eye(2), 1.0).filter([], [], 1.0, []), "dt"),
    (lambda: rf.allan_deviation([], 0.1), "y"),
    (lambda: rf.allan_deviation([1.0], 0.1), "y"),
    (lambda: rf.allan_deviation([1.0, np.nan, 2.0], 0.1), "y[1]"),
    (lambda: rf.allan_deviation(X, 0.0), "tau0"),
    (lambda: rf.allan_deviation(X, 0.1, 0), "m"),
    (lambda: rf.allan_deviation(X, 0.1, [1, 30]), "m[1]"),
    (lambda: rf.allan_readout([1.0, 2.0], [1.0]), "adev"),
    (lambda: rf.allan_readout([1.0, -2.0], [1.0, 1.0]), "tau[1]"),
    (lambda: rf.RateEstimate(np.nan, 1.0), "rate"),
    (lambda: rf.RateEstimate(1.0, 0.0), "std_err"),
    (lambda: rf.RateEstimate(1.0, -1.0), "std_err"),
    (lambda: rf.RateEstimate(1.0, 1.0, sigma=0.0), "sigma"),
    (lambda: rf.RateEstimate(1.0, 1.0, iterations=-1), "iterations"),
    (lambda: rf.RateEstimate(1.0, 1.0, variance_source="fisher"), "variance_source"),
    (lambda: rf.RateEstimate(1.0, 1.0).conf_int(1.0), "level"),
    (lambda: rf.RateEstimate(1.0, 1.0).conf_int(np.nan), "level"),
    (lambda: rf.Systematic(bias=-1.0), "bias"),
    (lambda: rf.Systematic(scale=np.inf), "scale"),
    (lambda: rf.fuse([]), "estimates"),
    (lambda: rf.fuse([None, None]), "estimates"),
    (lambda: rf.fuse([(np.nan, 1.0)]), "estimates[0]"),
    (lambda: rf.fuse([(1.0, 1.0), (1.0, 0.0)]), "estimates[1]"),
    (lambda: rf.fuse([(1.0, 1.0)] * 17), "estimates"),
    (lambda: rf.fuse([(1.0, 1.0)], [None, None]), "systematic"),
    (lambda: rf.fuse([(1.0, 1.0)], [(-1.0, 0.0)]), "systematic[0]"),
    (lambda: rf.sample_mean_rate([1.0]), "samples"),
    (lambda: rf.sample_mean_rate([1.0, 2.0], scale=0.0), "scale"),
    (lambda: rf.ls_slope([0.0, 1.0, 2.0], [0.0, 1.0]), "angles"),
    (lambda: rf.ls_slope([1.0, 1.0, 1.0], [0.0, 1.0, 2.0]), "times"),
    (lambda: rf.fit_scale_factor([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], [1.0, 0.0, 1.0]), "variance[1]"),
    (lambda: rf.fit_scale_factor([1.0, 2.0], [1.0, 2.0, 3.0], [1.0, 1.0]), "y"),
]


@pytest.mark.parametrize(("call", "name"), VALUE_ERRORS)
def test_value_error_names_the_argument(call, name: str) -> None:
    with pytest.raises(ValueError, match=re.escape(name)):
        call()


TYPE_ERRORS = [
    (lambda: rf.UniformGauss("1.0"), "half_width"),
    (lambda: rf.UniformGauss(None), "half_width"),
    (lambda: UG.logpdf("0.5", 1.0), "e"),
    (lambda: UG.logpdf(b"0.5", 1.0), "e"),
    (lambda: UG.logpdf(["a", "b"], 1.0), "e"),
    (lambda: UG.logpdf([1.0, None], 1.0), "e"),
    (lambda: UG.logpdf(object(), 1.0), "e"),
    (lambda: UG.logpdf(0.5, "x"), "sigma"),
    (lambda: UG.logpdf(np.array([1 + 2j]), 1.0), "e"),
    (lambda: UG.logpdf(np.array([True]), 1.0), "e"),
    (lambda: UG.logpdf(True, 1.0), "e"),
    (lambda: UG.logpdf(np.array(["1.0"]), 1.0), "e"),
    (lambda: UG.logpdf(np.array([1.0], dtype=object), 1.0), "e"),
    (lambda: UG.logpdf([[1.0], [1.0, 2.0]], 1.0), "e"),
    (lambda: UG.logpdf(np.array(["2020-01-01"], dtype="datetime64[D]"), 1.0), "e"),
    (lambda: UG.fisher_information({"a": 1}), "sigma"),
    (lambda: rf.GaussMixture("abc", [0.0], [1.0]), "weights"),
    (lambda: rf.GaussMixture([1.0], [0.0], [None]), "sigmas"),
    (lambda: MIX.logpdf(0.0, "1"), "scale"),
    (lambda: rf.fit_mixture("1,2,3"), "samples"),
    (lambda: rf.fit_mixture(X, max_components="3"), "max_components"),
    (lambda: rf.fit_mixture(X, weights=["x"] * 50), "weights"),
    (lambda: rf.KalmanCV(0.0, 0.0, "eye", 0.0), "p0"),
    (lambda: rf.KalmanCV(0.0, 0.0, np.eye(2), 1.0).filter([0.1], [1.0], 1.0, ["yes"]), "is_rate"),
    (lambda: rf.allan_deviation(X, 0.1, 1.5), "m"),
    (lambda: rf.allan_deviation(X, 0.1, [1.0, 2.0]), "m"),
    (lambda: rf.allan_deviation(X, "0.1"), "tau0"),
    (lambda: rf.fuse("abc"), "estimates"),
    (lambda: rf.fuse(3.0), "estimates"),
    (lambda: rf.fuse([1.0]), "estimates[0]"),
    (lambda: rf.fuse([(1.0, 2.0, 3.0)]), "estimates[0]"),
    (lambda: rf.fuse([("a", 1.0)]), "estimates[0]"),
    (lambda: rf.fuse([(1.0, 1.0)], ["ab"]), "systematic[0]"),
    (lambda: rf.fuse([(1.0, 1.0)], [(1.0,)]), "systematic[0]"),
    (lambda: rf.RateEstimate("1", 1.0), "rate"),
    (lambda: rf.scale_asymmetry(1.0, 2.0), "cw"),
]


def message(exc: BaseException) -> str:
    """The message with its notes (PEP 678): pyo3 names a scalar argument it could not convert
    in a note, which Python 3.11 and later have."""
    return "\n".join([str(exc), *getattr(exc, "__notes__", [])])


@pytest.mark.parametrize(("call", "name"), TYPE_ERRORS)
def test_type_error_names_the_argument(call, name: str) -> None:
    with pytest.raises(TypeError) as info:
        call()
    if sys.version_info >= (3, 11):
        assert re.search(rf"(^|\W){re.escape(name)}", message(info.value)), message(info.value)


def test_read_only_and_non_contiguous_arrays_are_accepted() -> None:
    x = np.linspace(-2.0, 2.0, 11)
    x.setflags(write=False)
    np.testing.assert_array_equal(UG.logpdf(x, 1.0), UG.logpdf(x.copy(), 1.0))
    y = np.asfortranarray(np.arange(12.0).reshape(3, 4))
    np.testing.assert_array_equal(UG.logpdf(y, 1.0), UG.logpdf(np.ascontiguousarray(y), 1.0))
    big_endian = np.linspace(0.0, 1.0, 5).astype(">f8")
    np.testing.assert_array_equal(
        UG.logpdf(big_endian, 1.0), UG.logpdf(np.linspace(0.0, 1.0, 5), 1.0)
    )


# The simulator, calibration and the study.

REC = rf.simulate(rate=0.1, duration=0.3, seed=1)

SIM_VALUE_ERRORS = [
    (lambda: rf.simulate(rate=np.nan), "rate"),
    (lambda: rf.simulate(rate=-np.inf), "rate"),
    (lambda: rf.simulate(rate=1e300, duration=0.1), "rate must be at most 1e4 rad/s"),
    (lambda: rf.simulate(rate=-2e4), "rate must be at most 1e4 rad/s"),
    (
        lambda: rf.simulate(motion={"kind": "constant", "rate": 1e5, "duration": 1}),
        "motion.rate: must be at most 1e4 rad/s in magnitude, got 1e5",
    ),
    (
        lambda: rf.simulate(motion={"kind": "ramp", "to": 2e4, "duration": 1}),
        "motion.to: must be at most 1e4 rad/s",
    ),
    (lambda: rf.estimate(rf.Recording(4096, 0.1)), "recording has no samples"),
    (
        lambda: rf.estimate(rf.Recording(4096, 0.1, tangential_times=[0.0], tangential=[0.1])),
        "recording has no gyro, encoder or centripetal samples",
    ),
    (lambda: rf.simulate(rate=0.1, duration=-1.0), "duration"),
    (lambda: rf.simulate(duration=0.0), "duration"),
    (lambda: rf.simulate(rate=0.1, duration=np.nan), "duration"),
    (lambda: rf.simulate(rate=0.1, duration=1e9), "duration"),
    (lambda: rf.simulate(rate=0.1, scenario="both"), "scenario"),
    (lambda: rf.simulate(rate=0.1, motion={"kind": "rest", "duration": 1.0}), "motion"),
    (lambda: rf.simulate(motion={"kind": "spin", "duration": 1.0}), "motion"),
    (lambda: rf.simulate(motion={"kind": "constant", "rate": 1.0}), "duration"),
    (lambda: rf.simulate(motion={"kind": "constant", "rate": np.nan, "duration": 1}), "rate"),
    (lambda: rf.simulate(motion={"kind": "constant", "rate": 1, "duration": -1}), "duration"),
    (
        lambda: rf.simulate(
            motion={"kind": "sequence", "segments": [{"kind": "rest", "duration": 0}]}
        ),
        "motion.segments[0].duration",
    ),
    (lambda: rf.simulate(motion={"kind": "rest", "duration": 1, "rate": 2}), "rate"),
    (lambda: rf.simulate(motion={"kind": "constant", "rate": "fast", "duration": 1}), "motion"),
    (lambda: rf.simulate(rate=0.1, seed=-1), "seed"),
    (lambda: rf.simulate(rate=0.1, seed=2**64), "seed"),
    (lambda: rf.estimate(REC, window=0.0), "window"),
    (lambda: rf.estimate(REC, window=np.nan), "window"),
    (lambda: rf.estimate(REC, window=1e-12), "window"),
    (lambda: rf.estimate(REC, window=1e-9), "recording spans 0.299 s: windows of 1e-9 s would"),
    (lambda: rf.calibrate(REC, [(REC, 0.1)]), "rotations"),
    (lambda: rf.calibrate(REC, [(REC, np.nan)] * 3), "rotations[0]"),
    (
        lambda: rf.calibrate(rf.Recording(2**20, 0.25), [(REC, 0.1), (REC, -0.1), (REC, 0.2)]),
        "rest",
    ),
    (lambda: rf.reproduce(trials=0), "trials"),
    (lambda: rf.reproduce(trials=-3), "trials"),
    (lambda: rf.reproduce(trials=1, seed=-1), "seed"),
    (lambda: rf.study_calibration(scenario="x"), "scenario"),
    (lambda: rf.Recording(0, 0.1), "counts_per_revolution"),
    (lambda: rf.Recording(-5, 0.1), "counts_per_revolution"),
    (lambda: rf.Recording(4096, 0.0), "radius"),
    (lambda: rf.Recording(4096, 0.1, gyro_times=[0, 1], gyro=[1.0]), "gyro"),
    (lambda: rf.Recording(4096, 0.1, gyro_times=[0, 1]), "gyro"),
    (lambda: rf.Recording(4096, 0.1, gyro_times=[1, 0], gyro=[1.0, 2.0]), "gyro_times[1]"),
    (lambda: rf.Recording(4096, 0.1, gyro_times=[0, 1], gyro=[1.0, np.nan]), "gyro[1]"),
    (lambda: rf.Recording(4096, 0.1, tangential_times=[np.inf], tangential=[0.0]), "tangential"),
    (lambda: rf.Recording(4096, 0.1, encoder_times=[0, 1], encoder_counts=[1]), "encoder_counts"),
    (
        lambda: rf.Recording(
            4096, 0.1, encoder_times=[0, 1], encoder_counts=np.array([0, 2**63], dtype=np.uint64)
        ),
        "encoder_counts[1] must fit in int64 (at most 2**63 - 1), got 9223372036854775808",
    ),
    (lambda: rf.Recording(4096, 0.1, centripetal_times=[[0]], centripetal=[[1.0]]), "centripetal"),
    (lambda: rf.Recording(4096, 0.1, metadata={"seed": "1\n2"}), "seed"),
    (lambda: rf.Recording(4096, 0.1, metadata={"radius_m": "1"}), "radius_m"),
    (lambda: rf.Recording(4096, 0.1, profile="a\nb"), "profile"),
    (lambda: rf.Calibration.from_toml("x = 1", "cal.toml"), "cal.toml:1: x"),
]


@pytest.mark.parametrize(("call", "name"), SIM_VALUE_ERRORS)
def test_sim_value_error_names_the_argument(call, name: str) -> None:
    with pytest.raises(ValueError, match=re.escape(name)):
        call()


SIM_TYPE_ERRORS = [
    (lambda: rf.simulate(rate="fast"), "rate"),
    (lambda: rf.simulate(rate=0.1, seed=1.5), "seed"),
    (lambda: rf.simulate(rate=0.1, seed=True), "seed"),
    (lambda: rf.simulate(rate=0.1, stand=42), "stand"),
    (lambda: rf.simulate(motion=42), "motion"),
    (lambda: rf.simulate(motion={1: "constant"}), "motion"),
    (lambda: rf.simulate(motion={"kind": "rest", "duration": object()}), "motion"),
    (lambda: rf.estimate("recording.csv"), "recording"),
    (lambda: rf.estimate(REC, calibration=3), "calibration"),
    (lambda: rf.calibrate(3, []), "rest"),
    (lambda: rf.calibrate(REC, "abc"), "rotations"),
    (lambda: rf.calibrate(REC, [REC] * 3), "rotations[0]"),
    (lambda: rf.calibrate(REC, [(REC, "fast")] * 3), "rotations[0]"),
    (lambda: rf.reproduce(trials=2.5), "trials"),
    (lambda: rf.Recording(4096, 0.1, encoder_times=[0, 1], encoder_counts=[1.0, 2.0]), "encoder"),
    (lambda: rf.Recording(4096, 0.1, gyro_times=["a"], gyro=[1.0]), "gyro_times"),
]


@pytest.mark.parametrize(("call", "name"), SIM_TYPE_ERRORS)
def test_sim_type_error_names_the_argument(call, name: str) -> None:
    with pytest.raises(TypeError) as info:
        call()
    if sys.version_info >= (3, 11):
        assert re.search(rf"(^|\W){re.escape(name)}", message(info.value)), message(info.value)


GOOD_CSV = """# format = ratefuse-recording 1
# counts_per_revolution = 4096
# radius_m = 0.1
time_s,sensor,value
0.0,encoder,10
0.0,gyro,0.001
0.001,encoder,12
"""

MALFORMED_CSV = [
    # (what to replace in GOOD_CSV, by what, the located error the message must hold)
    ("0.0,gyro,0.001", "0.0,gyro,abc", "log.csv:6: value: not a number: `abc`"),
    (
        "0.001,encoder,12",
        "0.001,encoder,12.5",
        "log.csv:7: value: encoder count must be an integer",
    ),
    ("0.0,gyro,0.001", "0.0,magnetometer,1", "log.csv:6: sensor: unknown sensor `magnetometer`"),
    ("0.0,gyro,0.001", "0.0,gyro,1,2", "log.csv:6: expected 3 columns"),
    ("0.0,gyro,0.001", "0.0,gyro", "log.csv:6: expected 3 columns (time_s,sensor,value), got 2"),
    ("0.0,gyro,0.001", "0.0,gyro,NaN", "log.csv:6: value: must be finite"),
    ("0.001,encoder,12", "-1.0,encoder,12", "log.csv:7: time_s: time goes back for encoder"),
    ("# counts_per_revolution = 4096\n", "", "log.csv:3: counts_per_revolution: missing"),
    ("# radius_m = 0.1", "# radius_m = -0.1", "log.csv:3: radius_m: must be positive"),
    ("# format = ratefuse-recording 1", "# format = ratefuse-recording 9", "log.csv:1: format"),
    ("time_s,sensor,value", "t,sensor,value", "log.csv:4: expected the header"),
]


@pytest.mark.parametrize(("old", "new", "where"), MALFORMED_CSV)
def test_malformed_csv_names_file_line_and_field(tmp_path, old: str, new: str, where: str) -> None:
    assert old in GOOD_CSV
    path = tmp_path / "log.csv"
    path.write_text(GOOD_CSV.replace(old, new))
    with pytest.raises(ValueError, match=re.escape(where)) as info:
        rf.read_recording(path)
    assert str(path) in str(info.value)


def test_good_csv_reads_and_missing_files_are_os_errors(tmp_path) -> None:
    path = tmp_path / "log.csv"
    path.write_text(GOOD_CSV)
    rec = rf.read_recording(path)
    assert rec.encoder_counts.tolist() == [10, 12]
    assert rec.gyro.tolist() == [0.001]
    with pytest.raises(FileNotFoundError, match=r"nothing\.csv"):
        rf.read_recording(tmp_path / "nothing.csv")
    with pytest.raises(FileNotFoundError, match=r"nothing\.toml"):
        rf.simulate(rate=0.1, stand=tmp_path / "nothing.toml")
    with pytest.raises(FileNotFoundError, match=r"nothing\.toml"):
        rf.estimate(REC, calibration=tmp_path / "nothing.toml")
    with pytest.raises(FileNotFoundError, match=r"nothing\.toml"):
        rf.simulate(motion=tmp_path / "nothing.toml")
    with pytest.raises(OSError, match="missing"):
        REC.to_csv(tmp_path / "missing" / "out.csv")


def test_bad_stand_profile_names_file_line_and_field(tmp_path) -> None:
    good = (Path(__file__).resolve().parents[2] / "stands" / "default.toml").read_text()
    path = tmp_path / "stand.toml"
    path.write_text(good.replace("sigma = 2.0e-5", "sigma = -1.0"))
    line = next(i for i, s in enumerate(path.read_text().splitlines(), 1) if s == "sigma = -1.0")
    with pytest.raises(ValueError, match=re.escape(f"stand.toml:{line}: gyro.sigma: must be")):
        rf.simulate(rate=0.1, stand=path)
    with pytest.raises(ValueError, match=re.escape(f"stand.toml:{line}: gyro.sigma")):
        rf.reproduce(trials=1, quick=True, stand=path)
    bad_motion = tmp_path / "motion.toml"
    bad_motion.write_text('kind = "constant"\nrate = 1.0\nduration = -2.0\n')
    with pytest.raises(ValueError, match=re.escape("motion.toml:3: duration")):
        rf.simulate(motion=bad_motion)


# The bad-input catalogue (docs/bad-input.md): the estimators, fusion and calibration files.
# Tests named `test_known_gap_*` would pin behaviour that is weaker than it should be (the doc's
# "Known gaps"): fixing the gap fails the test, and the doc's row is updated with it. None is
# left here.

W = np.linspace(-1.0, 1.0, 41)
F32_MAX = float(np.finfo(np.float32).max)

ESTIMATOR_TYPE_ERRORS = [
    (lambda: rf.fit_gyro(np.array(["1.0", "2.0"]), 0.5), "samples"),
    (lambda: rf.fit_gyro(np.array([1.0, 2.0], dtype=object), 0.5), "samples"),
    (lambda: rf.fit_gyro(np.array([1.0 + 1j, 2.0]), 0.5), "samples"),
    (lambda: rf.fit_gyro(np.array([True, False]), 0.5), "samples"),
    (lambda: rf.fit_gyro([1.0, None], 0.5), "samples"),
    (lambda: rf.fit_gyro([1.0, 2.0], "0.5"), "half_width"),
    (lambda: rf.fit_gyro([1.0, 2.0], 0.5 + 0j), "half_width"),
    (lambda: rf.fit_gyro([1.0, 2.0], 0.5, "1"), "scale"),
    (lambda: rf.fit_gyro([1.0, 2.0], 0.5, sigma="0.1"), "sigma"),
    (lambda: rf.fit_gyro_batch(np.array([[1.0, 2.0]], dtype=object), 0.5), "samples"),
    (lambda: rf.fit_centripetal(np.array([1j]), 0.5, 0.25), "samples"),
    (lambda: rf.fit_centripetal([1.0, 2.0], 0.5, "r"), "radius"),
    (lambda: rf.fit_tangential(np.array([None, 1.0]), 0.5, 0.25), "samples"),
    (lambda: rf.fit_encoder(np.array([0j, 1, 2]), [1, 2, 3], MIX), "times"),
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], np.array([1, 2, 3], dtype=object), MIX), "angles"),
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], np.array([True, False, True]), MIX), "angles"),
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], np.array(["1", "2", "3"]), MIX), "angles"),
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], np.array([1.0, 2.0, 3.0 + 1j]), MIX), "angles"),
    (lambda: rf.fit_encoder_batch([0.0, 1.0, 2.0], np.ones((2, 3), dtype=complex), MIX), "angles"),
    # Python ints beyond int64 make an object array: refused (as not integer counts)
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], [0, 1, 2**64], MIX), "angles"),
]


@pytest.mark.parametrize(("call", "name"), ESTIMATOR_TYPE_ERRORS)
def test_estimator_type_error_names_the_argument(call, name: str) -> None:
    with pytest.raises(TypeError) as info:
        call()
    if sys.version_info >= (3, 11):
        assert re.search(rf"(^|\W){re.escape(name)}", message(info.value)), message(info.value)


ESTIMATOR_VALUE_ERRORS = [
    # (call, a fragment of the message: the argument, and the index or the reason)
    (lambda: rf.fit_gyro([1.0, 2.0, -np.inf], 0.5), "samples[2] must be finite, got -inf"),
    (lambda: rf.fit_gyro([np.nan], 0.5), "samples[0] must be finite, got NaN"),
    (
        lambda: rf.fit_gyro([1e300, -1e300, 0.0], 0.5),
        "samples: degenerate data: the variance is not representable",
    ),
    (
        lambda: rf.fit_gyro([0.0, 1.0, 2.0, 0.5], 0.5, 5e-324),
        "samples: degenerate data: the estimate is not representable",
    ),
    (lambda: rf.fit_gyro([1.0, 2.0], -0.5), "half_width must be positive"),
    (lambda: rf.fit_gyro([1.0, 2.0], np.nan), "half_width must be finite"),
    (lambda: rf.fit_gyro([1.0, 2.0], 0.5, sigma=0.0), "sigma must be positive, got 0"),
    (lambda: rf.fit_gyro([1.0, 2.0], 0.5, sigma=np.nan), "sigma must be finite, got NaN"),
    (lambda: rf.fit_gyro([1.0, 2.0], 0.5, np.nan), "scale must be finite"),
    # a negative scale is a sensor mounted the other way (accepted): zero is the error
    (lambda: rf.fit_gyro([1.0, 2.0], 0.5, 0.0), "scale must be non-zero"),
    (lambda: rf.fit_tangential([1.0, 2.0], 0.5, 0.25, -0.0), "scale must be non-zero"),
    (lambda: rf.sample_mean_rate([1.0, 2.0], scale=0.0), "scale must be non-zero"),
    (lambda: rf.fit_gyro([[1.0, 2.0]], 0.5), "samples must be 1-D"),
    (lambda: rf.fit_encoder([], [], MIX), "times must not be empty"),
    (lambda: rf.fit_encoder([0.0], [1], MIX), "times: too few samples: need at least 3, got 1"),
    (lambda: rf.fit_encoder([0.0, 1.0], [1, 2], MIX), "need at least 3, got 2"),
    (lambda: rf.fit_encoder([0.0, 1.0, 1.0], [1, 2, 3], MIX), "times[2] is not after"),
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], [0.0, np.nan, 2.0], MIX), "angles[1] must be finite"),
    (
        lambda: rf.fit_encoder([0.0, 1.0, 2.0], [-1e308, 0.0, 1e308], MIX),
        "angle differences are not representable",
    ),
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], [-(2**63), 0, 2**63 - 1], MIX), "overflow i64"),
    # uint64 counts beyond int64 would wrap in the conversion (2**64 - 1 read as -1)
    (
        lambda: rf.fit_encoder([0.0, 1.0, 2.0], np.array([0, 1, 2**64 - 1], dtype=np.uint64), MIX),
        "angles[2] must fit in int64 (at most 2**63 - 1), got 18446744073709551615",
    ),
    (
        lambda: rf.fit_encoder_batch(
            [0.0, 1.0, 2.0], np.array([[0, 1, 2], [2**63, 1, 2]], dtype=np.uint64), MIX
        ),
        "angles[1, 0] must fit in int64",
    ),
    (
        lambda: rf.fit_encoder([0.0, 1.0, 2.0], [1, 2, 3], rf.GaussMixture([1.0], [0.0], [1e-160])),
        "mixture: degenerate data: the mixture's information is not finite",
    ),
    (
        lambda: rf.GaussMixture([0.5, 0.5], [0.0, 1.0], [1.0, 5e-324]),
        "sigmas[1] is too small (subnormal: 1 / sigma overflows), got 5e-324",
    ),
    (lambda: rf.fit_centripetal([], 0.5, 0.25), "samples must not be empty"),
    (lambda: rf.fit_centripetal([1.0, np.inf], 0.5, 0.25), "samples[1] must be finite"),
    (lambda: rf.fit_centripetal([1.0, 2.0], 0.5, -0.25), "radius must be positive"),
    (lambda: rf.fit_tangential([1.0, 2.0], 0.5, 0.0), "radius must be positive"),
    (lambda: rf.GaussMixture([1.5, -0.5], [0.0, 1.0], [1.0, 1.0]), "weights[1] must be positive"),
    (lambda: rf.GaussMixture([np.nan, 0.5], [0.0, 1.0], [1.0, 1.0]), "weights[0] must be finite"),
    (lambda: rf.GaussMixture([0.4, 0.4], [0.0, 1.0], [1.0, 1.0]), "weights must sum to 1"),
    (lambda: rf.GaussMixture([1.0], [0.0], [-1.0]), "sigmas[0] must be positive"),
    (lambda: rf.fuse([(1.0, np.inf)]), "estimates[0]: variance must be finite"),
    (lambda: rf.fuse([(1.0, 1.0), (1.0, -1.0)]), "estimates[1]: variance must be positive"),
    (lambda: rf.fuse([(1.0, 1.0)], [(np.nan, 0.0)]), "systematic[0]: bias must be finite"),
    # 1e300 and 1 (unit variance) cannot both be right: chi2 is not representable
    (
        lambda: rf.fuse([(1e300, 1e-150), (1.0, 1.0)]),
        "estimates: degenerate data: the consistency statistic is not representable",
    ),
    # the mean is taken about the most precise rate, so 1e308 and 1.7e308 fuse (1.35e308), but
    # their consistency statistic overflows; -1.7e308 and 1.7e308 differ by more than f64 holds
    (
        lambda: rf.fuse([(1e308, 1.0), (1.7e308, 1.0)]),
        "estimates: degenerate data: the consistency statistic is not representable",
    ),
    (
        lambda: rf.fuse([(-1.7e308, 1.0), (1.7e308, 1.0)]),
        "estimates: degenerate data: the fused rate is not representable",
    ),
]


@pytest.mark.parametrize(("call", "fragment"), ESTIMATOR_VALUE_ERRORS)
def test_estimator_value_error_names_the_argument(call, fragment: str) -> None:
    with pytest.raises(ValueError, match=re.escape(fragment)):
        call()


def test_ints_are_accepted_where_floats_are_needed() -> None:
    # integer (and float32) arrays and int scalars are converted to float64, as numpy does
    ref = rf.fit_gyro(np.arange(10.0), 0.5)
    for y in (np.arange(10), list(range(10)), np.arange(10.0, dtype=np.float32)):
        assert rf.fit_gyro(y, 0.5).rate == ref.rate
    assert rf.fit_gyro(np.arange(10.0), 1).rate == rf.fit_gyro(np.arange(10.0), 1.0).rate


def test_estimators_accept_non_contiguous_and_read_only_arrays() -> None:
    ref = rf.fit_gyro(W.copy(), 0.5).rate
    ro = W.copy()
    ro.setflags(write=False)
    assert rf.fit_gyro(ro, 0.5).rate == ref
    assert rf.fit_gyro(np.linspace(-1.0, 1.0, 81)[::2], 0.5).rate == ref
    assert rf.fit_gyro(W.astype(">f8"), 0.5).rate == ref
    y = np.random.default_rng(1).normal(size=(3, 50))
    np.testing.assert_array_equal(
        rf.fit_gyro_batch(np.asfortranarray(y), 0.5).rate, rf.fit_gyro_batch(y, 0.5).rate
    )
    t, c = np.arange(20.0), np.arange(0, 200, 10)
    strided = rf.fit_encoder(t[::2], c[::2], MIX).rate
    assert strided == rf.fit_encoder(t[::2].copy(), c[::2].copy(), MIX).rate


def test_collapsed_stuck_and_extreme_windows_give_closed_forms() -> None:
    d = 0.5
    # range below 2d (collapse): sigma 0, no iterations (the closed form)
    est = rf.fit_gyro([0.1, 0.5, -0.2, 0.3, 0.05, 0.45, -0.1], d, 2.0, 0.1)
    assert (est.sigma, est.iterations, est.converged) == (0.0, 0, True)
    assert est.rate == pytest.approx((0.5 * (0.5 - 0.2) - 0.1) / 2.0)
    # one sample and a window of subnormals collapse too
    for y in ([0.3], [5e-324, 1e-310, 2e-308]):
        assert rf.fit_gyro(y, d).sigma == 0.0
    # stuck (all equal), at a rail, at 1e300 or float32's max: the value, a cell's variance
    for v in (7.0, 20.0, 1e300, F32_MAX):
        est = rf.fit_gyro(np.full(30, v), d)
        assert (est.rate, est.sigma) == (v, 0.0)
        assert est.std_err == pytest.approx(d / np.sqrt(3.0))
    # with sigma calibrated: the one-parameter fit at that sigma
    est = rf.fit_gyro(np.full(30, 7.0), d, sigma=0.2)
    assert (est.rate, est.sigma) == (7.0, 0.2)
    # a stuck encoder: rate 0
    assert rf.fit_encoder([0.0, 1.0, 2.0, 3.0], [5, 5, 5, 5], MIX).rate == 0.0
    # two samples with the scale known are enough for the encoder
    assert rf.fit_encoder([0.0, 1.0], [1, 200], MIX, fix_scale=True).rate == pytest.approx(199.0)


def test_malformed_calibration_toml_names_the_line_and_field() -> None:
    good = rf.study_calibration().to_toml()
    rf.Calibration.from_toml(good, "cal.toml")
    for old, new, fragment in [
        ("sigma = 0.00002", "sigma = -0.00002", "gyro.sigma: must be positive, got -0.00002"),
        ("scale_factor = 1.0", 'scale_factor = "one"', "gyro.scale_factor: invalid type: string"),
        ("radius = 0.25", "radius = 0.25\nradiuss = 1", "radiuss: unknown field `radiuss`"),
    ]:
        bad = good.replace(old, new, 1)
        last = new.splitlines()[-1]
        line = next(i for i, s in enumerate(bad.splitlines(), 1) if s == last)
        with pytest.raises(ValueError, match=re.escape(f"cal.toml:{line}: {fragment}")):
            rf.Calibration.from_toml(bad, "cal.toml")


def test_fallback_flags_are_exposed() -> None:
    d = 0.5
    # stuck (one level): collapsed and not identifiable, the closed form's variance
    est = rf.fit_gyro(np.full(30, 7.0), d)
    flags = (est.fallback, est.scale_collapsed, est.not_identifiable, est.scale_fixed)
    assert flags == (True, True, True, False)
    assert (est.variance_source, est.uninformative) == ("closed_form", False)
    assert "variance_source='closed_form', scale_collapsed=True, not_identifiable=True" in repr(est)
    # range below 2d: collapsed only
    est = rf.fit_gyro([0.1, 0.5, -0.2, 0.3, 0.05, 0.45, -0.1], d, 2.0, 0.1)
    assert (est.fallback, est.scale_collapsed, est.not_identifiable) == (True, True, False)
    # the joint fit: no flag, the observed information
    y = np.random.default_rng(1).normal(size=200) * 2.0
    est = rf.fit_gyro(y, d)
    assert (est.fallback, est.scale_fixed, est.variance_source) == (False, False, "observed")
    assert repr(est).endswith(f"iterations={est.iterations})")
    # stuck with sigma calibrated: the fixed-sigma fit after the fallback
    est = rf.fit_gyro(np.full(30, 7.0), d, sigma=0.2)
    assert (est.fallback, est.scale_fixed, est.not_identifiable) == (True, True, True)
    # sigma known: fixed, no fallback; a small window (below 32 samples) with sigma
    # calibrated: sigma held at it, the observed information of the rate
    assert rf.fit_gyro(y[:50], d, sigma=2.0, fix_sigma=True).scale_fixed
    small = rf.fit_gyro(y[:10], d, sigma=2.0)
    assert (small.scale_fixed, small.variance_source) == (True, "observed")
    # a ramp with sigma calibrated: the steady-window gate's closed form, the mean with the
    # law's variance of a mean, (sigma^2 + d^2/3) / N
    ramp = np.linspace(-50.0, 50.0, 128) + np.random.default_rng(3).normal(size=128) * 0.2
    est = rf.fit_gyro(ramp, d, sigma=0.2)
    assert (est.not_steady, est.scale_fixed, est.variance_source) == (True, True, "expected")
    assert est.rate == pytest.approx(ramp.mean(), abs=1e-12)
    assert est.std_err == pytest.approx(np.sqrt((0.2**2 + d * d / 3) / 128), rel=1e-12)
    assert "not_steady=True" in repr(est)
    assert not rf.fit_gyro(y, d, sigma=2.0).not_steady
    # the centripetal sensor near rest says nothing about the rate
    acc = np.random.default_rng(2).normal(size=50) * 0.1
    est = rf.fit_centripetal(acc, 0.05, 0.25, pilot_rate=0.01)
    assert est.uninformative
    assert not est.fallback
    # a stuck encoder (its scale calibrated at 1): collapsed, fitted with the scale fixed
    est = rf.fit_encoder([0.0, 1.0, 2.0, 3.0], [5, 5, 5, 5], MIX)
    assert (est.fallback, est.scale_collapsed, est.scale_fixed) == (True, True, True)
    # classical estimators: their own formula, no flag
    est = rf.sample_mean_rate([1.0, 2.0, 3.0])
    assert (est.fallback, est.variance_source) == (False, "closed_form")
    # built in Python: no flag by default, or the ones given
    est = rf.RateEstimate(1.0, 0.1)
    assert (est.fallback, est.uninformative, est.variance_source) == (False, False, "observed")
    est = rf.RateEstimate(1.0, 0.1, variance_source="expected", not_identifiable=True)
    assert (est.fallback, est.not_identifiable, est.variance_source) == (True, True, "expected")
    # batches: one entry per window
    b = rf.fit_gyro_batch(np.vstack([y[:50], np.full(50, 7.0)]), d)
    assert b.fallback.tolist() == [False, True]
    assert b.scale_collapsed.tolist() == [False, True]
    assert b.not_identifiable.tolist() == [False, True]
    assert b.scale_fixed.tolist() == [False, False]
    assert b.variance_source == ["observed", "closed_form"]
    b = rf.fit_encoder_batch([0.0, 1.0, 2.0, 3.0], [[5, 5, 5, 5], [0, 10, 20, 31]], MIX)
    assert b.scale_collapsed.tolist() == [True, False]


def test_uint64_counts_within_int64_are_accepted() -> None:
    t = [0.0, 1.0, 2.0]
    counts = np.array([0, 10, 2**63 - 1], dtype=np.uint64)
    ref = rf.fit_encoder(t, counts.astype(np.int64), MIX)
    est = rf.fit_encoder(t, counts, MIX)
    assert (est.rate, est.first_count) == (ref.rate, ref.first_count)
    small = rf.fit_encoder(t, np.array([0, 10, 20], dtype=np.uint64), MIX)
    assert small.rate == rf.fit_encoder(t, [0, 10, 20], MIX).rate


def test_fusion_of_extreme_estimates() -> None:
    # a subnormal variance: its weight is taken relative to the smallest variance, so the good
    # estimate beside it is kept (it dominates)
    f = rf.fuse([(1.0, 5e-324), (1.0, 1.0)])
    assert (f.rate, f.variance, f.used, f.chi2) == (1.0, 5e-324, 2, 0.0)
    assert f.weights[0] == 1.0
    # a large but representable rate fuses
    f = rf.fuse([(1e300, 2.0**-996), (1e300, 2.0**-900)])
    assert (f.rate, f.chi2) == (1e300, 0.0)


def test_simulating_an_absurd_rate_is_refused() -> None:
    with pytest.raises(ValueError, match=re.escape("rate must be at most 1e4 rad/s in magnitude")):
        rf.simulate(rate=1e300, duration=0.1)
    rec = rf.simulate(rate=1e4, duration=0.01)
    assert np.isfinite(rec.centripetal).all()
    assert np.isfinite(rec.gyro).all()


def test_a_missing_calibration_field_is_missing_at_the_top_level() -> None:
    bad = rf.study_calibration().to_toml().replace("radius = 0.25\n", "", 1)
    with pytest.raises(ValueError, match=re.escape("cal.toml: missing field `radius` at the top")):
        rf.Calibration.from_toml(bad, "cal.toml")


def _copy(rec: rf.Recording, **change: Any) -> rf.Recording:
    streams: dict[str, Any] = {
        "encoder_times": rec.encoder_times,
        "encoder_counts": rec.encoder_counts,
        "gyro_times": rec.gyro_times,
        "gyro": rec.gyro,
        "centripetal_times": rec.centripetal_times,
        "centripetal": rec.centripetal,
    }
    streams.update(change)
    return rf.Recording(rec.counts_per_revolution, rec.radius, **streams)


def test_estimate_on_degenerate_recordings() -> None:
    # no samples: an error naming the recording (see SIM_VALUE_ERRORS)
    with pytest.raises(ValueError, match=re.escape("recording has no samples")):
        rf.estimate(rf.Recording(REC.counts_per_revolution, REC.radius))
    # a duplicated encoder timestamp (allowed in a recording): the second sample is dropped and
    # counted, and the encoder ML answers from the rest
    t = REC.encoder_times.copy()
    t[5] = t[4]
    table = rf.estimate(_copy(REC, encoder_times=t))
    clean = rf.estimate(REC)
    assert np.isfinite(table["encoder_ml_deg_s"]).all()
    assert abs(table["encoder_ml_deg_s"][0] - clean["encoder_ml_deg_s"][0]) < (
        3.0 * clean["encoder_ml_se"][0]
    )
    assert table["dropped_samples"].tolist() == [1.0] + [0.0] * (len(table["dropped_samples"]) - 1)
    # a gyro reading 1e300 everywhere: weight 0, the fused rates are the other sensors'
    table = rf.estimate(_copy(REC, gyro=np.full(REC.gyro.size, 1e300)))
    assert np.isfinite(table["ml_fusion_deg_s"]).all()
    assert np.isfinite(table["checked_deg_s"]).all()
    assert (table["w_gyro"] == 0).all()
    # NaN samples cannot reach the pipeline from Python: the Recording refuses them
    with pytest.raises(ValueError, match=re.escape("gyro[1]")):
        _copy(REC, gyro=np.r_[REC.gyro[:1], np.nan, REC.gyro[2:]])


def test_a_recording_of_another_stand_is_refused() -> None:
    # the same motion on an encoder of twice the resolution, estimated with the default stand's
    # calibration: refused (its encoder's rate would be twice the truth), naming both values
    other = rf.Recording(
        2 * REC.counts_per_revolution,
        REC.radius,
        encoder_times=REC.encoder_times,
        encoder_counts=2 * REC.encoder_counts,
        gyro_times=REC.gyro_times,
        gyro=REC.gyro,
    )
    why = f"recording has an encoder of {2 * REC.counts_per_revolution} counts per revolution"
    with pytest.raises(ValueError, match=re.escape(why)):
        rf.estimate(other)
    with pytest.raises(ValueError, match=re.escape(why)):
        rf.Stream.replay(other, window=64)
    wider = rf.Recording(
        REC.counts_per_revolution, 2 * REC.radius, gyro_times=REC.gyro_times, gyro=REC.gyro
    )
    with pytest.raises(ValueError, match=re.escape("accelerometers at a radius of")):
        rf.estimate(wider)
    # calibrating the default stand from another stand's recordings
    with pytest.raises(ValueError, match=re.escape("rest: static recording has an encoder of")):
        rf.calibrate(other, [(REC, 0.1), (REC, -0.1), (REC, 0.2)])
