"""Metrics of many Recording CSVs, spread over the worker processes of ``process_pool`` (a chunk
of handshakes per task)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from quadshake_cli.analysis.handshake_metrics import RecordingError, recording_metrics
from quadshake_cli.analysis.metrics_cache import MetricsCache, entry_key
from quadshake_cli.process_pool import default_workers, run_parallel

#: what the analysis's workers import (metrics: pandas, scipy.signal; figures: matplotlib), once
#: in the fork server instead of in every worker (~2 s each)
WORKER_PRELOAD = (
    "pandas",
    "scipy.signal",
    "matplotlib.pyplot",
    "quadshake_cli.analysis.handshake_metrics",
    "quadshake_cli.analysis.figures",
)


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
    except MemoryError as exc:  # e.g. DTW of a recording far longer than any handshake
        return Outcome(job.path, None, f"{job.path}: cannot be analysed (MemoryError: {exc})")


def _run_chunk(jobs: Sequence[Job], fs: float | None) -> list[Outcome]:
    return [_run(job, fs) for job in jobs]


def analyse_files(
    jobs: Sequence[Job],
    fs: float | None = None,
    workers: int | None = None,
    while_waiting: Callable[[], None] | None = None,
    cache: MetricsCache | None = None,
    announce: Callable[[int, int], None] | None = None,
) -> list[Outcome]:
    """Outcomes in the order of ``jobs``; workers = 1 runs in this process (no pool).

    fs: sampling rate in Hz, None to infer it per file from t_s. while_waiting: called once in
    this process once the work is handed to the workers (before it, with workers = 1), to overlap
    other work (figures that need no metrics) with the metrics. cache: metrics of recordings
    analysed before are taken from it, and the new ones added (the caller saves it). announce:
    called with (recordings to compute, recordings found in the cache) before computing.
    """
    outcomes: list[Outcome | None] = [None] * len(jobs)
    keys: list[str | None] = [None] * len(jobs)
    if cache is not None:
        for i, job in enumerate(jobs):
            keys[i] = entry_key(job.path, job.is_passive, fs)
            hit = cache.get(keys[i])
            if hit is not None:
                outcomes[i] = Outcome(job.path, dict(hit), None)
    todo = [i for i, outcome in enumerate(outcomes) if outcome is None]
    if announce is not None:
        announce(len(todo), len(jobs) - len(todo))
    computed = _compute([jobs[i] for i in todo], fs, workers, while_waiting)
    for i, outcome in zip(todo, computed, strict=True):
        outcomes[i] = outcome
        if cache is not None and outcome.metrics is not None:
            cache.put(keys[i], outcome.metrics)
    return outcomes  # type: ignore[return-value]


def _compute(
    jobs: Sequence[Job],
    fs: float | None,
    workers: int | None,
    while_waiting: Callable[[], None] | None,
) -> list[Outcome]:
    workers = default_workers() if workers is None else max(1, int(workers))
    if workers > 1 and len(jobs) > 1:
        from quadshake_cli.analysis.dtw import kernel_available

        kernel_available()  # build the kernel once here, not in every worker at the same time
    # ~16 chunks per worker: few round trips, and the last ones short enough (~0.5 s for a
    # 25-subject study) that the workers finish together
    size = max(1, -(-len(jobs) // (16 * workers)))
    chunks = [partial(_run_chunk, jobs[i : i + size], fs) for i in range(0, len(jobs), size)]
    done = run_parallel(chunks, workers, while_waiting, preload=WORKER_PRELOAD)
    return [outcome for chunk in done for outcome in chunk]
