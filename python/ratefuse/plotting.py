"""The study's figures from the tables of :func:`ratefuse.reproduce` or ``ratefuse reproduce``.

- :func:`fig2`: per-sensor RMS rate error against the rate (``per_sensor.csv``: columns
  scenario, window_s, rate_deg_s, sensor, estimator, rms_error_deg_s);
- :func:`fig3`: RMS rate error of the fusion methods and the baselines against the rate
  (``methods.csv``: columns scenario, window_s, rate_deg_s, method, rms_error_deg_s).

Both are log-log, one panel per window length (columns) and scenario (rows). A table is a
:class:`ratefuse.Study` (the result of :func:`ratefuse.reproduce`: :func:`fig2` takes its
``per_sensor`` table, :func:`fig3` its ``methods``), a path to the CSV, a mapping of column names
to sequences (a ``dict`` of arrays such as ``Study.methods``, a pandas DataFrame), or a sequence
of row mappings. matplotlib (the ``plot`` extra) is imported only when a figure is drawn.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, Union, cast

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ratefuse._native import Study

__all__ = ["METHODS_COLUMNS", "PER_SENSOR_COLUMNS", "fig2", "fig3", "read_table"]

Table = Union[str, "os.PathLike[str]", Mapping[str, Iterable[Any]], Sequence[Mapping[str, Any]]]
# what fig2 and fig3 take: a table, or the Study holding both
FigureTable = Union["Study", Table]

PER_SENSOR_COLUMNS = (
    "scenario",
    "window_s",
    "rate_deg_s",
    "sensor",
    "estimator",
    "rms_error_deg_s",
)
METHODS_COLUMNS = ("scenario", "window_s", "rate_deg_s", "method", "rms_error_deg_s")

_NUMERIC = ("window_s", "rate_deg_s", "rms_error_deg_s")

# Readable names for the method keys of methods.csv.
_METHOD_LABELS = {
    "ml_fusion": "ML fusion",
    "ml_fusion_random": "ML fusion, random variances only",
    "switching": "switching by speed range",
    "mean": "arithmetic mean",
    "ivw_classical": "inverse-variance fusion of classical estimates",
    "kalman": "Kalman filter (CV)",
    "crlb": "Cramér–Rao bound",
}

# fig3's (line style, marker, marker size, line width, z-order) by method: ML fusion thick and
# on top, the variant weighted without the budgets (often on the same points) dashed beneath it
_METHOD_STYLES = {
    "ml_fusion": ("-", "o", 4.0, 2.4, 4),
    "ml_fusion_random": ("--", "x", 4.0, 1.3, 3),
}
_OTHER_STYLE = ("-", "o", 3.0, 1.1, 2)


def read_table(table: Table, columns: Sequence[str]) -> dict[str, list[Any]]:
    """The table's ``columns`` as lists (numeric columns as floats).

    Raises ``ValueError`` naming a missing column, a bad number, or a ragged table, and
    ``TypeError`` for an argument that is none of the accepted forms.
    """
    if isinstance(table, (str, os.PathLike)):
        with open(table, newline="") as f:
            rows: list[Mapping[str, Any]] = list(csv.DictReader(f))
        source = os.fspath(table)
        data = _from_rows(rows, columns, source)
    elif isinstance(table, Mapping) or hasattr(table, "columns"):
        cols = cast("Mapping[str, Iterable[Any]]", table)
        data = {}
        for c in columns:
            try:
                data[c] = list(cols[c])
            except KeyError:
                raise ValueError(f"table has no column {c!r}") from None
        lengths = {len(v) for v in data.values()}
        if len(lengths) > 1:
            raise ValueError("table columns have different lengths")
        source = "table"
    elif isinstance(table, Iterable):
        data = _from_rows(list(table), columns, "table")
        source = "table"
    else:
        raise TypeError(f"table must be a path, a mapping of columns or rows, not {type(table)}")
    for c in _NUMERIC:
        if c in data:
            try:
                data[c] = [float(v) for v in data[c]]
            except (TypeError, ValueError):
                raise ValueError(
                    f"{source}: column {c!r} holds a value that is not a number"
                ) from None
    for c in columns:
        if c not in _NUMERIC:
            data[c] = [str(v) for v in data[c]]
    return data


def _from_rows(
    rows: list[Mapping[str, Any]], columns: Sequence[str], source: str
) -> dict[str, list[Any]]:
    data: dict[str, list[Any]] = {c: [] for c in columns}
    for i, row in enumerate(rows):
        for c in columns:
            if c not in row:
                raise ValueError(f"{source}: row {i + 1} has no column {c!r}")
            data[c].append(row[c])
    return data


def _unique(values: Iterable[Any]) -> list[Any]:
    seen: dict[Any, None] = {}
    for v in values:
        seen.setdefault(v, None)
    return list(seen)


def _grid(
    data: dict[str, list[Any]],
    scenario: str | None,
    title: str,
    figsize: tuple[float, float] | None,
) -> tuple[Figure, list[str], list[float], list[list[Axes]]]:
    from matplotlib.figure import Figure

    scenarios = _unique(data["scenario"])
    if scenario is not None:
        if scenario not in scenarios:
            raise ValueError(f"scenario {scenario!r} is not in the table (it has {scenarios})")
        scenarios = [scenario]
    windows = sorted(_unique(data["window_s"]), reverse=True)
    if not scenarios or not windows:
        raise ValueError("the table is empty")
    rows, cols = len(scenarios), len(windows)
    fig = Figure(figsize=figsize or (4.2 * cols, 3.6 * rows + 0.6), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False, sharex=True, sharey=True)
    fig.suptitle(title)
    return fig, scenarios, windows, [list(r) for r in axes]


def _series(
    data: dict[str, list[Any]],
    scenario: str,
    window: float,
    keys: Sequence[str],
    key: tuple[str, ...],
) -> tuple[list[float], list[float]]:
    pts = sorted(
        (r, e)
        for s, w, r, e, *k in zip(
            data["scenario"],
            data["window_s"],
            data["rate_deg_s"],
            data["rms_error_deg_s"],
            *(data[c] for c in keys),
        )
        if s == scenario
        and w == window
        and tuple(k) == key
        and r > 0
        and e > 0
        and math.isfinite(e)
    )
    return [p[0] for p in pts], [p[1] for p in pts]


def _label_axes(axes: list[list[Axes]], scenarios: list[str], windows: list[float]) -> None:
    for i, row in enumerate(axes):
        for j, ax in enumerate(row):
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.grid(True, which="major", alpha=0.35)
            ax.set_title(f"{scenarios[i]}, window T = {windows[j]:g} s", fontsize=10)
            if i == len(axes) - 1:
                ax.set_xlabel("rate (deg/s)")
            if j == 0:
                ax.set_ylabel("RMS rate error (deg/s)")


def _table(table: FigureTable, part: str) -> Table:
    """``table``, or its ``part`` when it is a :class:`ratefuse.Study`."""
    from ratefuse._native import Study

    if isinstance(table, Study):
        return cast("Table", getattr(table, part))
    return table


def _is_ml(estimator: str) -> bool:
    e = estimator.lower()
    return e in ("ml", "mle") or e.startswith("ml_")


def fig2(
    per_sensor: FigureTable,
    *,
    scenario: str | None = None,
    out: str | os.PathLike[str] | None = None,
    figsize: tuple[float, float] | None = None,
) -> Figure:
    """Fig. 2: each sensor's RMS rate error against the rate, ML (solid; ``ml``, ``ml_runup``)
    beside the classical estimators (dashed, dotted, dash-dotted), one panel per window length
    and scenario.

    ``per_sensor``: a :class:`ratefuse.Study`, its ``per_sensor`` table, or the
    ``per_sensor.csv`` table in another form (see :data:`PER_SENSOR_COLUMNS`); ``scenario``: draw
    only this one; ``out``: also save the figure there (format from the suffix). Returns the
    matplotlib ``Figure``.
    """
    data = read_table(_table(per_sensor, "per_sensor"), PER_SENSOR_COLUMNS)
    fig, scenarios, windows, axes = _grid(data, scenario, "Per-sensor RMS rate error", figsize)
    sensors = _unique(data["sensor"])
    estimators = _unique(data["estimator"])
    colours = {s: f"C{i % 10}" for i, s in enumerate(sensors)}
    # ML estimators (``ml``, ``mle``, ``ml_runup``, ...) solid and on top; the classical ones
    # dashed, dotted, dash-dotted in turn
    classical = [e for e in estimators if not _is_ml(e)]
    styles = {
        e: "-" if _is_ml(e) else ("--", ":", "-.")[classical.index(e) % 3] for e in estimators
    }
    for i, scen in enumerate(scenarios):
        for j, w in enumerate(windows):
            ax = axes[i][j]
            for s in sensors:
                for e in estimators:
                    x, y = _series(data, scen, w, ("sensor", "estimator"), (s, e))
                    if x:
                        ax.plot(
                            x,
                            y,
                            styles[e],
                            color=colours[s],
                            marker="o",
                            markersize=3,
                            linewidth=1.8 if _is_ml(e) else 1.1,
                            zorder=3 if _is_ml(e) else 2,
                            label=f"{s} ({e})",
                        )
    _label_axes(axes, scenarios, windows)
    _legend(fig, axes)
    if out is not None:
        fig.savefig(out, dpi=150)
    return fig


def fig3(
    methods: FigureTable,
    *,
    scenario: str | None = None,
    out: str | os.PathLike[str] | None = None,
    figsize: tuple[float, float] | None = None,
) -> Figure:
    """Fig. 3: RMS rate error of ML fusion (thick, drawn on top) and the baselines against the
    rate, with the Cramér–Rao bound of the fused estimate (black, dashed), one panel per window
    length and scenario; ``ml_fusion_random`` (the fusion weighted without the systematic
    budgets), where the table has it, is dashed.

    ``methods``: a :class:`ratefuse.Study`, its ``methods`` table, or the ``methods.csv`` table
    in another form (see :data:`METHODS_COLUMNS`); ``scenario``: draw only this one; ``out``:
    also save the figure there. Returns the matplotlib ``Figure``.
    """
    data = read_table(_table(methods, "methods"), METHODS_COLUMNS)
    fig, scenarios, windows, axes = _grid(data, scenario, "RMS rate error of the methods", figsize)
    names = _unique(data["method"])
    others = [m for m in names if m != "crlb"]
    colours = {m: f"C{i % 10}" for i, m in enumerate(others)}
    for i, scen in enumerate(scenarios):
        for j, w in enumerate(windows):
            ax = axes[i][j]
            for m in names:
                x, y = _series(data, scen, w, ("method",), (m,))
                if not x:
                    continue
                label = _METHOD_LABELS.get(m, m)
                if m == "crlb":
                    ax.plot(x, y, "--", color="black", linewidth=1.2, label=label, zorder=5)
                else:
                    ls, marker, size, width, z = _METHOD_STYLES.get(m, _OTHER_STYLE)
                    ax.plot(
                        x,
                        y,
                        ls,
                        color=colours[m],
                        marker=marker,
                        markersize=size,
                        linewidth=width,
                        label=label,
                        zorder=z,
                    )
    _label_axes(axes, scenarios, windows)
    _legend(fig, axes)
    if out is not None:
        fig.savefig(out, dpi=150)
    return fig


def _legend(fig: Figure, axes: list[list[Axes]]) -> None:
    handles: dict[str, Any] = {}
    for row in axes:
        for ax in row:
            for h, lab in zip(*ax.get_legend_handles_labels()):
                handles.setdefault(lab, h)
    if handles:
        fig.legend(
            list(handles.values()),
            list(handles.keys()),
            loc="outside lower center",
            ncols=min(len(handles), 4),
            fontsize=8,
        )
