"""`quadshake robot emulate` in a process of its own, on a free 127.0.0.1 port, for the CLI tests."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_emulator(*args: str) -> tuple[subprocess.Popen, int, str]:
    """(process, port, status line): the emulator is listening once it printed its status."""
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "quadshake_cli", "robot", "emulate", "--port", str(port), *args],
        cwd=ROOT,
        stderr=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    return proc, port, proc.stderr.readline()


def stop_emulator(proc: subprocess.Popen) -> tuple[int, str]:
    """Ctrl-C; (exit status, the rest of its stderr: the final counters)."""
    proc.send_signal(signal.SIGINT)
    _, rest = proc.communicate(timeout=20)
    return proc.returncode, rest
