"""Stand design sweeps: :func:`sweep` and :class:`SweepResult`.

A sweep runs the study of :func:`ratefuse.reproduce` for every candidate stand of a grid (the
product of stand-profile field values) and says which candidates meet a rate-accuracy
specification. It runs here (rayon, all cores) by default, or as tasks on a Dask cluster with
``client=``: the same seed gives the same table bit for bit either way, whatever the number of
workers and the order the tasks finish in, because each point's seed comes from its coordinates
(candidate, scenario, window, rate) and the table is assembled in coordinate order.

The task functions :func:`calibrate_task` and :func:`points_task` are module-level so that Dask
pickles them by reference; they call the native extension, whose arguments and results pickle.
"""

from __future__ import annotations

import importlib
import math
import os
import sys
import time
import uuid
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Union

import numpy as np
from numpy.typing import NDArray

from ratefuse import _native
from ratefuse._native import SweepCalibration, SweepPlan, SweepTable

__all__ = ["SweepResult", "calibrate_task", "points_task", "sweep"]

_Path = Union[str, "os.PathLike[str]"]
Spec = Union[
    float,
    Callable[[float, float], float],
    Mapping[float, Union[float, Sequence[float]]],
    Sequence[Sequence[float]],
    NDArray[np.float64],
]

SPLITS = ("auto", "candidate", "window", "point")


def calibrate_task(plan: SweepPlan, candidate: int, scenario: int) -> SweepCalibration:
    """One Dask task: a candidate's calibration in one scenario (shared by its points)."""
    return _native.sweep_calibration(plan, candidate, scenario)


def points_task(
    plan: SweepPlan,
    candidate: int,
    scenario: int,
    points: list[tuple[int, int]],
    calibration: SweepCalibration | None,
    threads: int | None,
) -> list[Any]:
    """One Dask task: points ``(window, rate)`` of a candidate in a scenario."""
    return _native.sweep_points(plan, candidate, scenario, points, calibration, threads)


def _spec_table(
    spec: Spec, windows_s: Sequence[float], rates_deg_s: Sequence[float]
) -> list[list[float]]:
    """The specification as a ``[window][rate]`` table of allowed fused RMS errors (NaN: none)."""
    if isinstance(spec, (int, float)) and not isinstance(spec, bool):
        return [[float(spec)] * len(rates_deg_s) for _ in windows_s]
    if callable(spec):
        return [[float(spec(r, w)) for r in rates_deg_s] for w in windows_s]
    if isinstance(spec, Mapping):
        unknown = [w for w in spec if float(w) not in [float(x) for x in windows_s]]
        if unknown:
            raise ValueError(f"spec: window {unknown[0]} is not one of windows_s {list(windows_s)}")
        table = []
        for w in windows_s:
            limit = next((v for k, v in spec.items() if float(k) == float(w)), math.nan)
            if isinstance(limit, (int, float)):
                table.append([float(limit)] * len(rates_deg_s))
            else:
                row = [float(x) for x in limit]
                if len(row) != len(rates_deg_s):
                    raise ValueError(
                        f"spec[{w}]: needs one limit per rate ({len(rates_deg_s)}), got {len(row)}"
                    )
                table.append(row)
        return table
    a = np.asarray(spec, dtype=np.float64)
    if a.shape != (len(windows_s), len(rates_deg_s)):
        raise ValueError(
            f"spec: needs shape (windows, rates) = ({len(windows_s)}, {len(rates_deg_s)}), "
            f"got {a.shape}"
        )
    return [[float(x) for x in row] for row in a]


