"""Controller and grasp-detector settings shared by every backend (values from the protocol)."""

from __future__ import annotations

from dataclasses import dataclass, field

from quadshake_cli.robot_model import go1_model


def _go1_torque_limits_nm() -> tuple[float, float, float]:
    """The Go1's motor torque limits (hip, thigh, calf), N·m: robots/go1.yaml ``limits.torque_nm``."""
    return go1_model().limits.torque_nm


@dataclass(frozen=True)
class ControllerSettings:
    """The paper's Cartesian PD: Kp = k·I₃, Kd = kd_ratio·Kp, joint damping kd_joint.

    rate_hz: control rate (Hz); kd_ratio: s; kd_joint: N·m·s/rad; waiting_stiffness: k (N/m) used
    while waiting for a grasp and returning; torque_limits_nm: per joint (hip, thigh, calf), N·m;
    max_stiffness: N/m, the controller clamps k to it (a protocol sets it from robots/go1.yaml's
    safe_ranges; inf: no clamp beyond the torque limits).
    """

    rate_hz: float = 1000.0
    kd_ratio: float = 0.02
    kd_joint: float = 0.8
    waiting_stiffness: float = 200.0
    torque_limits_nm: tuple[float, float, float] = field(default_factory=_go1_torque_limits_nm)
    max_stiffness: float = float("inf")

    @property
    def dt_s(self) -> float:
        return 1.0 / self.rate_hz


@dataclass(frozen=True)
class GraspSettings:
    """When a grasp counts as detected.

    detector: "ratio" (the paper: |τ| > threshold·|τ_nom|) or "deviation" (|τ − τ_nom| >
    (threshold − 1)·|τ_nom| + floor_nm, which also sees pushes that unload gravity);
    min_joints: of the 3 FR joints; nominal_window_s: s of waiting averaged into τ_nom;
    settle_s: s ignored after waiting starts; debounce_s: s the condition must hold;
    floor_nm: N·m added to the deviation threshold against torque noise;
    ratio_floor_nm: N·m, the least rise over |τ_nom| the ratio rule accepts (|τ| > max(threshold·
    |τ_nom|, |τ_nom| + ratio_floor_nm)): with waiting torques of 0.2–0.7 N·m, 150 % alone is a
    rise of 0.1–0.35 N·m, within a real tauEst's noise (bench/bench_grasp.py).
    """

    detector: str = "ratio"
    threshold: float = 1.5
    min_joints: int = 2
    nominal_window_s: float = 1.0
    settle_s: float = 1.0
    debounce_s: float = 0.02
    floor_nm: float = 0.05
    ratio_floor_nm: float = 0.0
