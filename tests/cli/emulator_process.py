"""`quadshake robot emulate` in a process of its own, on a free 127.0.0.1 port, for the tests.

Every test that talks UDP runs the emulator this way: it keeps its own 1 kHz clock in its own
interpreter, so neither the test nor the client under test can stall it (and the reverse). What
the emulator saw comes back through its final counters (stderr) and its damping journal
(``--journal``: one JSON line per switch to or from damping, with time.monotonic()).
"""

from __future__ import annotations

import json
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
    try:
        _, rest = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:  # never leave an emulator running behind a test
        proc.kill()
        _, rest = proc.communicate(timeout=20)
    return proc.returncode, rest


def counters(final: str) -> dict[str, int]:
    """The emulator's final counters ("go1 emulator stopped: 5 commands, 0 rejected, ...")."""
    line = next(x for x in final.splitlines() if "emulator stopped:" in x)
    parts = line.split(": ", 1)[1].strip().split(", ")
    return {p.split()[1]: int(p.split()[0]) for p in parts}


def read_journal(path: Path, kind: str = "damping") -> list[dict]:
    """The emulator's journal entries that carry key ``kind`` ("damping": the switches to and
    from damping, {"t_mono_s", "damping", "received", "answered"}; "silence": its start)."""
    if not Path(path).exists():
        return []
    entries = [json.loads(x) for x in Path(path).read_text().splitlines() if x.strip()]
    return [e for e in entries if kind in e]
