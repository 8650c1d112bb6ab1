"""The Go1 backend's settings: robots/go1.yaml's ``limits:`` and ``network:``, then a bench config.

A *bench config* is a YAML file with the same two sections, holding what one lab's bench needs
beyond the shipped defaults (a longer watchdog on a loaded laptop, the CRC transform a firmware
wants, ...). It is named by the environment variable ``QUADSHAKE_GO1_CONFIG`` or passed
explicitly; its keys replace the shipped ones, section by section. The robot's address never
has a default here: it comes from --robot-ip / --robot-port, or from a bench config passed
explicitly (:func:`bench_address`; never from the shipped file or the environment variable).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from quadshake_cli.hal.go1.safety import GuardSettings, SafetyLimits

BENCH_CONFIG_ENV = "QUADSHAKE_GO1_CONFIG"


class ConfigError(ValueError):
    """A robot or bench configuration file that cannot be used (exit 3 in the CLI)."""


@dataclass(frozen=True)
class Go1Settings:
    """limits / guards: the safety layer; rate_hz: Hz (1000 or 500); encrypt_crc: send the
    transformed CRC; local_port: our UDP port (0 = any); local_ip: the interface to bind (None:
    the one the OS routes to the robot); sources: the files read, in order."""

    limits: SafetyLimits
    guards: GuardSettings
    rate_hz: float = 1000.0
    encrypt_crc: bool = False
    local_port: int = 0
    local_ip: str | None = None
    sources: tuple[str, ...] = ()


def _section(path: Path, data: Mapping, name: str) -> Mapping:
    """data[name] (a mapping; empty when absent), or ConfigError naming the file."""
    section = data.get(name) or {}
    if not isinstance(section, Mapping):
        raise ConfigError(f"{path}: {name}: must be a mapping")
    return section


def _read(path: Path) -> Mapping:
    import yaml

    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"cannot read Go1 settings {path}: {exc}") from exc
    if not isinstance(data, Mapping):
        raise ConfigError(f"{path}: expected a mapping with limits: / network: sections")
    return data


LIMIT_VECTORS = ("joint_min_rad", "joint_max_rad", "torque_nm", "speed_radps")
LIMIT_SCALARS = ("kp_max", "kd_max", "first_torque_nm", "soft_start_s")
NETWORK_KEYS = (
    "robot_ip", "robot_port", "local_port", "local_ip", "rate_hz", "watchdog_s", "encrypt_crc",
    "tilt_limit_deg", "power_factor", "position_margin_rad", "overheat_c", "battery_min_pct",
    "estop_buttons",
)  # fmt: skip
NULLABLE = ("power_factor", "position_margin_rad", "robot_ip", "robot_port", "local_ip")


def _number(path: Path, key: str, value: object) -> float:
    """value as a finite float, or ConfigError naming the key (bools and strings refused)."""
    import math

    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ConfigError(f"{path}: {key}: {value!r} is not a finite number")
    return float(value)


def check_bench(path: Path, data: Mapping, shipped: Mapping) -> None:
    """Refuse a bench config that is malformed or beyond the robot's physical limits.

    shipped: robots/go1.yaml (its ``limits:`` are physical: a bench may only tighten them; its
    ``bench_bounds:`` give [min, max] for the ``network:`` guards). One ConfigError line naming
    the key, the value and what is allowed.
    """
    unknown = sorted(set(data) - {"limits", "network"})
    if unknown:
        raise ConfigError(f"{path}: unknown section {unknown[0]!r} (expected limits: / network:)")
    physical = shipped.get("limits") or {}
    bounds = shipped.get("bench_bounds") or {}
    limits = data.get("limits") or {}
    network = data.get("network") or {}
    for name, section in (("limits", limits), ("network", network)):
        if not isinstance(section, Mapping):
            raise ConfigError(f"{path}: {name}: must be a mapping")
    for key, value in limits.items():
        where = f"limits.{key}"
        if key in LIMIT_VECTORS:
            if not isinstance(value, list | tuple) or len(value) != 3:
                raise ConfigError(f"{path}: {where}: expected 3 numbers (hip, thigh, calf)")
            got = [_number(path, where, v) for v in value]
            ref = [float(v) for v in physical[key]]
            for j, (g, r) in enumerate(zip(got, ref, strict=True)):
                if key == "joint_min_rad":
                    bad, side = g < r, "below"
                elif key == "joint_max_rad":
                    bad, side = g > r, "beyond"
                else:
                    bad, side = not 0.0 <= g <= r, "beyond"
                if bad:
                    raise ConfigError(
                        f"{path}: {where}[{j}] = {g:g} is {side} the Go1's physical limit {r:g} "
                        "(robots/go1.yaml); a bench config may only tighten it"
                    )
        elif key in LIMIT_SCALARS:
            g = _number(path, where, value)
            lo, hi = (0.0, float(physical[key])) if key in ("kp_max", "kd_max") else bounds[key]
            if not float(lo) <= g <= float(hi):
                raise ConfigError(
                    f"{path}: {where} = {g:g} outside [{float(lo):g}, {float(hi):g}] "
                    "(robots/go1.yaml)"
                )
        else:
            raise ConfigError(f"{path}: unknown key limits.{key}")
    for key, value in network.items():
        where = f"network.{key}"
        if key not in NETWORK_KEYS:
            raise ConfigError(f"{path}: unknown key {where}")
        if value is None and key in NULLABLE:
            continue
        if key == "estop_buttons":
            from quadshake_cli.hal.go1.safety import button_mask

            if not isinstance(value, list | tuple) or not all(isinstance(b, str) for b in value):
                raise ConfigError(
                    f"{path}: {where}: expected a list of button names, got {value!r}"
                )
            try:
                button_mask(value)
            except ValueError as exc:
                raise ConfigError(f"{path}: {where}: {exc}") from exc
        elif key == "encrypt_crc":
            if not isinstance(value, bool):
                raise ConfigError(f"{path}: {where}: expected true or false, got {value!r}")
        elif key in ("robot_ip", "local_ip"):
            if not isinstance(value, str) or not value.strip():
                raise ConfigError(f"{path}: {where}: expected an IPv4 address, got {value!r}")
        elif key in ("robot_port", "local_port"):
            lo = 1 if key == "robot_port" else 0
            if isinstance(value, bool) or not isinstance(value, int) or not lo <= value < 65536:
                raise ConfigError(f"{path}: {where}: expected an integer {lo}–65535, got {value!r}")
        elif key == "rate_hz":
            if _number(path, where, value) not in (500.0, 1000.0):
                raise ConfigError(
                    f"{path}: {where} = {value!r}: the Go1 loop runs at 500 or 1000 Hz"
                )
        else:
            g = _number(path, where, value)
            lo, hi = (float(b) for b in bounds[key])
            if not lo <= g <= hi:
                raise ConfigError(
                    f"{path}: {where} = {g:g} outside [{lo:g}, {hi:g}] (robots/go1.yaml bench_bounds)"
                )
    lo_j = limits.get("joint_min_rad", physical.get("joint_min_rad"))
    hi_j = limits.get("joint_max_rad", physical.get("joint_max_rad"))
    for j, (a, b) in enumerate(zip(lo_j, hi_j, strict=True)):
        if not float(a) < float(b):
            raise ConfigError(f"{path}: joint {j}: limits [{a}, {b}] rad are empty")


def load_go1_settings(
    robot_yaml: Path | None = None, bench_config: Path | str | None = None
) -> Go1Settings:
    """Settings from robot_yaml (default: the shipped robots/go1.yaml), overlaid by
    bench_config (default: the file named by $QUADSHAKE_GO1_CONFIG, if set), which is checked
    first (:func:`check_bench`)."""
    import dataclasses

    from quadshake_cli.paths import robots_dir
    from quadshake_cli.robot_model import RobotModelError, load_robot_model

    files = [Path(robot_yaml) if robot_yaml is not None else robots_dir() / "go1.yaml"]
    try:  # the robot's physical limits: the robot model is the one reader of limits:
        physical = dataclasses.asdict(load_robot_model(files[0]).limits)
    except RobotModelError as exc:
        raise ConfigError(str(exc)) from exc
    bench = bench_config if bench_config is not None else os.environ.get(BENCH_CONFIG_ENV)
    if bench:
        files.append(Path(bench))
    shipped = {**_read(files[0]), "limits": physical}
    limits: dict = dict(physical)
    network: dict = dict(_section(files[0], shipped, "network"))
    for path in files[1:]:
        data = _read(path)
        check_bench(path, data, shipped)
        limits.update(_section(path, data, "limits"))
        network.update(_section(path, data, "network"))
    try:
        return Go1Settings(
            limits=SafetyLimits.from_mapping(limits),
            guards=GuardSettings.from_mapping(network),
            rate_hz=float(network.get("rate_hz", 1000.0)),
            encrypt_crc=bool(network.get("encrypt_crc", False)),
            local_port=int(network.get("local_port") or 0),
            local_ip=network.get("local_ip") or None,
            sources=tuple(str(p) for p in files),
        )
    except (TypeError, ValueError, KeyError) as exc:
        raise ConfigError(f"Go1 settings ({', '.join(map(str, files))}): {exc}") from exc


def bench_address(bench_config: Path | str) -> tuple[str | None, int | None]:
    """network.robot_ip / robot_port of an explicitly given bench config (None where absent)."""
    path = Path(bench_config)
    network = _read(path).get("network") or {}
    if not isinstance(network, Mapping):
        raise ConfigError(f"{path}: network: must be a mapping")
    return network.get("robot_ip"), network.get("robot_port")
