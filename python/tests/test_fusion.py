"""fuse, RateEstimate and FusedEstimate: the inverse-variance formulas, budgets, intervals."""

import numpy as np
import pytest
from scipy import stats

import ratefuse as rf


def test_equal_sensors_halve_the_variance() -> None:
    f = rf.fuse([(1.0, 4.0), (3.0, 4.0)])
    assert f.rate == 2.0
    assert f.variance == 2.0
    assert f.std_err == np.sqrt(2.0)
    np.testing.assert_array_equal(f.weights, [0.5, 0.5])
    assert f.used == 2
    assert f.chi2 == 0.5


def test_rate_estimates_pairs_and_absent_sensors_mix() -> None:
    a = rf.RateEstimate(1.0, 0.1, sigma=0.3, loglike=-12.5, converged=True, iterations=4)
    f = rf.fuse([a, None, (1.2, 0.04)])
    p = np.array([1 / 0.01, 0.0, 1 / 0.04])
    np.testing.assert_allclose(f.weights, p / p.sum(), rtol=1e-15)
    assert f.rate == pytest.approx((100 * 1.0 + 25 * 1.2) / 125, rel=1e-15)
    assert f.used == 2


def test_systematic_budgets_enter_the_weights() -> None:
    # pilot passes: budgets at the fused rate; replicate the final pass by hand
    est = [(100.0, 1e-6), (100.001, 1e-4)]
    sys = [rf.Systematic(bias=0.0, scale=1e-4), None]
    f = rf.fuse(est, sys)
    v = np.array([1e-6 + (1e-4 * f.rate) ** 2, 1e-4])  # the budget at the fused rate
    p = 1 / v
    assert f.weights[0] == pytest.approx(p[0] / p.sum(), rel=1e-9)
    assert f.rate == pytest.approx(float(p @ [100.0, 100.001] / p.sum()), rel=1e-12)
    assert rf.fuse(est, [(0.0, 1e-4), None]).rate == f.rate
    assert rf.fuse(est, [(0.0, 1e-4, 0.0), (0.0, 0.0)]).rate == f.rate
    s = rf.Systematic(0.01, 1e-4, 2e-3)
    assert s.variance_at(2.0) == pytest.approx(
        0.01**2 + (1e-4 * 2.0) ** 2 + (2e-3 / 2.0) ** 2, rel=1e-15
    )
    assert (s.bias, s.scale, s.inv_rate) == (0.01, 1e-4, 2e-3)


# levels whose 1 - level is exact in binary, so both sides see the same tail
@pytest.mark.parametrize("level", [0.5, 0.6875, 0.9375, 1 - 2.0**-7, 1 - 2.0**-40])
def test_conf_int_uses_the_normal_quantile(level: float) -> None:
    r = rf.RateEstimate(2.0, 0.25)
    lo, hi = r.conf_int(level)
    z = stats.norm.isf((1 - level) / 2)
    assert (hi - 2.0) / 0.25 == pytest.approx(z, rel=1e-12)
    assert (2.0 - lo) / 0.25 == pytest.approx(z, rel=1e-12)
    f = rf.fuse([(2.0, 0.0625)])
    assert f.conf_int(level) == pytest.approx((lo, hi), rel=1e-15)


def test_rate_estimate_fields() -> None:
    r = rf.RateEstimate(1.5, 0.2, sigma=0.1, loglike=-3.0, converged=False, iterations=7)
    assert (r.rate, r.std_err, r.sigma, r.loglike, r.converged, r.iterations) == (
        1.5,
        0.2,
        0.1,
        -3.0,
        False,
        7,
    )
    assert r.variance == pytest.approx(0.04, rel=1e-15)
    assert r.conf_int() == r.conf_int(0.95)
    unknown = rf.RateEstimate(1.5, 0.2)
    assert np.isnan(unknown.sigma)
    assert np.isnan(unknown.loglike)
    assert "RateEstimate(rate=1.5" in repr(r)


def test_classical_estimators() -> None:
    y = np.array([1.0, 3.0, 2.0, 2.5])
    e = rf.sample_mean_rate(y, scale=2.0, bias=0.5)
    assert e.rate == pytest.approx((y.mean() - 0.5) / 2.0, rel=1e-15)
    assert e.std_err == pytest.approx(y.std(ddof=1) / np.sqrt(4) / 2.0, rel=1e-14)
    t = np.array([0.0, 0.1, 0.25, 0.3, 0.5])
    a = 3.0 + 2.0 * t + np.array([1e-3, -2e-3, 0.0, 1e-3, 5e-4])
    s = rf.ls_slope(t, a)
    fit = stats.linregress(t, a)
    assert s.rate == pytest.approx(fit.slope, rel=1e-12)
    assert s.std_err == pytest.approx(fit.stderr, rel=1e-10)


def test_scale_factor_fits() -> None:
    g = np.array([-2.0, -1.0, 0.0, 1.0, 2.0])
    y = 0.5 + 1.25 * g
    f = rf.fit_scale_factor(g, y, np.full(5, 1e-4))
    assert f.scale == pytest.approx(1.25, rel=1e-14)
    assert f.bias == pytest.approx(0.5, abs=1e-14)
    assert f.scale_se == pytest.approx(np.sqrt(1e-5), rel=1e-12)
    assert f.dof == 3
    o = rf.fit_scale_factor(g, y, np.full(5, 1e-4), bias=0.5)
    assert o.scale == pytest.approx(1.25, rel=1e-14)
    assert o.bias_se == 0.0
    pos = rf.fit_scale_factor([1.0, 2.0, 3.0], [1.0001, 2.0002, 3.0003], [1e-6] * 3, bias=0.0)
    neg = rf.fit_scale_factor([-1.0, -2.0, -3.0], [-0.9999, -1.9998, -2.9997], [1e-6] * 3, bias=0.0)
    ppm, se = rf.scale_asymmetry(pos, neg)
    assert ppm == pytest.approx(200.0, rel=1e-6)
    assert se > 0
