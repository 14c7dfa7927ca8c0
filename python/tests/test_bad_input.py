"""Bad input: ValueError naming the argument for values outside the domain, TypeError for what
cannot be converted; never a crash."""

import re
import sys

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
