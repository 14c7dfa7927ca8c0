"""Prototype (docs/coverage.md, "At a fixed rate: the output grid's phase"): how often the
flat-prior posterior interval of a quantised reading's mean covers it at a fixed phase of the
output grid.

Each window: n codes round(w0 + sigma z_i) in output steps, sigma = 1/6 step (the default
gyro's d/sigma = 3), w0 = 14 + phase. The exact likelihood of the mean (the interval-censored
Gaussian, which is the uniform + Gaussian law at the codes) on a fine grid, its posterior mean
and standard deviation under a flat prior, the interval mean +- 1.96 sd. Prints the coverage
over 2000 windows at each of 11 phases (seed 2): the spread is what any interval of the
likelihood does with 10 samples of two or three codes. Not used by ratefuse.
"""

import numpy as np
from scipy.stats import norm

rng = np.random.default_rng(2)
SIGMA = 1 / 6


def coverage(phase, n=10, trials=2000):
    w0 = 14 + phase
    grid = np.linspace(w0 - 1.5, w0 + 1.5, 1201)
    covered = 0
    for _ in range(trials):
        codes = np.round(w0 + SIGMA * rng.standard_normal(n))
        ll = np.zeros_like(grid)
        for k in np.unique(codes):
            m = (codes == k).sum()
            p = norm.cdf((k + 0.5 - grid) / SIGMA) - norm.cdf((k - 0.5 - grid) / SIGMA)
            ll += m * np.log(np.maximum(p, 1e-300))
        w = np.exp(ll - ll.max())
        w /= w.sum()
        mean = (w * grid).sum()
        sd = np.sqrt((w * (grid - mean) ** 2).sum())
        covered += abs(mean - w0) < 1.96 * sd
    return covered / trials


if __name__ == "__main__":
    for phase in np.linspace(0, 0.5, 11):
        print(f"phase {phase:.2f} step: coverage {coverage(phase):.3f}")
