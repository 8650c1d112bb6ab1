"""The toy recordings carry the Recording CSV columns and the motion they were asked for."""

from __future__ import annotations

import numpy as np
import pytest

from quadshake_cli.analysis.synthetic import ToyHand, synthetic_frame
from quadshake_cli.records.recording import COLUMNS, Recording


def test_columns_states_and_lengths():
    rng = np.random.default_rng(0)
    frame = synthetic_frame(3.0, 2.0, 100.0, ToyHand(0.03, 2.0), rng, wait_s=0.2, return_s=0.1)
    assert list(frame.columns) == list(COLUMNS)
    assert (frame["state"] == "shaking").sum() == 3000
    assert (frame["state"] == "waiting").sum() == 200
    rec = Recording.from_frame(frame)
    assert rec.shaking_s == pytest.approx(3.0)


def test_intended_trajectory_is_the_handshake_sinusoid():
    rng = np.random.default_rng(1)
    frame = synthetic_frame(5.0, 1.5, 100.0, None, rng, noise_m=0.0)
    shake = frame[frame["state"] == "shaking"]
    assert shake["z_d_m"].max() == pytest.approx(0.05, rel=1e-3)
    # no hand: the foot follows the stiffness-weighted command exactly
    ratio = shake["z_m"].abs().max() / shake["z_d_m"].abs().max()
    assert ratio == pytest.approx(100.0 / 250.0, rel=1e-6)


def test_same_seed_same_frame():
    a = synthetic_frame(3.0, 2.0, 100.0, None, np.random.default_rng(9))
    b = synthetic_frame(3.0, 2.0, 100.0, None, np.random.default_rng(9))
    assert a.equals(b)


def test_unknown_hand_is_nan():
    frame = synthetic_frame(
        3.0, 2.0, 100.0, ToyHand(0.03, 2.0), np.random.default_rng(2), hand_known=False
    )
    assert frame["hand_z_m"].isna().all()
