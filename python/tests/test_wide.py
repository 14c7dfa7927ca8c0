"""Wide logs (a row per tick, a column per sensor, in the logger's units) read through a column
map given as the TOML file, as dicts with its keys, or from a pandas DataFrame; the committed
example (stands/wide/) against the simulated run it was logged from."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ratefuse as rf

WIDE = Path(__file__).resolve().parents[2] / "stands" / "wide"
LOG = WIDE / "log.csv"
MAP = WIDE / "columns.toml"

# the map of stands/wide/columns.toml, as the dicts of its tables and its top-level keys
COLUMNS = {
    "time": "t_ms",
    "encoder": "enc_deg",
    "gyro": "gyro_code",
    "centripetal": "acc_c_g",
    "tangential": "acc_t_g",
}
UNITS = {"time": "ms", "encoder": "deg", "gyro": "code", "centripetal": "g", "tangential": "g"}
KEYS: dict[str, Any] = {
    "steps": {"gyro": 1.2e-4},
    "counts_per_revolution": 2**20,
    "radius_m": 0.25,
    "profile": "default",
}


def _same_run(rec: rf.Recording) -> None:
    """`rec` is the run of `ratefuse simulate --rate 10 --duration 0.5 --seed 18`."""
    sim = rf.simulate(rate=10.0 * math.pi / 180.0, duration=0.5, seed=18)
    assert (rec.counts_per_revolution, rec.radius, rec.profile) == (2**20, 0.25, "default")
    np.testing.assert_array_equal(rec.encoder_times, sim.encoder_times)
    np.testing.assert_array_equal(rec.encoder_counts, sim.encoder_counts)
    np.testing.assert_array_equal(rec.gyro_times, sim.gyro_times)
    np.testing.assert_array_equal(rec.gyro, sim.gyro)
    for got, want in [(rec.centripetal, sim.centripetal), (rec.tangential, sim.tangential)]:
        assert got.shape == (250,)
        np.testing.assert_allclose(got, want, rtol=5e-16, atol=0.0)
    np.testing.assert_array_equal(rec.centripetal_times, sim.centripetal_times)


def test_the_map_file_and_the_same_map_as_dicts_read_the_example_alike() -> None:
    from_file = rf.read_recording(LOG, columns=MAP)
    _same_run(from_file)
    from_dicts = rf.read_recording(str(LOG), columns=COLUMNS, units=UNITS, **KEYS)
    assert from_dicts.gyro_times.tolist() == from_file.gyro_times.tolist()
    # the file's [metadata] is the only difference
    assert from_file.metadata["source"].startswith("simulated")
    assert from_dicts.metadata == {}
    for name in ["encoder_times", "encoder_counts", "gyro", "centripetal", "tangential_times"]:
        assert getattr(from_dicts, name).tolist() == getattr(from_file, name).tolist()
    # without a map: the long format, as before (the wide header is not its header)
    with pytest.raises(ValueError, match=r"log\.csv:4: expected the header `time_s,sensor,value`"):
        rf.read_recording(LOG)


@pytest.mark.skipif(sys.version_info < (3, 11), reason="tomllib is Python 3.11's")
def test_the_toml_keys_are_the_arguments() -> None:
    import tomllib

    with MAP.open("rb") as f:
        spec = tomllib.load(f)
    assert rf.read_recording(LOG, **spec) == rf.read_recording(LOG, columns=MAP)


def test_units_convert_and_empty_cells_are_missing_samples(tmp_path: Path) -> None:
    log = tmp_path / "log.csv"
    log.write_text("tick,rate_dps,acc_mg,note\n10,180,,a\n11,,1000,b\n12,-90,500,c\n")
    rec = rf.read_recording(
        log,
        columns={"time": "tick", "gyro": "rate_dps", "centripetal": "acc_mg"},
        units={"time": "tick", "gyro": "deg/s", "centripetal": "mg"},
        steps={"time": "2 ms"},
        counts_per_revolution=4096,
        radius_m=0.1,
    )
    assert rec.gyro_times.tolist() == [0.02, 0.024]
    assert rec.gyro.tolist() == [math.pi, -90.0 * (math.pi / 180.0)]
    assert rec.centripetal_times.tolist() == [0.022, 0.024]
    assert rec.centripetal.tolist() == [9.80665, 500.0 * (9.80665 / 1000.0)]
    assert len(rec.encoder_counts) == 0


def _dialect(delimiter: str, decimal: str, preamble: list[str], units_row: bool) -> str:
    """stands/wide/log.csv rewritten in another dialect."""
    lines = [ln for ln in LOG.read_text().splitlines() if not ln.startswith("#")]
    header, rows = lines[0], lines[1:]
    out = [*preamble, header.replace(",", delimiter)]
    if units_row:
        out.append(delimiter.join(["ms", "deg", "code", "g", "g", "C"]))
    for row in rows:
        cells = [c.replace(".", decimal) for c in row.split(",")]
        out.append(delimiter.join(cells))
    return "\r\n".join(out) + "\r\n"


@pytest.mark.parametrize(
    ("delimiter", "decimal", "preamble", "units_row"),
    [
        (";", ",", [], False),
        (";", ",", ["DAQ export 2.1", "stand T-45; operator A", ""], True),
        ("\t", ".", ["Sampling: 1 kHz"], True),
        ("\t", ",", [], True),
        ("|", ".", [], False),
    ],
)
def test_a_log_in_another_dialect_reads_as_the_example(
    tmp_path: Path, delimiter: str, decimal: str, preamble: list[str], units_row: bool
) -> None:
    log = tmp_path / "log.csv"
    log.write_text(_dialect(delimiter, decimal, preamble, units_row), newline="")
    dialect: dict[str, Any] = {"delimiter": delimiter, "decimal": decimal}
    if preamble:
        dialect["header_line"] = len(preamble) + 1
    if units_row:
        dialect["skip_after_header"] = 1
    rec = rf.read_recording(log, columns=COLUMNS, units=UNITS, **KEYS, **dialect)
    assert rec == rf.read_recording(LOG, columns=COLUMNS, units=UNITS, **KEYS)
    _same_run(rec)
    # and read as if it were the plain dialect: the error says what to set
    hint = r"set `header_line = \d+` and `delimiter = " if preamble else r"set `delimiter = "
    with pytest.raises(ValueError, match=hint):
        rf.read_recording(log, columns=COLUMNS, units=UNITS, **KEYS)


@pytest.mark.parametrize(
    ("change", "error", "message"),
    [
        ({"header_line": -1}, ValueError, "header_line must not be negative, got -1"),
        ({"header_line": 1.5}, TypeError, "header_line must be an integer, not float"),
        ({"skip_after_header": True}, TypeError, "skip_after_header must be an integer, not bool"),
        ({"header_line": 0}, ValueError, "header_line: lines count from 1, got 0"),
        ({"decimal": ","}, ValueError, "decimal: `,` is also the delimiter"),
        ({"header_line": 10_000}, ValueError, r"header_line is 10000, but the log has 504 lines"),
    ],
)
def test_bad_dialect_keys_name_the_key(change: dict[str, Any], error: type, message: str) -> None:
    with pytest.raises(error, match=message):
        rf.read_recording(LOG, columns=COLUMNS, units=UNITS, **KEYS, **change)


@pytest.mark.parametrize(
    ("change", "error", "message"),
    [
        ({"units": {"gyro": "dps"}}, ValueError, r"units\.gyro: unknown unit `dps` \(expected"),
        ({"units": {"gyroo": "deg/s"}}, ValueError, r"units: unknown field `gyroo`"),
        (
            {"columns": {"time": "t_ms", "gyro": "rate"}, "units": {}, "steps": {}},
            ValueError,
            r"log\.csv:4: rate: no such column in the header \(named by columns\.gyro of the",
        ),
        ({"steps": {}}, ValueError, r"units\.gyro: `code` needs its step: `steps\.gyro`"),
        ({"radius_m": None}, ValueError, "radius_m is required"),
        ({"counts_per_revolution": -1}, ValueError, "counts_per_revolution must not be negative"),
        ({"columns": ["t_ms"]}, TypeError, "columns must be a dict"),
        ({"units": "ms"}, TypeError, "units must be a dict"),
        ({"metadata": {"radius_m": "1"}}, ValueError, r"metadata\.radius_m: is reserved"),
    ],
)
def test_bad_maps_name_the_key(change: dict[str, Any], error: type, message: str) -> None:
    args: dict[str, Any] = {"columns": COLUMNS, "units": UNITS, **KEYS, **change}
    args = {k: v for k, v in args.items() if v is not None}
    with pytest.raises(error, match=message):
        rf.read_recording(LOG, **args)


def test_a_map_file_takes_no_other_keys_and_keys_need_a_map() -> None:
    with pytest.raises(ValueError, match=r"units is given with a column map file"):
        rf.read_recording(LOG, columns=MAP, units=UNITS)
    with pytest.raises(ValueError, match=r"radius_m is given without columns"):
        rf.read_recording(LOG, radius_m=0.25)


def test_bad_cells_name_the_file_the_line_and_the_column(tmp_path: Path) -> None:
    lines = LOG.read_text().splitlines()
    lines[6] = "2,737403.173904419,1455,0.00084636,oops,23.500"
    log = tmp_path / "log.csv"
    log.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=r"log\.csv:7: acc_t_g: not a number: `oops`"):
        rf.read_recording(log, columns=MAP)


@pytest.mark.parametrize(
    ("unit", "wrap", "per_count"),
    [("counts", 2**32, 1.0), ("counts", 3600, 1.0), ("deg", 360.0, 0.1), ("rev", 1.0, 1 / 3600)],
)
def test_a_wrapped_encoder_reads_as_the_cumulative_path(
    tmp_path: Path, unit: str, wrap: float, per_count: float
) -> None:
    rng = np.random.default_rng(11)
    m = round(wrap / per_count)
    path = m - 40 + np.cumsum(rng.integers(-min(m // 3, 9000), min(m // 3, 9000) + 1, 500))
    wrapped = np.mod(path, m)
    assert np.any(np.abs(np.diff(wrapped)) > m / 2)  # it rolls over
    cols = {"time": "t", "encoder": "e"}
    keys: dict[str, Any] = {
        "units": {"encoder": unit},
        "counts_per_revolution": 3600,
        "radius_m": 1.0,
    }

    def values(counts: np.ndarray) -> np.ndarray:
        return counts if unit == "counts" else counts * per_count

    t = np.arange(500) * 1e-3
    got = rf.recording_from_columns({"t": t, "e": values(wrapped)}, cols, encoder_wrap=wrap, **keys)
    # unwrapping keeps the first logged value and the path's steps
    want = path - (path[0] - wrapped[0])
    np.testing.assert_array_equal(got.encoder_counts, want)
    # the same from a CSV file
    log = tmp_path / "log.csv"
    log.write_text(
        "t,e\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(t.tolist(), values(wrapped).tolist()))
    )
    from_csv = rf.read_recording(log, cols, encoder_wrap=wrap, **keys)
    np.testing.assert_array_equal(from_csv.encoder_counts, want)
    with pytest.raises(ValueError, match="encoder_wrap: must be positive and finite, got NaN"):
        rf.read_recording(log, cols, encoder_wrap=math.nan, **keys)


def test_missing_texts_are_no_sample_as_nan_is_in_arrays(tmp_path: Path) -> None:
    log = tmp_path / "log.csv"
    log.write_text("t,g,c\n0,0.5,NaN\n0.001,NaN,1.5\n0.002,0.25,-\n")
    keys: dict[str, Any] = {"counts_per_revolution": 3600, "radius_m": 1.0}
    cols = {"time": "t", "gyro": "g", "centripetal": "c"}
    rec = rf.read_recording(log, cols, missing=["NaN", "-"], **keys)
    arrays = {"t": np.array([0, 1e-3, 2e-3]), "g": np.array([0.5, np.nan, 0.25])}
    arrays["c"] = np.array([np.nan, 1.5, np.nan])
    assert rec == rf.recording_from_columns(arrays, cols, **keys)
    assert rec.gyro_times.tolist() == [0.0, 0.002]
    with pytest.raises(ValueError, match=r'set `missing = \["NaN"\]` in the column map'):
        rf.read_recording(log, cols, **keys)
    with pytest.raises(TypeError):
        rf.read_recording(log, cols, missing="NaN", **keys)


def test_dates_and_times_read_as_seconds_since_the_first_row(tmp_path: Path) -> None:
    log = tmp_path / "log.csv"
    rows = [f"2026-12-31T23:59:59.{990 + k}+03:00,{k}" for k in range(10)]
    rows += [f"2027-01-01T00:00:00.{k:03d}+03:00,{10 + k}" for k in range(5)]
    log.write_text("when,rate\n" + "\n".join(rows) + "\n")
    keys: dict[str, Any] = {"counts_per_revolution": 3600, "radius_m": 1.0}
    cols = {"time": "when", "gyro": "rate"}
    rec = rf.read_recording(log, cols, units={"time": "datetime"}, **keys)
    assert rec.gyro_times.tolist() == [k / 1000 for k in range(15)]
    assert rec.metadata["time_origin"] == "2026-12-31T20:59:59.990"
    with pytest.raises(ValueError, match=r'set `units.time = "datetime"`'):
        rf.read_recording(log, cols, **keys)


def test_numpy_datetimes_read_as_the_same_seconds_as_their_text(tmp_path: Path) -> None:
    start = np.datetime64("2026-12-31T23:59:59.990", "ms")
    t = start + np.arange(15).astype("timedelta64[ms]")
    keys: dict[str, Any] = {"counts_per_revolution": 3600, "radius_m": 1.0}
    cols = {"time": "when", "gyro": "rate"}
    units = {"time": "datetime"}
    g = np.arange(15.0)
    rec = rf.recording_from_columns({"when": t, "rate": g}, cols, units, **keys)
    log = tmp_path / "log.csv"
    log.write_text("when,rate\n" + "".join(f"{a},{b!r}\n" for a, b in zip(t, g.tolist())))
    assert rec == rf.read_recording(log, cols, units, **keys)
    assert rec.gyro_times.tolist() == [k / 1000 for k in range(15)]
    assert rec.metadata["time_origin"] == "2026-12-31T23:59:59.990"
    # NaT: no sample (a row with a gyro sample and no time is an error); in seconds, an error
    t_nat, g_nat = t.copy(), g.copy()
    t_nat[3], g_nat[3] = np.datetime64("NaT"), np.nan
    rec = rf.recording_from_columns({"when": t_nat, "rate": g_nat}, cols, units, **keys)
    assert len(rec.gyro) == 14
    with pytest.raises(ValueError, match=r"when\[3\]: empty, but the row has a gyro sample"):
        rf.recording_from_columns({"when": t_nat, "rate": g}, cols, units, **keys)
    with pytest.raises(ValueError, match=r"a date and time, not a number"):
        rf.recording_from_columns({"when": t, "rate": g}, cols, **keys)


def test_a_dict_of_arrays() -> None:
    data = {
        "t": np.array([0, 1, 2]),
        "enc": np.array([5.0, np.nan, 7.0]),
        "other": np.array(["a", "b", "c"]),
    }
    cols = {"time": "t", "encoder": "enc"}
    rec = rf.recording_from_columns(
        data, cols, {"time": "ms"}, counts_per_revolution=100, radius_m=1.0
    )
    assert rec.encoder_times.tolist() == [0.0, 0.002]
    assert rec.encoder_counts.tolist() == [5, 7]
    data["enc"] = np.array([5.0, 6.5, 7.0])
    with pytest.raises(ValueError, match=r"^data: enc\[1\]: encoder count must be an integer"):
        rf.recording_from_columns(data, cols, counts_per_revolution=100, radius_m=1.0)
    with pytest.raises(ValueError, match=r"^data: gyro: no such column .* the columns are t, enc"):
        rf.recording_from_columns(
            data, {**cols, "gyro": "gyro"}, counts_per_revolution=100, radius_m=1.0
        )
    data["enc"] = np.array(["5", "6", "7"])
    with pytest.raises(TypeError, match=r'column "enc" must hold numbers .* dtype <U1'):
        rf.recording_from_columns(data, cols, counts_per_revolution=100, radius_m=1.0)


def test_a_pandas_dataframe_gives_the_csv_files_recording() -> None:
    pd = pytest.importorskip("pandas")
    # pandas 3 parses floats exactly by default (and deprecates the option)
    exact = {"float_precision": "round_trip"} if int(pd.__version__.split(".")[0]) < 3 else {}
    df = pd.read_csv(LOG, comment="#", **exact)
    assert df["acc_c_g"].isna().sum() == 250  # the 500 Hz accelerometers: every other row
    rec = rf.recording_from_dataframe(df, COLUMNS, UNITS, **KEYS)
    csv = rf.read_recording(LOG, columns=COLUMNS, units=UNITS, **KEYS)
    assert rec == csv
    _same_run(rec)
    # the map's file works too, and a nullable integer column with a gap
    assert rf.recording_from_dataframe(df, MAP) == rf.read_recording(LOG, columns=MAP)
    small = pd.DataFrame(
        {"t": [0, 1, 2], "code": pd.array([3, None, -2], dtype="Int64"), "x": ["a", "b", "c"]}
    )
    rec = rf.recording_from_dataframe(
        small,
        {"time": "t", "gyro": "code"},
        {"time": "ms", "gyro": "code"},
        {"gyro": 0.5},
        counts_per_revolution=100,
        radius_m=1.0,
    )
    assert (rec.gyro_times.tolist(), rec.gyro.tolist()) == ([0.0, 0.002], [1.5, -1.0])
    small["t"] = [2, 1, 0]
    with pytest.raises(ValueError, match=r"^DataFrame: t\[2\]: time goes back for gyro"):
        rf.recording_from_dataframe(
            small,
            {"time": "t", "gyro": "code"},
            {"time": "ms", "gyro": "code"},
            {"gyro": 0.5},
            counts_per_revolution=100,
            radius_m=1.0,
        )


def test_a_dataframes_dates_and_times_with_or_without_a_zone() -> None:
    pd = pytest.importorskip("pandas")
    when = pd.date_range("2026-12-24 09:26:02.123", periods=6, freq="3ms")
    keys: dict[str, Any] = {"counts_per_revolution": 3600, "radius_m": 1.0}
    cols, units = {"time": "when", "gyro": "rate"}, {"time": "datetime"}
    naive = pd.DataFrame({"when": when, "rate": np.arange(6.0)})
    rec = rf.recording_from_dataframe(naive, cols, units, **keys)
    assert rec.gyro_times.tolist() == [0.0, 0.003, 0.006, 0.009, 0.012, 0.015]
    assert rec.metadata["time_origin"] == "2026-12-24T09:26:02.123"
    # the same instants logged in Moscow's zone: the same seconds, the origin in UTC
    zoned = naive.assign(when=when.tz_localize("UTC").tz_convert("Europe/Moscow"))
    rec_z = rf.recording_from_dataframe(zoned, cols, units, **keys)
    assert rec_z == rec
    # a missing time (NaT) with no sample in its row: skipped
    gap = naive.copy()
    gap.loc[2, "when"], gap.loc[2, "rate"] = pd.NaT, np.nan
    assert len(rf.recording_from_dataframe(gap, cols, units, **keys).gyro) == 5


def _mapped_arrays(rows: list[list[str]]) -> dict[str, np.ndarray]:
    """The columns the map names, of a log's rows (header first), as float arrays (NaN: empty)."""
    return {
        name: np.array([float(r[k]) if r[k] else np.nan for r in rows[1:]])
        for k, name in enumerate(rows[0])
        if name in COLUMNS.values()
    }


