import numpy as np
import pytest

from quadshake_cli.handshake.controller import cartesian_pd, clamp
from quadshake_cli.handshake.kinematics import foot_position, jacobian
from quadshake_cli.handshake.settings import ControllerSettings


def test_pd_law_matches_a_hand_computation():
    # At q = (0, 0.67, −1.3): p = (−0.0068, −0.08, −0.3391) and J from docs/specs/go1-model.md.
    q, dq = (0.0, 0.67, -1.3), (0.1, -0.2, 0.3)
    p = np.asarray(foot_position(q))
    jac = np.asarray(jacobian(q))
    p_d = p + np.array([0.01, 0.0, -0.02])
    k = 100.0
    out = cartesian_pd(q, dq, tuple(p_d), k, ControllerSettings())
    v = jac @ np.asarray(dq)
    force = k * (p_d - p) - 0.02 * k * v
    expected = jac.T @ force - 0.8 * np.asarray(dq)
    assert np.asarray(out.tau) == pytest.approx(expected, abs=1e-12)
    # With numbers: force = (1.0 − 2·v_x, −2·v_y, −2.0 − 2·v_z) N.
    assert force[0] == pytest.approx(1.0 - 2 * v[0])
    assert not out.saturated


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
