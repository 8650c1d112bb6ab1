"""The joint targets of the poses, designed by inverse kinematics (pure math; both backends use it).

The sitting pose is designed, not hand-typed: choose a nose-up body pitch, a trunk height and where
the front-left and rear feet touch the ground; inverse kinematics gives the joint targets. The FR paw
is given in the trunk frame. The numbers are the ``poses:`` of robots/go1.yaml
(:class:`quadshake_cli.robot_model.PoseSettings`); hal/sim/posture.py drives the PyBullet world
through these poses, the Go1 backend sends them as glides.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from quadshake_cli.handshake.kinematics import (
    FOOT_RADIUS_M,
    HIP_ORIGIN_M,
    SIDE,
    Vec3,
    inverse_kinematics,
)
from quadshake_cli.robot_model import PoseSettings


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
