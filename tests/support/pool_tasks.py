"""Module-level tasks for tests/test_process_pool.py (a worker must import them by name)."""

from __future__ import annotations

import os
import threading

#: held by the test process while it starts workers, as a live screen's thread holds its lock
SCREEN_LOCK = threading.Lock()


def lock_is_free() -> bool:
    """In a worker: can this module's lock be taken? (A forked worker inherits it held.)"""
    got = SCREEN_LOCK.acquire(timeout=2.0)
    if got:
        SCREEN_LOCK.release()
    return got


def pid() -> int:
    return os.getpid()
