"""ratefuse.Stream: the MCU's streaming fusion from Python, tick by tick or a recording at once."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ratefuse as rf

RATE = 0.3  # rad/s
HZ = 1000.0
TIMER = 1e-8


@pytest.fixture(scope="module")
def cal() -> rf.Calibration:
    return rf.study_calibration(scenario="with_systematic", seed=3)


@pytest.fixture(scope="module")
def rec() -> rf.Recording:
    return rf.simulate(rate=RATE, duration=0.4, scenario="with_systematic", seed=5)


def test_replay_gives_a_fused_rate_every_tick_once_the_windows_fill(
    cal: rf.Calibration, rec: rf.Recording
) -> None:
    out = rf.Stream.replay(rec, cal, window=64)
    n = len(out["t_s"])
    assert n == pytest.approx(400, abs=2)
    assert all(len(v) == n for v in out.values())
    ok = out["ok"] == 1.0
    # the accelerometers sample at 500 Hz: their 64-sample windows fill after 128 ticks
    assert ok[70:].all()
    assert not ok[:60].any()
    z = np.abs(out["rate"][ok] - RATE) / np.sqrt(out["variance"][ok])
    assert z.max() < 5.0, z.max()
    w = out["w_gyro"] + out["w_encoder"] + out["w_centripetal"] + out["w_tangential"]
    np.testing.assert_allclose(w[ok], 1.0, rtol=0, atol=1e-12)
    assert np.isnan(out["rate"][~ok]).all()


def test_pushing_by_hand_is_the_replay(cal: rf.Calibration, rec: rf.Recording) -> None:
    out = rf.Stream.replay(rec, cal, window=32)
    s = rf.Stream(cal, window=32)
    assert (s.window, s.dtype) == (32, "float64")
    tick = lambda t: np.floor(np.asarray(t) * HZ + 1e-9).astype(np.int64)  # noqa: E731
    g, e, c = tick(rec.gyro_times), tick(rec.encoder_times), tick(rec.centripetal_times)
    enc_ticks = np.round(rec.encoder_times / TIMER).astype(np.int64)
    k0 = min(g[0], e[0], c[0])
    got = []
    for i, k in enumerate(range(k0, k0 + len(out["t_s"]))):
        s.push_gyro(rec.gyro[g == k])
        s.push_encoder(enc_ticks[e == k], rec.encoder_counts[e == k])
        s.push_centripetal(rec.centripetal[c == k])
        t = s.update()
        if t is None:
            assert out["ok"][i] == 0.0
            continue
        got.append((i, t))
    assert len(got) == int(out["ok"].sum())
    for i, t in got:
        # the same stream, the same pushes: the same bits
        assert t.rate == out["rate"][i]
        assert t.variance == out["variance"][i]
        assert t.weights["encoder"] == out["w_encoder"][i]
        assert t.to_dict()["gyro_rate"] == out["gyro_rate"][i]
        assert t.std_err == math.sqrt(t.variance)
    last = got[-1][1]
    assert last.sensors["gyro"] is not None
    assert last.sensors["tangential"] is None
    assert set(last.solved) == {"gyro", "encoder", "centripetal", "tangential"}


def test_float32_follows_float64(cal: rf.Calibration, rec: rf.Recording) -> None:
    a = rf.Stream.replay(rec, cal, window=128, dtype="float32")
    b = rf.Stream.replay(rec, cal, window=128, dtype="float64")
    ok = (a["ok"] == 1.0) & (b["ok"] == 1.0)
    assert ok.sum() > 200
    z = np.abs(a["rate"][ok] - b["rate"][ok]) / np.sqrt(b["variance"][ok])
    # the firmware's check allows 0.05 standard errors between its f32 and the host's f64
    assert z.max() < 0.05, z.max()
    assert not np.array_equal(a["rate"][ok], b["rate"][ok])


def test_tangential_integration_from_rest() -> None:
    # at rest, then a ramp: the tangential accelerometer integrates from the known start
    motion = {
        "kind": "sequence",
        "segments": [
            {"kind": "rest", "duration": 0.3},
            {"kind": "ramp", "to": 0.5, "duration": 0.6},
        ],
    }
    rec = rf.simulate(motion=motion, scenario="random_only", seed=2)
    out = rf.Stream.replay(rec, window=64, start_at_rest=True)
    has = ~np.isnan(out["tangential_rate"])
    assert has[-100:].all()
    # its last integrated rate refers to the end of its last complete block (up to 128 ms
    # old in a ramp of 0.83 rad/s^2): within 0.12 rad/s of the final rate
    assert abs(out["tangential_rate"][-1] - 0.5) < 0.12
    # without a known start nothing is integrated
    assert np.isnan(rf.Stream.replay(rec, window=64)["tangential_rate"]).all()


def test_bad_input_is_refused_by_name(cal: rf.Calibration) -> None:
    with pytest.raises(ValueError, match="window"):
        rf.Stream(cal, window=100)
    with pytest.raises(ValueError, match="dtype"):
        rf.Stream(cal, dtype="float16")
    with pytest.raises(ValueError, match="encoder_tick_period"):
        rf.Stream(cal, encoder_tick_period=0.0)
    s = rf.Stream(cal, window=8)
    with pytest.raises(ValueError, match="y"):
        s.push_gyro(float("nan"))
    s.push_encoder(10, 0)
    with pytest.raises(ValueError, match="time"):
        s.push_encoder(10, 1)
    with pytest.raises(TypeError, match="tick"):
        s.push_encoder(11.5, 1)
    with pytest.raises(ValueError, match="lengths"):
        s.push_encoder(np.array([20, 21]), np.array([1]))
    assert s.update() is None
    with pytest.raises(TypeError):
        rf.Stream(cal, window=8).push_gyro("a")  # type: ignore[arg-type]


# --- the firmware's run, replayed bit for bit -------------------------------------------------
#
# crates/firmware/build.rs exports what the MCU runs (committed, regenerated by the build and
# refused when stale): the calibration in the MCU's units (the digital sensors in LSB), the
# stream's options, every push in order, and every tick's f32 results. scripts/firmware.sh
# requires the MCU's results to have those bits on every tick (`bitwise_host_f32=equal`), so a
# float32 Stream fed the same pushes must give them too.

FIRMWARE_DATA = Path(__file__).resolve().parents[2] / "crates" / "firmware" / "data"
OUTPUT_FIELDS = [
    "rate",
    "variance",
    "gyro_rate",
    "gyro_variance",
    "encoder_rate",
    "encoder_variance",
    "centripetal_rate",
    "centripetal_variance",
    "tangential_rate",
    "tangential_variance",
]
SENSORS = ["gyro", "encoder", "centripetal", "tangential"]


def _f32(bits: str) -> float:
    return float(np.array([int(bits, 16)], dtype=np.uint32).view(np.float32)[0])


def _bits(x: float) -> int:
    return int(np.array([x], dtype=np.float32).view(np.uint32)[0])


def _digest(records: list[list[float]]) -> int:
    """setup::digest: FNV-1a over the little-endian bits of each tick's 11 f64 fields."""
    h = 0xCBF29CE484222325
    for rec in records:
        for b in np.array(rec, dtype="<f8").tobytes():
            h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def _options(path: Path) -> dict[str, Any]:
    """stream.toml's `key = value` lines (tomllib is Python 3.11+; the package supports 3.9)."""
    out: dict[str, Any] = {}
    for line in path.read_text().splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        key, value = (x.strip() for x in line.split("=", 1))
        if value.startswith('"'):
            out[key] = value.strip('"')
        else:
            try:
                out[key] = int(value)
            except ValueError:
                out[key] = float(value)
    return out


