"""Pose design (IK on a chosen base pose) and the support-polygon margin."""

from __future__ import annotations

import math

import pytest

from quadshake_cli.hal.sim.posture import (
    PoseSettings,
    convex_hull,
    design,
    polygon_margin,
)
from quadshake_cli.hal.sim.world import robots_dir
from quadshake_cli.handshake.kinematics import HIP_ORIGIN_M, SIDE, foot_position

SDK_MIN = (-1.047, -0.663, -2.721)
SDK_MAX = (1.047, 2.966, -0.837)


def test_yaml_poses_are_read() -> None:
    settings = PoseSettings.from_yaml(robots_dir() / "go1.yaml")
    assert settings.sit_height_m == pytest.approx(0.24)
    assert settings.paw_trunk_m == (0.36, -0.16, -0.15)


def test_designed_targets_are_within_the_sdk_limits_and_put_feet_on_the_ground() -> None:
    settings = PoseSettings()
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


def test_paw_is_far_from_the_hip_roll_axis() -> None:
    poses = design(PoseSettings())
    assert poses.hip_roll_distance_m >= 0.15
    assert foot_position(poses.paw[0:3], -1.0) == pytest.approx(poses.p_nom, abs=1e-9)


def test_polygon_margin() -> None:
    hull = convex_hull([(0, 0), (1, 0), (1, 1), (0, 1), (0.5, 0.5)])
    assert len(hull) == 4
    assert polygon_margin(hull, (0.5, 0.5)) == pytest.approx(0.5)
    assert polygon_margin(hull, (0.9, 0.5)) == pytest.approx(0.1)
    assert polygon_margin(hull, (1.2, 0.5)) == pytest.approx(-0.2)
    assert polygon_margin(convex_hull([(0, 0), (1, 0)]), (0.5, 0)) == -math.inf
