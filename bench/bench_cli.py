"""Start-up time of `quadshake --help` (target < 0.3 s) beside a bare `python -c pass`."""

from __future__ import annotations

import statistics
import subprocess
import sys
import time


def timed(cmd: list[str], runs: int) -> float:
    samples = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run(cmd, capture_output=True, check=True)
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def main() -> None:
    runs = 3 if "--quick" in sys.argv else 10
    bare = timed([sys.executable, "-c", "pass"], runs)
    help_s = timed([sys.executable, "-m", "quadshake_cli", "--help"], runs)
    print(f"{'case':<28}{'median s':>10}")
    print(f"{'python -c pass':<28}{bare:>10.3f}")
    print(f"{'quadshake --help':<28}{help_s:>10.3f}")
    print(
        f"help start-up above bare python: {help_s - bare:.3f} s (target: total < 0.3 s) "
        f"-> {'ok' if help_s < 0.3 else 'MISSED'}"
    )


if __name__ == "__main__":
    main()
