"""Quaternion → rotation matrix and roll/pitch, with worked numbers and PyBullet's own conversion."""

from __future__ import annotations

import math

import numpy as np
import pytest

from quadshake_cli.handshake.rotation import quat_to_matrix, roll_pitch, rotation_entries


def test_a_quarter_turn_about_z_maps_x_to_y() -> None:
    h = math.sqrt(0.5)  # sin 45°, cos 45°
    rows = quat_to_matrix((0.0, 0.0, h, h))
    assert np.array(rows) == pytest.approx(np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]]), abs=1e-15)
    assert rotation_entries(0.0, 0.0, h, h) == tuple(v for row in rows for v in row)


def test_the_identity_and_a_half_turn_about_x() -> None:
    assert quat_to_matrix((0.0, 0.0, 0.0, 1.0)) == ((1, 0, 0), (0, 1, 0), (0, 0, 1))
    assert quat_to_matrix((1.0, 0.0, 0.0, 0.0)) == ((1, 0, 0), (0, -1, 0), (0, 0, -1))


def test_the_matrix_is_pybullets() -> None:
    from quadshake_cli.hal.sim.world import import_pybullet

    pb = import_pybullet()
    rng = np.random.default_rng(13)
    for _ in range(20):
        q = rng.normal(size=4)
        quat = tuple(float(v) for v in q / np.linalg.norm(q))
        expected = np.array(pb.getMatrixFromQuaternion(quat)).reshape(3, 3)
        assert np.array(quat_to_matrix(quat)) == pytest.approx(expected, abs=1e-12)


def test_roll_pitch_sign() -> None:
    half = math.radians(-20) / 2  # nose up: negative pitch about +y
    roll, pitch = roll_pitch((0.0, math.sin(half), 0.0, math.cos(half)))
    assert roll == pytest.approx(0.0, abs=1e-12)
    assert pitch == pytest.approx(math.radians(-20))
    half = math.radians(10) / 2  # 10° roll about +x
    assert roll_pitch((math.sin(half), 0.0, 0.0, math.cos(half))) == pytest.approx(
        (math.radians(10), 0.0), abs=1e-12
    )
