"""The same sweep on a Dask LocalCluster of 1 and of 2 worker processes, and the per-task
overhead against the task's own time (issue #19).

    python python/benchmarks/bench_sweep.py [--trials N] [--split candidate|window|point]
                                            [--quick] [--markdown]

The sweep is the committed grid ``stands/sweep_example.toml`` (6 candidates x 1 scenario x 2
windows x 7 rates = 84 points) at ``--trials`` windows per point (default 100). Each cluster is
``LocalCluster(n_workers=k, threads_per_worker=1, processes=True)``, each task on one rayon
thread (``threads_per_task=1``), so k workers use k cores. Reported per run:

- wall: ``time.perf_counter`` around ``ratefuse.sweep(..., client=client)``, the cluster
  already up and warmed by one untimed run of the same sweep (each worker has imported the
  extension);
- compute: the sum over tasks of the workers' own compute time (Dask's task stream,
  ``get_task_stream``, the "compute" start-stops), and the mean per task;
- overhead per task: ``(wall x workers - compute) / tasks``: what a task costs beyond its own
  work (scheduling, pickling the plan and the results, the idle tail at the end);
- the bare round trip of Dask on this machine: 200 no-op tasks submitted and gathered, wall /
  200 (1 worker).

The local executor (rayon on all cores, no Dask) is timed too, and every table is checked
equal to the local one, bit for bit. ``--quick``: 2 candidates, one window, two rates, 20
trials (a smoke run).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import ratefuse as rf

ROOT = Path(__file__).resolve().parents[2]
GRID = ROOT / "stands" / "sweep_example.toml"


def noop(x: int) -> int:
    return x


def task_compute(stream: list[dict[str, Any]]) -> list[float]:
    out = []
    for t in stream:
        out.append(sum(s["stop"] - s["start"] for s in t["startstops"] if s["action"] == "compute"))
    return out


def run(plan: rf.SweepPlan, workers: int, split: str, local: rf.SweepResult) -> dict[str, Any]:
    import distributed

    with (
        distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        rf.sweep(plan, client=client, split=split, progress=False)  # warm-up
        noop_wall = float("nan")
        if workers == 1:
            client.gather(client.map(noop, range(200), pure=False))  # warm-up
            t0 = time.perf_counter()
            client.gather(client.map(noop, range(200, 400), pure=False))
            noop_wall = (time.perf_counter() - t0) / 200
        with distributed.get_task_stream(client) as ts:
            t0 = time.perf_counter()
            result = rf.sweep(plan, client=client, split=split, progress=False)
            wall = time.perf_counter() - t0
        assert result == local, "the Dask table differs from the local one"
        compute = task_compute(ts.data)
    tasks = len(compute)
    return {
        "workers": workers,
        "wall": wall,
        "tasks": tasks,
        "compute": sum(compute),
        "per_task": sum(compute) / tasks,
        "overhead": (wall * workers - sum(compute)) / tasks,
        "noop": noop_wall,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--split", default="candidate", choices=["candidate", "window", "point"])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args()
    if args.quick:
        plan = rf.SweepPlan(
            {"gyro.sigma": [1e-5, 2e-5]},
            windows_s=[0.1],
            rates_deg_s=[0.01, 10.0],
            scenarios=["with_systematic"],
            trials=20,
        )
    else:
        plan = rf.SweepPlan.load(GRID).replace(trials=args.trials)
    t0 = time.perf_counter()
    local = rf.sweep(plan)
    local_wall = time.perf_counter() - t0
    rows = [run(plan, k, args.split, local) for k in (1, 2)]
    one, two = rows
    print(
        f"sweep: {plan.candidates} candidates, {plan.points} points x {plan.trials} windows, "
        f"split={args.split}"
    )
    print(f"local (rayon, all cores): {local_wall:.2f} s")
    if args.markdown:
        print(
            "\n| workers | tasks | wall, s | task compute, s (sum) | per task, s | "
            "overhead per task, s |"
        )
        print("| --- | --- | --- | --- | --- | --- |")
    for r in rows:
        if args.markdown:
            print(
                f"| {r['workers']} | {r['tasks']} | {r['wall']:.2f} | {r['compute']:.2f} | "
                f"{r['per_task']:.3f} | {r['overhead']:.3f} |"
            )
        else:
            print(
                f"{r['workers']} worker(s): {r['tasks']} tasks, wall {r['wall']:.2f} s, compute "
                f"{r['compute']:.2f} s ({r['per_task']:.3f} s per task), overhead "
                f"{r['overhead']:.3f} s per task"
            )
    print(f"\nspeed-up 1 -> 2 workers: {one['wall'] / two['wall']:.2f}x")
    print(f"Dask round trip of a no-op task (1 worker): {one['noop'] * 1e3:.2f} ms")
    print("tables: identical to the local run (bit for bit) for 1 and 2 workers")


if __name__ == "__main__":
    main()
