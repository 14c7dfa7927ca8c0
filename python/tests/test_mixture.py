"""GaussMixture: the density against scipy, and the EM fit against scikit-learn on the same data."""

import numpy as np
import pytest
from scipy import special, stats
from sklearn.mixture import GaussianMixture

import ratefuse as rf


def draw(rng: np.random.Generator, n: int, w, mu, sd) -> np.ndarray:
    comp = rng.choice(len(w), size=n, p=w)
    return rng.normal(np.asarray(mu)[comp], np.asarray(sd)[comp])


def test_logpdf_matches_scipy() -> None:
    w, mu, sd = np.array([0.2, 0.5, 0.3]), np.array([-3.0, 0.0, 2.5]), np.array([0.4, 0.8, 0.3])
    m = rf.GaussMixture(w, mu, sd)
    e = np.linspace(-40.0, 40.0, 801)
    for scale in (1.0, 0.37, 2.5):
        x = e / scale
        want = special.logsumexp(stats.norm.logpdf(x[:, None], mu, sd), b=w, axis=1) - np.log(scale)
        got = m.logpdf(e, scale)
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13)
    assert m.logpdf(0.3) == m.logpdf(0.3, 1.0)
    assert isinstance(m.logpdf(0.3), float)
    np.testing.assert_array_equal(m.weights, w)
    np.testing.assert_array_equal(m.means, mu)
    np.testing.assert_array_equal(m.sigmas, sd)
    assert len(m) == m.n_components == 3
    assert m.mean == pytest.approx(float(w @ mu))


def test_fisher_information_scales() -> None:
    m = rf.GaussMixture([1.0], [0.0], [0.5])
    assert m.fisher_information() == pytest.approx(4.0, rel=1e-12)
    assert m.fisher_information(2.0) == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("seed", [11, 12, 13])
def test_fit_is_no_worse_than_scikit_learn(seed: int) -> None:
    rng = np.random.default_rng(seed)
    x = draw(rng, 3000, [0.2, 0.5, 0.3], [-3.0, 0.0, 2.5], [0.4, 0.8, 0.3])
    ours = rf.fit_mixture(x, components=3)
    gm = GaussianMixture(
        n_components=3, tol=1e-10, max_iter=2000, n_init=10, reg_covar=1e-9, random_state=0
    )
    gm.fit(x.reshape(-1, 1))
    theirs = float(gm.score(x.reshape(-1, 1)) * x.size)
    assert ours.converged
    assert ours.n_components == 3
    # same likelihood surface: ours at least as high (to EM's tolerance)
    assert ours.loglike >= theirs - 1e-6 * abs(theirs), (ours.loglike, theirs)
    # the reported log-likelihood is that of the returned mixture
    assert ours.loglike == pytest.approx(float(np.sum(ours.mixture.logpdf(x))), rel=1e-10)
    order = np.argsort(gm.means_.ravel())
    np.testing.assert_allclose(ours.mixture.means, gm.means_.ravel()[order], atol=5e-3)
    np.testing.assert_allclose(ours.mixture.weights, gm.weights_[order], atol=5e-3)


def test_bic_chooses_the_generating_count() -> None:
    rng = np.random.default_rng(5)
    x = draw(rng, 4000, [0.3, 0.7], [-2.0, 1.5], [0.3, 0.5])
    fit = rf.fit_mixture(x, max_components=5)
    assert fit.n_components == 2
    m = rf.GaussMixture.fit(x, max_components=5)
    np.testing.assert_array_equal(m.means, fit.mixture.means)
    # BIC = -2 ln L + (3k - 1) ln n
    assert fit.bic == pytest.approx(-2.0 * fit.loglike + 5.0 * np.log(x.size), rel=1e-12)


def test_frequency_weights_equal_repeated_samples() -> None:
    x = np.array([0.0, 1.0, 5.0, 6.0, 6.5, 0.5, 5.5])
    c = np.array([2, 1, 1, 3, 1, 1, 2])
    a = rf.fit_mixture(x, weights=c, components=2)
    b = rf.fit_mixture(np.repeat(x, c), components=2)
    assert a.loglike == pytest.approx(b.loglike, abs=1e-8)
