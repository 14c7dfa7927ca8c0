"""sweep: bad grids refused before anything runs, naming the field; the table on a Dask
LocalCluster (two worker processes) equal to the local run's for the same seed, bit for bit,
however the work is split; the same when a worker is killed mid-run; pickling, pandas and
Parquet."""

from __future__ import annotations

import os
import pickle
import signal
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ratefuse as rf

ROOT = Path(__file__).resolve().parents[2]
GRID = {"gyro.sigma": [1.0e-5, 4.0e-5], "encoder.interpolation": [8, 32]}
SETTINGS: dict[str, Any] = {
    "windows": [0.1, 0.01],
    "rates_deg_s": [0.01, 10.0],
    "scenarios": ["with_systematic"],
    "trials": 20,
    "seed": 11,
}


def spec(rate: float, window: float) -> float:
    return 2.0e-3 + 1.0e-4 * rate + (3.0e-3 if window < 0.05 else 0.0)


@pytest.fixture(scope="module")
def local() -> rf.SweepResult:
    return rf.sweep(GRID, spec=spec, **SETTINGS)


def test_local_table(local: rf.SweepResult) -> None:
    t = local.table
    assert list(t)[:3] == ["candidate", "encoder.interpolation", "gyro.sigma"]
    assert len(t["candidate"]) == 4 * 2 * 2
    # the candidates count with the last axis (gyro.sigma) fastest
    np.testing.assert_array_equal(t["gyro.sigma"][::4], [1e-5, 4e-5, 1e-5, 4e-5])
    np.testing.assert_array_equal(t["encoder.interpolation"][::4], [8, 8, 32, 32])
    assert set(t["scenario"]) == {"with_systematic"}
    assert t["seed"].dtype == np.uint64
    assert (t["n"] == 20).all()
    assert np.isfinite(t["fused_rms_deg_s"]).all()
    assert (t["crlb_deg_s"] > 0).all()
    want = np.array([spec(r, w) for r, w in zip(t["rate_deg_s"], t["window_s"])])
    np.testing.assert_array_equal(t["spec_deg_s"], want)
    np.testing.assert_array_equal(t["meets_spec"], t["fused_rms_deg_s"] <= want)
    for c in range(4):
        rows = t["candidate"] == c
        assert (c in local.passing) == bool(t["meets_spec"][rows].all())
        ratio = (t["fused_rms_deg_s"][rows] / want[rows]).max()
        assert local.worst_margin[c] == ratio
    assert "| c0 | encoder.interpolation = 8, gyro.sigma = 0.00001 |" in local.summary


def test_the_same_grid_from_a_file_gives_the_same_table(local: rf.SweepResult) -> None:
    # the plan written as a grid file (what the CLI reads) and read back
    text = local.plan.to_toml()
    again = rf.sweep(rf.SweepPlan.from_toml(text))
    assert again == local
    assert again.native.csv() == local.native.csv()


def test_results_pickle(local: rf.SweepResult) -> None:
    again = pickle.loads(pickle.dumps(local))
    assert again == local
    assert pickle.loads(pickle.dumps(local.plan)) == local.plan
    cal = rf._native.sweep_calibration(local.plan, 1, 0)
    back = pickle.loads(pickle.dumps(cal))
    # a calibration that went through pickle gives the same points as the task's own
    points = [(0, 1), (1, 0)]
    a = rf._native.sweep_points(local.plan, 1, 0, points, back, 1)
    b = rf._native.sweep_points(local.plan, 1, 0, points)
    assert a == b
    with pytest.raises(ValueError, match="calibration is candidate 1's"):
        rf._native.sweep_points(local.plan, 2, 0, points, back)


def test_pandas_and_parquet(local: rf.SweepResult, tmp_path: Path) -> None:
    pq = pytest.importorskip("pyarrow.parquet")
    df = local.to_pandas()
    assert list(df.columns) == list(local.table)
    assert len(df) == 16
    local.write(tmp_path)
    assert sorted(os.listdir(tmp_path)) == ["summary.md", "sweep.csv", "sweep.parquet", "sweep.png"]
    back = pq.read_table(tmp_path / "sweep.parquet").to_pydict()
    for name, col in local.table.items():
        np.testing.assert_array_equal(np.asarray(back[name]), col, err_msg=name)


@pytest.mark.plot
def test_plot(local: rf.SweepResult) -> None:
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    fig = local.plot()
    assert len(fig.axes) == 2
    # one line per candidate and the spec, in each panel
    assert all(len(ax.get_lines()) == 5 for ax in fig.axes)


