"""The simulator, recordings and their CSV format, calibration and windowed estimation: a round
trip simulate -> calibrate -> estimate on the default stand, with the truth known."""

from __future__ import annotations

import math
from pathlib import Path
from types import MappingProxyType

import numpy as np
import pytest

import ratefuse as rf

DEG = 180.0 / math.pi
STANDS = Path(__file__).resolve().parents[2] / "stands"


def test_simulate_gives_arrays_per_sensor_in_si_units() -> None:
    rate = 0.2  # rad/s
    rec = rf.simulate(rate=rate, duration=1.0, scenario="random_only", seed=7)
    assert rec.profile == "default"
    assert rec.counts_per_revolution == 2**20
    assert rec.radius == 0.25
    assert rec.metadata == {
        "scenario": "random_only",
        "seed": "7",
        "source": "simulated",
        "trial": "0",
    }
    assert rec.encoder_counts.dtype == np.int64
    for times, values, n in [
        (rec.encoder_times, rec.encoder_counts, 1000),
        (rec.gyro_times, rec.gyro, 1000),
        (rec.centripetal_times, rec.centripetal, 500),
        (rec.tangential_times, rec.tangential, 500),
    ]:
        assert times.shape == values.shape == (n,)
        assert times[0] == 0.0
        assert np.all(np.diff(times) > 0)
    # the gyro reads rate + its 1e-5 rad/s bias to within its output step; the encoder's angle
    # grows at the rate; the centripetal accelerometer reads omega^2 R plus its bias
    assert abs(rec.gyro.mean() - rate - 1e-5) < 1.2e-4
    slope = rf.ls_slope(rec.encoder_times, rec.encoder_angles)
    assert abs(slope.rate - rate) < 5 * slope.std_err
    np.testing.assert_allclose(rec.centripetal.mean(), rate**2 * 0.25 + 5e-4, atol=5e-5)
    assert abs(rec.tangential.mean() + 3e-4) < 5e-5  # no angular acceleration, only the bias
    angles = rec.encoder_angles
    np.testing.assert_allclose(
        angles, (rec.encoder_counts - rec.encoder_counts[0]) * 2 * np.pi / 2**20
    )


def test_simulate_is_deterministic_for_a_seed() -> None:
    a = rf.simulate(rate=0.1, seed=3)
    assert a == rf.simulate(rate=0.1, seed=3)
    assert a != rf.simulate(rate=0.1, seed=4)
    assert a != rf.simulate(rate=0.1, seed=3, scenario="random_only")


def test_motions_from_dicts_and_toml_files(tmp_path: Path) -> None:
    motion = {
        "kind": "sequence",
        "segments": [
            {"kind": "ramp", "to": 1.0, "duration": 2},
            {"kind": "constant", "rate": 1.0, "duration": 1.0},
        ],
    }
    rec = rf.simulate(motion=motion, scenario="random_only")
    assert rec.gyro_times[-1] == pytest.approx(2.999)  # the motion's duration, 3 s
    g = rec.gyro - 1e-5
    assert abs(g[:200].mean() - 0.05) < 2e-3  # ramping at 0.5 rad/s^2
    assert abs(g[-500:].mean() - 1.0) < 1e-4
    # the tangential accelerometer sees R domega/dt = 0.125 m/s^2 during the ramp only
    assert abs(rec.tangential[:900].mean() - 0.125 + 3e-4) < 1e-3
    assert abs(rec.tangential[-400:].mean() + 3e-4) < 1e-4
    # a longer recording than the motion keeps the final rate; a shorter one cuts it
    assert len(rf.simulate(motion=motion, duration=4.0).gyro) == 4000
    assert len(rf.simulate(motion=motion, duration=0.5).gyro) == 500
    # the same motion from TOML
    toml = tmp_path / "motion.toml"
    toml.write_text(
        'kind = "sequence"\n'
        '[[segments]]\nkind = "ramp"\nto = 1.0\nduration = 2.0\n'
        '[[segments]]\nkind = "constant"\nrate = 1.0\nduration = 1.0\n'
    )
    assert rf.simulate(motion=toml, scenario="random_only") == rec
    assert rf.simulate(motion=MappingProxyType(motion), scenario="random_only") == rec
    assert rf.simulate(motion=str(toml), scenario="random_only") == rec
    # rest by default; a constant rate of 1 s by default
    rest = rf.simulate(scenario="random_only")
    assert len(rest.gyro) == 1000
    assert abs(rest.centripetal.mean() - 5e-4) < 5e-5
    assert rf.simulate(duration=1.0, seed=5) == rf.simulate(
        motion={"kind": "rest", "duration": 1.0}, seed=5
    )
    assert rf.simulate(rate=0.3, seed=5) == rf.simulate(
        motion={"kind": "constant", "rate": 0.3, "duration": 1.0}, seed=5
    )
    # the default stand profile from its file is the built-in one
    assert rf.simulate(rate=0.3, seed=5, stand=STANDS / "default.toml") == rf.simulate(
        rate=0.3, seed=5
    )