def _tick_values(t: rf.StreamTick | None) -> list[float]:
    if t is None:
        return [math.nan] * 11
    out = [t.rate, t.variance]
    for name in SENSORS:
        pair = t.sensors[name]
        out.extend(pair if pair is not None else (math.nan, math.nan))
    return [*out, float(t.used)]


def test_float32_replays_the_firmwares_run_bit_for_bit() -> None:
    opts = _options(FIRMWARE_DATA / "stream.toml")
    s = rf.Stream(
        str(FIRMWARE_DATA / "calibration.toml"),
        window=opts["window"],
        dtype=opts["dtype"],
        encoder_tick_period=opts["encoder_tick_period"],
        tangential_period=opts["tangential_period"],
    )
    assert s.dtype == "float32"
    s.start_integration(opts["integration_start_rate"], opts["integration_start_variance"])
    pushes: dict[int, list[dict[str, str]]] = {}
    with (FIRMWARE_DATA / "inputs.csv").open(newline="") as f:
        for row in csv.DictReader(f):
            pushes.setdefault(int(row["tick"]), []).append(row)
    with (FIRMWARE_DATA / "outputs_f32.csv").open(newline="") as f:
        want = list(csv.DictReader(f))
    ticks = opts["ticks"]
    assert len(want) == ticks
    got = []
    for k in range(ticks):
        for row in pushes.get(k, []):
            if row["sensor"] == "encoder":
                s.push_encoder(int(row["timer_tick"]), int(row["count"]))
            else:
                getattr(s, "push_" + row["sensor"])(_f32(row["f32_bits"]))
        try:
            t = s.update()
        except ValueError:  # no usable sensor: the firmware records the tick as all NaN
            t = None
        got.append(_tick_values(t))
    estimated = 0
    present = dict.fromkeys(SENSORS, 0)
    for k, (g, w) in enumerate(zip(got, want, strict=True)):
        assert int(w["tick"]) == k
        for i, name in enumerate(OUTPUT_FIELDS):
            expected = int(w[name], 16)
            if math.isnan(_f32(w[name])):
                assert math.isnan(g[i]), (k, name, g[i])
            else:
                assert _bits(g[i]) == expected, (k, name, g[i], _f32(w[name]))
                # a float32 Stream's values are float32 values widened exactly
                assert float(np.float32(g[i])) == g[i]
        used = w["used"]
        assert (math.isnan(g[10]) and used == "") or g[10] == float(used), (k, used, g[10])
        estimated += not math.isnan(g[0])
        for name in SENSORS:
            present[name] += not math.isnan(g[OUTPUT_FIELDS.index(name + "_rate")])
    # the comparison is not vacuous: a fused rate on most ticks, every sensor on many
    assert estimated > ticks // 2, estimated
    assert min(present.values()) > ticks // 4, present
    # and the files are the run the MCU checked: their digest is the firmware's f32_digest_host
    assert _digest(got) == int(opts["digest"], 16)
