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
    transformed CRC; local_port: our UDP port (0 = any); sources: the files read, in order."""

    limits: SafetyLimits
    guards: GuardSettings
    rate_hz: float = 1000.0
    encrypt_crc: bool = False
    local_port: int = 0
    sources: tuple[str, ...] = ()


def _read(path: Path) -> Mapping:
    import yaml

    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"cannot read Go1 settings {path}: {exc}") from exc
    if not isinstance(data, Mapping):
        raise ConfigError(f"{path}: expected a mapping with limits: / network: sections")
    return data


def load_go1_settings(
    robot_yaml: Path | None = None, bench_config: Path | str | None = None
) -> Go1Settings:
    """Settings from robot_yaml (default: the shipped robots/go1.yaml), overlaid by
    bench_config (default: the file named by $QUADSHAKE_GO1_CONFIG, if set)."""
    from quadshake_cli.paths import robots_dir

    files = [Path(robot_yaml) if robot_yaml is not None else robots_dir() / "go1.yaml"]
    bench = bench_config if bench_config is not None else os.environ.get(BENCH_CONFIG_ENV)
    if bench:
        files.append(Path(bench))
    limits: dict = {}
    network: dict = {}
    for path in files:
        data = _read(path)
        for name, target in (("limits", limits), ("network", network)):
            section = data.get(name) or {}
            if not isinstance(section, Mapping):
                raise ConfigError(f"{path}: {name}: must be a mapping")
            target.update(section)
    try:
        return Go1Settings(
            limits=SafetyLimits.from_mapping(limits),
            guards=GuardSettings.from_mapping(network),
            rate_hz=float(network.get("rate_hz", 1000.0)),
            encrypt_crc=bool(network.get("encrypt_crc", False)),
            local_port=int(network.get("local_port") or 0),
            sources=tuple(str(p) for p in files),
        )
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"Go1 settings ({', '.join(map(str, files))}): {exc}") from exc


def bench_address(bench_config: Path | str) -> tuple[str | None, int | None]:
    """network.robot_ip / robot_port of an explicitly given bench config (None where absent)."""
    path = Path(bench_config)
    network = _read(path).get("network") or {}
    if not isinstance(network, Mapping):
        raise ConfigError(f"{path}: network: must be a mapping")
    return network.get("robot_ip"), network.get("robot_port")
