"""Stand → sit on the rear legs → raise the front-right paw in the PyBullet world, by smooth
joint-PD interpolation, and the support-polygon check after sitting.

The joint targets come from handshake/poses.py (designed by inverse kinematics), their numbers from
the ``poses:`` of robots/go1.yaml (quadshake_cli/robot_model.py); this module only drives the world.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from quadshake_cli.handshake.poses import Poses
from quadshake_cli.handshake.trajectory import smoothstep
from quadshake_cli.robot_model import PoseSettings, go1_model


def joint_pd(
    q_d: tuple[float, ...] | list[float],
    q: list[float],
    dq: list[float],
    kp: float,
    kd: float,
    limits: tuple[float, ...],
) -> list[float]:
    """τ = kp (q_d − q) − kd q̇ per joint (N·m), clamped to the motor limits (N·m, one per joint)."""
    out = []
    for qd_i, q_i, dq_i, lim in zip(q_d, q, dq, limits, strict=False):
        t = kp * (qd_i - q_i) - kd * dq_i
        out.append(-lim if t < -lim else (lim if t > lim else t))
    return out


def glide(
    world,
    start: tuple[float, ...],
    end: tuple[float, ...],
    duration_s: float,
    settings: PoseSettings,
    on_step: Callable[[], None] | None = None,
) -> None:
    """Smooth-step the 12 joint targets from start to end over duration_s under joint PD."""
    n = max(1, round(duration_s / world.dt_s))
    kp, kd = settings.kp_nm_per_rad, settings.kd_nms_per_rad
    limits = go1_model().limits.torque_per_motor_nm
    for i in range(n + 1):
        u = smoothstep(i / n)
        target = [a + (b - a) * u for a, b in zip(start, end, strict=True)]
        q, dq = world.joint_states()
        world.step(joint_pd(target, q, dq, kp, kd, limits))
        if on_step is not None:
            on_step()


def hold(world, target, duration_s: float, settings: PoseSettings) -> None:
    """Hold the 12 joint targets (rad) for duration_s under joint PD."""
    glide(world, target, target, duration_s, settings)


def stand_up(world, poses: Poses, settings: PoseSettings) -> None:
    """Spawn standing (legs at the stand pose, trunk level) and let the robot settle."""
    world.reset(list(poses.stand), (0.0, 0.0, settings.stand_height_m))
    hold(world, poses.stand, settings.stand_settle_s, settings)


def sit_down(world, poses: Poses, settings: PoseSettings) -> None:
    """Standing → sitting on the rear legs, all four feet down."""
    glide(world, poses.stand, poses.sit, settings.sit_s, settings)


def raise_paw(world, poses: Poses, settings: PoseSettings) -> None:
    """Sitting → FR paw raised to its nominal position (joint PD)."""
    glide(world, poses.sit, poses.paw, settings.paw_s, settings)


def convex_hull(points: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """Counter-clockwise convex hull of 2-D points (monotone chain)."""
    pts = sorted(set(points))
    if len(pts) < 3:
        return pts

    def cross(o, a, b) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def polygon_margin(hull: list[tuple[float, float]], point: tuple[float, float]) -> float:
    """Signed distance (m) of a point inside a CCW convex polygon (negative: outside)."""
    if len(hull) < 3:
        return -math.inf
    margin = math.inf
    for i, a in enumerate(hull):
        b = hull[(i + 1) % len(hull)]
        ex, ey = b[0] - a[0], b[1] - a[1]
        d = (ex * (point[1] - a[1]) - ey * (point[0] - a[0])) / math.hypot(ex, ey)
        margin = min(margin, d)
    return margin


def support_margin(world) -> float:
    """How far (m) the robot's COM projection lies inside the polygon of its ground contacts."""
    contacts = world.ground_contacts()
    hull = convex_hull([(c[1][0], c[1][1]) for c in contacts])
    com = world.com_world()
    return polygon_margin(hull, (com[0], com[1]))
