"""fig2 and fig3 on small synthetic tables in the CLI's CSV layout."""

import csv
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from ratefuse import plotting

RATES = np.geomspace(1e-3, 1e3, 7)


def write_csv(path: Path, header: list[str], rows: list[list[object]]) -> Path:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    return path


def per_sensor_rows() -> list[list[object]]:
    rows = []
    for scenario in ("random", "systematic"):
        for window in (1.0, 0.1, 0.01):
            for sensor, base in (("gyro", 1e-3), ("encoder", 1e-4), ("centripetal", 1e-2)):
                for estimator in ("ml", "classical"):
                    k = 1.0 if estimator == "ml" else 1.3
                    for r in RATES:
                        rows.append(
                            [
                                scenario,
                                window,
                                r,
                                sensor,
                                estimator,
                                k * base * (1 + r) / np.sqrt(window),
                            ]
                        )
    return rows


def methods_rows() -> list[list[object]]:
    rows = []
    for window in (1.0, 0.1):
        for method, k in (
            ("ml_fusion", 1.0),
            ("switching", 1.3),
            ("mean", 2.0),
            ("ivw_classical", 1.2),
            ("kalman", 1.5),
            ("crlb", 0.95),
        ):
            for r in RATES:
                rows.append(["random", window, r, method, k * 1e-4 * (1 + np.sqrt(r))])
    return rows


@pytest.mark.plot
def test_fig2_from_csv(tmp_path: Path) -> None:
    path = write_csv(
        tmp_path / "per_sensor.csv", list(plotting.PER_SENSOR_COLUMNS), per_sensor_rows()
    )
    out = tmp_path / "fig2.png"
    fig = plotting.fig2(path, out=out)
    assert out.stat().st_size > 10_000
    axes = fig.get_axes()
    assert len(axes) == 6  # 2 scenarios x 3 windows
    for ax in axes:
        assert ax.get_xscale() == "log"
        assert ax.get_yscale() == "log"
        assert len(ax.get_lines()) == 6  # 3 sensors x 2 estimators
    assert axes[0].get_ylabel() == "RMS rate error (deg/s)"
    assert axes[-1].get_xlabel() == "rate (deg/s)"
    assert "window T = 1 s" in axes[0].get_title()
    assert fig.legends


@pytest.mark.plot
def test_fig3_from_a_mapping_and_one_scenario(tmp_path: Path) -> None:
    rows = methods_rows()
    table = {c: [r[i] for r in rows] for i, c in enumerate(plotting.METHODS_COLUMNS)}
    fig = plotting.fig3(table, scenario="random", out=tmp_path / "fig3.svg")
    assert (tmp_path / "fig3.svg").exists()
    axes = fig.get_axes()
    assert len(axes) == 2
    labels = [line.get_label() for line in axes[0].get_lines()]
    assert "ML fusion" in labels
    assert "Cramér–Rao bound" in labels
    x, _ = axes[0].get_lines()[0].get_data()
    np.testing.assert_allclose(x, RATES)


def test_table_errors(tmp_path: Path) -> None:
    path = write_csv(
        tmp_path / "bad.csv",
        ["scenario", "window_s", "rate_deg_s", "method"],
        [["a", 1, 1, "mean"]],
    )
    with pytest.raises(ValueError, match="rms_error_deg_s"):
        plotting.fig3(path)
    with pytest.raises(ValueError, match="scenario 'nope'"):
        plotting.fig3(
            {c: [r[i] for r in methods_rows()] for i, c in enumerate(plotting.METHODS_COLUMNS)},
            scenario="nope",
        )
    rows = methods_rows()
    rows[0][4] = "n/a"
    with pytest.raises(ValueError, match="rms_error_deg_s"):
        plotting.fig3(write_csv(tmp_path / "nan.csv", list(plotting.METHODS_COLUMNS), rows))
    with pytest.raises(TypeError, match="table"):
        plotting.fig2(42)  # type: ignore[arg-type]
