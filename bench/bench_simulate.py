"""In-silico study throughput, both physics side by side in one run, and the time of a comparison.

1. The same virtual subjects of the same protocol through the session runner with `--physics none`
   (InstantRobot, compact records) and `--physics pybullet` (SimRobot, a CSV per handshake), one
   worker in this process: subjects per second (wall and CPU) and their ratio.
2. `quadshake simulate compare chappuis2024 ideal-point --subjects 200 --physics none` as a
   command in its own process, with the default workers (one per CPU): its wall time (the target
   is ≤ 60 s on a 2-core machine).

Usage: python bench/bench_simulate.py [--quick] [--subjects-none N] [--subjects-pybullet N]
[--compare-subjects N]. --quick uses the short test protocol and 20 subjects for the comparison.
On a machine busy with other work the wall times grow; the CPU columns do not.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from quadshake_cli.study.insilico import make_tasks, run_study
from quadshake_cli.study.protocol import load_protocol
from quadshake_cli.study.virtual_cohort import load_cohort

ROOT = Path(__file__).resolve().parents[1]


def per_subject(protocol, cohort, physics: str, subjects: int) -> tuple[float, float, int]:
    """(wall s, CPU s, complete subjects) for `subjects` subjects in this process."""
    with tempfile.TemporaryDirectory() as tmp:
        tasks = make_tasks(protocol, cohort, subjects, 7, Path(tmp) / "sessions", physics)
        start, cpu = time.perf_counter(), time.process_time()
        outcomes = run_study(tasks, workers=1)
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    return wall, cpu, sum(o.ok for o in outcomes)


def compare_wall(subjects: int) -> tuple[float, float, int]:
    """Wall time, CPU time (the command and its worker processes) and exit status of the
    comparison command in its own process."""
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory() as tmp:
        argv = [sys.executable, "-m", "quadshake_cli", "simulate", "compare", "chappuis2024",
                "ideal-point", "--subjects", str(subjects), "--physics", "none",
                "--out", str(Path(tmp) / "cmp")]  # fmt: skip
        start = time.perf_counter()
        done = subprocess.run(argv, capture_output=True, text=True, cwd=tmp)
        wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if done.returncode:
        print(done.stderr[-2000:], file=sys.stderr)
    return wall, cpu, done.returncode


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--subjects-none", type=int, default=None)
    parser.add_argument("--subjects-pybullet", type=int, default=None)
    parser.add_argument("--compare-subjects", type=int, default=None)
    args = parser.parse_args()
    name = str(ROOT / "tests" / "data" / "short.yaml") if args.quick else "chappuis2024"
    n_none = args.subjects_none or (10 if args.quick else 40)
    n_pb = args.subjects_pybullet or (1 if args.quick else 2)
    n_cmp = args.compare_subjects or (20 if args.quick else 200)
    protocol, cohort = load_protocol(name), load_cohort("default")
    per_subject(protocol, cohort, "none", 1)  # imports and caches warm, as in a worker
    rows = {}
    for physics, n in (("none", n_none), ("pybullet", n_pb)):
        wall, cpu, ok = per_subject(protocol, cohort, physics, n)
        rows[physics] = (n, ok, wall, cpu)
        print(f"{physics}: {ok}/{n} subjects in {wall:.2f} s (CPU {cpu:.2f} s)", flush=True)
    print(f"\nprotocol {protocol.name}, one worker, {os.cpu_count()} CPU cores here")
    print(f"{'physics':<10}{'subjects':>9}{'s/subject':>11}{'CPU s/subj':>12}{'subjects/s':>12}")
    for physics, (n, ok, wall, cpu) in rows.items():
        print(f"{physics:<10}{ok:>9}{wall / n:>11.3f}{cpu / n:>12.3f}{ok / wall:>12.2f}")
    none, pb = rows["none"], rows["pybullet"]
    print(
        f"none is {(pb[2] / pb[0]) / (none[2] / none[0]):.0f}× faster per subject than pybullet "
        f"(CPU: {(pb[3] / pb[0]) / (none[3] / none[0]):.0f}×)"
    )
    load = os.getloadavg()[0]
    wall, cpu, code = compare_wall(n_cmp)
    cores = os.cpu_count() or 1
    print(
        f"\n`simulate compare chappuis2024 ideal-point --subjects {n_cmp} --physics none`: "
        f"{wall:.1f} s wall, {cpu:.1f} s CPU (≈ {cpu / cores:.1f} s on {cores} free cores), "
        f"exit {code}; load average {load:.1f} before it"
        + ("  (target ≤ 60 s on 2 cores)" if n_cmp == 200 else "")
    )
    return 1 if code else 0


if __name__ == "__main__":
    sys.exit(main())
