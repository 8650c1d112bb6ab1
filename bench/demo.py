"""`make demo`: one simulated handshake, a whole session of the paper's protocol on the simulator
with a virtual subject (unattended), its records, a refit, then a short in-silico study of 5
virtual subjects and its report — the main job, end to end, in a temporary folder.

Usage: python bench/demo.py --dir TMPDIR
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path


def quadshake(*args: str, check: bool = True) -> int:
    print(f"\n$ quadshake {' '.join(args)}", flush=True)
    return subprocess.run([sys.executable, "-m", "quadshake_cli", *args], check=check).returncode


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--dir", required=True, help="temporary folder for the demo's records")
    args = parser.parse_args()
    root = Path(args.dir)
    sessions = root / "sessions"
    start = time.perf_counter()
    quadshake("protocol", "show", "chappuis2024")
    quadshake("robot", "try", "--backend", "sim", "--subject-seed", "1")
    quadshake(
        "session",
        "start",
        "--subject",
        "demo01",
        "--virtual-subject",
        "1",
        "--no-input",
        "--seed",
        "1",
        "--sessions-dir",
        str(sessions),
    )
    quadshake("session", "show", "demo01", "--sessions-dir", str(sessions))
    quadshake(
        "session", "refit", "demo01", "--model", "ideal-point", "--sessions-dir", str(sessions)
    )
    # A short in-silico study: 5 virtual subjects on the pilot protocol, then its report.
    quadshake(
        "simulate", "--subjects", "5", "--protocol", "pilot", "--out", str(root / "study"),
        "--seed", "1",
    )  # fmt: skip
    print(f"\ndemo finished in {time.perf_counter() - start:.0f} s; records in {root}")


if __name__ == "__main__":
    main()
