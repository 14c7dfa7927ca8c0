"""python/benchmarks/bench_sweep.py in quick mode: the same sweep on 1 and 2 Dask workers gives
the local table (the script asserts it); only that and the report's shape are checked, never a
time."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

pytest.importorskip("distributed")

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_sweep.py"


def test_quick_benchmark_runs_and_the_tables_agree(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    spec = importlib.util.spec_from_file_location("bench_sweep", SCRIPT)
    assert spec is not None
    assert spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    monkeypatch.setattr(sys, "argv", ["bench_sweep.py", "--quick", "--markdown"])
    mod.main()
    out = capsys.readouterr().out
    assert "| 1 | 2 |" in out, out
    assert "| 2 | 2 |" in out, out
    assert "speed-up 1 -> 2 workers: " in out
    assert "tables: identical to the local run (bit for bit) for 1 and 2 workers" in out
