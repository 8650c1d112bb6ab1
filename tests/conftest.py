"""How the suite shares the machine: in parallel, with the real-time tests one at a time.

pyproject.toml runs the suite in worker processes (pytest-xdist, ``-n 5 --dist loadgroup``) so
that a loaded 2-core machine still finishes it in minutes. Two rules place the tests:

- the tests of one file run in one worker, so a module's fixtures are built once;
- the tests marked ``udp`` (a Go1 over real UDP sockets on 127.0.0.1: the emulator process, the
  1 kHz control process) all run in one worker, one after another. Each of those processes asks
  for SCHED_FIFO on one pinned CPU where the machine allows it; two sessions at once would share
  that CPU and starve each other's loops.
"""

from __future__ import annotations

import pytest

UDP_GROUP = "realtime-udp"


def xdist_group_of(item: pytest.Item) -> str:
    """The worker group of a test: the real-time UDP group, or its file."""
    if item.get_closest_marker("udp") is not None:
        return UDP_GROUP
    return item.nodeid.split("::", 1)[0]


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        item.add_marker(pytest.mark.xdist_group(xdist_group_of(item)))
