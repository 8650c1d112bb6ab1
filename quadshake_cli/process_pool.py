"""The one pool of worker processes: the analysis's metrics and figures, a study's subjects.

Start method: ``forkserver`` (``spawn`` where the platform has none). Workers are forked from a
small server process started once, not from the caller: they inherit none of its threads (a live
screen's refresher, a Dask client), open files or simulator connections, which ``fork`` would
copy mid-state; and, unlike ``spawn``, a worker does not re-import everything — the modules named
in ``preload`` are imported once in the server and every worker starts with them loaded.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import TypeVar

T = TypeVar("T")


def default_workers() -> int:
    """One worker per CPU this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def start_method() -> str:
    """forkserver where the platform has it, else spawn (see the module's docstring)."""
    import multiprocessing

    return "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


def worker_pool(workers: int, preload: Sequence[str] = ()):
    """A ProcessPoolExecutor of ``workers`` processes.

    preload: modules the workers need (e.g. numpy, scipy.signal), imported once in the fork server
    rather than in every worker; it takes effect when this process first starts the server."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    context = multiprocessing.get_context(start_method())
    if preload and context.get_start_method() == "forkserver":
        context.set_forkserver_preload(["__main__", *preload])
    return ProcessPoolExecutor(max_workers=workers, mp_context=context)


def warm_up(preload: Sequence[str] = ()) -> None:
    """Start the fork server now, in the background, so that its imports (preload) overlap with
    the caller's own work instead of delaying the first worker; nothing to do under spawn."""
    import multiprocessing

    context = multiprocessing.get_context(start_method())
    if context.get_start_method() == "forkserver":
        from multiprocessing import forkserver

        if preload:
            context.set_forkserver_preload(["__main__", *preload])
        forkserver.ensure_running()  # returns once the server is spawned, before its imports


def _call(task: Callable[[], T]) -> T:
    return task()


def run_parallel(
    tasks: Sequence[Callable[[], T]],
    workers: int | None = None,
    while_waiting: Callable[[], None] | None = None,
    preload: Sequence[str] = (),
) -> list[T]:
    """Each task's result, in order. tasks: picklable callables without arguments (module-level
    functions or functools.partial of them). workers = 1 runs them here, after while_waiting;
    otherwise while_waiting runs in this process while the workers run the tasks."""
    workers = default_workers() if workers is None else max(1, int(workers))
    if workers == 1 or len(tasks) < 2:
        if while_waiting is not None:
            while_waiting()
        return [task() for task in tasks]
    with worker_pool(min(workers, len(tasks)), preload) as pool:
        futures = [pool.submit(_call, task) for task in tasks]
        if while_waiting is not None:
            while_waiting()
        return [future.result() for future in futures]
