"""The Go1's facts, from robots/go1.yaml, read once: leg kinematics, joint and motor limits, poses.

This module is their only home: the leg kinematics (handshake/kinematics.py), the pose design
(handshake/poses.py), the simulator, the Go1 backend's clamps and its emulator all take the numbers
from here. The file is read on first use and cached; a file with a missing or malformed key raises
:class:`RobotModelError` with one line that names the key and says how to fix it. There are no
shadow defaults: every number comes from the YAML (docs/specs/go1-model.md quotes their sources).

Leg order everywhere: FR, FL, RR, RL (the SDK's), joints (hip, thigh, calf).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from quadshake_cli.paths import robots_dir

LEGS = ("FR", "FL", "RR", "RL")
#: Side sign of each leg: −1 for the right legs, +1 for the left (docs/specs/go1-model.md §5).
SIDE = {"FR": -1.0, "FL": 1.0, "RR": -1.0, "RL": 1.0}
#: Fore/aft sign of each leg's hip: +1 front, −1 rear.
FORE = {"FR": 1.0, "FL": 1.0, "RR": -1.0, "RL": -1.0}
DEFAULT_ROBOT_FILE = "go1.yaml"

Vec3 = tuple[float, float, float]


class RobotModelError(ValueError):
    """A robot YAML that cannot be used (exit 3, invalid configuration, in the CLI)."""


@dataclass(frozen=True)
class LegKinematics:
    """The leg's geometry (m): hip → thigh lateral offset l1, thigh l2, calf l3, the foot sphere's
    radius, and the hip-roll joint origin of each leg in the trunk frame."""

    hip_offset_m: float
    thigh_m: float
    calf_m: float
    foot_radius_m: float
    hip_origin_m: Mapping[str, Vec3]


@dataclass(frozen=True)
class JointLimits:
    """Per joint (hip, thigh, calf), the same for the four legs (the right hips mirror).

    joint_min_rad / joint_max_rad: the SDK Safety limits, rad; torque_nm: N·m; speed_radps: rad/s;
    kp_max: N·m/rad; kd_max: N·m·s/rad (the largest gains ever sent); first_torque_nm: N·m, the
    largest torque of a joint's first command after damping; soft_start_s: s to rise to torque_nm.
    """

    joint_min_rad: Vec3
    joint_max_rad: Vec3
    torque_nm: Vec3
    speed_radps: Vec3
    kp_max: float
    kd_max: float
    first_torque_nm: float
    soft_start_s: float

    @property
    def torque_per_motor_nm(self) -> tuple[float, ...]:
        """torque_nm for the 12 motors (FR FL RR RL × hip thigh calf), N·m."""
        return self.torque_nm * 4


@dataclass(frozen=True)
class PoseSettings:
    """The poses and the joint-PD gains that move between them (robots/go1.yaml ``poses:``).

    stand_q_rad: (hip, thigh, calf) of every leg standing, rad; stand_height_m: trunk origin above
    the ground when spawned, m; stand_settle_s: s standing still; sit_pitch_deg: nose-up pitch the
    sitting pose is designed for, deg; sit_height_m: trunk origin above the ground in that design,
    m; rear_feet_xy_m: x, |y| of the rear feet from the trunk origin, m; front_left_foot_xy_m: x, y
    of the front-left foot, m; sit_s: s from standing to sitting; paw_trunk_m: the FR foot raised,
    trunk frame, m; paw_s: s to raise it; paw_hold_s: s under the Cartesian PD before ready;
    kp_nm_per_rad, kd_nms_per_rad: the joint PD; min_support_margin_m: m, the COM projection inside
    the contact polygon after sitting.
    """

    stand_q_rad: Vec3
    stand_height_m: float
    stand_settle_s: float
    sit_pitch_deg: float
    sit_height_m: float
    rear_feet_xy_m: tuple[float, float]
    front_left_foot_xy_m: tuple[float, float]
    sit_s: float
    paw_trunk_m: Vec3
    paw_s: float
    paw_hold_s: float
    kp_nm_per_rad: float
    kd_nms_per_rad: float
    min_support_margin_m: float


@dataclass(frozen=True)
class RobotModel:
    """One robot YAML: its name, URDF, leg kinematics, limits and poses; source: the file read."""

    name: str
    urdf_path: Path
    kinematics: LegKinematics
    limits: JointLimits
    poses: PoseSettings
    source: Path


class _Section:
    """Typed reads of one mapping of the YAML, each failure one RobotModelError line."""

    def __init__(self, path: Path, where: str, data: object) -> None:
        if not isinstance(data, Mapping):
            raise RobotModelError(f"{path}: {where}: expected a mapping; see the shipped go1.yaml")
        self.path, self.where, self.data = path, where, data

    def _raw(self, key: str) -> object:
        if key not in self.data:
            raise RobotModelError(
                f"{self.path}: {self.where}.{key} is missing; add it (the shipped go1.yaml has it)"
            )
        return self.data[key]

    def section(self, key: str) -> _Section:
        return _Section(self.path, f"{self.where}.{key}", self._raw(key))

    def _check(self, key: str, value: object, minimum: float | None) -> float:
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise RobotModelError(
                f"{self.path}: {self.where}.{key}: {value!r} is not a finite number"
            )
        if minimum is not None and value < minimum:
            raise RobotModelError(
                f"{self.path}: {self.where}.{key}: {value!r} is below {minimum:g}; give a value ≥ {minimum:g}"
            )
        return float(value)

    def number(self, key: str, minimum: float | None = None) -> float:
        return self._check(key, self._raw(key), minimum)

    def numbers(self, key: str, count: int, minimum: float | None = None) -> tuple[float, ...]:
        value = self._raw(key)
        if not isinstance(value, list | tuple) or len(value) != count:
            raise RobotModelError(
                f"{self.path}: {self.where}.{key}: {value!r}: expected a list of {count} numbers"
            )
        return tuple(self._check(key, v, minimum) for v in value)


def _kinematics(s: _Section) -> LegKinematics:
    x, y, z = s.numbers("hip_origin_m", 3)
    return LegKinematics(
        hip_offset_m=s.number("hip_offset_m", 0.0),
        thigh_m=s.number("thigh_m", 0.0),
        calf_m=s.number("calf_m", 0.0),
        foot_radius_m=s.number("foot_radius_m", 0.0),
        hip_origin_m={leg: (FORE[leg] * x, SIDE[leg] * y, z) for leg in LEGS},
    )


def _limits(s: _Section) -> JointLimits:
    limits = JointLimits(
        joint_min_rad=s.numbers("joint_min_rad", 3),  # type: ignore[arg-type]
        joint_max_rad=s.numbers("joint_max_rad", 3),  # type: ignore[arg-type]
        torque_nm=s.numbers("torque_nm", 3, 0.0),  # type: ignore[arg-type]
        speed_radps=s.numbers("speed_radps", 3, 0.0),  # type: ignore[arg-type]
        kp_max=s.number("kp_max", 0.0),
        kd_max=s.number("kd_max", 0.0),
        first_torque_nm=s.number("first_torque_nm", 0.0),
        soft_start_s=s.number("soft_start_s", 0.0),
    )
    for j, (lo, hi) in enumerate(zip(limits.joint_min_rad, limits.joint_max_rad, strict=True)):
        if not lo < hi:
            raise RobotModelError(
                f"{s.path}: {s.where}: joint {j}: [{lo:g}, {hi:g}] rad is empty; "
                "joint_min_rad must be below joint_max_rad"
            )
    return limits


def _poses(s: _Section) -> PoseSettings:
    stand, sit, paw, gains = (s.section(k) for k in ("stand", "sit", "paw", "gains"))
    return PoseSettings(
        stand_q_rad=stand.numbers("q_rad", 3),  # type: ignore[arg-type]
        stand_height_m=stand.number("trunk_height_m", 0.0),
        stand_settle_s=stand.number("settle_s", 0.0),
        sit_pitch_deg=sit.number("pitch_deg"),
        sit_height_m=sit.number("trunk_height_m", 0.0),
        rear_feet_xy_m=sit.numbers("rear_feet_xy_m", 2),  # type: ignore[arg-type]
        front_left_foot_xy_m=sit.numbers("front_left_foot_xy_m", 2),  # type: ignore[arg-type]
        sit_s=sit.number("duration_s", 0.0),
        paw_trunk_m=paw.numbers("foot_trunk_m", 3),  # type: ignore[arg-type]
        paw_s=paw.number("duration_s", 0.0),
        paw_hold_s=paw.number("hold_s", 0.0),
        kp_nm_per_rad=gains.number("kp_nm_per_rad", 0.0),
        kd_nms_per_rad=gains.number("kd_nms_per_rad", 0.0),
        min_support_margin_m=s.number("min_support_margin_m"),
    )


def parse_robot_model(path: Path, text: str) -> RobotModel:
    """The RobotModel in YAML ``text`` (read from ``path``, named in every error)."""
    import yaml

    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's when built with it
    try:
        data = yaml.load(text, Loader=loader)  # noqa: S506 (a safe loader)
    except yaml.YAMLError as exc:
        problem = " ".join(str(exc).split())
        raise RobotModelError(f"{path}: not valid YAML ({problem}); fix the syntax") from exc
    top = _Section(path, "robot", data if data is not None else {})
    name, urdf = top._raw("name"), top._raw("urdf")
    if not isinstance(name, str) or not isinstance(urdf, str):
        raise RobotModelError(f"{path}: name: and urdf: must be strings (e.g. go1, go1.urdf)")
    return RobotModel(
        name=name,
        urdf_path=path.parent / urdf,
        kinematics=_kinematics(top.section("kinematics")),
        limits=_limits(top.section("limits")),
        poses=_poses(top.section("poses")),
        source=path,
    )


@functools.lru_cache(maxsize=8)
def _load(resolved: Path) -> RobotModel:
    try:
        text = resolved.read_text(encoding="utf-8")
    except OSError as exc:
        raise RobotModelError(
            f"cannot read the robot model {resolved}: {exc.strerror or exc}; check the path"
        ) from exc
    return parse_robot_model(resolved, text)


def load_robot_model(path: Path | str | None = None) -> RobotModel:
    """The robot model in ``path`` (default: the shipped robots/go1.yaml), read once per file."""
    chosen = Path(path) if path is not None else robots_dir() / DEFAULT_ROBOT_FILE
    return _load(chosen.resolve())


@functools.lru_cache(maxsize=1)
def go1_model() -> RobotModel:
    """The shipped Go1 model (robots/go1.yaml), read on first use; cheap to call again."""
    return load_robot_model()
