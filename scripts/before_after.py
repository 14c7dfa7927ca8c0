#!/usr/bin/env python3
"""A before/after table of two `ratefuse reproduce` runs: the fused RMS error and the coverage of
the fused 95 % interval at every point, with the change in Monte Carlo standard errors.

Usage: scripts/before_after.py BEFORE/methods.csv AFTER/methods.csv > table.md

The RMS difference is judged against three Monte Carlo standard errors of the before/after
ratio, 3 sqrt(1/(2 n_before) + 1/(2 n_after)) (the relative standard error of an RMS over n
independent windows is about 1/sqrt(2n)).
"""

import csv
import sys


def read(path: str) -> dict[tuple[str, str, str], dict[str, str]]:
    with open(path, newline="") as f:
        return {
            (r["scenario"], r["window_s"], r["rate_deg_s"]): r
            for r in csv.DictReader(f)
            if r["method"] == "ml_fusion"
        }


def main() -> None:
    before, after = read(sys.argv[1]), read(sys.argv[2])
    print("| scenario | T, s | rate, deg/s | fused RMS before | after | after / before | "
          "3 MC se | coverage before | after |")
    print("|---|---|---|---|---|---|---|---|---|")
    worse = 0
    for key, b in before.items():
        a = after.get(key)
        if a is None:
            continue
        rb, ra = float(b["rms_error_deg_s"]), float(a["rms_error_deg_s"])
        tol = 3.0 * (1.0 / (2 * int(b["n"])) + 1.0 / (2 * int(a["n"]))) ** 0.5
        ratio = ra / rb
        mark = " (worse)" if ratio > 1.0 + tol else ""
        worse += ratio > 1.0 + tol
        print(f"| {key[0]} | {key[1]} | {float(key[2]):.0e} | {rb:.3e} | {ra:.3e} | "
              f"{ratio:.3f}{mark} | {tol:.3f} | {b['coverage95']} | {a['coverage95']} |")
    print(f"\nPoints worse beyond three Monte Carlo standard errors: {worse} of {len(before)}.")


if __name__ == "__main__":
    main()
