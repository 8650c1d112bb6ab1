"""Quaternion → rotation matrix and roll/pitch: the one home of this math (pure floats).

Quaternions are (x, y, z, w), PyBullet's order; matrices are rows. The simulator, its control loop
and the Go1 emulator all use these.
"""

from __future__ import annotations

import math

Quat = tuple[float, float, float, float]


def rotation_entries(x: float, y: float, z: float, w: float) -> tuple[float, ...]:
    """Row-major entries (r00, r01, r02, r10, …, r22) of the unit quaternion (x, y, z, w)."""
    return (
        1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
        2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
        2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y),
    )  # fmt: skip


def quat_to_matrix(quat: Quat) -> tuple[tuple[float, ...], ...]:
    """Rotation matrix (rows) of a unit quaternion (x, y, z, w)."""
    r = rotation_entries(*quat)
    return (r[0:3], r[3:6], r[6:9])


def roll_pitch(quat: Quat) -> tuple[float, float]:
    """Roll and pitch (rad, ROS convention: nose-up pitch is negative) of a quaternion."""
    x, y, z, w = quat
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    s = 2 * (w * y - z * x)
    pitch = math.asin(-1.0 if s < -1.0 else (1.0 if s > 1.0 else s))
    return roll, pitch
