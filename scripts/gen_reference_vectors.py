#!/usr/bin/env python3
"""Reference vectors from the packages engineers would use instead of ratefuse's own code.

Writes, under crates/core/tests/data/:
  kalman_filterpy.csv   a constant-velocity Kalman filter run by filterpy.kalman.KalmanFilter
  allan_allantools.csv  overlapping Allan deviations by allantools.oadev (frequency data)
  em_sklearn.csv        a 3-component mixture fitted by sklearn.mixture.GaussianMixture

Run from the repository root:
  .venv/bin/python scripts/gen_reference_vectors.py
(the venv that scripts/test.sh makes has numpy, filterpy, allantools and scikit-learn).
"""
import os
import sys

import allantools
import filterpy
import numpy as np
import sklearn
from filterpy.kalman import KalmanFilter
from sklearn.mixture import GaussianMixture

OUT = os.path.join(os.path.dirname(__file__), "..", "crates", "core", "tests", "data")
CMD = "# made by: .venv/bin/python scripts/gen_reference_vectors.py"


def kalman():
    rng = np.random.default_rng(20261212)
    q = 1e-4
    kf = KalmanFilter(dim_x=2, dim_z=1)
    kf.x = np.array([[0.1], [0.5]])
    kf.P = np.array([[1e-2, 0.0], [0.0, 1.0]])
    lines = [
        CMD,
        f"# filterpy {filterpy.__version__}, numpy {np.__version__}; seed 20261212",
        "# initial x = [0.1, 0.5], P = diag(1e-2, 1), acceleration PSD q = 1e-4",
        "# per step: predict(dt) with F = [[1,dt],[0,1]], Q = q[[dt^3/3,dt^2/2],[dt^2/2,dt]],",
        "# then update with z (kind: angle -> H=[1,0], rate -> H=[0,1]) and variance r;",
        "# the state and covariance after the update follow",
        "kind,dt,z,r,x0,x1,p00,p01,p11",
    ]
    theta, omega = 0.0, 0.5
    for k in range(400):
        dt = float(rng.uniform(0.0005, 0.002))
        omega += 0.01 * rng.standard_normal() * np.sqrt(dt)
        theta += omega * dt
        kf.F = np.array([[1.0, dt], [0.0, 1.0]])
        kf.Q = q * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
        kf.predict()
        if k % 3 == 0:
            kind, h, r, z = "rate", np.array([[0.0, 1.0]]), 1e-4, omega + 1e-2 * rng.standard_normal()
        else:
            kind, h, r, z = "angle", np.array([[1.0, 0.0]]), 1e-8, theta + 1e-4 * rng.standard_normal()
        kf.H = h
        kf.R = np.array([[r]])
        kf.update(np.array([[z]]))
        x, p = kf.x.ravel(), kf.P
        lines.append(",".join(repr(float(v)) for v in [dt, z, r, x[0], x[1], p[0, 0], p[0, 1], p[1, 1]]).join([kind + ",", ""]))
    return lines


def allan():
    rng = np.random.default_rng(7)
    n, rate = 4000, 100.0
    y = 1e-3 * rng.standard_normal(n) + np.cumsum(1e-6 * rng.standard_normal(n))
    ms = [1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1000]
    taus, adev, _, ns = allantools.oadev(y, rate=rate, data_type="freq", taus=[m / rate for m in ms])
    lines = [
        CMD,
        f"# allantools {allantools.__version__}, numpy {np.__version__}; seed 7",
        "# allantools.oadev(y, rate=100, data_type='freq', taus=m/100)",
        "# rows 'result,m,tau,adev,n' then 'y,value' for the 4000 input samples",
    ]
    for t, a, c in zip(taus, adev, ns):
        lines.append(f"result,{int(round(t * rate))},{float(t)!r},{float(a)!r},{int(c)}")
    lines += [f"y,{float(v)!r}" for v in y]
    return lines


def em():
    rng = np.random.default_rng(11)
    w = np.array([0.2, 0.5, 0.3])
    mu = np.array([-3.0, 0.0, 2.5])
    sd = np.array([0.4, 0.8, 0.3])
    n = 3000
    comp = rng.choice(3, size=n, p=w)
    x = rng.normal(mu[comp], sd[comp])
    gm = GaussianMixture(n_components=3, tol=1e-10, max_iter=2000, n_init=10, reg_covar=1e-9, random_state=0)
    gm.fit(x.reshape(-1, 1))
    ll = float(gm.score(x.reshape(-1, 1)) * n)
    order = np.argsort(gm.means_.ravel())
    lines = [
        CMD,
        f"# scikit-learn {sklearn.__version__}, numpy {np.__version__}; seed 11",
        "# GaussianMixture(n_components=3, tol=1e-10, max_iter=2000, n_init=10, reg_covar=1e-9, random_state=0)",
        "# rows: 'true,w,mu,sigma' (generating components), 'sklearn,w,mu,sigma' (fitted),",
        "# 'loglike,total' (sklearn's score * n), then 'x,value' for the samples",
    ]
    for j in range(3):
        lines.append(f"true,{float(w[j])!r},{float(mu[j])!r},{float(sd[j])!r}")
    for j in order:
        lines.append(f"sklearn,{float(gm.weights_[j])!r},{float(gm.means_[j, 0])!r},{float(np.sqrt(gm.covariances_[j, 0, 0]))!r}")
    lines.append(f"loglike,{ll!r}")
    lines += [f"x,{float(v)!r}" for v in x]
    return lines


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, fn in [("kalman_filterpy.csv", kalman), ("allan_allantools.csv", allan), ("em_sklearn.csv", em)]:
        with open(os.path.join(OUT, name), "w") as f:
            f.write("\n".join(fn()) + "\n")
        print("wrote", name, file=sys.stderr)


if __name__ == "__main__":
    main()
