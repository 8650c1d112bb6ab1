"""Options more than one command takes, declared once: the same flag, the same help everywhere."""

from __future__ import annotations

from pathlib import Path

import typer

SESSIONS_DIR = typer.Option(Path("sessions"), "--sessions-dir", help="Folder of subject records.")
ROBOT_IP = typer.Option(
    None, "--robot-ip", help="The Go1's address (go1; no default; 127.0.0.1 for the emulator)."
)
ROBOT_PORT = typer.Option(None, "--robot-port", help="The Go1's UDP port (go1; the Go1's is 8007).")
BENCH_CONFIG = typer.Option(
    None,
    "--bench-config",
    help="A lab's Go1 settings YAML (limits, network); its network.robot_ip / robot_port name "
    "the robot when --robot-ip / --robot-port are not given.",
)
