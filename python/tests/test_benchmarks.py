"""python/benchmarks/bench_scipy.py in quick mode: ratefuse and scipy's BFGS give the same rates
on the same windows. Only the answers are checked, never a time."""

from __future__ import annotations

import importlib.util
import math
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
from numpy.typing import NDArray

import ratefuse as rf

FloatArray = NDArray[np.float64]
Objective = Callable[[FloatArray], tuple[float, FloatArray]]

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_scipy.py"


@pytest.fixture(scope="module")
def bench() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_scipy", SCRIPT)
    assert spec is not None
    assert spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    # dataclasses look their module up in sys.modules
    sys.modules[spec.name] = mod
    try:
        spec.loader.exec_module(mod)
    finally:
        del sys.modules[spec.name]
    return mod


def test_answers_agree_in_every_case(bench: ModuleType) -> None:
    rows = bench.run_cases(bench.Config.quick(), seed=11)
    assert [r.label for r in rows] == [
        "gyro continuous, h=1",
        "gyro continuous, h=10",
        "gyro continuous, h=1",
        "gyro continuous, h=10",
        "gyro quantised, h=1",
        "gyro quantised, h=1 (scipy on np.unique groups)",
        "encoder",
        "encoder",
    ]
    for r in rows:
        assert r.windows >= 1, r
        assert r.max_diff_se <= bench.AGREEMENT_SE, r
        assert r.batch_equals_fit, r
        # most windows are solved (a fallback is dropped, not compared)
        assert r.excluded <= r.generated // 4, r
        for t in (r.rf_fit_us, r.rf_batch_us, r.scipy_us):
            assert math.isfinite(t)
            assert t > 0


def test_scipy_likelihoods_match_ratefuse(bench: ModuleType) -> None:
    """The scipy side's log-densities are ratefuse's (so both fit the same likelihood)."""
    d = bench.GYRO_D
    e = np.array([-40.0, -3.0, -1.0, -0.2, 0.0, 0.7, 1.0, 2.5, 30.0]) * d
    for h in (1.0, 10.0):
        sigma = d / h
        x = e / d
        # ug_nll_grad works in units of d: add back ln d per sample
        ours = np.array(
            [
                -bench.ug_nll_grad(np.array([0.0, math.log(1 / h)]), x[i : i + 1], None)[0]
                for i in range(x.size)
            ]
        ) - math.log(d)
        np.testing.assert_allclose(ours, rf.UniformGauss(d).logpdf(e, sigma), rtol=1e-12)
    mix = bench.Mixture.of(bench.ENC_WEIGHTS, bench.ENC_MEANS, bench.ENC_SIGMAS)
    g = rf.GaussMixture(bench.ENC_WEIGHTS, bench.ENC_MEANS, bench.ENC_SIGMAS)
    r = np.array([-8.0, -1.0, -0.25, 0.0, 0.3, 2.0, 9.0])
    lam = 1.3
    tau = np.zeros(1)
    ours = np.array(
        [
            -bench.mix_nll_grad(np.array([0.0, 0.0, math.log(lam)]), tau, r[i : i + 1], mix)[0]
            for i in range(r.size)
        ]
    )
    np.testing.assert_allclose(ours, g.logpdf(r, lam), rtol=1e-12)


def test_gradients_match_finite_differences(bench: ModuleType) -> None:
    rng = np.random.default_rng(5)
    x = rng.uniform(-1, 1, 50) + 0.3 * rng.standard_normal(50)
    tau = np.linspace(-1, 1, 40)
    mix = bench.Mixture.of(bench.ENC_WEIGHTS, bench.ENC_MEANS, bench.ENC_SIGMAS)
    cr = 3.0 + 7.0 * tau + rng.normal(0.0, 0.4, tau.size)
    problems: list[tuple[Objective, FloatArray]] = [
        (lambda p: bench.ug_nll_grad(p, x, None), np.array([0.05, math.log(0.3)])),
        (lambda p: bench.mix_nll_grad(p, tau, cr, mix), np.array([2.9, 7.1, 0.2])),
    ]
    for fg, p in problems:
        _, g = fg(p)
        step = 1e-6
        fd = [(fg(p + step * u)[0] - fg(p - step * u)[0]) / (2 * step) for u in np.eye(p.size)]
        np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-6)


def test_main_prints_the_table(bench: ModuleType, capsys: pytest.CaptureFixture[str]) -> None:
    assert bench.main(["--quick", "--markdown", "--seed", "3"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("Machine: ")
    assert "| case | N |" in out
    assert "answers agree: yes" in out
