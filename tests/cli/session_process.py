"""`quadshake session start|resume` of a virtual subject in a process of its own, optionally killed
at a crash point (QUADSHAKE_CRASH_AT, study/records.py). Shared by the crash and chaos tests."""

import os
import subprocess
import sys
from pathlib import Path

#: What the operator types at a real subject's start (group, age, initials, consent).
OPERATOR = ("--group", "male", "--age", "30", "--operator", "AB", "--consent")


def session_argv(command: str, subject: str, root: Path, *extra: str) -> list[str]:
    return [
        sys.executable, "-m", "quadshake_cli", "session", command, "--subject", subject,
        "--sessions-dir", str(root), *extra,
    ]  # fmt: skip


def run_session(
    root: Path, command: str, subject: str, protocol: str, crash: str | None = None
) -> subprocess.CompletedProcess:
    """start (seed 13) or resume subject under root, answered by virtual subject 6."""
    extra = ["--protocol", protocol, "--seed", "13"] if command == "start" else []
    argv = session_argv(command, subject, root, *extra, "--virtual-subject", "6", "--no-input")
    env = {k: v for k, v in os.environ.items() if k != "QUADSHAKE_CRASH_AT"}
    if crash:
        env["QUADSHAKE_CRASH_AT"] = crash
    return subprocess.run(argv, env=env, capture_output=True, text=True, timeout=300)
