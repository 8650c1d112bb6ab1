"""Go1 leg forward kinematics, analytic Jacobian and inverse kinematics (docs/specs/go1-model.md §5).

Leg frame: origin at the hip-roll (abduction) joint, axes parallel to the trunk (x forward, y left,
z up). Joint order (hip, thigh, calf), radians. Side sign: −1 for right legs (FR, RR), +1 for left.
The scalar functions use plain floats (the 1 kHz loop calls them); ``*_batch`` variants take arrays.
The lengths are robots/go1.yaml's (quadshake_cli/robot_model.py), never written here.
"""

from __future__ import annotations

import math

import numpy as np

from quadshake_cli.robot_model import SIDE as SIDE  # re-exported: each leg's side sign
from quadshake_cli.robot_model import go1_model

# The Go1's leg, from robots/go1.yaml ``kinematics:`` (read once; module constants because the
# 1 kHz loop calls the scalar functions below).
_LEG = go1_model().kinematics
HIP_OFFSET_M = _LEG.hip_offset_m  # l1, hip → thigh lateral offset
THIGH_M = _LEG.thigh_m  # l2
CALF_M = _LEG.calf_m  # l3
FOOT_RADIUS_M = _LEG.foot_radius_m  # the foot sphere, its centre is the "foot" below
#: Hip-roll joint origins in the trunk frame, m: (f·|x|, s·|y|, z) per leg.
HIP_ORIGIN_M = dict(_LEG.hip_origin_m)

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]


def foot_position(q: Vec3, side: float = -1.0) -> Vec3:
    """Foot centre (x, y, z) in m, leg frame, for joint angles q (rad)."""
    q1, q2, q3 = q
    c1, s1 = math.cos(q1), math.sin(q1)
    k = THIGH_M * math.cos(q2) + CALF_M * math.cos(q2 + q3)
    m = THIGH_M * math.sin(q2) + CALF_M * math.sin(q2 + q3)
    return (-m, side * HIP_OFFSET_M * c1 + k * s1, side * HIP_OFFSET_M * s1 - k * c1)


def foot_position_and_jacobian(q: Vec3, side: float = -1.0) -> tuple[Vec3, Mat3]:
    """Foot position (m) and J = ∂p/∂q (m/rad), rows x, y, z, in one pass of trigonometry."""
    q1, q2, q3 = q
    c1, s1 = math.cos(q1), math.sin(q1)
    c2, s2 = math.cos(q2), math.sin(q2)
    c23, s23 = math.cos(q2 + q3), math.sin(q2 + q3)
    k = THIGH_M * c2 + CALF_M * c23
    m = THIGH_M * s2 + CALF_M * s23
    l1s = side * HIP_OFFSET_M
    p = (-m, l1s * c1 + k * s1, l1s * s1 - k * c1)
    jac = (
        (0.0, -k, -CALF_M * c23),
        (-l1s * s1 + k * c1, -s1 * m, -s1 * CALF_M * s23),
        (l1s * c1 + k * s1, c1 * m, c1 * CALF_M * s23),
    )
    return p, jac


def jacobian(q: Vec3, side: float = -1.0) -> Mat3:
    """J = ∂(x, y, z)/∂(q1, q2, q3) in m/rad."""
    return foot_position_and_jacobian(q, side)[1]


def inverse_kinematics(p: Vec3, side: float = -1.0) -> Vec3:
    """Joint angles (rad) that put the foot at p (m, leg frame); knee bent backward (q3 < 0).

    Raises ValueError when p is out of reach.
    """
    x, y, z = p
    l1, l2, l3 = HIP_OFFSET_M, THIGH_M, CALF_M
    r2 = y * y + z * z - l1 * l1
    if r2 <= 0:
        raise ValueError(f"foot position {p} is inside the hip offset circle")
    k = math.sqrt(r2)
    q1 = math.atan2(side * l1 * z + k * y, side * l1 * y - k * z)
    cos_q3 = (x * x + k * k - l2 * l2 - l3 * l3) / (2 * l2 * l3)
    if not -1.0 <= cos_q3 <= 1.0:
        raise ValueError(f"foot position {p} is out of the leg's reach")
    q3 = -math.acos(cos_q3)
    a = l2 + l3 * math.cos(q3)
    b = l3 * math.sin(q3)
    q2 = math.atan2(-b * k - a * x, a * k - b * x)
    return (q1, q2, q3)


def foot_position_batch(q: np.ndarray, side: float = -1.0) -> np.ndarray:
    """Vectorized FK: q of shape (n, 3) rad → foot positions (n, 3) m."""
    q = np.asarray(q, dtype=float)
    q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2]
    k = THIGH_M * np.cos(q2) + CALF_M * np.cos(q2 + q3)
    m = THIGH_M * np.sin(q2) + CALF_M * np.sin(q2 + q3)
    l1s = side * HIP_OFFSET_M
    return np.stack([-m, l1s * np.cos(q1) + k * np.sin(q1), l1s * np.sin(q1) - k * np.cos(q1)], -1)


def shake_axis(pitch_rad: float) -> Vec3:
    """World vertical seen in the leg frame for body pitch θ (rad, ROS sign: nose-up is negative).

    The paper's mapping a_x = −a·sin θ, a_z = a·cos θ.
    """
    return (-math.sin(pitch_rad), 0.0, math.cos(pitch_rad))
