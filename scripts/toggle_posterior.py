"""Prototype (docs/coverage.md, "A coarse encoder at sub-count motion"): the flat-prior
posterior of a window's slope as its interval, for integer counts of a line with sub-count
Gaussian noise.

Each window: n counts round(a0 + b tau_i + sigma z_i) at tau uniform on [-1, 1], the phase a0
uniform in a count, the slope b in counts per half-window fixed. The likelihood of (a, b) is
the product of the interval-censored probabilities of the counts; its posterior mean and
standard deviation of b under a flat prior, on an 81 x 81 grid around the least-squares line,
give the interval mean +- 1.96 sd. Prints (sigma, n, b, coverage, mean z^2) over 200 windows a
point, seed 1. Not used by ratefuse: the measurement behind a fix not yet made.
"""

import numpy as np
from scipy.stats import norm

rng = np.random.default_rng(1)


def log_p(x, s):
    return np.log(np.maximum(norm.cdf((0.5 - x) / s) - norm.cdf((-0.5 - x) / s), 1e-300))


def run(n, s, b_half, trials=200, grid=81):
    tau = np.linspace(-1, 1, n)
    covered = 0
    z2 = []
    for _ in range(trials):
        c = np.round(rng.uniform(0, 1) + b_half * tau + s * rng.standard_normal(n))
        design = np.vstack([np.ones(n), tau]).T
        a_ls, b_ls = np.linalg.lstsq(design, c, rcond=None)[0]
        w = 0.6 + 6 * s
        ag = np.linspace(a_ls - w, a_ls + w, grid)
        bg = np.linspace(b_ls - w, b_ls + w, grid)
        aa, bb = np.meshgrid(ag, bg, indexing="ij")
        ll = np.zeros_like(aa)
        for t, ci in zip(tau, c):
            ll += log_p(ci - (aa + bb * t), s)
        p = np.exp(ll - ll.max())
        p /= p.sum()
        mean = (p * bb).sum()
        sd = np.sqrt((p * (bb - mean) ** 2).sum())
        z = (mean - b_half) / sd
        z2.append(z * z)
        covered += abs(z) < 1.96
    return covered / trials, float(np.mean(z2))


if __name__ == "__main__":
    for s, n in [(0.02, 100), (0.02, 30), (0.16, 30), (0.16, 10), (0.05, 100)]:
        for b in [0.0, 0.02, 0.1, 0.18, 0.5, 1.0, 3.0]:
            cov, z2 = run(n, s, b)
            print(f"sigma {s} n {n} b {b}: coverage {cov:.3f}, mean z^2 {z2:.2f}")
