import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from quadshake_cli.handshake.kinematics import (
    foot_position,
    foot_position_and_jacobian,
    foot_position_batch,
    inverse_kinematics,
    jacobian,
    shake_axis,
)

# Worked values for the FR leg (s = −1) from docs/specs/go1-model.md §5.
WORKED = [
    ((0, 0, 0), (0, -0.08, -0.426), [[0, -0.426, -0.213], [0.426, 0, 0], [-0.08, 0, 0]]),
    (
        (0, 0.67, -1.3),
        (-0.0068, -0.08, -0.3391),
        [[0, -0.3391, -0.1721], [0.3391, 0, 0], [-0.08, 0.0068, -0.1255]],
    ),
    (
        (0, 0.9, -1.8),
        (0, -0.08, -0.2648),
        [[0, -0.2648, -0.1324], [0.2648, 0, 0], [-0.08, 0, -0.1668]],
    ),
    (
        (0, 1.2, -2.0),
        (-0.0457, -0.08, -0.2256),
        [[0, -0.2256, -0.1484], [0.2256, 0, 0], [-0.08, 0.0457, -0.1528]],
    ),
    (
        (-0.1, 0.8, -1.5),
        (-0.0156, -0.1107, -0.3018),
        [[0, -0.3113, -0.1629], [0.3018, 0.0016, -0.0137], [-0.1107, 0.0155, -0.1365]],
    ),
]

joint = st.tuples(st.floats(-0.8, 0.8), st.floats(-0.6, 2.9), st.floats(-2.7, -0.85))


@pytest.mark.parametrize(("q", "p", "jac"), WORKED)
def test_fk_and_jacobian_match_the_worked_values(q, p, jac):
    assert foot_position(q, -1.0) == pytest.approx(p, abs=1e-4)
    assert np.asarray(jacobian(q, -1.0)) == pytest.approx(np.asarray(jac), abs=1e-4)


@given(joint, st.sampled_from([-1.0, 1.0]))
def test_jacobian_equals_finite_differences(q, side):
    _, jac = foot_position_and_jacobian(q, side)
    h = 1e-6
    for j in range(3):
        qp, qm = list(q), list(q)
        qp[j] += h
        qm[j] -= h
        col = (np.asarray(foot_position(qp, side)) - np.asarray(foot_position(qm, side))) / (2 * h)
        assert np.asarray(jac)[:, j] == pytest.approx(col, abs=1e-7)


@given(joint, st.sampled_from([-1.0, 1.0]))
def test_inverse_kinematics_round_trips(q, side):
    p = foot_position(q, side)
    k = math.sqrt(p[1] ** 2 + p[2] ** 2 - 0.08**2)
    if k < 0.05:  # near the singular hip-offset circle the knee-back solution is ill-conditioned
        return
    assert foot_position(inverse_kinematics(p, side), side) == pytest.approx(p, abs=1e-9)


def test_ik_refuses_an_unreachable_point():
    with pytest.raises(ValueError, match="reach"):
        inverse_kinematics((0.0, -0.08, -0.5))


def test_batch_fk_equals_scalar_fk():
    rng = np.random.default_rng(3)
    q = rng.uniform([-0.8, -0.6, -2.7], [0.8, 2.9, -0.85], size=(50, 3))
    batch = foot_position_batch(q, -1.0)
    for row, p in zip(q, batch, strict=True):
        assert p == pytest.approx(foot_position(tuple(row), -1.0), abs=1e-12)


def test_shake_axis_is_world_vertical_in_the_pitched_leg_frame():
    # Nose-up by 25° is a pitch of −25° (ROS sign): world up leans forward in the body frame.
    ax, ay, az = shake_axis(math.radians(-25))
    assert (ax, ay, az) == pytest.approx(
        (math.sin(math.radians(25)), 0, math.cos(math.radians(25)))
    )
    assert ax**2 + az**2 == pytest.approx(1.0)
