"""Builds the chosen backend's `Robot` for a protocol; the runner never knows which one it got."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from quadshake_cli.hal.robot import BackendUnavailable, Robot
from quadshake_cli.seeds import Purpose, generator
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
    raw_log_dir: Path | None = None  # go1: where the raw LowCmd/LowState log goes (None: none)


def robot_address(options: BackendOptions) -> tuple[str | None, int | None]:
    """The Go1's address: the flags, else the bench config's network.robot_ip / robot_port."""
    ip, port = options.robot_ip, options.robot_port
    if options.bench_config is not None and (ip is None or port is None):
        from quadshake_cli.hal.go1.settings import bench_address

        named_ip, named_port = bench_address(options.bench_config)
        ip = ip if ip is not None else named_ip
        port = port if port is not None else named_port
    return ip, port


def check_address(ip: object, port: object) -> tuple[str, int]:
    """The robot's address if it can name one robot: a unicast IPv4/IPv6 address or a host name,
    and a port in 1–65535. Else BackendUnavailable naming what is wrong (exit 4)."""
    import ipaddress

    if isinstance(port, bool) or not isinstance(port, int) or not 1 <= port <= 65535:
        raise BackendUnavailable(
            f"robot port {port!r} is not a UDP port; give --robot-port 1–65535 "
            "(the Go1's low-level port is 8007)"
        )
    if not isinstance(ip, str) or not ip.strip():
        raise BackendUnavailable(
            f"robot address {ip!r} is empty; give --robot-ip, e.g. 127.0.0.1 for the emulator"
        )
    try:
        address = ipaddress.ip_address(ip)
    except ValueError:
        if not all(part and (part.isalnum() or "-" in part) for part in ip.split(".")):
            raise BackendUnavailable(
                f"robot address {ip!r} is neither an IP address nor a host name; give --robot-ip"
            ) from None
        return ip, port
    if address.is_unspecified or address.is_multicast or str(address) == "255.255.255.255":
        raise BackendUnavailable(
            f"robot address {ip} names no single robot (unspecified, broadcast or multicast); "
            "give the robot's own address with --robot-ip"
        )
    return ip, port


def robot_name(options: BackendOptions) -> str:
    """How the records name the robot: "sim", or the Go1's "IP:PORT" (validated)."""
    if options.backend != "go1":
        return "sim"
    ip, port = check_address(*robot_address(options))
    return f"{ip}:{port}"


def robot_factory(protocol: Protocol, options: BackendOptions) -> Callable[[], Robot]:
    """A function that builds the Robot (called when the session starts to move).

    Everything that can be checked without moving is checked here, before any record is written:
    the backend's name, the Go1's address (check_address) and its settings (robots/go1.yaml and the
    bench config: ConfigError, exit 3)."""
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
    settings = None
    if options.backend == "go1":
        from quadshake_cli.hal.go1.settings import load_go1_settings

        ip, port = check_address(ip, port)
        settings = load_go1_settings(bench_config=options.bench_config)

    # what the protocol sets on either backend: the controller, the grasp detector, the timings
    from_protocol = {
        "controller": protocol.controller,
        "grasp": protocol.grasp,
        "return_s": protocol.return_s,
        "grasp_timeout_s": protocol.grasp_timeout_s,
    }

    def make() -> Robot:
        if options.backend == "sim":
            from quadshake_cli.hal.sim.robot import SimRobot

            return SimRobot(
                **from_protocol,
                hand=options.hand,
                rng=generator(options.seed, Purpose.SIM_TRIAL_VARIATION),
                gui=options.gui,
                restore_between=True,
            )
        from quadshake_cli.hal.go1.robot import Go1Robot

        return Go1Robot(
            robot_ip=ip,
            robot_port=port,
            local_port=options.local_port or settings.local_port,
            local_host=settings.local_ip or "",
            raw_log_dir=options.raw_log_dir,
            rate_hz=settings.rate_hz,
            limits=settings.limits,
            guards=settings.guards,
            encrypt_crc=settings.encrypt_crc,
            **from_protocol,
        )

    return make
