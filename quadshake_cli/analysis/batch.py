"""Metrics of many Recording CSVs, spread over worker processes (one handshake per task), and the
same worker pool for any list of independent tasks (the report's figures)."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import TypeVar

from quadshake_cli.analysis.handshake_metrics import RecordingError, preload, recording_metrics
from quadshake_cli.analysis.metrics_cache import MetricsCache, entry_key

T = TypeVar("T")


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


def default_workers() -> int:
    """One worker per available CPU."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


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
        preload()  # and import scipy.signal once, before the workers fork
    # ~16 chunks per worker: few round trips, and the last ones short enough (~0.5 s for a
    # 25-subject study) that the workers finish together
    size = max(1, -(-len(jobs) // (16 * workers)))
    chunks = [partial(_run_chunk, jobs[i : i + size], fs) for i in range(0, len(jobs), size)]
    return [outcome for chunk in run_parallel(chunks, workers, while_waiting) for outcome in chunk]


def worker_pool(workers: int):
    """A ProcessPoolExecutor of ``workers`` processes, forked where the platform allows: fork
    starts a worker in ~10 ms with everything this process imported (numpy, the DTW kernel,
    matplotlib) already loaded; spawn re-imports everything in every worker (~0.5 s CPU each)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("fork" if "fork" in methods else None)
    return ProcessPoolExecutor(max_workers=workers, mp_context=context)


def _call(task: Callable[[], T]) -> T:
    return task()


def run_parallel(
    tasks: Sequence[Callable[[], T]],
    workers: int | None = None,
    while_waiting: Callable[[], None] | None = None,
) -> list[T]:
    """Each task's result, in order. tasks: picklable callables without arguments (module-level
    functions or functools.partial of them). workers = 1 runs them here, after while_waiting;
    otherwise while_waiting runs in this process while the workers run the tasks."""
    workers = default_workers() if workers is None else max(1, int(workers))
    if workers == 1 or len(tasks) < 2:
        if while_waiting is not None:
            while_waiting()
        return [task() for task in tasks]
    with worker_pool(min(workers, len(tasks))) as pool:
        futures = [pool.submit(_call, task) for task in tasks]
        if while_waiting is not None:
            while_waiting()
        return [future.result() for future in futures]