def _encoder_within_four_se(rec: rf.Recording) -> np.ndarray:
    """The encoder's rate of each of the example run's five 0.1 s windows within four of its
    stated standard errors of the run's 10 deg/s; its standard errors."""
    out = rf.estimate(rec, window=0.1)
    enc, se = out["encoder_ml_deg_s"], out["encoder_ml_se"]
    assert len(enc) == 5
    assert np.all(np.abs(enc - 10.0) < 4.0 * se), (enc, se)
    return se


def test_an_angle_logged_coarser_than_a_count_warns_and_reads(tmp_path: Path) -> None:
    """The example's angle to 3 decimals of a degree (2.913 counts of 2^20 a revolution): read,
    with a `UserWarning` naming the grid and the decimals that would do; the counts are the
    rounded angles. With full digits (the example) nothing is said."""
    lines = LOG.read_text().splitlines()
    out = []
    for line in lines:
        cells = line.split(",")
        if not line.startswith("#") and cells[0] != "t_ms":
            cells[1] = f"{float(cells[1]):.3f}"
        out.append(",".join(cells))
    log = tmp_path / "coarse.csv"
    log.write_text("\n".join(out) + "\n")
    with pytest.warns(UserWarning, match=r"logged to 3 decimals, a grid of 2\.913 counts"):
        rec = rf.read_recording(log, columns=MAP)
    assert rec.metadata["encoder_log_decimals"] == "3"
    full = rf.read_recording(LOG, columns=MAP)
    step = 2**20 / 360.0 * 1e-3
    worst = np.max(np.abs(rec.encoder_counts - full.encoder_counts))
    assert worst <= 0.5 * step + 1.0, worst
    # the same numbers as arrays say what their text does (the recording, metadata and all)
    rows = [line.split(",") for line in out if not line.startswith("#")]
    arrays = _mapped_arrays(rows)
    with pytest.warns(UserWarning, match=r"logged to 3 decimals"):
        from_arrays = rf.recording_from_columns(arrays, COLUMNS, UNITS, **KEYS)
    with pytest.warns(UserWarning, match=r"logged to 3 decimals"):
        from_text = rf.read_recording(log, columns=COLUMNS, units=UNITS, **KEYS)
    assert from_arrays == from_text
    # estimated on the log's own 360 000 steps a revolution: the rate of every window within
    # four of its stated standard errors of the run's 10 deg/s, as the full log's is
    se = _encoder_within_four_se(rec)
    assert np.all(se > rf.estimate(full, window=0.1)["encoder_ml_se"])


