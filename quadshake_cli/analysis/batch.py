"""Metrics of many Recording CSVs, spread over worker processes (one handshake per task)."""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from quadshake_cli.analysis.handshake_metrics import RecordingError, recording_metrics


@dataclass(frozen=True)
class Job:
    """One CSV to analyse: its path and, when the record knows it, whether it was passive."""

    path: Path
    is_passive: bool | None = None


@dataclass(frozen=True)
class Outcome:
    """metrics (dict of handshake_metrics) or error (a message naming the file)."""

    path: Path
    metrics: dict | None
    error: str | None


def _run(job: Job, fs: float | None) -> Outcome:
    try:
        return Outcome(job.path, recording_metrics(job.path, fs, job.is_passive), None)
    except (RecordingError, ValueError) as exc:
        return Outcome(job.path, None, str(exc))


def _run_star(args: tuple[Job, float | None]) -> Outcome:
    return _run(*args)


def default_workers() -> int:
    """One worker per available CPU."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def analyse_files(
    jobs: Sequence[Job], fs: float | None = None, workers: int | None = None
) -> list[Outcome]:
    """Outcomes in the order of ``jobs``; workers = 1 runs in this process (no pool).

    fs: sampling rate in Hz, None to infer it per file from t_s.
    """
    workers = default_workers() if workers is None else max(1, int(workers))
    if workers == 1 or len(jobs) < 2:
        return [_run(job, fs) for job in jobs]
    from concurrent.futures import ProcessPoolExecutor

    from quadshake_cli.analysis.dtw import kernel_available

    kernel_available()  # build the kernel once here, not in every worker at the same time
    chunk = max(1, len(jobs) // (8 * workers))
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(_run_star, [(job, fs) for job in jobs], chunksize=chunk))
