"""A whole session of the paper's protocol (33 handshakes) on the simulator with a virtual subject.

Target: <= 60 s wall on a 2-core machine (about 100+ s of robot time). Prints robot time, wall time
and their ratio.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import pandas as pd
import yaml

from quadshake_cli.cli.environment import Environment
from quadshake_cli.cli.main import run


def main() -> None:
    protocol = "chappuis2024"
    if "--quick" in sys.argv:
        protocol = str(Path(__file__).resolve().parents[1] / "tests" / "data" / "short.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        env = Environment(width=100, no_color=True)
        start = time.perf_counter()
        code = run(
            [
                "session",
                "start",
                "--subject",
                "bench",
                "--protocol",
                protocol,
                "--sessions-dir",
                tmp,
                "--virtual-subject",
                "1",
                "--no-input",
                "--seed",
                "1",
            ],
            env,
        )
        wall = time.perf_counter() - start
        folder = Path(tmp) / "bench"
        summary = yaml.safe_load((folder / "session.yaml").read_text())
        csvs = sorted((folder / "handshakes").glob("*.csv"))
        robot_s = sum(len(pd.read_csv(p, usecols=["t_s"])) for p in csvs) / 1000.0
    print(f"\n{'session':<34}{'value':>12}")
    print(f"{'protocol':<34}{protocol if len(protocol) < 13 else 'short':>12}")
    print(f"{'status':<34}{summary['status']:>12}")
    print(f"{'handshakes performed':<34}{len(csvs):>12d}")
    print(f"{'robot time in handshakes (s)':<34}{robot_s:>12.1f}")
    print(f"{'wall time, whole session (s)':<34}{wall:>12.1f}")
    print(f"{'robot time / wall time':<34}{robot_s / wall:>12.2f}")
    verdict = "ok" if wall <= 60 else "MISSED"
    print(f"target: <= 60 s wall for the 33-handshake session -> {verdict}")
    sys.exit(code)


if __name__ == "__main__":
    main()
