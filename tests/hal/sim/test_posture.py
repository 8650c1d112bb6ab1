"""The support-polygon margin the simulator checks after sitting (the pose design is tested in
tests/handshake/test_poses.py)."""

from __future__ import annotations

import math

import pytest

from quadshake_cli.hal.sim.posture import convex_hull, joint_pd, polygon_margin


def test_polygon_margin() -> None:
    hull = convex_hull([(0, 0), (1, 0), (1, 1), (0, 1), (0.5, 0.5)])
    assert len(hull) == 4
    assert polygon_margin(hull, (0.5, 0.5)) == pytest.approx(0.5)
    assert polygon_margin(hull, (0.9, 0.5)) == pytest.approx(0.1)
    assert polygon_margin(hull, (1.2, 0.5)) == pytest.approx(-0.2)
    assert polygon_margin(convex_hull([(0, 0), (1, 0)]), (0.5, 0)) == -math.inf


def test_joint_pd_clamps_each_joint_to_its_own_limit() -> None:
    # 100·(1 − 0) − 2·0.5 = 99 N·m asked of each joint; the limits are the Go1's hip/thigh/calf
    tau = joint_pd(
        (1.0, 1.0, 1.0, -1.0), [0.0] * 4, [0.5] * 4, 100.0, 2.0, (23.7, 23.7, 35.55, 30.0)
    )
    assert tau == [23.7, 23.7, 35.55, -30.0]
    assert joint_pd((0.1,), [0.0], [0.5], 100.0, 2.0, (23.7,)) == [pytest.approx(9.0)]
