"""`make demo`: the main job, shown on a simulator — grows with the project.

Usage: python bench/demo.py --dir TMPDIR
"""

from __future__ import annotations

import argparse
import subprocess
import sys


def quadshake(*args: str) -> None:
    print(f"\n$ quadshake {' '.join(args)}", flush=True)
    subprocess.run([sys.executable, "-m", "quadshake_cli", *args], check=True)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--dir", required=True, help="temporary folder for the demo's records")
    args = parser.parse_args()
    quadshake("protocol", "show", "chappuis2024")
    del args


if __name__ == "__main__":
    main()
