"""UniformGauss.logpdf against 60-digit mpmath values and against a scipy.special.log_ndtr
formula, both to 1e-12 relative."""

import math

import mpmath
import numpy as np
import pytest
from scipy import special

import ratefuse as rf

mpmath.mp.dps = 60


def mp_logpdf(e: float, d: float, sigma: float) -> float:
    """ln([Phi((e+d)/s) - Phi((e-d)/s)] / 2d) at 60 digits.

    The density is even in e, so the mass is taken as Q((|e|-d)/s) - Q((|e|+d)/s) with
    Q(x) = erfc(x/sqrt2)/2, the upper tail: mpmath's erfc keeps its relative precision however
    small it gets, and at 60 digits the difference of the two tails loses at most the digits
    of their ratio, which stays far above the 17 that are compared.
    """
    ae, d_, s = mpmath.mpf(abs(e)), mpmath.mpf(d), mpmath.mpf(sigma)
    q = lambda x: mpmath.erfc(x / mpmath.sqrt(2)) / 2  # noqa: E731
    mass = q((ae - d_) / s) - q((ae + d_) / s)
    return float(mpmath.log(mass / (2 * d_)))


def close(got: float, want: float, rtol: float = 1e-12) -> bool:
    # relative to |ln f|, with the floor 1 where ln f crosses 0 (d ~ 1/2 and e inside the step)
    return abs(got - want) <= rtol * max(abs(want), 1.0)


# (half_width d, sigma, e): the narrow branch (d/sigma < 0.1), the wide one, the switch at
# d/sigma = 0.1, the centre, the edges, and tails down to ln f ~ -5e5.
MP_POINTS = [
    (d, s, e)
    for d, s in [
        (1.0, 1.0),
        (1.0, 0.01),
        (1.0, 10.0),
        (1e-3, 1.0),
        (0.5, 1e-4),
        (1.0, 9.999999),
        (2.0, 0.3),
    ]
    for e in [0.0, 0.3 * d, d - 1e-9, d, 1.5 * d, 3.0 * s + d, -(10.0 * s + d), 40.0 * s, 1e3 * s]
]


@pytest.mark.parametrize(("d", "sigma", "e"), MP_POINTS)
def test_logpdf_matches_mpmath(d: float, sigma: float, e: float) -> None:
    got = rf.UniformGauss(d).logpdf(e, sigma)
    want = mp_logpdf(e, d, sigma)
    assert close(got, want), (got, want)


def scipy_logpdf(e: np.ndarray, d: float, sigma: np.ndarray) -> np.ndarray:
    """ln f from scipy: reflect to the lower tail, a = -(|e|+d)/s < b = (d-|e|)/s, then
    ln(Phi(b) - Phi(a)) = ln Phi(b) + log1mexp(ln Phi(a) - ln Phi(b)) with Maechler's switch."""
    ae = np.abs(e)
    la = special.log_ndtr(-(ae + d) / sigma)
    lb = special.log_ndtr((d - ae) / sigma)
    x = la - lb
    log1mexp = np.where(x > -math.log(2.0), np.log(-np.expm1(x)), np.log1p(-np.exp(x)))
    return lb + log1mexp - math.log(2.0 * d)


def scipy_formula_is_accurate(e: np.ndarray, d: float, sigma: np.ndarray) -> np.ndarray:
    """Where the scipy formula itself holds 1e-12.

    log_ndtr is accurate to a few ulp everywhere, but the formula then subtracts
    ln Phi(a) - ln Phi(b): in the far tail both are about -x^2/2 and their difference (about
    -2|e|d/sigma^2) can be small, so its rounding error, relative to the difference, is about
    eps * |ln Phi(a)| / |ln Phi(a) - ln Phi(b)|. log1mexp then turns an error dx into a relative
    error of at most dx / |x| in the mass when x is near 0 (a narrow interval). Points where
    eps * |ln Phi(a)| / |x| or eps / |x| exceed 1e-14 are left to the mpmath test (that is,
    narrow steps d << sigma, and narrow steps in the tail).
    """
    ae = np.abs(e)
    la = special.log_ndtr(-(ae + d) / sigma)
    lb = special.log_ndtr((d - ae) / sigma)
    x = np.abs(la - lb)
    eps = np.finfo(float).eps
    return (eps * np.maximum(np.abs(la), 1.0) / x < 1e-14) & (x > 0)


def test_logpdf_matches_scipy_log_ndtr_formula() -> None:
    checked = 0
    for d in [0.5, 1.0, 3.0]:
        ug = rf.UniformGauss(d)
        sigma = np.geomspace(1e-3, 20.0, 31)[:, None]
        e = np.concatenate([np.linspace(-5.0 * d, 5.0 * d, 41), [100.0, -250.0]])[None, :]
        e, sigma = np.broadcast_arrays(e, sigma)
        ok = scipy_formula_is_accurate(e, d, sigma)
        got = ug.logpdf(e[ok], sigma[ok])
        want = scipy_logpdf(e[ok], d, sigma[ok])
        np.testing.assert_array_less(np.abs(got - want), 1e-12 * np.maximum(np.abs(want), 1.0))
        checked += int(ok.sum())
    assert checked > 2000  # most of the grid is in the formula's accurate region


def test_density_integrates_to_one() -> None:
    from scipy import integrate

    ug = rf.UniformGauss(0.7)
    total, _ = integrate.quad(
        lambda x: math.exp(ug.logpdf(x, 0.2)), -5.0, 5.0, points=[-0.7, 0.7], limit=200
    )
    assert abs(total - 1.0) < 1e-10


def test_fisher_information_values() -> None:
    # J(h) of METHOD.md at h = d/sigma = 1 and 10, divided by sigma^2
    ug = rf.UniformGauss(1.0)
    assert round(ug.fisher_information(1.0), 5) == 0.75082
    assert round(ug.fisher_information(0.1) * 0.01, 6) == 0.090320
    arr = ug.fisher_information(np.array([1.0, 0.1]))
    assert arr.shape == (2,)
    assert arr[0] == ug.fisher_information(1.0)


def test_shapes_follow_the_input() -> None:
    ug = rf.UniformGauss(1.0)
    assert isinstance(ug.logpdf(0.5, 1.0), float)
    assert isinstance(ug.logpdf(np.float64(0.5), 1.0), float)
    zero_d = ug.logpdf(np.array(0.5), 1.0)
    assert isinstance(zero_d, np.ndarray)
    assert zero_d.shape == ()
    assert ug.logpdf([0.5, 1.0], 1.0).shape == (2,)
    grid = ug.logpdf(np.zeros((4, 3)), np.array([0.5, 1.0, 2.0]))
    assert grid.shape == (4, 3)
    assert grid.dtype == np.float64
    np.testing.assert_array_equal(grid[2], [ug.logpdf(0.0, s) for s in (0.5, 1.0, 2.0)])
    # integer and float32 input are converted; a non-contiguous view too
    assert ug.logpdf(np.array([1], dtype=np.int32), 2)[0] == ug.logpdf(1.0, 2.0)
    x = np.linspace(-3, 3, 20)
    np.testing.assert_array_equal(ug.logpdf(x[::3], 1.0), ug.logpdf(x[::3].copy(), 1.0))
    assert ug.half_width == 1.0
