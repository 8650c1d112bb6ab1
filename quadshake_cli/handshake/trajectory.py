"""The desired foot trajectory of a handshake: z(t) = z_nom + a·sin(2πft) along the shake axis."""

from __future__ import annotations

import math

from quadshake_cli.handshake.kinematics import Vec3, shake_axis
from quadshake_cli.handshake.params import Handshake


def shaking_target(p_nom: Vec3, handshake: Handshake, t_s: float, pitch_rad: float) -> Vec3:
    """p_d (m, leg frame) at t_s seconds into the shake, for body pitch θ (rad).

    The world-vertical amplitude a is mapped into the leg frame: a_x = −a·sin θ, a_z = a·cos θ.
    """
    offset = handshake.amplitude_m * math.sin(2.0 * math.pi * handshake.frequency_hz * t_s)
    ax, _, az = shake_axis(pitch_rad)
    return (p_nom[0] + ax * offset, p_nom[1], p_nom[2] + az * offset)


def smoothstep(u: float) -> float:
    """0 → 1 with zero slope at both ends (3u² − 2u³), u clipped to [0, 1]."""
    u = 0.0 if u < 0.0 else (1.0 if u > 1.0 else u)
    return u * u * (3.0 - 2.0 * u)


def blend(start: Vec3, end: Vec3, u: float) -> Vec3:
    """Smooth interpolation from start to end; u in [0, 1] is the elapsed share of the move."""
    s = smoothstep(u)
    return (
        start[0] + (end[0] - start[0]) * s,
        start[1] + (end[1] - start[1]) * s,
        start[2] + (end[2] - start[2]) * s,
    )


def height_on_axis(p: Vec3, p_nom: Vec3, pitch_rad: float) -> float:
    """Displacement (m) of p from p_nom along the shake axis (the world vertical)."""
    ax, _, az = shake_axis(pitch_rad)
    return ax * (p[0] - p_nom[0]) + az * (p[2] - p_nom[2])
