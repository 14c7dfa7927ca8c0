"""Draw Fig. 2 and Fig. 3 from the tables of ``ratefuse reproduce``.

    cargo run --release -- reproduce --out results     # writes results/per_sensor.csv, methods.csv
    python python/examples/figures.py results          # writes results/fig2_py.png, fig3_py.png

Needs ``pip install '.[plot]'`` (matplotlib).
"""

import argparse
import sys
from pathlib import Path

from ratefuse import plotting


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "results", nargs="?", default="results", type=Path, help="the reproduce output folder"
    )
    parser.add_argument("--scenario", default=None, help="draw only this scenario")
    args = parser.parse_args()
    per_sensor, methods = args.results / "per_sensor.csv", args.results / "methods.csv"
    missing = [str(p) for p in (per_sensor, methods) if not p.exists()]
    if missing:
        print(
            f"missing {', '.join(missing)}: run "
            f"`cargo run --release -- reproduce --out {args.results}` first",
            file=sys.stderr,
        )
        return 1
    plotting.fig2(per_sensor, scenario=args.scenario, out=args.results / "fig2_py.png")
    plotting.fig3(methods, scenario=args.scenario, out=args.results / "fig3_py.png")
    print(f"wrote {args.results / 'fig2_py.png'} and {args.results / 'fig3_py.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
