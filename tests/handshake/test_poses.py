"""Pose design (IK on a chosen base pose) from robots/go1.yaml's poses."""

from __future__ import annotations

import dataclasses
import math

import pytest

from quadshake_cli.handshake.kinematics import HIP_ORIGIN_M, SIDE, foot_position
from quadshake_cli.handshake.poses import design
from quadshake_cli.robot_model import go1_model

SDK_MIN = (-1.047, -0.663, -2.721)
SDK_MAX = (1.047, 2.966, -0.837)


def test_designed_targets_are_within_the_sdk_limits_and_put_feet_on_the_ground() -> None:
    settings = go1_model().poses
    poses = design(settings)
    for q in (poses.sit, poses.paw):
        for i, angle in enumerate(q):
            assert SDK_MIN[i % 3] <= angle <= SDK_MAX[i % 3]
    beta = math.radians(settings.sit_pitch_deg)
    for leg, k in (("FL", 3), ("RR", 6), ("RL", 9)):
        x, y, z = foot_position(poses.paw[k : k + 3], SIDE[leg])
        ox, oy, oz = HIP_ORIGIN_M[leg]
        bx, bz = x + ox, z + oz
        world_z = settings.sit_height_m + math.sin(beta) * bx + math.cos(beta) * bz
        assert world_z == pytest.approx(0.02, abs=1e-9)  # foot sphere resting on the ground


def test_the_front_left_foot_lands_where_the_yaml_puts_it() -> None:
    # robots/go1.yaml: front_left_foot_xy_m [0.20, −0.02] at 30° pitch, trunk 0.24 m up
    poses = design(go1_model().poses)
    x, y, z = foot_position(poses.sit[3:6], SIDE["FL"])
    ox, oy, oz = HIP_ORIGIN_M["FL"]
    bx, by, bz = x + ox, y + oy, z + oz
    c, s = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
    assert (c * bx - s * bz, by) == pytest.approx((0.20, -0.02), abs=1e-9)


def test_paw_is_far_from_the_hip_roll_axis() -> None:
    poses = design(go1_model().poses)
    assert poses.hip_roll_distance_m >= 0.15
    assert foot_position(poses.paw[0:3], -1.0) == pytest.approx(poses.p_nom, abs=1e-9)
    # the paw of robots/go1.yaml, (0.36, −0.16, −0.15) m in the trunk, seen from the FR hip
    assert poses.p_nom == pytest.approx((0.36 - 0.1881, -0.16 + 0.04675, -0.15), abs=1e-12)
    assert poses.hip_roll_distance_m == pytest.approx(math.hypot(0.11325, 0.15), abs=1e-12)


def test_a_foot_out_of_reach_is_refused() -> None:
    far = dataclasses.replace(go1_model().poses, paw_trunk_m=(0.9, -0.16, -0.15))
    with pytest.raises(ValueError, match="out of the leg's reach"):
        design(far)
