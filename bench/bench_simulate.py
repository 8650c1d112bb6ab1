"""In-silico study throughput: virtual subjects per minute with 1 and 2 local workers, same subjects.

Usage: python bench/bench_simulate.py [--quick] [--subjects N]. The full run uses the paper's protocol;
--quick the short test protocol.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from quadshake_cli.study.cohort import load_cohort
from quadshake_cli.study.protocol import load_protocol
from quadshake_cli.study.simulate import make_tasks, run_tasks


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--subjects", type=int, default=2)
    args = parser.parse_args()
    name = "chappuis2024"
    if args.quick:
        name = str(Path(__file__).resolve().parents[1] / "tests" / "data" / "short.yaml")
    protocol, cohort = load_protocol(name), load_cohort("default")
    rates = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            tasks = make_tasks(protocol, cohort, args.subjects, seed=7, sessions_dir=Path(tmp))
            start = time.perf_counter()
            outcomes = run_tasks(tasks, workers)
            wall = time.perf_counter() - start
        ok = sum(o.ok for o in outcomes)
        rates[workers] = ok / wall * 60.0
        print(
            f"{workers} worker(s): {ok}/{len(tasks)} subjects in {wall:.1f} s "
            f"-> {rates[workers]:.2f} subjects/min",
            flush=True,
        )
    print(f"\n{'protocol':<22}{protocol.name:>16}")
    print(f"{'CPU cores':<22}{os.cpu_count():>16}")
    print(f"{'subjects/min, 1 worker':<22}{rates[1]:>16.2f}")
    print(f"{'subjects/min, 2 workers':<22}{rates[2]:>16.2f}")
    print(f"{'scaling 2 vs 1':<22}{rates[2] / rates[1]:>16.2f}  (ideal 2.0 on 2 free cores)")


if __name__ == "__main__":
    main()
