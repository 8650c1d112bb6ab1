import ast
import functools
import os
from pathlib import Path

from quadshake_cli.process_pool import run_parallel, start_method, worker_pool

ROOT = Path(__file__).resolve().parents[1]


def test_a_worker_inherits_no_lock_the_caller_holds() -> None:
    # A thread of the caller (a live screen, a Dask client) may hold a lock when the pool starts
    # its workers; a forked worker would inherit it held and wait forever on it.
    from support import pool_tasks

    with pool_tasks.SCREEN_LOCK:
        free = run_parallel([pool_tasks.lock_is_free, pool_tasks.lock_is_free], workers=2)
    assert free == [True, True]


def test_results_keep_their_order_and_run_in_other_processes() -> None:
    tasks = [functools.partial(pow, 2, k) for k in range(6)] + [os.getpid]
    out = run_parallel(tasks, workers=2)
    assert out[:6] == [1, 2, 4, 8, 16, 32]
    assert out[6] != os.getpid()


def test_the_start_method_is_one_that_copies_no_thread_state() -> None:
    assert start_method() in ("forkserver", "spawn")


def test_every_process_pool_is_this_one() -> None:
    # no module but process_pool makes a ProcessPoolExecutor or chooses a start method
    found = []
    for path in sorted((ROOT / "quadshake_cli").rglob("*.py")):
        if path.name == "process_pool.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            name = getattr(node, "id", None) or getattr(node, "attr", None)
            if name in ("ProcessPoolExecutor", "get_context", "set_start_method"):
                found.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert found == []
    with worker_pool(1) as pool:  # the one factory both the analysis and a study's subjects use
        assert pool.submit(os.getpid).result() != os.getpid()
