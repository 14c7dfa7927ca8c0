"""fit_gyro and fit_encoder against scipy.optimize.minimize on the same likelihood, written
here with scipy.special alone: the rates agree within 1e-6 of their standard errors, and the
standard errors with a finite-difference observed information."""

import math
import re
import sys

import numpy as np
import pytest
from scipy import optimize, special

import ratefuse as rf


def ug_logpdf(e: np.ndarray, d: float, sigma: float) -> np.ndarray:
    """ln of the uniform(+-d) + N(0, sigma^2) density (log_ndtr, reflected to the lower tail)."""
    ae = np.abs(e)
    la = special.log_ndtr(-(ae + d) / sigma)
    lb = special.log_ndtr((d - ae) / sigma)
    x = la - lb
    l1 = np.where(x > -math.log(2.0), np.log(-np.expm1(x)), np.log1p(-np.exp(x)))
    return lb + l1 - math.log(2.0 * d)


def hessian(f, x: np.ndarray, h: np.ndarray) -> np.ndarray:
    n = x.size
    out = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            ei, ej = np.eye(n)[i] * h[i], np.eye(n)[j] * h[j]
            out[i, j] = (f(x + ei + ej) - f(x + ei - ej) - f(x - ei + ej) + f(x - ei - ej)) / (
                4 * h[i] * h[j]
            )
    return out


def gradient(f, x: np.ndarray, h: np.ndarray) -> np.ndarray:
    return np.array([(f(x + e) - f(x - e)) / (2 * e[i]) for i, e in enumerate(np.diag(h))])


