"""allan_deviation against allantools.oadev on frequency data (1e-10 relative)."""

import allantools
import numpy as np
import pytest

import ratefuse as rf


def test_matches_allantools(rng: np.random.Generator) -> None:
    n, rate = 4000, 100.0
    y = 1e-3 * rng.standard_normal(n) + np.cumsum(1e-6 * rng.standard_normal(n)) + 0.25
    ms = np.array([1, 2, 3, 4, 8, 16, 32, 64, 100, 128, 256, 512, 1000, 1999])
    taus, adev, _, ns = allantools.oadev(y, rate=rate, data_type="freq", taus=ms / rate)
    got = rf.allan_deviation(y, 1.0 / rate, ms)
    np.testing.assert_allclose(got.tau, taus, rtol=1e-12)
    np.testing.assert_allclose(got.adev, adev, rtol=1e-10)
    np.testing.assert_array_equal(got.terms, ns)
    assert len(got) == ms.size


def test_default_factors_are_octaves(rng: np.random.Generator) -> None:
    y = rng.standard_normal(1000)
    a = rf.allan_deviation(y, 0.01)
    np.testing.assert_array_equal(a.tau, 0.01 * 2.0 ** np.arange(9))
    single = rf.allan_deviation(y, 0.01, 4)
    assert single.adev[0] == a.adev[2]


def test_readout_of_white_noise(rng: np.random.Generator) -> None:
    sigma_y, tau0 = 2e-3, 0.01
    y = sigma_y * rng.standard_normal(200_000)
    r = rf.allan_deviation(y, tau0).readout()
    # white rate noise: sigma(tau) = N / sqrt(tau) with N = sigma_y sqrt(tau0)
    assert r.arw == pytest.approx(sigma_y * np.sqrt(tau0), rel=0.05)
    same = rf.allan_readout(
        [0.01, 0.1, 1.0, 10.0], [0.002 / np.sqrt(t) for t in (0.01, 0.1, 1.0, 10.0)]
    )
    assert same.arw == pytest.approx(0.002, rel=1e-12)
    assert same.tau_min == 10.0
