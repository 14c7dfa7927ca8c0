"""KalmanCV against filterpy.kalman.KalmanFilter on the same measurements (1e-9 relative)."""

import numpy as np
import pytest
from filterpy.kalman import KalmanFilter

import ratefuse as rf


def scenario(rng: np.random.Generator, n: int = 400):
    dts, zs, rs, kinds = [], [], [], []
    theta, omega = 0.0, 0.5
    for k in range(n):
        dt = float(rng.uniform(0.0005, 0.002))
        omega += 0.01 * rng.standard_normal() * np.sqrt(dt)
        theta += omega * dt
        if k % 3 == 0:
            kinds.append(True)
            rs.append(1e-4)
            zs.append(omega + 1e-2 * rng.standard_normal())
        else:
            kinds.append(False)
            rs.append(1e-8)
            zs.append(theta + 1e-4 * rng.standard_normal())
        dts.append(dt)
    return np.array(dts), np.array(zs), np.array(rs), np.array(kinds)


def filterpy_run(dts, zs, rs, kinds, x0, p0, q):
    kf = KalmanFilter(dim_x=2, dim_z=1)
    kf.x = np.array(x0, dtype=float).reshape(2, 1)
    kf.P = np.array(p0, dtype=float)
    xs, ps = [], []
    for dt, z, r, is_rate in zip(dts, zs, rs, kinds):
        kf.F = np.array([[1.0, dt], [0.0, 1.0]])
        kf.Q = q * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
        kf.predict()
        kf.H = np.array([[0.0, 1.0]]) if is_rate else np.array([[1.0, 0.0]])
        kf.R = np.array([[r]])
        kf.update(np.array([[z]]))
        xs.append(kf.x.ravel().copy())
        ps.append(kf.P.copy())
    return np.array(xs), np.array(ps)


def assert_close(a: np.ndarray, b: np.ndarray, rtol: float) -> None:
    # relative to each quantity's own magnitude over the run (p01 passes through 0)
    scale = np.broadcast_to(np.max(np.abs(b), axis=0, keepdims=True), b.shape)
    np.testing.assert_array_less(np.abs(a - b), rtol * scale)


def test_filter_matches_filterpy(rng: np.random.Generator) -> None:
    dts, zs, rs, kinds = scenario(rng)
    x0, p0, q = [0.1, 0.5], np.diag([1e-2, 1.0]), 1e-4
    want_x, want_p = filterpy_run(dts, zs, rs, kinds, x0, p0, q)
    kf = rf.KalmanCV(x0[0], x0[1], p0, q)
    got_x, got_p = kf.filter(dts, zs, rs, kinds)
    assert got_x.shape == (dts.size, 2)
    assert got_p.shape == (dts.size, 2, 2)
    assert_close(got_x, want_x, 1e-9)
    assert_close(got_p, want_p, 1e-9)
    # the filter is left at the last step
    assert kf.rate == got_x[-1, 1]
    np.testing.assert_array_equal(kf.covariance, got_p[-1])
    assert kf.rate_variance == got_p[-1, 1, 1]


def test_step_methods_equal_the_batch(rng: np.random.Generator) -> None:
    dts, zs, _, kinds = scenario(rng, 30)
    a = rf.KalmanCV(0.0, 0.5, [[1e-2, 0.0], [0.0, 1.0]], 1e-4)
    b = rf.KalmanCV(0.0, 0.5, [[1e-2, 0.0], [0.0, 1.0]], 1e-4)
    xs, _ = a.filter(dts, zs, 1e-6, kinds)
    for dt, z, is_rate in zip(dts, zs, kinds):
        b.predict(dt)
        if is_rate:
            b.update_rate(z, 1e-6)
        else:
            b.update_angle(z, 1e-6)
    np.testing.assert_array_equal(b.state, xs[-1])
    assert b.angle == xs[-1, 0]


def test_rejected_input_leaves_the_filter_unchanged() -> None:
    kf = rf.KalmanCV(0.0, 1.0, np.eye(2), 0.0)
    with pytest.raises(ValueError, match=r"z\[1\]"):
        kf.filter([0.1, 0.1], [0.0, np.nan], 1.0, [False, False])
    assert kf.rate == 1.0
    np.testing.assert_array_equal(kf.covariance, np.eye(2))
