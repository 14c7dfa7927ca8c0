#!/usr/bin/env python3
"""Markdown tables of the criterion medians left by `cargo bench --bench solvers`.

Reads target/criterion/<group>/<function>/<N>/new/estimates.json (criterion's own output) and
prints one table per solver group (rows N, columns the functions) with the ratios the
issue asks for, then the likelihood-pass and fused-update groups. Standard library only.

    cargo bench --bench solvers && python3 scripts/bench_tables.py
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent / "target" / "criterion"


def median_ns(path: Path) -> float:
    return float(json.loads(path.read_text())["median"]["point_estimate"])


def fmt(ns: float) -> str:
    if ns != ns:  # NaN
        return "–"
    if ns < 1e3:
        return f"{ns:.0f} ns"
    if ns < 1e6:
        return f"{ns / 1e3:.3g} µs"
    return f"{ns / 1e6:.3g} ms"


def load() -> dict[tuple[str, str, str], float]:
    rows: dict[tuple[str, str, str], float] = {}
    for est in ROOT.glob("*/*/*/new/estimates.json"):
        group, function, n = est.parts[-5], est.parts[-4], est.parts[-3]
        rows[(group, function, n)] = median_ns(est)
    for est in ROOT.glob("*/*/new/estimates.json"):
        group, function = est.parts[-4], est.parts[-3]
        if (ROOT / group / function / "new").is_dir():
            rows[(group, function, "")] = median_ns(est)
    return rows


SOLVER_COLUMNS = [
    "newton_cold",
    "newton_warm",
    "newton_slide",
    "bfgs_cold",
    "bfgs_warm",
    "newton_cold_f32",
    "newton_warm_f32",
    "newton_cold_ungrouped",
    "argmin_newton",
    "argmin_bfgs",
]


def solver_table(rows: dict[tuple[str, str, str], float], group: str) -> str:
    present = [c for c in SOLVER_COLUMNS if any(k[0] == group and k[1] == c for k in rows)]
    sizes = sorted({int(k[2]) for k in rows if k[0] == group and k[2]})
    head = ["N", *present, "argmin BFGS / ours", "argmin Newton / ours"]
    if "newton_cold_ungrouped" in present:
        head.append("ungrouped / grouped")
    out = ["| " + " | ".join(head) + " |", "|" + "---:|" * len(head)]
    for n in sizes:
        get = lambda c: rows.get((group, c, str(n)), float("nan"))  # noqa: E731
        ours = get("newton_cold")
        cells = [str(n), *[fmt(get(c)) for c in present]]
        cells.append(f"{get('argmin_bfgs') / ours:.1f}x")
        cells.append(f"{get('argmin_newton') / ours:.1f}x" if get("argmin_newton") == get("argmin_newton") else "–")
        if "newton_cold_ungrouped" in present:
            cells.append(f"{get('newton_cold_ungrouped') / ours:.1f}x")
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def main() -> int:
    if not ROOT.is_dir():
        print(f"no criterion output under {ROOT}: run `cargo bench --bench solvers` first", file=sys.stderr)
        return 1
    rows = load()
    for group in ("gyro_continuous", "gyro_quantised", "encoder"):
        print(f"### {group}\n")
        print(solver_table(rows, group))
        print()
    print("### pass (one value + gradient + Hessian pass)\n")
    print("| kernel | N | per pass | per sample |\n|---|---:|---:|---:|")
    for (g, f, n), v in sorted(rows.items()):
        if g == "pass":
            print(f"| {f} | {n} | {fmt(v)} | {fmt(v / int(n))} |")
    print("\n### fused_update (one StreamingFusion tick)\n")
    print("| | per tick |\n|---|---:|")
    for (g, f, _), v in sorted(rows.items()):
        if g == "fused_update":
            print(f"| {f} | {fmt(v)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