def _plan(
    grid: Mapping[str, Sequence[Any]] | _Path | SweepPlan,
    stand: _Path | None,
    spec: Spec | None,
    windows: Sequence[float] | None,
    rates_deg_s: Sequence[float] | None,
    scenarios: Sequence[str] | None,
    trials: int | None,
    seed: int | None,
) -> SweepPlan:
    if isinstance(grid, (SweepPlan, str, os.PathLike)):
        given = {
            "stand": stand,
            "spec": spec,
            "windows": windows,
            "rates_deg_s": rates_deg_s,
            "scenarios": scenarios,
        }
        extra = [k for k, v in given.items() if v is not None]
        if extra:
            raise ValueError(
                f"{', '.join(extra)}: a grid file or SweepPlan gives these itself (only trials "
                "and seed can be overridden)"
            )
        plan = grid if isinstance(grid, SweepPlan) else SweepPlan.load(grid)
        return plan.replace(trials=trials, seed=seed)
    # validate the grid and the settings first (a bad grid is refused before the spec is read)
    plan = SweepPlan(
        grid,
        stand=stand,
        windows_s=windows,
        rates_deg_s=rates_deg_s,
        scenarios=scenarios,
        trials=trials,
        seed=seed,
    )
    if spec is None:
        return plan
    table = _spec_table(spec, list(plan.windows_s), list(plan.rates_deg_s))
    return SweepPlan(
        grid,
        stand=stand,
        spec=table,
        windows_s=windows,
        rates_deg_s=rates_deg_s,
        scenarios=scenarios,
        trials=trials,
        seed=seed,
    )


class _Bar:
    """A text progress bar on stderr."""

    def __init__(self, total: int, show: bool) -> None:
        self.total, self.done, self.show, self.t0 = total, 0, show, time.monotonic()

    def step(self) -> None:
        self.done += 1
        if self.show:
            width = 40
            full = width * self.done // max(self.total, 1)
            elapsed = time.monotonic() - self.t0
            sys.stderr.write(
                f"\r[{'#' * full}{' ' * (width - full)}] {self.done}/{self.total} tasks "
                f"{elapsed:.0f} s"
            )
            if self.done == self.total:
                sys.stderr.write("\n")
            sys.stderr.flush()


def _choose_split(plan: SweepPlan, split: str, slots: int) -> str:
    if split != "auto":
        return split
    pairs = plan.candidates * len(plan.scenarios)
    if pairs >= 2 * slots:
        return "candidate"
    if pairs * len(plan.windows_s) >= 2 * slots:
        return "window"
    return "point"


def _groups(plan: SweepPlan, split: str) -> list[tuple[int, int, list[tuple[int, int]]]]:
    """The tasks: (candidate, scenario, points) with points ``(window, rate)``."""
    nw, nr = len(plan.windows_s), len(plan.rates_deg_s)
    out = []
    for c in range(plan.candidates):
        for s in range(len(plan.scenarios)):
            if split == "candidate":
                out.append((c, s, [(w, r) for w in range(nw) for r in range(nr)]))
            elif split == "window":
                out.extend((c, s, [(w, r) for r in range(nr)]) for w in range(nw))
            else:
                out.extend((c, s, [(w, r)]) for w in range(nw) for r in range(nr))
    return out


def _run_dask(
    plan: SweepPlan,
    client: Any,
    split: str,
    threads_per_task: int,
    retries: int,
    progress: bool,
    command: str,
) -> SweepTable:
    distributed: Any = importlib.import_module("distributed")
    t0 = time.monotonic()
    slots = max(1, sum(client.nthreads().values()))
    split = _choose_split(plan, split, slots)
    tag = uuid.uuid4().hex[:8]
    groups = _groups(plan, split)
    calibrations: dict[tuple[int, int], Any] = {}
    futures = []
    for k, (c, s, points) in enumerate(groups):
        cal = None
        if split != "candidate":
            # the pair's calibration: one task, a dependency of each of its point tasks
            if (c, s) not in calibrations:
                calibrations[(c, s)] = client.submit(
                    calibrate_task,
                    plan,
                    c,
                    s,
                    key=f"ratefuse-sweep-{tag}-cal-{c}-{s}",
                    retries=retries,
                )
            cal = calibrations[(c, s)]
        futures.append(
            client.submit(
                points_task,
                plan,
                c,
                s,
                points,
                cal,
                threads_per_task,
                key=f"ratefuse-sweep-{tag}-points-{c}-{s}-{k}",
                retries=retries,
            )
        )
    bar = _Bar(len(futures), progress)
    results: list[Any] = []
    for future in distributed.as_completed(futures):
        results.extend(future.result())
        bar.step()
    return SweepTable.from_points(plan, results, elapsed=time.monotonic() - t0, command=command)


