"""Stand → sit on the rear legs → raise the front-right paw, by smooth joint-PD interpolation.

The sitting pose is designed, not hand-typed: choose a nose-up body pitch, a trunk height and where
the front-left and rear feet touch the ground; inverse kinematics gives the joint targets. The FR paw
is given in the trunk frame. Numbers live in the ``poses:`` section of robots/go1.yaml.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from quadshake_cli.handshake.kinematics import HIP_ORIGIN_M, SIDE, Vec3, inverse_kinematics
from quadshake_cli.handshake.trajectory import smoothstep

FOOT_RADIUS_M = 0.02
GO1_TORQUE_LIMITS_12: tuple[float, ...] = (23.7, 23.7, 35.55) * 4


@dataclass(frozen=True)
class PoseSettings:
    """The poses and the joint-PD gains used to move between them (units in the field names)."""

    stand_q_rad: Vec3 = (0.0, 0.8, -1.6)
    stand_height_m: float = 0.33
    stand_settle_s: float = 0.5
    sit_pitch_deg: float = 30.0
    sit_height_m: float = 0.24
    rear_feet_xy_m: tuple[float, float] = (-0.10, 0.13)
    front_left_foot_xy_m: tuple[float, float] = (0.17, 0.0)
    sit_s: float = 2.0
    paw_trunk_m: Vec3 = (0.36, -0.15, -0.14)
    paw_s: float = 1.0
    paw_hold_s: float = 1.5
    kp_nm_per_rad: float = 100.0
    kd_nms_per_rad: float = 2.0
    min_support_margin_m: float = 0.04

    @classmethod
    def from_yaml(cls, path: Path) -> PoseSettings:
        """Read the ``poses:`` section of a robot YAML (robots/go1.yaml); defaults where absent."""
        import yaml

        with open(path) as fh:
            data = yaml.safe_load(fh) or {}
        poses = data.get("poses") or {}
        stand, sit = poses.get("stand", {}), poses.get("sit", {})
        paw, gains = poses.get("paw", {}), poses.get("gains", {})
        d = cls()
        return cls(
            stand_q_rad=tuple(stand.get("q_rad", d.stand_q_rad)),  # type: ignore[arg-type]
            stand_height_m=float(stand.get("trunk_height_m", d.stand_height_m)),
            stand_settle_s=float(stand.get("settle_s", d.stand_settle_s)),
            sit_pitch_deg=float(sit.get("pitch_deg", d.sit_pitch_deg)),
            sit_height_m=float(sit.get("trunk_height_m", d.sit_height_m)),
            rear_feet_xy_m=tuple(sit.get("rear_feet_xy_m", d.rear_feet_xy_m)),  # type: ignore[arg-type]
            front_left_foot_xy_m=tuple(  # type: ignore[arg-type]
                sit.get("front_left_foot_xy_m", d.front_left_foot_xy_m)
            ),
            sit_s=float(sit.get("duration_s", d.sit_s)),
            paw_trunk_m=tuple(paw.get("foot_trunk_m", d.paw_trunk_m)),  # type: ignore[arg-type]
            paw_s=float(paw.get("duration_s", d.paw_s)),
            paw_hold_s=float(paw.get("hold_s", d.paw_hold_s)),
            kp_nm_per_rad=float(gains.get("kp_nm_per_rad", d.kp_nm_per_rad)),
            kd_nms_per_rad=float(gains.get("kd_nms_per_rad", d.kd_nms_per_rad)),
            min_support_margin_m=float(poses.get("min_support_margin_m", d.min_support_margin_m)),
        )


@dataclass(frozen=True)
class Poses:
    """Joint targets (12, rad, order FR FL RR RL × hip thigh calf) and the nominal paw (m, FR leg frame)."""

    stand: tuple[float, ...]
    sit: tuple[float, ...]  # all four feet down (FR mirrors FL)
    paw: tuple[float, ...]  # FR raised
    p_nom: Vec3
    hip_roll_distance_m: float


def design(settings: PoseSettings) -> Poses:
    """Joint targets from the designed base pose (raises ValueError if a foot is out of reach)."""
    beta = math.radians(settings.sit_pitch_deg)
    c, s = math.cos(beta), math.sin(beta)
    h = settings.sit_height_m

    def world_to_trunk(x: float, y: float, z: float) -> Vec3:
        # trunk pitched nose-up by beta about y, origin at height h above the ground point (0, 0)
        z -= h
        return (c * x + s * z, y, -s * x + c * z)

    rx, ry = settings.rear_feet_xy_m
    fx, fy = settings.front_left_foot_xy_m
    feet = {
        "FL": (fx, fy, FOOT_RADIUS_M),
        "RR": (rx, -abs(ry), FOOT_RADIUS_M),
        "RL": (rx, abs(ry), FOOT_RADIUS_M),
    }
    q: dict[str, Vec3] = {}
    for leg, world in feet.items():
        bx, by, bz = world_to_trunk(*world)
        ox, oy, oz = HIP_ORIGIN_M[leg]
        q[leg] = inverse_kinematics((bx - ox, by - oy, bz - oz), SIDE[leg])
    ox, oy, oz = HIP_ORIGIN_M["FR"]
    px, py, pz = settings.paw_trunk_m
    p_nom = (px - ox, py - oy, pz - oz)
    q["FR"] = inverse_kinematics(p_nom, SIDE["FR"])
    fl = q["FL"]
    fr_down = (-fl[0], fl[1], fl[2])
    stand = tuple(settings.stand_q_rad) * 4
    sit = (*fr_down, *fl, *q["RR"], *q["RL"])
    paw = (*q["FR"], *fl, *q["RR"], *q["RL"])
    return Poses(stand, sit, paw, p_nom, math.hypot(p_nom[1], p_nom[2]))


def joint_pd(
    q_d: tuple[float, ...] | list[float],
    q: list[float],
    dq: list[float],
    kp: float,
    kd: float,
    limits: tuple[float, ...] = GO1_TORQUE_LIMITS_12,
) -> list[float]:
    """τ = kp (q_d − q) − kd q̇ per joint (N·m), clamped to the motor limits."""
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
    for i in range(n + 1):
        u = smoothstep(i / n)
        target = [a + (b - a) * u for a, b in zip(start, end, strict=True)]
        q, dq = world.joint_states()
        world.step(joint_pd(target, q, dq, kp, kd))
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