def test_an_angle_logged_in_single_precision_warns_and_reads(tmp_path: Path) -> None:
    """The example's angle from 36 000 deg (a hundred turns on), as a float32: from a numpy
    float32 array and from its text in float32's shortest form alike, read with a
    `UserWarning` naming the float32's grid there (2^-8 deg, 11.378 counts of 2^20 a
    revolution), the same recording (the counts of the float32s, not of their text), and
    estimated on the float32's 92 160 steps a revolution; in float64 nothing is said."""
    rows = [line.split(",") for line in LOG.read_text().splitlines() if not line.startswith("#")]
    arrays = _mapped_arrays(rows)
    enc = arrays["enc_deg"]
    turned = enc - enc[np.isfinite(enc)][0] + 36_000.0
    single = dict(arrays, enc_deg=turned.astype(np.float32))
    grid = r"single precision \(float32\), at its largest on a grid of 3\.90625e-3 of its unit"
    with pytest.warns(UserWarning, match=grid):
        rec = rf.recording_from_columns(single, COLUMNS, UNITS, **KEYS)
    assert rec.metadata["encoder_log_single_precision_grid"] == "3.90625e-3"
    assert rec.metadata["encoder_log_steps_per_revolution"] == "92160"
    # the text a float32 column is written as (numpy's and pandas' shortest form)
    header = ",".join(rows[0])
    k = rows[0].index("enc_deg")
    lines = [header]
    for r, x in zip(rows[1:], single["enc_deg"], strict=True):
        cells = list(r)
        cells[k] = "" if math.isnan(x) else str(x)
        lines.append(",".join(cells))
    log = tmp_path / "single.csv"
    log.write_text("\n".join(lines) + "\n")
    with pytest.warns(UserWarning, match=grid):
        from_text = rf.read_recording(log, columns=COLUMNS, units=UNITS, **KEYS)
    assert from_text == rec
    # estimated on those steps: the rate of every window within four of its stated standard
    # errors of the run's 10 deg/s, less precise than the float64 log's
    se = _encoder_within_four_se(rec)
    # the same angles in float64: no warning (pytest's filterwarnings = error)
    plain = rf.recording_from_columns(dict(arrays, enc_deg=turned), COLUMNS, UNITS, **KEYS)
    assert "encoder_log_single_precision_grid" not in plain.metadata
    assert np.all(se > rf.estimate(plain, window=0.1)["encoder_ml_se"])