@pytest.mark.parametrize(
    ("grid", "kwargs", "message"),
    [
        ({"gyro.sigmaa": [1e-5]}, {}, r"grid\.gyro\.sigmaa: unknown field `gyro\.sigmaa`"),
        ({"magnetometer.sigma": [1.0]}, {}, r"grid\.magnetometer\.sigma: unknown field"),
        (
            {"gyro.sigma": [1e-5, -1.0]},
            {},
            r"grid\.gyro\.sigma: gyro\.sigma = -1: the profile refuses it: gyro\.sigma: must be "
            r"positive, got -1",
        ),
        ({"encoder.interpolation": [0]}, {}, r"grid\.encoder\.interpolation: .* at least 1"),
        ({"gyro.sigma": ["low"]}, {}, r"grid\.gyro\.sigma: gyro\.sigma = \"low\": invalid type"),
        ({"gyro.sigma": 1e-5}, {}, r"grid\.gyro\.sigma: must be a list of values"),
        ({"gyro.sigma": []}, {}, r"grid\.gyro\.sigma: must list at least one value"),
        (
            {"gyro.quantum": [1e-4], "gyro.range": [1e-5]},
            {},
            r"gyro\.range: must be at least the quantum",
        ),
        ({"gyro.sigma": [1e-5]}, {"spec": {0.5: 1e-3}}, r"spec: window 0\.5 is not one of"),
        ({"gyro.sigma": [1e-5]}, {"spec": [[1e-3]]}, r"spec: needs shape \(windows, rates\)"),
        ({"gyro.sigma": [1e-5]}, {"spec": -1.0}, r"spec\[0\]\[0\]: must be positive"),
        ({"gyro.sigma": [1e-5]}, {"trials": 0}, r"trials: must be at least 1, got 0"),
        ({"gyro.sigma": [1e-5]}, {"split": "tasks"}, r"split must be one of"),
    ],
)
def test_bad_grids_are_refused_before_anything_runs(
    grid: dict[str, Any], kwargs: dict[str, Any], message: str
) -> None:
    settings = {**SETTINGS, **kwargs}
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=message):
        rf.sweep(grid, client=_NoClient(), **settings)
    # nothing ran: no point of the study takes this little
    assert time.perf_counter() - t0 < 0.5


class _NoClient:
    """A client that fails the test if anything is submitted to it."""

    def __getattr__(self, name: str) -> Any:
        raise AssertionError(f"client.{name} used for a refused grid")


def test_a_grid_file_gives_its_own_settings() -> None:
    with pytest.raises(ValueError, match="spec, windows: a grid file or SweepPlan gives these"):
        rf.sweep(ROOT / "stands" / "sweep_example.toml", spec=1.0, windows=[0.1])


def test_bad_grid_file_names_the_line(tmp_path: Path) -> None:
    grid = tmp_path / "grid.toml"
    text = (ROOT / "stands" / "sweep_example.toml").read_text()
    grid.write_text(text.replace("gyro.sigma = [", "gyro.sigmaa = ["))
    line = text[: text.index("gyro.sigma = [")].count("\n") + 1
    with pytest.raises(ValueError, match=rf"grid\.toml:{line}: grid\.gyro\.sigmaa: unknown field"):
        rf.SweepPlan.load(grid)


distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client() -> Iterator[Any]:
    # the scheduler's HTTP server on a free port, not 8787, which another cluster (another
    # pytest worker's, another user's) may hold
    with (
        distributed.LocalCluster(
            n_workers=2, processes=True, threads_per_worker=1, dashboard_address=":0"
        ) as cluster,
        distributed.Client(cluster) as c,
    ):
        yield c


@pytest.mark.parametrize("split", ["candidate", "window", "point", "auto"])
def test_dask_table_equals_the_local_one(client: Any, local: rf.SweepResult, split: str) -> None:
    result = rf.sweep(GRID, spec=spec, client=client, split=split, progress=False, **SETTINGS)
    assert result == local
    for name, col in local.table.items():
        np.testing.assert_array_equal(result.table[name], col, err_msg=name)


def test_a_worker_killed_mid_run_gives_the_same_table(client: Any, local: rf.SweepResult) -> None:
    # 16 point tasks and 4 calibration tasks; one worker is killed while it runs one of them
    pids: dict[str, int] = client.run(os.getpid)
    assert len(pids) == 2
    out: dict[str, Any] = {}

    def run() -> None:
        try:
            out["result"] = rf.sweep(
                GRID, spec=spec, client=client, split="point", progress=False, **SETTINGS
            )
        except BaseException as e:  # handed to the test's thread
            out["error"] = e

    thread = threading.Thread(target=run)
    thread.start()
    killed = None
    deadline = time.monotonic() + 60
    while killed is None and time.monotonic() < deadline and thread.is_alive():
        busy = [w for w, keys in client.processing().items() if keys and w in pids]
        if busy:
            killed = pids[busy[0]]
            os.kill(killed, signal.SIGKILL)
        else:
            time.sleep(0.02)
    thread.join(timeout=300)
    assert not thread.is_alive()
    assert killed is not None, "no worker was busy to kill"
    assert "error" not in out, out.get("error")
    assert out["result"] == local
    # the killed process is gone and its nanny started another
    client.wait_for_workers(2, timeout=60)
    assert killed not in client.run(os.getpid).values()


def test_the_readme_example_gives_the_committed_table() -> None:
    # the README's Python sweep is the CLI's example grid: the same table, byte for byte
    grid = {"gyro.sigma": [1e-5, 2e-5, 8e-5], "encoder.interpolation": [4, 32]}

    def readme_spec(rate: float, window: float) -> float:
        return (1.2e-3 if window < 0.05 else 1e-3) + 1e-4 * rate

    res = rf.sweep(
        grid,
        spec=readme_spec,
        windows=[0.1, 0.01],
        rates_deg_s=[1e-3, 1e-2, 0.1, 1, 10, 100, 1000],
        scenarios=["with_systematic"],
        trials=200,
    )
    assert res.passing == [1, 4]
    assert res.native.csv() == (ROOT / "docs" / "sweep" / "sweep.csv").read_text()
    assert res == rf.sweep(ROOT / "stands" / "sweep_example.toml")