def test_csv_round_trip_is_exact(tmp_path: Path) -> None:
    rec = rf.simulate(rate=-0.7, duration=0.5, seed=11)
    path = tmp_path / "run.csv"
    rec.to_csv(path)
    lines = path.read_text().splitlines()
    assert lines[0] == "# format = ratefuse-recording 1"
    assert "# counts_per_revolution = 1048576" in lines
    assert "time_s,sensor,value" in lines
    back = rf.read_recording(path)
    assert back == rec
    np.testing.assert_array_equal(back.gyro, rec.gyro)
    np.testing.assert_array_equal(back.encoder_counts, rec.encoder_counts)
    assert rf.read_recording(str(path)) == rec


def test_recording_from_arrays_equals_the_simulated_one(tmp_path: Path) -> None:
    rec = rf.simulate(rate=0.05, duration=0.2, seed=2)
    built = rf.Recording(
        rec.counts_per_revolution,
        rec.radius,
        encoder_times=rec.encoder_times,
        encoder_counts=rec.encoder_counts,
        gyro_times=rec.gyro_times,
        gyro=rec.gyro,
        centripetal_times=rec.centripetal_times,
        centripetal=rec.centripetal,
        tangential_times=rec.tangential_times,
        tangential=rec.tangential,
        profile=rec.profile,
        metadata=rec.metadata,
    )
    assert built == rec
    # a stand with an encoder and a gyro only
    small = rf.Recording(
        4096,
        0.1,
        encoder_times=[0.0, 0.001, 0.002],
        encoder_counts=np.array([10, 12, 14], dtype=np.int32),
        gyro_times=[0.0, 0.001],
        gyro=[0.01, 0.011],
    )
    assert small.encoder_counts.tolist() == [10, 12, 14]
    assert small.centripetal.shape == (0,)
    small.to_csv(tmp_path / "small.csv")
    assert rf.read_recording(tmp_path / "small.csv") == small


@pytest.fixture(scope="module")
def calibration() -> rf.Calibration:
    """A calibration from simulated recordings of a random-only stand: 5 s at rest and 2 s
    rotations at -20, -5, 5, 20 and 60 deg/s (the rates given in rad/s)."""
    rest = rf.simulate(duration=5.0, scenario="random_only", seed=5)
    rotations = [
        (rf.simulate(rate=deg / DEG, duration=2.0, scenario="random_only", seed=10 + i), deg / DEG)
        for i, deg in enumerate([-20.0, -5.0, 5.0, 20.0, 60.0])
    ]
    return rf.calibrate(rest, rotations)


def test_calibrate_recovers_the_stand(calibration: rf.Calibration) -> None:
    g = calibration.gyro
    # random only: the scale factor is the nominal 1 and the bias the profile's 1e-5 rad/s
    assert abs(g.scale_factor - 1.0) < 4 * g.scale_factor_se
    assert abs(g.bias - 1e-5) < 4 * max(g.bias_se, 1e-9)
    assert g.sigma == pytest.approx(2e-5, rel=0.1)
    assert g.half_width == pytest.approx(6e-5, rel=1e-6)  # detected from the output grid
    c = calibration.centripetal
    assert abs(c.scale_factor - 1.0) < 4 * c.scale_factor_se
    assert calibration.stand == "default"
    assert calibration.radius == 0.25
    enc = calibration.encoder
    assert enc.counts_per_revolution == 2**20
    assert 1 <= len(enc.weights) <= 5
    assert enc.weights.sum() == pytest.approx(1.0)
    assert isinstance(enc.mixture, rf.GaussMixture)
    assert enc.periodic.shape[1] == 2
    report = calibration.report
    assert report is not None
    assert report.startswith("# ratefuse calibration report")
    assert "Allan" in report
    assert "rotations[4]" in report


def test_calibration_toml_round_trip(calibration: rf.Calibration, tmp_path: Path) -> None:
    text = calibration.to_toml()
    back = rf.Calibration.from_toml(text)
    assert back.to_toml() == text
    assert back.report is None
    assert back.gyro.scale_factor == calibration.gyro.scale_factor
    path = tmp_path / "cal.toml"
    path.write_text(text)
    assert rf.Calibration.load(path).to_toml() == text
    bad = text.replace("version = 1", "version = 9")
    with pytest.raises(ValueError, match=r"cal\.toml:\d+: version"):
        rf.Calibration.from_toml(bad, "cal.toml")


