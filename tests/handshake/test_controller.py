import pytest

from quadshake_cli.handshake.controller import cartesian_pd, clamp
from quadshake_cli.handshake.kinematics import foot_position
from quadshake_cli.handshake.settings import ControllerSettings


def test_pd_law_gives_the_hand_computed_torques_at_rest():
    # FR leg at q = (0, 0.9, -1.8): foot (0, -0.08, -0.2648) m and
    # J = [[0, -0.2648, -0.1324], [0.2648, 0, 0], [-0.08, 0, -0.1668]] (docs/specs/go1-model.md §5).
    # p_d - p = (1, 0, -2) cm and k = 100 N/m: F = (1.0, 0, -2.0) N, tau = J^T F, by hand:
    # (0.16, -0.2648, -0.1324 + 0.3336) N·m.
    q = (0.0, 0.9, -1.8)
    p = foot_position(q)
    assert p == pytest.approx((0.0, -0.08, -0.2648), abs=1e-4)
    p_d = (p[0] + 0.01, p[1], p[2] - 0.02)
    out = cartesian_pd(q, (0.0, 0.0, 0.0), p_d, 100.0, ControllerSettings())
    assert out.tau == pytest.approx((0.16, -0.2648, 0.2012), abs=2e-4)
    assert out.v == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    assert not out.saturated


def test_pd_law_damps_the_foot_and_the_joints_by_the_hand_computed_amounts():
    # Same pose, moving at dq = (0.1, -0.2, 0.3) rad/s: v = J dq = (0.01324, 0.02648, -0.05804) m/s;
    # Kd = 0.02 * 100 = 2 N·s/m, so F = (1 - 0.02648, -0.05296, -2 + 0.11608) N; then
    # tau = J^T F - 0.8 dq = (0.0567, -0.0978, -0.0547) N·m (each figure worked from the table).
    q, dq = (0.0, 0.9, -1.8), (0.1, -0.2, 0.3)
    p = foot_position(q)
    p_d = (p[0] + 0.01, p[1], p[2] - 0.02)
    out = cartesian_pd(q, dq, p_d, 100.0, ControllerSettings())
    assert out.v == pytest.approx((0.01324, 0.02648, -0.05804), abs=3e-5)
    assert out.tau == pytest.approx((0.0567, -0.0978, -0.0547), abs=3e-4)


def test_zero_error_and_rest_give_zero_torque():
    q = (0.0, 0.9, -1.8)
    out = cartesian_pd(q, (0.0, 0.0, 0.0), foot_position(q), 200.0, ControllerSettings())
    assert out.tau == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)


def test_torques_are_clamped_to_the_motor_limits():
    q = (0.0, 0.9, -1.8)
    p = foot_position(q)
    far = (p[0] + 5.0, p[1] - 5.0, p[2] + 5.0)  # 5 m away: a huge force
    out = cartesian_pd(q, (0.0, 0.0, 0.0), far, 200.0, ControllerSettings())
    assert out.saturated
    assert all(abs(t) <= lim for t, lim in zip(out.tau, (23.7, 23.7, 35.55), strict=True))
    assert any(abs(t) == lim for t, lim in zip(out.tau, (23.7, 23.7, 35.55), strict=True))


def test_clamp_turns_nan_into_zero():
    assert clamp(float("nan"), 1.0) == 0.0
    assert clamp(float("inf"), 2.0) == 2.0
    assert clamp(-3.0, 2.0) == -2.0
