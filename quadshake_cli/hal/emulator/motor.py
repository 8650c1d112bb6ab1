"""What each of the Go1's motors applies for a LowCmd, and the tauEst it reports.

The motor law of a Go1 joint motor (docs/specs/go1-lowlevel-udp.md):

    τ = tau + Kp·(q_des − q) + Kd·(dq_des − dq)   (mode 0x0A; PosStopF / VelStopF drop their term)
    τ = −kd_damping·dq                              (mode 0x00, damping)

clamped to the motor limits (robots/go1.yaml), then Coulomb friction and tauEst noise (MotorModel).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from quadshake_cli.hal.go1.wire import (
    MODE_SERVO,
    N_JOINTS,
    POS_STOP_F,
    VEL_STOP_F,
    LowCmd,
)
from quadshake_cli.robot_model import go1_model

MOTOR_TORQUE_NM: tuple[float, ...] = go1_model().limits.torque_per_motor_nm  # robots/go1.yaml
DAMPING_KD = (
    1.0  # N·m·s/rad, the emulator's passive damping in mode 0x00 (not documented by Unitree)
)


def motor_torques(
    cmd: LowCmd,
    q: Sequence[float],
    dq: Sequence[float],
    limits: Sequence[float] = MOTOR_TORQUE_NM,
    damping_kd: float = DAMPING_KD,
) -> list[float]:
    """The torque (N·m) each of the 12 motors applies for ``cmd`` at angles q (rad), rates dq."""
    out = []
    for i in range(N_JOINTS):
        m = cmd.motors[i]
        if m.mode == MODE_SERVO:
            t = m.tau
            if m.kp != 0.0 and m.q != POS_STOP_F:
                t += m.kp * (m.q - q[i])
            if m.kd != 0.0:
                t += m.kd * ((0.0 if m.dq == VEL_STOP_F else m.dq) - dq[i])
        else:
            t = -damping_kd * dq[i]
        lim = limits[i]
        out.append(0.0 if t != t else -lim if t < -lim else lim if t > lim else t)
    return out


@dataclass(frozen=True)
class MotorModel:
    """The motor between the commanded torque and the joint, and what it reports.

    friction_nm: Coulomb friction (N·m) opposing each joint's motion, smoothed over
    ±friction_speed_radps (rad/s) so that a joint at rest feels none; noise_nm: standard deviation
    (N·m) of Gaussian noise on the reported tauEst (the motor's estimate from its current, not the
    command); seed: the noise's randomness. Zeros (the default) report the applied torque exactly.
    Neither value is a measured Go1 figure: docs/operator.md lists this among the emulator's limits.
    """

    friction_nm: float = 0.0
    friction_speed_radps: float = 0.05
    noise_nm: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        values = (self.friction_nm, self.noise_nm)
        if (
            not all(math.isfinite(v) and v >= 0 for v in values)
            or not self.friction_speed_radps > 0
        ):
            raise ValueError("motor model: friction and noise must be finite and ≥ 0 N·m")

    def at_joint(self, tau: Sequence[float], dq: Sequence[float]) -> list[float]:
        """The torque (N·m) reaching each joint: the motor's minus friction."""
        f, v = self.friction_nm, self.friction_speed_radps
        return [t - f * math.tanh(w / v) for t, w in zip(tau, dq, strict=True)]

    def tau_est(self, tau: Sequence[float], rng: np.random.Generator) -> list[float]:
        """The tauEst (N·m) the motors report for the torques they apply."""
        noise = rng.normal(0.0, self.noise_nm, len(tau))
        return [t + float(n) for t, n in zip(tau, noise, strict=True)]
