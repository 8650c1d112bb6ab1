"""Builds the chosen backend's `Robot` for a protocol; the runner never knows which one it got."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from quadshake_cli.hal.robot import BackendUnavailable, Robot
from quadshake_cli.study.protocol import Protocol

BACKENDS = ("sim", "go1")


@dataclass(frozen=True)
class BackendOptions:
    """backend: "sim" or "go1"; gui: PyBullet viewer (sim); robot_ip/robot_port: the Go1's
    address, required for go1 — there is no default; local_port: our UDP port (0 = any);
    hand: the virtual person's HandParams on the simulator (None = no hand: grasps time out);
    bench_config: a lab's YAML with `limits:` / `network:` overrides for the Go1, which may also
    name the robot (network.robot_ip / robot_port) — an explicit choice, like the flags."""

    backend: str = "sim"
    gui: bool = False
    robot_ip: str | None = None
    robot_port: int | None = None
    local_port: int = 0
    hand: object | None = None
    seed: int = 0
    bench_config: Path | None = None


def robot_address(options: BackendOptions) -> tuple[str | None, int | None]:
    """The Go1's address: the flags, else the bench config's network.robot_ip / robot_port."""
    ip, port = options.robot_ip, options.robot_port
    if options.bench_config is not None and (ip is None or port is None):
        from quadshake_cli.hal.go1.settings import bench_address

        named_ip, named_port = bench_address(options.bench_config)
        ip = ip if ip is not None else named_ip
        port = port if port is not None else named_port
    return ip, port


def robot_factory(protocol: Protocol, options: BackendOptions) -> Callable[[], Robot]:
    """A function that builds the Robot (called when the session starts to move)."""
    if options.backend not in BACKENDS:
        raise BackendUnavailable(
            f"unknown backend {options.backend!r}; choose one of {', '.join(BACKENDS)}"
        )
    ip, port = robot_address(options) if options.backend == "go1" else (None, None)
    if options.backend == "go1" and (ip is None or port is None):
        raise BackendUnavailable(
            "the go1 backend needs the robot's address: give --robot-ip and --robot-port or a "
            "--bench-config naming it (there is no default address; for the emulator: "
            "--robot-ip 127.0.0.1 --robot-port 8007)"
        )

    def make() -> Robot:
        if options.backend == "sim":
            import numpy as np

            from quadshake_cli.hal.sim.robot import SimRobot

            return SimRobot(
                controller=protocol.controller,
                grasp=protocol.grasp,
                return_s=protocol.return_s,
                grasp_timeout_s=protocol.grasp_timeout_s,
                hand=options.hand,
                rng=np.random.default_rng([options.seed, 0x51A]),
                gui=options.gui,
                restore_between=True,
            )
        from quadshake_cli.hal.go1.robot import Go1Robot
        from quadshake_cli.hal.go1.settings import load_go1_settings

        settings = load_go1_settings(bench_config=options.bench_config)
        return Go1Robot(
            robot_ip=ip,
            robot_port=port,
            local_port=options.local_port or settings.local_port,
            limits=settings.limits,
            guards=settings.guards,
            encrypt_crc=settings.encrypt_crc,
            controller=protocol.controller,
            grasp=protocol.grasp,
            return_s=protocol.return_s,
            grasp_timeout_s=protocol.grasp_timeout_s,
        )

    return make
