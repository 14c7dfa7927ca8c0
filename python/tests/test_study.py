"""reproduce: a quick study with a handful of trials, its tables against the CSV files the
command line's writer makes from the same study, and the figures drawn from it."""

from __future__ import annotations

import csv
import inspect
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ratefuse as rf

TRIALS = 4
PER_SENSOR = [
    "scenario",
    "window_s",
    "rate_deg_s",
    "sensor",
    "estimator",
    "rms_error_deg_s",
    "n",
    "coverage95",
]
METHODS = ["scenario", "window_s", "rate_deg_s", "method", "rms_error_deg_s", "n", "coverage95"]


@pytest.fixture(scope="module")
def study_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("reproduce")


@pytest.fixture(scope="module")
def study(study_dir: Path) -> rf.Study:
    return rf.reproduce(trials=TRIALS, seed=7, quick=True, out=study_dir)


def test_quick_study_tables(study: rf.Study) -> None:
    assert study.trials == TRIALS
    assert study.seed == 7
    np.testing.assert_allclose(study.rates_deg_s, 10.0 ** np.arange(-3, 4))
    np.testing.assert_array_equal(study.windows_s, [1.0, 0.1, 0.01])
    assert study.scenarios == ["random_only", "with_systematic"]
    points = 7 * 3 * 2
    per_sensor, methods = study.per_sensor, study.methods
    assert list(per_sensor) == PER_SENSOR
    assert list(methods) == METHODS
    assert all(len(v) == points * 9 for v in per_sensor.values())
    assert all(len(v) == points * 7 for v in methods.values())
    assert per_sensor["n"].dtype == np.int64
    assert per_sensor["rms_error_deg_s"].dtype == np.float64
    assert set(methods["method"]) == {
        "ml_fusion",
        "ml_fusion_random",
        "switching",
        "mean",
        "ivw_classical",
        "kalman",
        "crlb",
    }
    assert set(per_sensor["sensor"]) == {"gyro", "encoder", "centripetal", "tangential"}
    fusion = methods["method"] == "ml_fusion"
    assert np.all(methods["n"][fusion] == TRIALS)
    assert np.all(np.isfinite(methods["rms_error_deg_s"][fusion]))
    assert np.all(methods["rms_error_deg_s"][fusion] > 0)
    assert set(study.calibrations) == {"random_only", "with_systematic"}
    assert study.calibrations["random_only"].gyro.bias_budget == 0.0
    assert study.calibrations["with_systematic"].gyro.bias_budget > 0.0
    assert study.summary.startswith("# ratefuse reproduce: summary")
    assert "ratefuse.reproduce(trials=4, seed=7, quick=True" in study.summary
    assert study.elapsed > 0


def read_csv(path: Path) -> dict[str, list[str]]:
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [r[k] for r in rows] for k in rows[0]}


def test_out_writes_the_five_files_with_the_same_tables(study: rf.Study, study_dir: Path) -> None:
    names = {"per_sensor.csv", "methods.csv", "fig2.png", "fig3.png", "summary.md"}
    assert names <= {p.name for p in study_dir.iterdir()}
    assert (study_dir / "summary.md").read_text() == study.summary
    for name, table in (("per_sensor.csv", study.per_sensor), ("methods.csv", study.methods)):
        written = read_csv(study_dir / name)
        assert list(written) == list(table)
        for col, values in table.items():
            if values.dtype.kind == "U":
                assert written[col] == values.tolist(), col
            elif values.dtype.kind == "i":
                assert [int(v) for v in written[col]] == values.tolist(), col
            else:
                # the CSV prints 7 significant digits (coverage95: 4 decimals)
                got = np.array([float(v) for v in written[col]])
                atol = 5e-5 if col == "coverage95" else 0.0
                np.testing.assert_allclose(got, values, rtol=5e-7, atol=atol, err_msg=col)


def test_write_again_gives_the_same_files(study: rf.Study, study_dir: Path, tmp_path: Path) -> None:
    study.write(tmp_path / "again")
    for name in ("per_sensor.csv", "methods.csv", "summary.md"):
        assert (tmp_path / "again" / name).read_bytes() == (study_dir / name).read_bytes()
    assert (tmp_path / "again" / "fig3.png").stat().st_size > 10_000
    # a file where the directory should be: an OSError, and nothing written
    (tmp_path / "file").write_text("")
    with pytest.raises(OSError, match="file"):
        study.write(tmp_path / "file")


@pytest.mark.plot
def test_figures_from_the_study(study: rf.Study, tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    from ratefuse import plotting

    fig = plotting.fig3(study, out=tmp_path / "fig3.png")
    assert (tmp_path / "fig3.png").stat().st_size > 10_000
    axes = fig.get_axes()
    assert len(axes) == 6  # 2 scenarios x 3 windows
    labels = [line.get_label() for line in axes[0].get_lines()]
    assert labels[0] == "ML fusion"
    assert "Cramér–Rao bound" in labels
    assert "ML fusion, random variances only" in labels
    x, _ = axes[0].get_lines()[0].get_data()
    np.testing.assert_allclose(np.asarray(x, dtype=float), study.rates_deg_s)
    # the table itself, and one scenario of it
    assert len(plotting.fig3(study.methods, scenario="with_systematic").get_axes()) == 3
    fig2 = plotting.fig2(study)
    assert len(fig2.get_axes()) == 6
    assert len(plotting.fig2(study.per_sensor, scenario="random_only").get_axes()) == 3


@pytest.mark.plot
def test_the_fig3_example_runs(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    example = Path(__file__).resolve().parents[1] / "examples" / "reproduce_fig3.py"
    out = tmp_path / "fig3.png"
    done = subprocess.run(
        [sys.executable, str(example), "--trials", "2", "--out", str(out)],
        capture_output=True,
        text=True,
        check=False,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    assert f"wrote {out}" in done.stdout
    assert out.stat().st_size > 10_000


def test_verdicts_are_the_summary_lines(study: rf.Study) -> None:
    verdicts = study.verdicts
    assert [(v.scenario, v.window_s) for v in verdicts] == [
        (s, w) for s in study.scenarios for w in study.windows_s.tolist()
    ]
    section = study.summary.split("### Verdicts\n\n", 1)[1].split("\nWhy:", 1)[0]
    assert section == "".join(f"- {v}\n" for v in verdicts)
    for v in verdicts:
        assert isinstance(v, rf.Verdict)
        assert v.low_claim_met == (v.low_vs_switching >= 1.25)
        assert v.high_claim_met == (v.high_vs_switching > 10.0)
        assert f"low_claim_met={v.low_claim_met}" in repr(v)


def test_the_signature_shows_the_seed_reproduce_uses() -> None:
    default = inspect.signature(rf.reproduce).parameters["seed"].default
    assert rf.reproduce(trials=1, quick=True).seed == default
