"""The controller's second line of defence: Kp never exceeds ControllerSettings.max_stiffness."""

import math

import pytest

from quadshake_cli.handshake.controller import cartesian_pd
from quadshake_cli.handshake.kinematics import foot_position_and_jacobian
from quadshake_cli.handshake.settings import ControllerSettings
from quadshake_cli.study.protocol import load_protocol, load_safe_ranges

Q = (0.0, 0.9, -1.7)  # rad, a paw-like FR pose


def _tau(stiffness: float, settings: ControllerSettings) -> tuple[float, float, float]:
    p, _ = foot_position_and_jacobian(Q)
    target = (p[0], p[1], p[2] + 0.01)  # 1 cm above the foot
    return cartesian_pd(Q, (0.0, 0.0, 0.0), target, stiffness, settings).tau


def test_a_huge_stiffness_is_clamped_to_the_bound():
    bounded = ControllerSettings(max_stiffness=500.0)
    assert _tau(900_000.0, bounded) == pytest.approx(_tau(500.0, bounded), abs=1e-12)
    unbounded = ControllerSettings()
    assert max(map(abs, _tau(900_000.0, unbounded))) > 10 * max(map(abs, _tau(500.0, unbounded)))


def test_a_stiffness_within_the_bound_is_untouched_and_nan_commands_nothing():
    bounded = ControllerSettings(max_stiffness=500.0)
    assert _tau(120.0, bounded) == pytest.approx(_tau(120.0, ControllerSettings()), abs=1e-15)
    assert _tau(math.nan, bounded) == (0.0, 0.0, 0.0)


def test_every_protocol_carries_the_robot_models_bound():
    safe = load_safe_ranges()
    assert safe.stiffness.high == 500.0 and safe.rates_hz == (500.0, 1000.0)
    assert load_protocol("chappuis2024").controller.max_stiffness == safe.stiffness.high