def sweep(
    grid: Mapping[str, Sequence[Any]] | _Path | SweepPlan,
    stand: _Path | None = None,
    spec: Spec | None = None,
    windows: Sequence[float] | None = None,
    rates_deg_s: Sequence[float] | None = None,
    scenarios: Sequence[str] | None = None,
    trials: int | None = None,
    seed: int | None = None,
    client: Any = None,
    split: str = "auto",
    threads_per_task: int = 1,
    retries: int = 2,
    progress: bool | None = None,
) -> SweepResult:
    """Sweeps candidate stands through the study; which meet ``spec``.

    ``grid``: stand-profile field paths (``"gyro.sigma"``, ``"encoder.interpolation"``,
    ``"encoder.harmonics[0].amplitude_arcsec"``, ...) mapped to lists of values, the product
    of the lists being the candidates (axes in the order of their paths, the last one varying
    fastest); or the path of a grid file (what ``ratefuse sweep GRID.toml`` reads, which then
    gives every setting; ``trials`` and ``seed`` override it), or a :class:`SweepPlan`.
    ``stand``: the base profile's path (the built-in default if None). Every candidate is built
    and validated before anything runs: an unknown field path or a value the profile refuses
    raises ``ValueError`` naming the field.

    ``spec``: the allowed fused RMS error in deg/s, per window and rate: a number (everywhere),
    a function ``f(rate_deg_s, window_s)``, a mapping ``{window_s: number or one limit per
    rate}`` (windows left out have no limit), or an array of shape ``(windows, rates)`` (NaN:
    no limit). ``windows`` (s), ``rates_deg_s``, ``scenarios`` (``"random_only"``,
    ``"with_systematic"``), ``trials`` (windows per point, default 1000) and ``seed`` (default
    20190301) default to those of :func:`ratefuse.reproduce`.

    ``client``: a ``dask.distributed.Client`` to run on; None runs here with rayon on all
    cores. On Dask the work is split into tasks (``split``: ``"candidate"``, one per candidate
    and scenario; ``"window"`` or ``"point"``, finer, with one calibration task per candidate
    and scenario that the point tasks depend on; ``"auto"`` picks the coarsest that gives at
    least two tasks per worker thread), each using ``threads_per_task`` threads, submitted
    with ``retries`` and gathered as they finish, with a progress bar on stderr (``progress``:
    default when stderr is a terminal). A worker lost mid-run is replaced by Dask and its tasks
    run again: the table is the same.
    """
    plan = _plan(grid, stand, spec, windows, rates_deg_s, scenarios, trials, seed)
    if split not in SPLITS:
        raise ValueError(f"split must be one of {', '.join(SPLITS)}, got {split!r}")
    if threads_per_task < 1:
        raise ValueError(f"threads_per_task must be at least 1, got {threads_per_task}")
    if retries < 0:
        raise ValueError(f"retries must not be negative, got {retries}")
    show = sys.stderr.isatty() if progress is None else progress
    command = f"ratefuse.sweep(trials={plan.trials}, seed={plan.seed})"
    if client is None:
        return SweepResult(_native.sweep_local(plan, command=command))
    return SweepResult(
        _run_dask(plan, client, split, threads_per_task, retries, show, command + " on Dask")
    )