def test_estimate_windows_a_recording(calibration: rf.Calibration, tmp_path: Path) -> None:
    rate = 0.5  # rad/s
    rec = rf.simulate(rate=rate, duration=1.0, scenario="random_only", seed=21)
    table = rf.estimate(rec, window=0.1, calibration=calibration)
    assert list(table) == [
        "t_start_s",
        "t_end_s",
        "gyro_ml_deg_s",
        "gyro_ml_se",
        "encoder_ml_deg_s",
        "encoder_ml_se",
        "centripetal_ml_deg_s",
        "centripetal_ml_se",
        "ml_fusion_deg_s",
        "ml_fusion_se",
        "w_gyro",
        "w_encoder",
        "w_centripetal",
        "switching_deg_s",
        "mean_deg_s",
        "ivw_classical_deg_s",
        "kalman_deg_s",
        "checked_deg_s",
        "checked_se",
        "p_fail_gyro",
        "p_fail_encoder",
        "p_fail_centripetal",
        "conflict",
        "dropped_samples",
    ]
    assert all(v.shape == (10,) and v.dtype == np.float64 for v in table.values())
    # clean data: nothing screened out, no sensor judged failed, the check equals the fusion
    assert np.all(table["dropped_samples"] == 0)
    assert np.all(table["conflict"] == 0)
    for col in ("p_fail_gyro", "p_fail_encoder", "p_fail_centripetal"):
        assert np.all(table[col] < 0.5), col
    np.testing.assert_allclose(
        table["checked_deg_s"],
        table["ml_fusion_deg_s"],
        rtol=0,
        atol=float(np.max(table["ml_fusion_se"])),
    )
    np.testing.assert_allclose(table["t_start_s"], np.arange(10) * 0.1, atol=1e-12)
    np.testing.assert_allclose(table["t_end_s"] - table["t_start_s"], 0.1)
    truth = rate * DEG  # the tables are in deg/s
    for col in ("gyro_ml", "encoder_ml", "ml_fusion"):
        z = (table[f"{col}_deg_s"] - truth) / table[f"{col}_se"]
        assert np.all(np.abs(z) < 5), (col, z)
    weights = table["w_gyro"] + table["w_encoder"] + table["w_centripetal"]
    np.testing.assert_allclose(weights, 1.0, atol=1e-12)
    for col in ("switching_deg_s", "mean_deg_s", "ivw_classical_deg_s", "kalman_deg_s"):
        assert np.all(np.abs(table[col] - truth) < 0.05), col
    # the calibration as a file gives the same table; so does a recording read back from CSV
    (tmp_path / "cal.toml").write_text(calibration.to_toml())
    rec.to_csv(tmp_path / "rec.csv")
    again = rf.estimate(rf.read_recording(tmp_path / "rec.csv"), 0.1, tmp_path / "cal.toml")
    for k, v in table.items():
        np.testing.assert_array_equal(again[k], v, err_msg=k)


def test_estimate_with_the_default_calibration() -> None:
    rec = rf.simulate(rate=0.01, duration=0.5, seed=4)
    table = rf.estimate(rec)  # window 0.1 s, the study's calibration of the default stand
    assert table["t_start_s"].shape == (5,)
    # at rest the centripetal accelerometer carries no rate: NaN where it gives none, weight 0
    assert np.all(np.isfinite(table["ml_fusion_deg_s"]))
    z = (table["ml_fusion_deg_s"] - 0.01 * DEG) / table["ml_fusion_se"]
    assert np.all(np.abs(z) < 5)
    default = rf.study_calibration()
    np.testing.assert_array_equal(
        table["ml_fusion_deg_s"], rf.estimate(rec, 0.1, default)["ml_fusion_deg_s"]
    )
    # a recording shorter than the window has no full window
    assert rf.estimate(rec, window=1.0, calibration=default)["t_start_s"].shape == (0,)


def _with_metadata(rec: rf.Recording, metadata: dict[str, str]) -> rf.Recording:
    return rf.Recording(
        rec.counts_per_revolution,
        rec.radius,
        encoder_times=rec.encoder_times,
        encoder_counts=rec.encoder_counts,
        gyro_times=rec.gyro_times,
        gyro=rec.gyro,
        centripetal_times=rec.centripetal_times,
        centripetal=rec.centripetal,
        tangential_times=rec.tangential_times,
        tangential=rec.tangential,
        profile=rec.profile,
        metadata=metadata,
    )


def test_the_default_calibration_follows_the_recordings_scenario() -> None:
    # no calibration: the study calibration of the scenario the metadata names
    # (with_systematic when it names none), as the CLI's `ratefuse estimate` takes it
    rec = rf.simulate(rate=1e-3 / DEG, duration=0.3, scenario="random_only", seed=6)
    cals = {s: rf.study_calibration(scenario=s) for s in ("random_only", "with_systematic")}
    tables = {s: rf.estimate(rec, 0.1, c) for s, c in cals.items()}
    assert not np.array_equal(
        tables["random_only"]["encoder_ml_se"], tables["with_systematic"]["encoder_ml_se"]
    )
    for metadata, scenario in [
        (rec.metadata, "random_only"),
        ({**rec.metadata, "scenario": "with_systematic"}, "with_systematic"),
        ({k: v for k, v in rec.metadata.items() if k != "scenario"}, "with_systematic"),
        ({**rec.metadata, "scenario": "both"}, "with_systematic"),
    ]:
        table = rf.estimate(_with_metadata(rec, metadata))
        for k, v in tables[scenario].items():
            np.testing.assert_array_equal(table[k], v, err_msg=f"{metadata} {k}")
    # the stream's replay reads the recording the same way
    replayed = rf.Stream.replay(rec, window=64)
    np.testing.assert_array_equal(
        replayed["rate"], rf.Stream.replay(rec, cals["random_only"], window=64)["rate"]
    )