def polish(nll, x0: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """scipy's optimum, in coordinates scaled to about one standard error each.

    Nelder-Mead (scipy.optimize.minimize) finds the optimum to about 1e-7 of a standard error
    (the objective, of order n, resolves no finer); Newton's method on the gradient by central
    differences of step 1e-3 standard errors (rounding error about eps n / 1e-3, truncation
    about 1e-6 of the third derivative) then takes it below 1e-8.
    """
    f = lambda z: nll(x0 + z * scale)  # noqa: E731
    h = np.full(x0.size, 1e-3)
    res = optimize.minimize(
        f,
        np.zeros_like(x0),
        method="Nelder-Mead",
        options={"xatol": 1e-9, "fatol": 1e-14, "maxiter": 20000, "maxfev": 40000},
    )
    # Newton on the gradient (scipy.optimize.root) from the Nelder-Mead point
    root = optimize.root(
        lambda z: gradient(f, z, h), res.x, jac=lambda z: hessian(f, z, h), tol=1e-13
    )
    assert np.max(np.abs(gradient(f, root.x, h))) < 1e-8, root
    return x0 + root.x * scale


@pytest.mark.parametrize("seed", range(6))
def test_fit_gyro_matches_scipy(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    n, d, sigma, m, b, omega = 400, 0.05, 0.3, 2.0, 0.1, rng.uniform(-3, 3)
    y = m * omega + b + rng.uniform(-d, d, n) + sigma * rng.standard_normal(n)
    est = rf.fit_gyro(y, d, m, b)
    assert est.converged

    def nll(p: np.ndarray) -> float:
        return -float(np.sum(ug_logpdf(y - p[0], d, math.exp(p[1]))))

    x0 = np.array([np.mean(y), math.log(np.std(y))])
    se0 = np.array([np.std(y) / math.sqrt(n), 1 / math.sqrt(2 * n)])
    mu, ls = polish(nll, x0, se0)
    rate = (mu - b) / m
    assert abs(est.rate - rate) <= 1e-6 * est.std_err, (est.rate, rate, est.std_err)
    assert est.sigma == pytest.approx(math.exp(ls), rel=1e-6)
    # the core reports the log-likelihood of its last evaluated point, before the final Newton
    # correction: equal to a few 1e-9
    assert est.loglike == pytest.approx(-nll(np.array([mu, ls])), abs=1e-6)
    cov = np.linalg.inv(hessian(nll, np.array([mu, ls]), 1e-3 * se0))
    assert est.std_err == pytest.approx(math.sqrt(cov[0, 0]) / abs(m), rel=1e-4)


@pytest.mark.parametrize("seed", range(4))
def test_fit_gyro_with_a_calibration_prior_matches_scipy(seed: int) -> None:
    # h = 100, N = 300: a window whose range may fall below 2d, where the plain joint ML does not
    # exist; with the prior on ln sigma the penalised maximum does, and scipy finds the same one
    rng = np.random.default_rng(300 + seed)
    n, d, sigma, omega = 300, 0.5, 0.005, 0.7
    y = omega + rng.uniform(-d, d, n) + sigma * rng.standard_normal(n)
    s_cal, rel = sigma * 1.03, 0.05
    est = rf.fit_gyro(y, d, sigma=s_cal, sigma_rel_err=rel)
    assert est.converged

    def nll(p: np.ndarray) -> float:
        pen = (p[1] - math.log(s_cal)) ** 2 / (2 * rel**2)
        return -float(np.sum(ug_logpdf(y - p[0], d, math.exp(p[1])))) + pen

    x0 = np.array([0.5 * (y.min() + y.max()), math.log(s_cal)])
    se0 = np.array([sigma, rel])
    mu, ls = polish(nll, x0, se0)
    assert abs(est.rate - mu) <= 1e-6 * est.std_err, (est.rate, mu, est.std_err)
    assert est.sigma == pytest.approx(math.exp(ls), rel=1e-6)
    # the reported log-likelihood is the data's, without the prior
    data_ll = float(np.sum(ug_logpdf(y - mu, d, math.exp(ls))))
    assert est.loglike == pytest.approx(data_ll, abs=1e-6)


def test_fit_gyro_batch_equals_single_windows(rng: np.random.Generator) -> None:
    d, sigma = 0.05, 0.3
    y = 1.5 + rng.uniform(-d, d, (5, 200)) + sigma * rng.standard_normal((5, 200))
    batch = rf.fit_gyro_batch(y, d)
    assert len(batch) == 5
    for i in range(5):
        one = rf.fit_gyro(y[i], d)
        assert batch.rate[i] == one.rate
        assert batch.std_err[i] == one.std_err
        assert batch.sigma[i] == one.sigma
        assert batch.iterations[i] == one.iterations
    assert batch.offset is None
    warm = rf.fit_gyro_batch(y, d, warm_start=True)
    np.testing.assert_allclose(warm.rate, batch.rate, rtol=0, atol=1e-6 * batch.std_err.min())


MIX = rf.GaussMixture([0.3, 0.7], [-0.5, 0.2143], [0.4, 0.3])


def encoder_window(rng: np.random.Generator, n: int, k: float, offset: int):
    t = np.sort(rng.uniform(0.0, 0.1, n))
    comp = rng.choice(2, n, p=MIX.weights)
    e = rng.normal(MIX.means[comp], MIX.sigmas[comp])
    rate = rng.uniform(-5.0, 5.0)
    c = np.round(offset + k * rate * t + e).astype(np.int64)
    return t, c


@pytest.mark.parametrize("seed", range(6))
def test_fit_encoder_matches_scipy(seed: int) -> None:
    rng = np.random.default_rng(200 + seed)
    n, k = 300, 2.0e4
    t, c = encoder_window(rng, n, k, offset=2**31 + seed)
    est = rf.fit_encoder(t, c, MIX, k, scale=None)
    assert isinstance(est, rf.EncoderEstimate)
    assert est.converged
    tr = t - t[0]
    cr = (c - c[0]).astype(float)
    w, mu, sd = MIX.weights, MIX.means, MIX.sigmas

    def nll(p: np.ndarray) -> float:
        lam = math.exp(p[2])
        x = (cr - p[0] - p[1] * tr) / lam
        lg = special.logsumexp(
            -0.5 * ((x[:, None] - mu) / sd) ** 2, b=w / (sd * math.sqrt(2 * math.pi)), axis=1
        )
        return -float(np.sum(lg - p[2]))

    ls = np.polyfit(tr, cr, 1)
    x0 = np.array([ls[1], ls[0], 0.0])
    se0 = np.array([0.05, est.std_err * k, 0.05])
    p = polish(nll, x0, se0)
    rate = p[1] / k
    assert abs(est.rate - rate) <= 1e-6 * est.std_err, (est.rate, rate, est.std_err)
    assert est.scale == pytest.approx(math.exp(p[2]), rel=1e-6)
    assert est.loglike == pytest.approx(-nll(p), abs=1e-6)
    cov = np.linalg.inv(hessian(nll, p, 1e-3 * se0))
    assert est.std_err == pytest.approx(math.sqrt(cov[1, 1]) / k, rel=1e-4)
    # the angle at the window's mean time, from the first count
    assert est.offset == pytest.approx(
        (p[0] + p[1] * est.time) / k, abs=1e-6 * abs(est.offset) + 1e-12
    )
    assert est.first_count == c[0]


def test_fit_encoder_batch_equals_single_windows(rng: np.random.Generator) -> None:
    k = 2.0e4
    t, _ = encoder_window(rng, 150, k, 0)
    rows = np.stack(
        [
            np.round(k * r * t + rng.normal(0.0, 0.35, t.size)).astype(np.int64)
            for r in (0.5, -1.0, 3.0)
        ]
    )
    batch = rf.fit_encoder_batch(t, rows, MIX, k)
    two_d = rf.fit_encoder_batch(np.tile(t, (3, 1)), rows, MIX, k)
    np.testing.assert_array_equal(batch.rate, two_d.rate)
    for i in range(3):
        one = rf.fit_encoder(t, rows[i], MIX, k)
        assert batch.rate[i] == one.rate
        assert batch.std_err[i] == one.std_err
        assert batch.offset is not None
        assert batch.offset[i] == one.offset


def test_fit_encoder_float_angles_equal_the_integer_path(rng: np.random.Generator) -> None:
    """Whole counts passed as float64 give the integer path's estimate exactly (tolerance 0):
    the counts, below 2**52 in magnitude, convert to float64 exactly, their differences from
    the first are exact too, and MIX (standard deviation 0.47 counts) is solved in the counts'
    own unit, so the solver sees bit-identical data. The same windows in degrees (angles,
    mixture and counts_per_rad in degrees) are solved in a power-of-two unit near the
    mixture's spread and agree within the solver's tolerance: the rate within 1e-6 standard
    errors, the standard error within 1e-6 of itself."""
    k = 2.0e4
    deg = 180.0 / math.pi
    u = deg / k  # degrees per count
    mix_deg = rf.GaussMixture(MIX.weights, MIX.means * u, MIX.sigmas * u)
    for i, offset in enumerate([0, 2**31 - 7, -(3 * 2**40), 2**51 - 123]):
        t, c = encoder_window(rng, [50, 300][i % 2], k, offset)
        for scale in (1.0, None):
            a = rf.fit_encoder(t, c, MIX, k, scale=scale)
            b = rf.fit_encoder(t, c.astype(np.float64), MIX, k, scale=scale)
            assert not a.fallback
            for name in ("rate", "std_err", "sigma", "loglike", "offset", "offset_std_err"):
                assert getattr(b, name) == getattr(a, name), name
            assert (b.iterations, b.variance_source) == (a.iterations, a.variance_source)
            assert b.first_count == 0
            assert a.first_count == c[0]
            d = rf.fit_encoder(t, (c - c[0]) * u, mix_deg, deg, scale=scale)
            assert abs(d.rate - a.rate) <= 1e-6 * a.std_err, (d.rate, a.rate)
            assert d.std_err == pytest.approx(a.std_err, rel=1e-6)
            assert d.offset == pytest.approx(a.offset, rel=1e-6, abs=1e-6 * a.offset_std_err)
            # the log-likelihood is in the angles' unit: the density in degrees
            assert d.loglike == pytest.approx(a.loglike - t.size * math.log(u), abs=1e-6)
    # float32 angles are taken too (converted to float64)
    t, c = encoder_window(rng, 100, k, 0)
    a = rf.fit_encoder(t, c, MIX, k)
    assert rf.fit_encoder(t, c.astype(np.float32), MIX, k).rate == a.rate


def test_fit_encoder_batch_float_angles(rng: np.random.Generator) -> None:
    k = 2.0e4
    t, _ = encoder_window(rng, 150, k, 0)
    rows = np.stack(
        [
            np.round(2**40 + k * r * t + rng.normal(0.0, 0.35, t.size)).astype(np.int64)
            for r in (0.5, -1.0, 3.0)
        ]
    )
    for warm in (False, True):
        ints = rf.fit_encoder_batch(t, rows, MIX, k, warm_start=warm)
        reals = rf.fit_encoder_batch(t, rows.astype(np.float64), MIX, k, warm_start=warm)
        for name in ("rate", "std_err", "sigma", "loglike", "iterations", "offset"):
            np.testing.assert_array_equal(getattr(reals, name), getattr(ints, name), name)
    # radians: the same windows as angles, the mixture in radians, the default counts_per_rad
    mix_rad = rf.GaussMixture(MIX.weights, MIX.means / k, MIX.sigmas / k)
    rad = rf.fit_encoder_batch(t, (rows - rows[:, :1]) / k, mix_rad)
    ints = rf.fit_encoder_batch(t, rows, MIX, k)
    np.testing.assert_allclose(rad.rate, ints.rate, rtol=0, atol=1e-6 * ints.std_err.min())
    np.testing.assert_allclose(rad.std_err, ints.std_err, rtol=1e-6)
    one = rf.fit_encoder(t, (rows[1] - rows[1, 0]) / k, mix_rad)
    assert rad.rate[1] == one.rate


def test_accelerometers() -> None:
    rng = np.random.default_rng(3)
    d, sigma, radius, omega = 1e-3, 0.01, 0.5, 2.0
    y = omega**2 * radius + rng.uniform(-d, d, 400) + sigma * rng.standard_normal(400)
    ce = rf.fit_centripetal(y, d, radius, pilot_rate=-omega)
    assert isinstance(ce, rf.CentripetalEstimate)
    assert ce.rate < 0
    assert ce.rate == pytest.approx(-math.sqrt(ce.acceleration / radius), rel=1e-14)
    assert abs(ce.rate + omega) < 5 * ce.std_err
    assert not ce.uninformative
    at_rest = rf.fit_centripetal(sigma * rng.standard_normal(400), d, radius, pilot_rate=0.0)
    assert at_rest.uninformative
    alpha = rf.fit_tangential(
        0.3 * radius + rng.uniform(-d, d, 400) + sigma * rng.standard_normal(400), d, radius
    )
    assert abs(alpha.rate - 0.3) < 5 * alpha.std_err


BAD = [
    (lambda: rf.fit_gyro([], 0.5), ValueError, "samples"),
    (lambda: rf.fit_gyro([1.0, np.nan], 0.5), ValueError, "samples[1]"),
    (lambda: rf.fit_gyro([1.0, 2.0], 0.0), ValueError, "half_width"),
    (lambda: rf.fit_gyro([1.0, 2.0], 0.5, 0.0), ValueError, "scale"),
    (lambda: rf.fit_gyro([1.0, 2.0], 0.5, bias=np.inf), ValueError, "bias"),
    (lambda: rf.fit_gyro([1.0, 2.0], 0.5, sigma=-1.0), ValueError, "sigma"),
    (lambda: rf.fit_gyro([1.0, 2.0], 0.5, fix_sigma=True), ValueError, "sigma"),
    (
        lambda: rf.fit_gyro([1.0, 2.0], 0.5, sigma=0.1, sigma_rel_err=0.0),
        ValueError,
        "sigma_rel_err",
    ),
    (lambda: rf.fit_gyro([1.0, 2.0], 0.5, sigma_rel_err=0.05), ValueError, "sigma_rel_err"),
    (
        lambda: rf.fit_gyro_batch([[1.0, 2.0]], 0.5, sigma=0.1, sigma_rel_err=np.nan),
        ValueError,
        "sigma_rel_err",
    ),
    (lambda: rf.fit_gyro("abc", 0.5), TypeError, "samples"),
    (lambda: rf.fit_gyro_batch([1.0, 2.0], 0.5), ValueError, "samples"),
    (lambda: rf.fit_gyro_batch([[1.0, np.inf]], 0.5), ValueError, "samples[0, 1]"),
    (lambda: rf.fit_gyro_batch(np.zeros((0, 3)), 0.5), ValueError, "samples"),
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], [1.0, np.nan, 3.0], MIX), ValueError, "angles[1]"),
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], [1.0, 2.0, np.inf], MIX), ValueError, "angles[2]"),
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], [1 + 0j, 2, 3], MIX), TypeError, "angles"),
    (
        lambda: rf.fit_encoder_batch([0.0, 1.0, 2.0], [[0.0, 1.0, 2.0], [0.0, np.nan, 1.0]], MIX),
        ValueError,
        "angles[1, 1]",
    ),
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], ["a", "b", "c"], MIX), TypeError, "angles"),
    (lambda: rf.fit_encoder([0.0, 1.0], [1, 2, 3], MIX), ValueError, "angles"),
    (lambda: rf.fit_encoder([0.0, 2.0, 1.0], [1, 2, 3], MIX), ValueError, "times[2]"),
    (lambda: rf.fit_encoder([0.0, np.nan, 1.0], [1, 2, 3], MIX), ValueError, "times[1]"),
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], [1, 2, 3], MIX, 0.0), ValueError, "counts_per_rad"),
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], [1, 2, 3], MIX, scale=0.0), ValueError, "scale"),
    (lambda: rf.fit_encoder([0.0, 1.0, 2.0], [1, 2, 3], "mix"), TypeError, "mixture"),
    (lambda: rf.fit_encoder_batch([0.0, 1.0], [[1, 2, 3]], MIX), ValueError, "times"),
    (lambda: rf.fit_encoder_batch([0.0, 1.0, 2.0], [1, 2, 3], MIX), ValueError, "angles"),
    (lambda: rf.fit_centripetal([1.0, 2.0], 0.5, 0.0), ValueError, "radius"),
    (lambda: rf.fit_centripetal([1.0, 2.0], 0.5, 1.0, pilot_rate=np.nan), ValueError, "pilot_rate"),
    (lambda: rf.fit_tangential([], 0.5, 1.0), ValueError, "samples"),
]


@pytest.mark.parametrize(("call", "exc", "name"), BAD)
def test_bad_input_names_the_argument(call, exc: type, name: str) -> None:
    with pytest.raises(exc) as info:
        call()
    text = "\n".join([str(info.value), *getattr(info.value, "__notes__", [])])
    # pyo3 names an argument it cannot convert in a note (PEP 678, Python 3.11+)
    if exc is ValueError or sys.version_info >= (3, 11):
        assert re.search(r"(^|\W)" + re.escape(name), text), text
