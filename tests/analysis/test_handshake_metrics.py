"""Per-handshake metrics from Recording frames and CSVs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from quadshake_cli.analysis.handshake_metrics import (
    METRIC_KEYS,
    RecordingError,
    handshake_metrics,
    read_recording,
    recording_metrics,
)
from quadshake_cli.analysis.synthetic import HAND_STIFFNESS, ToyHand, synthetic_frame
from quadshake_cli.records.recording import Recording


def test_synchronous_handshake_with_a_larger_hand_motion():
    rng = np.random.default_rng(0)
    k = 115.0
    frame = synthetic_frame(3.5, 1.53, k, ToyHand(0.05, 1.53, 0.3), rng)
    r = handshake_metrics(frame)
    assert set(r) == set(METRIC_KEYS)
    assert r["shaking_s"] == pytest.approx(3.0)
    w = k / (k + HAND_STIFFNESS)
    # measured = w·z_d + (1−w)·hand: its amplitude is the phasor sum of the two motions
    expected = abs(w * 0.035 + (1 - w) * 0.05 * np.exp(-0.3j))
    assert r["amplitude_measured_m"] == pytest.approx(expected, rel=0.03)
    assert r["amplitude_error_signed_pct"] == pytest.approx(100 * (expected / 0.035 - 1), abs=3)
    assert r["frequency_error_pct"] < 0.5
    assert not r["frequency_flag"]
    # PLV: commanded vs measured foot, the signals a real Go1 has too; the hand's is separate
    assert r["plv_source"] == "foot"
    measured_lag = -np.angle(w + (1 - w) * (0.05 / 0.035) * np.exp(-0.3j))
    assert r["plv"] > 0.99 and r["plv_phase_rad"] == pytest.approx(measured_lag, abs=0.03)
    assert r["plv_hand"] > 0.99 and r["plv_hand_phase_rad"] == pytest.approx(0.3, abs=0.03)
    assert r["hand_amplitude_m"] == pytest.approx(0.05, rel=0.03)
    assert r["dtw_path_length"] >= 3000
    assert r["dtw_mean_m"] == pytest.approx(r["dtw_m"] / r["dtw_path_length"])
    assert r["mean_abs_torque_nm"] > 0


def test_anti_phase_handshake_has_higher_dtw_than_synchronous():
    rng = np.random.default_rng(1)
    sync = handshake_metrics(synthetic_frame(3.5, 2.05, 73.3, ToyHand(0.035, 2.05, 0.0), rng))
    anti = handshake_metrics(synthetic_frame(3.5, 2.05, 73.3, ToyHand(0.035, 2.05, np.pi), rng))
    assert anti["dtw_m"] > 3 * sync["dtw_m"]
    assert anti["plv"] > 0.95 and abs(abs(anti["plv_phase_rad"]) - np.pi) < 0.1


def test_passive_handshake_has_nan_errors_but_torque_and_hand_motion():
    rng = np.random.default_rng(2)
    r = handshake_metrics(synthetic_frame(0.0, 0.0, 30.0, ToyHand(0.04, 2.0), rng))
    assert r["is_passive_measured"]
    for key in ("amplitude_error_pct", "frequency_error_pct", "amplitude_error_signed_pct"):
        assert math.isnan(r[key])
    assert not r["frequency_flag"]
    assert r["mean_abs_torque_nm"] > 0
    assert r["hand_amplitude_m"] == pytest.approx(0.04, rel=0.03)
    assert r["dtw_m"] > 0


def test_explicit_passive_flag_overrides_inference():
    rng = np.random.default_rng(3)
    frame = synthetic_frame(3.0, 2.0, 100.0, None, rng)
    assert math.isnan(handshake_metrics(frame, is_passive=True)["amplitude_error_pct"])
    # a still hand damps the foot to k/(k + k_hand) = 0.4 of the command: a 60 % error
    assert handshake_metrics(frame, is_passive=False)["amplitude_error_pct"] == pytest.approx(
        60.0, abs=1.0
    )


def test_plv_is_the_same_whether_the_hand_is_known_or_not():
    """Simulation (hand known) and a Go1 (hand unknown) get PLV from the same signals."""
    known = handshake_metrics(
        synthetic_frame(3.0, 2.0, 100.0, ToyHand(0.03, 2.0, 0.8), np.random.default_rng(4))
    )
    unknown = handshake_metrics(
        synthetic_frame(
            3.0, 2.0, 100.0, ToyHand(0.03, 2.0, 0.8), np.random.default_rng(4), hand_known=False
        )
    )
    assert unknown["plv_source"] == known["plv_source"] == "foot"
    assert unknown["plv"] == known["plv"] and unknown["plv_phase_rad"] == known["plv_phase_rad"]
    assert math.isnan(unknown["hand_amplitude_m"]) and math.isnan(unknown["plv_hand"])
    assert abs(known["plv_hand_phase_rad"] - 0.8) < 0.05  # the hand lags by its own 0.8 rad
    assert abs(known["plv_phase_rad"]) < abs(known["plv_hand_phase_rad"])  # the foot lags less


def test_csv_written_by_recording_round_trips(tmp_path):
    rng = np.random.default_rng(5)
    frame = synthetic_frame(4.0, 1.8, 120.0, ToyHand(0.045, 1.8, 0.2), rng)
    path = tmp_path / "T01A.csv"
    Recording.from_frame(frame).save_csv(path)
    from_csv = recording_metrics(path)
    direct = handshake_metrics(frame)
    for key in ("amplitude_error_pct", "dtw_m", "plv", "mean_abs_torque_nm"):
        assert from_csv[key] == pytest.approx(direct[key], rel=1e-3)
    assert set(read_recording(path).columns) <= set(frame.columns)


def test_missing_columns_and_short_windows_raise_with_the_file_name(tmp_path):
    rng = np.random.default_rng(6)
    frame = synthetic_frame(3.0, 2.0, 100.0, None, rng)
    with pytest.raises(RecordingError, match="z_m"):
        handshake_metrics(frame.drop(columns=["z_m"]))
    short = synthetic_frame(3.0, 2.0, 100.0, None, rng, shake_s=0.3)
    path = tmp_path / "T02B.csv"
    short.to_csv(path, index=False)
    with pytest.raises(RecordingError, match="T02B.csv"):
        recording_metrics(path)
    bad = tmp_path / "T03A.csv"
    bad.write_text("not,a\nrecording")
    with pytest.raises(RecordingError, match="T03A.csv"):
        recording_metrics(bad)


def test_nan_in_the_measured_foot_is_refused():
    rng = np.random.default_rng(7)
    frame = synthetic_frame(3.0, 2.0, 100.0, None, rng)
    frame.loc[1000, "z_m"] = np.nan
    with pytest.raises(RecordingError, match="z_m"):
        handshake_metrics(frame)


def test_reading_only_the_shaking_rows_changes_no_metric(tmp_path):
    rng = np.random.default_rng(8)
    frame = synthetic_frame(4.0, 1.6, 90.0, ToyHand(0.04, 1.7, 0.1), rng)
    path = tmp_path / "T04A.csv"
    Recording.from_frame(frame).save_csv(path)
    shaking = int((frame["state"] == "shaking").sum())
    window, whole = read_recording(path), read_recording(path, window=None)
    assert len(whole) == len(frame) and len(window) == shaking < len(frame)
    assert set(window["state"]) == {"shaking"}
    a, b = handshake_metrics(window), handshake_metrics(whole)
    assert all(a[k] == b[k] or (a[k] != a[k] and b[k] != b[k]) for k in METRIC_KEYS)
    idle = tmp_path / "T05A.csv"  # never shook: read whole, refused by the metrics by name
    Recording.from_frame(frame[frame["state"] != "shaking"]).save_csv(idle)
    assert len(read_recording(idle)) == len(frame) - shaking
    with pytest.raises(RecordingError, match="T05A.csv.*shaking window has 0 samples"):
        recording_metrics(idle)
