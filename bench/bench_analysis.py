"""Benchmark of the analysis: DTW per 3000 × 3000 pair (compiled kernel vs numpy), and a full
analysis of a 25-subject study (825 handshakes: metrics, tables, figures).

    .venv/bin/python bench/bench_analysis.py            # full
    .venv/bin/python bench/bench_analysis.py --quick    # fewer repeats, 5 subjects
    .venv/bin/python bench/bench_analysis.py --sessions DIR   # analyse real records instead

Targets: DTW <= 10 ms per pair; 825 handshakes analysed in <= 10 s wall on a 2-core machine.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from quadshake_cli.analysis import dtw as D  # noqa: E402

DTW_TARGET_MS = 10.0
STUDY_TARGET_S = 10.0


def _timed(fn, repeats: int) -> float:
    """Median wall time of fn() in ms."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(1e3 * (time.perf_counter() - t0))
    return statistics.median(times)


def bench_dtw(quick: bool) -> list[tuple[str, float, float, float]]:
    rng = np.random.default_rng(0)
    t = np.arange(3000) / 1000.0
    x = 0.035 * np.sin(2 * np.pi * 1.53 * t)
    y = 0.045 * np.sin(2 * np.pi * 1.6 * t - 0.3) + 0.002 * rng.standard_normal(3000)
    have_c = D.kernel_available()
    rows = []
    for label, fn in (("D only", D.dtw), ("D and |P|", D.dtw_with_length)):
        numpy_ms = _timed(lambda fn=fn: fn(x, y, backend="numpy"), 1 if quick else 3)
        c_ms = _timed(lambda fn=fn: fn(x, y, backend="c"), 5 if quick else 30) if have_c else np.nan
        if have_c:
            assert fn(x, y, backend="c") == fn(x, y, backend="numpy"), "backends disagree"
        rows.append((label, c_ms, numpy_ms, numpy_ms / c_ms))
    return rows


def _cpu_per_handshake(root: Path, sample: int = 40) -> dict[str, float]:
    """CPU ms per handshake (read + metrics, one process): a figure the machine's load distorts
    less than wall time. Split into the DTW part and the rest."""
    from quadshake_cli.analysis.handshake_metrics import read_recording, recording_metrics

    files = sorted(root.glob("*/handshakes/*.csv"))[:sample]
    if not files:
        return {}
    recording_metrics(files[0])  # imports and caches out of the measurement
    t0 = time.process_time()
    for f in files:
        recording_metrics(f)
    total = 1e3 * (time.process_time() - t0) / len(files)
    t0 = time.process_time()
    for f in files:
        frame = read_recording(f)
        win = (frame["state"] == "shaking").to_numpy()
        D.dtw_with_length(frame["z_d_m"].to_numpy()[win], frame["z_m"].to_numpy()[win])
    with_read = 1e3 * (time.process_time() - t0) / len(files)
    return {"cpu ms / handshake": total, "  of which read + DTW": with_read}


def bench_study(quick: bool, sessions: Path | None) -> dict[str, float]:
    """pipeline.analyze (what `quadshake analyze` runs) on a synthetic study, timed by phase."""
    import resource

    from quadshake_cli.analysis.pipeline import analyze
    from quadshake_cli.analysis.synthetic_study import write_synthetic_study

    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory(prefix="qs-bench-") as tmp:
        root = Path(tmp) / "sessions"
        if sessions is None:
            t0 = time.perf_counter()
            write_synthetic_study(root, 5 if quick else 25, np.random.default_rng(1))
            out["synthesize (not counted)"] = time.perf_counter() - t0
        else:
            root = sessions
        out.update(_cpu_per_handshake(root))
        timings: dict[str, float] = {}
        cpu0 = time.process_time()
        kids0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t_start = time.perf_counter()
        result = analyze(
            root, Path(tmp) / "report", include_pilot=True, timings=timings, cache=False
        )
        total = time.perf_counter() - t_start
        kids = resource.getrusage(resource.RUSAGE_CHILDREN)
        out["handshakes"] = float(result.n_handshakes)
        out["warnings"] = float(len(result.warnings))
        out["files written"] = float(len(result.files))
        out["PNG figures"] = float(sum(1 for f in result.files if f.suffix == ".png"))
        for key in ("load + metrics", "  of which belief figures", "csv", "tables", "figures"):
            out[key] = timings.get(key.strip().removeprefix("of which "), float("nan"))
        out["total (analyze)"] = total
        out["CPU s, main process"] = time.process_time() - cpu0
        out["CPU s, workers"] = (kids.ru_utime + kids.ru_stime) - (kids0.ru_utime + kids0.ru_stime)
        # what a user waits for: a fresh process, imports included (~2 s of them)
        t_cli = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "quadshake_cli", "analyze", "--sessions-dir", str(root),
             "--out", str(Path(tmp) / "report-cli"), "--include-pilot", "--no-cache"],
            check=True, capture_output=True, cwd=Path(__file__).resolve().parents[1],
        )  # fmt: skip
        out["quadshake analyze (CLI)"] = time.perf_counter() - t_cli
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats, 5 subjects")
    parser.add_argument("--sessions", type=Path, default=None, help="analyse this sessions folder")
    args = parser.parse_args(argv)

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"# bench_analysis ({'quick' if args.quick else 'full'}); CPUs {os.cpu_count()}, "
        f"load average {load:.2f} at start"
    )
    print()
    print("DTW, one 3000 × 3000 pair (median ms)")
    print(f"{'':12} {'compiled':>10} {'numpy':>10} {'numpy/comp':>11} {'target':>8}")
    for label, c_ms, np_ms, ratio in bench_dtw(args.quick):
        print(f"{label:12} {c_ms:10.2f} {np_ms:10.1f} {ratio:10.1f}× {DTW_TARGET_MS:7.0f}")
    if not D.kernel_available():
        print("(no C compiler: compiled column is NaN, the numpy kernel is in use)")
    print()
    study = bench_study(args.quick, args.sessions)
    n = int(study.pop("handshakes"))
    print(f"Study analysis, {n} handshakes (wall s unless said)")
    for key in ("synthesize (not counted)", "cpu ms / handshake", "  of which read + DTW"):
        if key in study:
            print(f"  {key:26} {study.pop(key):8.2f}")
    for key, value in study.items():
        print(f"  {key:26} {value:8.2f}" if value % 1 else f"  {key:26} {value:8.0f}")
    for label, key in (
        ("825 handshakes, wall s", "total (analyze)"),
        ("  the CLI, fresh process", "quadshake analyze (CLI)"),
    ):
        scaled = study[key] * 825 / max(n, 1)
        verdict = "meets" if scaled <= STUDY_TARGET_S else "MISSES"
        print(
            f"  {label:26} {scaled:8.2f}   target {STUDY_TARGET_S:.0f} s: {verdict}"
            + ("" if n == 825 else f" (scaled from {n})")
        )
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    cpu = study["CPU s, main process"] + study["CPU s, workers"]
    print(
        f"  {'  on idle cores (est.)':26} {cpu * 825 / max(n, 1) / cores:8.2f}   = CPU s of"
        f" main + workers / {cores} cores (a floor: wall under load is higher)"
    )
    print(f"load average at end {os.getloadavg()[0]:.2f}" if hasattr(os, "getloadavg") else "")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
