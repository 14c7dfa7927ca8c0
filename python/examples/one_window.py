"""One window of a simulated stand, estimated per sensor and fused, from Python.

    python python/examples/one_window.py

The gyro outputs ``y = M omega + b + u + n`` (u uniform over half a step, n Gaussian); the
encoder gives integer counts of a line ``K omega t`` with errors from a two-component mixture.
"""

import numpy as np

import ratefuse as rf

rng = np.random.default_rng(7)
omega = 0.8  # rad/s

# gyro: 1000 samples, scale factor 2, bias 0.01, step 2 d = 0.02, noise 0.05
d, m, b = 0.01, 2.0, 0.01
y = m * omega + b + rng.uniform(-d, d, 1000) + 0.05 * rng.standard_normal(1000)
gyro = rf.fit_gyro(y, d, m, b)
print("gyro     ", gyro)
print("          95% interval", gyro.conf_int())

# encoder: 200 timestamped counts over 0.1 s, 2e5 counts per radian, mixture errors
mixture = rf.GaussMixture([0.3, 0.7], [-0.5, 0.2143], [0.4, 0.3])
t = np.sort(rng.uniform(0.0, 0.1, 200))
comp = rng.choice(2, t.size, p=mixture.weights)
counts = np.round(
    2**31 + 2e5 * omega * t + rng.normal(mixture.means[comp], mixture.sigmas[comp])
).astype(np.int64)
enc = rf.fit_encoder(t, counts, mixture, 2e5)
print("encoder  ", enc)

# fused, the gyro with a 50 ppm scale-factor uncertainty
fused = rf.fuse([gyro, enc], [rf.Systematic(scale=5e-5), None])
print("fused    ", fused)
