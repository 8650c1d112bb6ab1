"""The paper's Cartesian PD law for the shaking leg, with torque clamping.

    τ = Jᵀ(q) [Kp (p_d − p) − Kd v] − Kd_joint q̇,   Kp = k·I₃, Kd = kd_ratio·Kp, v = J q̇

All backends call :func:`cartesian_pd` — there is no second copy of this law anywhere.
"""

from __future__ import annotations

from typing import NamedTuple

from quadshake_cli.handshake.kinematics import Mat3, Vec3, foot_position_and_jacobian
from quadshake_cli.handshake.settings import ControllerSettings


class PDOutput(NamedTuple):
    """One control step: joint torques (N·m, clamped), foot position (m) and velocity (m/s).

    A NamedTuple, not a dataclass: one is made every millisecond."""

    tau: Vec3
    p: Vec3
    v: Vec3
    saturated: bool


def clamp(value: float, limit: float) -> float:
    """value clamped to [−limit, +limit]; NaN becomes 0 (never command a NaN torque)."""
    if value != value:  # NaN
        return 0.0
    return -limit if value < -limit else (limit if value > limit else value)


def cartesian_pd(
    q: Vec3,
    dq: Vec3,
    p_d: Vec3,
    stiffness: float,
    settings: ControllerSettings,
    side: float = -1.0,
) -> PDOutput:
    """Torques for joint angles q (rad), rates dq (rad/s), desired foot p_d (m, leg frame).

    stiffness: k in N/m, clamped to settings.max_stiffness. Torques are clamped to
    settings.torque_limits_nm.
    """
    p, jac = foot_position_and_jacobian(q, side)
    return cartesian_pd_from_kinematics(p, jac, dq, p_d, stiffness, settings)


def cartesian_pd_from_kinematics(
    p: Vec3,
    jac: Mat3,
    dq: Vec3,
    p_d: Vec3,
    stiffness: float,
    settings: ControllerSettings,
) -> PDOutput:
    """The same law when the foot position p (m) and Jacobian (m/rad) are already known."""
    (j00, j01, j02), (j10, j11, j12), (j20, j21, j22) = jac
    dq0, dq1, dq2 = dq
    v = (
        j00 * dq0 + j01 * dq1 + j02 * dq2,
        j10 * dq0 + j11 * dq1 + j12 * dq2,
        j20 * dq0 + j21 * dq1 + j22 * dq2,
    )
    # The second line behind protocol validation: k never exceeds the safe bound (NaN → 0).
    kp = 0.0 if stiffness != stiffness else min(stiffness, settings.max_stiffness)
    kd = settings.kd_ratio * kp
    fx = kp * (p_d[0] - p[0]) - kd * v[0]
    fy = kp * (p_d[1] - p[1]) - kd * v[1]
    fz = kp * (p_d[2] - p[2]) - kd * v[2]
    kj = settings.kd_joint
    raw = (
        j00 * fx + j10 * fy + j20 * fz - kj * dq0,
        j01 * fx + j11 * fy + j21 * fz - kj * dq1,
        j02 * fx + j12 * fy + j22 * fz - kj * dq2,
    )
    lim = settings.torque_limits_nm
    tau = (clamp(raw[0], lim[0]), clamp(raw[1], lim[1]), clamp(raw[2], lim[2]))
    return PDOutput(tau=tau, p=p, v=v, saturated=tau != raw)
