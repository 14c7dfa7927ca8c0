"""Stand logs with the encoder's angle written to a few decimals: the encoder's and the fused 95 %
intervals, estimated as a user does (`read_recording` through a column map, `estimate`).

    .venv/bin/python scripts/angle_log_decimals.py RATE_DEG_S WINDOW_S RUNS [SCENARIO]

`RUNS` simulated constant-rate runs of ten windows each (seeds 0..RUNS-1, the study calibration
of `SCENARIO`, `random_only` by default), each written as a wide log (time in s, gyro in rad/s
with all their digits) with the angle in deg to 6, 4, 3 and 2 decimals, in rev to 4 and in rad
to 4, and estimated. Prints per log the coverage, mean z^2 and RMS error of the encoder's and
the fused intervals. The README's "Wide logs" quotes `RATE 0.1 20` at 0.37, 1.0, 3.3 and
10.7 deg/s in both scenarios.
"""

from __future__ import annotations

import math
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

import ratefuse as rf

CASES = [("deg", 6), ("deg", 4), ("deg", 3), ("deg", 2), ("rev", 4), ("rad", 4)]
PER_REV = {"deg": 360.0, "rev": 1.0, "rad": 2.0 * math.pi}
OFFSET = 2**31  # the default stand's count at zero scale angle: a logger's angle starts at 0


def write_log(rec: rf.Recording, unit: str, decimals: int, path: Path) -> None:
    counts = rec.encoder_counts.astype(np.int64) - OFFSET
    angle = counts * (PER_REV[unit] / rec.counts_per_revolution)
    with path.open("w") as f:
        f.write("t,e,g\n")
        for t, x, g in zip(rec.encoder_times, angle, rec.gyro, strict=True):
            f.write(f"{float(t)!r},{x:.{decimals}f},{float(g)!r}\n")


def main() -> None:
    rate, window, runs = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
    scenario = sys.argv[4] if len(sys.argv) > 4 else "random_only"
    cal = rf.study_calibration(scenario=scenario)
    z: dict[tuple[str, int, str], list[np.ndarray]] = {}
    err: dict[tuple[str, int, str], list[np.ndarray]] = {}
    with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the coarse logs' warning, expected
        for seed in range(runs):
            rec = rf.simulate(
                rate=math.radians(rate), duration=window * 10.05, scenario=scenario, seed=seed
            )
            for unit, decimals in CASES:
                path = Path(tmp) / f"{unit}{decimals}.csv"
                write_log(rec, unit, decimals, path)
                log = rf.read_recording(
                    path,
                    columns={"time": "t", "encoder": "e", "gyro": "g"},
                    units={"encoder": unit},
                    counts_per_revolution=rec.counts_per_revolution,
                    radius_m=0.25,
                )
                out = rf.estimate(log, window=window, calibration=cal)
                for key in ["encoder_ml", "ml_fusion"]:
                    e = out[f"{key}_deg_s"] - rate
                    z.setdefault((unit, decimals, key), []).append(e / out[f"{key}_se"])
                    err.setdefault((unit, decimals, key), []).append(e)
    for unit, decimals in CASES:
        line = f"{unit} to {decimals} decimals:"
        for key in ["encoder_ml", "ml_fusion"]:
            zz = np.concatenate(z[(unit, decimals, key)])
            ee = np.concatenate(err[(unit, decimals, key)])
            ok = np.isfinite(zz)
            line += (
                f"  {key} covers {np.mean(np.abs(zz[ok]) < 1.959964):.3f}"
                f" z^2 {np.mean(zz[ok] ** 2):6.2f} rms {np.sqrt(np.mean(ee[ok] ** 2)):.2e}"
                f" ({ok.sum()})"
            )
        print(line)


if __name__ == "__main__":
    main()
