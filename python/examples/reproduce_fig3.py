"""Redo the study from Python and draw Fig. 3 (RMS rate error of the methods against the rate).

    python python/examples/reproduce_fig3.py                  # quick look, 50 windows per point
    python python/examples/reproduce_fig3.py --trials 200 --out fig3.png

Runs ``ratefuse.reproduce(quick=True, trials=...)`` (7 rates from 1e-3 to 1e3 deg/s, windows of
1, 0.1 and 0.01 s, both scenarios; all cores, about a second per 20 windows per point) and draws
its methods table with :func:`ratefuse.plotting.fig3`. Needs ``pip install '.[plot]'``
(matplotlib).
"""

import argparse
import sys
from pathlib import Path

import ratefuse
from ratefuse import plotting


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--trials", type=int, default=50, help="windows per point (default 50)")
    parser.add_argument("--seed", type=int, default=20190301, help="run seed")
    parser.add_argument("--scenario", default=None, help="draw only this scenario")
    parser.add_argument("--out", type=Path, default=Path("fig3_quick.png"), help="the PNG to write")
    args = parser.parse_args()
    study = ratefuse.reproduce(trials=args.trials, seed=args.seed, quick=True)
    plotting.fig3(study, scenario=args.scenario, out=args.out)
    print(
        f"{len(study.rates_deg_s)} rates x {len(study.windows_s)} windows x "
        f"{len(study.scenarios)} scenarios, {study.trials} windows per point in "
        f"{study.elapsed:.1f} s; wrote {args.out}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
