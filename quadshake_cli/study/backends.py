"""Builds the chosen backend's `Robot` for a protocol; the runner never knows which one it got."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from quadshake_cli.hal.robot import BackendUnavailable, Robot
from quadshake_cli.study.protocol import Protocol

BACKENDS = ("sim", "go1")


@dataclass(frozen=True)
class BackendOptions:
    """backend: "sim" or "go1"; gui: PyBullet viewer (sim); robot_ip/robot_port: the Go1's
    address, required for go1 — there is no default; local_port: our UDP port (0 = any);
    hand: the virtual person's HandParams on the simulator (None = no hand: grasps time out)."""

    backend: str = "sim"
    gui: bool = False
    robot_ip: str | None = None
    robot_port: int | None = None
    local_port: int = 0
    hand: object | None = None
    seed: int = 0


def robot_factory(protocol: Protocol, options: BackendOptions) -> Callable[[], Robot]:
    """A function that builds the Robot (called when the session starts to move)."""
    if options.backend not in BACKENDS:
        raise BackendUnavailable(
            f"unknown backend {options.backend!r}; choose one of {', '.join(BACKENDS)}"
        )
    if options.backend == "go1" and (options.robot_ip is None or options.robot_port is None):
        raise BackendUnavailable(
            "the go1 backend needs the robot's address: give --robot-ip and --robot-port "
            "(there is no default address; for the emulator: --robot-ip 127.0.0.1 --robot-port 8007)"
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

        return Go1Robot(
            robot_ip=options.robot_ip,
            robot_port=options.robot_port,
            local_port=options.local_port,
            controller=protocol.controller,
            grasp=protocol.grasp,
            return_s=protocol.return_s,
            grasp_timeout_s=protocol.grasp_timeout_s,
        )

    return make
