"""Do two processes running sweep tasks slow each other down on this machine? (issue #19)

    python python/benchmarks/bench_sweep_cores.py

One candidate's work from the committed grid ``stands/sweep_example.toml`` at 100 windows a
point, on one thread (``threads=1``): its calibration, then its 14 points one at a time with
that calibration, timed with ``time.perf_counter``; in one process alone, in two processes side
by side (``multiprocessing``, spawn), and alone again. No Dask: this is the sweep's own cost, to
set beside the compute time per task that ``bench_sweep.py`` reads from Dask's task stream.
Prints (calibration s, points s) per process and the 1-minute load average.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import time
from pathlib import Path

GRID = Path(__file__).resolve().parents[2] / "stands" / "sweep_example.toml"


def work(_: int) -> tuple[float, float]:
    import ratefuse as rf

    plan = rf.SweepPlan.load(GRID).replace(trials=100)
    t0 = time.perf_counter()
    cal = rf._native.sweep_calibration(plan, 0, 0)
    t1 = time.perf_counter()
    for w in range(len(plan.windows_s)):
        for r in range(len(plan.rates_deg_s)):
            rf._native.sweep_points(plan, 0, 0, [(w, r)], cal, 1)
    t2 = time.perf_counter()
    return round(t1 - t0, 3), round(t2 - t1, 3)


def load() -> str:
    return f"load {os.getloadavg()[0]:.2f}"


def main() -> None:
    ctx = mp.get_context("spawn")
    for label, n in (("alone", 1), ("side by side", 2), ("alone", 1)):
        with ctx.Pool(n) as pool:
            print(f"{label:>12}: {pool.map(work, range(n))} ({load()})")


if __name__ == "__main__":
    main()