class SweepResult:
    """A finished sweep: the tidy table, the candidates that meet the specification, the
    summary, and writers (CSV, PNG and Markdown from the native side; Parquet through pyarrow).
    Pickles; two results are equal when their plans and tables are, bit for bit."""

    def __init__(self, native: SweepTable) -> None:
        self._native = native

    @property
    def native(self) -> SweepTable:
        """The native table (``ratefuse._native.SweepTable``)."""
        return self._native

    @property
    def plan(self) -> SweepPlan:
        """What was run."""
        return self._native.plan

    @property
    def table(self) -> dict[str, NDArray[Any]]:
        """The tidy table, a dict of 1-D numpy arrays (see ``SweepTable.table``)."""
        return self._native.table

    @property
    def passing(self) -> list[int]:
        """The candidates that meet the specification at every scenario, window and rate."""
        return self._native.passing

    @property
    def worst_margin(self) -> NDArray[np.float64]:
        """Each candidate's largest fused RMS error / limit (below 1: it meets the spec)."""
        return self._native.worst_margin

    @property
    def summary(self) -> str:
        """The summary (Markdown)."""
        return self._native.summary

    @property
    def elapsed(self) -> float:
        """Wall-clock time of the run, s."""
        return self._native.elapsed

    def label(self, candidate: int) -> str:
        """``"path = value, ..."`` of a candidate."""
        return self.plan.label(candidate)

    def to_pandas(self) -> Any:
        """The table as a pandas DataFrame (needs pandas)."""
        pandas: Any = importlib.import_module("pandas")
        return pandas.DataFrame(self.table)

    def to_parquet(self, path: _Path) -> None:
        """Writes the table as Parquet through pyarrow (needs pyarrow)."""
        pa: Any = importlib.import_module("pyarrow")
        pq: Any = importlib.import_module("pyarrow.parquet")
        pq.write_table(pa.table(self.table), os.fspath(path))

    def write(self, out: _Path, parquet: bool = True) -> None:
        """Writes ``sweep.csv``, ``sweep.png`` and ``summary.md`` into the directory ``out``,
        and ``sweep.parquet`` when ``parquet`` (needs pyarrow)."""
        self._native.write(out)
        if parquet:
            self.to_parquet(os.path.join(os.fspath(out), "sweep.parquet"))

    def plot(self, scenario: str | None = None, window_s: float | None = None) -> Any:
        """Achieved fused RMS error against rate for each candidate with the specification, on
        matplotlib axes (one panel per scenario and window; needs matplotlib): candidates
        meeting the specification everywhere are solid and marked, the others dashed."""
        plt: Any = importlib.import_module("matplotlib.pyplot")
        t = self.table
        plan = self.plan
        scenarios = [scenario] if scenario is not None else plan.scenarios
        windows = [window_s] if window_s is not None else [float(w) for w in plan.windows_s]
        fig, axes = plt.subplots(
            len(scenarios),
            len(windows),
            squeeze=False,
            figsize=(5 * len(windows), 4 * len(scenarios)),
        )
        passing = set(self.passing)
        for i, sc in enumerate(scenarios):
            for j, w in enumerate(windows):
                ax = axes[i][j]
                at = (t["scenario"] == sc) & (t["window_s"] == w)
                for c in range(plan.candidates):
                    rows = at & (t["candidate"] == c)
                    ok = c in passing
                    ax.loglog(
                        t["rate_deg_s"][rows],
                        t["fused_rms_deg_s"][rows],
                        "-o" if ok else "--",
                        label=f"c{c} {self.label(c)}" + (" ✓" if ok else ""),
                    )
                rows = at & (t["candidate"] == 0)
                if np.isfinite(t["spec_deg_s"][rows]).any():
                    ax.loglog(t["rate_deg_s"][rows], t["spec_deg_s"][rows], "k:", label="spec")
                ax.set_title(f"{sc}, T = {w} s")
                ax.set_xlabel("rate, deg/s")
                ax.set_ylabel("fused RMS error, deg/s")
                ax.legend(fontsize="x-small")
        fig.tight_layout()
        return fig

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SweepResult) and self._native == other._native

    def __repr__(self) -> str:
        return f"SweepResult({self._native!r})"
