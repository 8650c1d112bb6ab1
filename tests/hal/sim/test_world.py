"""The PyBullet world: model, COM-vs-trunk correction, analytic FK agreement."""

from __future__ import annotations

import pytest

from quadshake_cli.hal.sim.world import SimWorld
from quadshake_cli.handshake.kinematics import HIP_ORIGIN_M, foot_position
from quadshake_cli.handshake.rotation import quat_to_matrix


@pytest.fixture(scope="module")
def world():
    w = SimWorld()
    yield w
    w.close()


def test_model_mass_and_joints(world: SimWorld) -> None:
    pb = world.pb
    total = sum(
        pb.getDynamicsInfo(world.robot, j, physicsClientId=world.cid)[0]
        for j in [-1, *world.joints]
    )
    assert total == pytest.approx(12.743, abs=0.01)
    assert len(world.joints) == 12
    assert world.com_offset == pytest.approx((0.0223, 0.002, -0.0005))


def test_trunk_pose_corrects_the_com_offset_and_fk_agrees(world: SimWorld) -> None:
    q = [0.1, 0.7, -1.4, -0.1, 0.8, -1.6, 0.0, 0.9, -1.8, 0.0, 1.0, -2.0]
    world.reset(q, (0.1, -0.2, 0.5))
    origin, quat = world.trunk_pose()
    assert origin == pytest.approx((0.1, -0.2, 0.5), abs=1e-9)
    rot = quat_to_matrix(quat)
    p = foot_position(tuple(q[0:3]), -1.0)
    hip = HIP_ORIGIN_M["FR"]
    body = [hip[i] + p[i] for i in range(3)]
    expected = [origin[i] + sum(rot[i][j] * body[j] for j in range(3)) for i in range(3)]
    pb = world.pb
    link = pb.getLinkState(
        world.robot, world.calf_link["FR"], computeForwardKinematics=True, physicsClientId=world.cid
    )
    lrot = quat_to_matrix(link[5])
    foot = [link[4][i] + lrot[i][2] * -0.213 for i in range(3)]  # calf frame origin + (0, 0, −l3)
    assert foot == pytest.approx(expected, abs=1e-7)
