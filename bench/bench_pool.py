"""The one worker pool's start method: `analyze` with forkserver (the pool's) beside fork (what
analysis/batch.py used before), on the same synthetic study, side by side in one run.

Usage: python bench/bench_pool.py [--quick] [--subjects N] [--repeats R]. Each measurement runs in
a fresh process (the fork server is per process, started by `analyze`, as in `quadshake analyze`),
methods alternating; printed: the wall time per method and its ratio. (No CPU figure: a fork
server's workers are not this process's children, so getrusage cannot count them.)
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _measure(method: str, sessions: Path, out: Path) -> dict[str, float]:
    """In this (fresh) process: analyze sessions with the pool forced to `method`."""
    import quadshake_cli.process_pool as pool
    from quadshake_cli.analysis.pipeline import analyze

    pool.start_method = lambda: method  # the one switch: the pool's start method
    t0 = time.perf_counter()  # the imports count: `quadshake analyze` pays them either way
    if method == "fork":  # as batch.py did (inside analyze) before its workers forked
        import pandas  # noqa: F401
        import scipy.signal  # noqa: F401
    result = analyze(sessions, out, include_pilot=True, workers=2, cache=False)
    wall = time.perf_counter() - t0
    return {"wall_s": wall, "handshakes": float(result.n_handshakes)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="5 subjects, one repeat")
    parser.add_argument("--subjects", type=int, default=25)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument(
        "--child", nargs=3, metavar=("METHOD", "SESSIONS", "OUT"), help=argparse.SUPPRESS
    )
    args = parser.parse_args(argv)
    if args.child:
        method, sessions, out = args.child
        print(json.dumps(_measure(method, Path(sessions), Path(out))))
        return 0
    subjects, repeats = (5, 1) if args.quick else (args.subjects, args.repeats)
    import numpy as np

    from quadshake_cli.analysis.synthetic_study import write_synthetic_study

    runs: dict[str, list[dict[str, float]]] = {"forkserver": [], "fork": []}
    with tempfile.TemporaryDirectory(prefix="qs-bench-pool-") as tmp:
        sessions = Path(tmp) / "sessions"
        write_synthetic_study(sessions, subjects, np.random.default_rng(1))
        for r in range(repeats):
            for method in runs:
                out = Path(tmp) / f"report-{method}-{r}"
                cmd = [sys.executable, __file__, "--child", method, str(sessions), str(out)]
                done = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=ROOT)
                runs[method].append(json.loads(done.stdout.strip().splitlines()[-1]))
    mean = {m: {k: sum(r[k] for r in rs) / len(rs) for k in rs[0]} for m, rs in runs.items()}
    print(f"analyze, {subjects} synthetic subjects, workers=2, {repeats} run(s) per method")
    print(f"{'method':<12}{'wall s':>10}{'handshakes':>12}")
    for m, v in mean.items():
        print(f"{m:<12}{v['wall_s']:>10.2f}{v['handshakes']:>12.0f}")
    print(f"forkserver / fork: wall ×{mean['forkserver']['wall_s'] / mean['fork']['wall_s']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
