"""Stand logs with the encoder's angle or the gyro's rate written to a few decimals: the
per-sensor and the fused 95 % intervals, estimated as a user does (`read_recording` through a
column map, `estimate`).

    .venv/bin/python scripts/log_decimals.py RATE_DEG_S WINDOW_S RUNS [SCENARIO]

`RUNS` simulated constant-rate runs of ten windows each (seeds 0..RUNS-1, the study calibration
of `SCENARIO`, `random_only` by default), each written as wide logs (time in s with all its
digits): the angle in deg to 6, 4, 3 and 2 decimals, in rev to 4 and in rad to 4 (the gyro in
rad/s with all its digits), then the gyro in deg/s to 4, 3 and 2 decimals (the angle to 6);
each estimated. Prints per log the coverage, mean z^2 and RMS error of the encoder's, the
gyro's and the fused intervals. The README's "Wide logs" quotes `RATE 0.1 20`.
"""

from __future__ import annotations

import math
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

import ratefuse as rf

# (encoder unit, its decimals, gyro unit, its decimals; None: all the digits)
CASES: list[tuple[str, int, str, int | None]] = [
    ("deg", 6, "rad/s", None),
    ("deg", 4, "rad/s", None),
    ("deg", 3, "rad/s", None),
    ("deg", 2, "rad/s", None),
    ("rev", 4, "rad/s", None),
    ("rad", 4, "rad/s", None),
    ("deg", 6, "deg/s", 4),
    ("deg", 6, "deg/s", 3),
    ("deg", 6, "deg/s", 2),
]
PER_REV = {"deg": 360.0, "rev": 1.0, "rad": 2.0 * math.pi}
OFFSET = 2**31  # the default stand's count at zero scale angle: a logger's angle starts at 0
KEYS = ["encoder_ml", "gyro_ml", "ml_fusion"]


def write_log(rec: rf.Recording, case: tuple[str, int, str, int | None], path: Path) -> None:
    unit, decimals, gyro_unit, gyro_decimals = case
    counts = rec.encoder_counts.astype(np.int64) - OFFSET
    angle = counts * (PER_REV[unit] / rec.counts_per_revolution)
    gyro = np.degrees(rec.gyro) if gyro_unit == "deg/s" else rec.gyro
    with path.open("w") as f:
        f.write("t,e,g\n")
        for t, x, g in zip(rec.encoder_times, angle, gyro, strict=True):
            gt = repr(float(g)) if gyro_decimals is None else f"{g:.{gyro_decimals}f}"
            f.write(f"{float(t)!r},{x:.{decimals}f},{gt}\n")


def main() -> None:
    rate, window, runs = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
    scenario = sys.argv[4] if len(sys.argv) > 4 else "random_only"
    cal = rf.study_calibration(scenario=scenario)
    z: dict[tuple[int, str], list[np.ndarray]] = {}
    err: dict[tuple[int, str], list[np.ndarray]] = {}
    with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the coarse logs' warning, expected
        for seed in range(runs):
            rec = rf.simulate(
                rate=math.radians(rate), duration=window * 10.05, scenario=scenario, seed=seed
            )
            for i, case in enumerate(CASES):
                path = Path(tmp) / f"log{i}.csv"
                write_log(rec, case, path)
                log = rf.read_recording(
                    path,
                    columns={"time": "t", "encoder": "e", "gyro": "g"},
                    units={"encoder": case[0], "gyro": case[2]},
                    counts_per_revolution=rec.counts_per_revolution,
                    radius_m=0.25,
                )
                out = rf.estimate(log, window=window, calibration=cal)
                for key in KEYS:
                    e = out[f"{key}_deg_s"] - rate
                    z.setdefault((i, key), []).append(e / out[f"{key}_se"])
                    err.setdefault((i, key), []).append(e)
    for i, (unit, decimals, gyro_unit, gyro_decimals) in enumerate(CASES):
        gd = "all" if gyro_decimals is None else str(gyro_decimals)
        line = f"angle {unit} {decimals}, gyro {gyro_unit} {gd}:"
        for key in KEYS:
            zz = np.concatenate(z[(i, key)])
            ee = np.concatenate(err[(i, key)])
            ok = np.isfinite(zz)
            line += (
                f"  {key} {np.mean(np.abs(zz[ok]) < 1.959964):.3f}"
                f" (z^2 {np.mean(zz[ok] ** 2):.2f}, rms {np.sqrt(np.mean(ee[ok] ** 2)):.1e})"
            )
        print(line)


if __name__ == "__main__":
    main()
