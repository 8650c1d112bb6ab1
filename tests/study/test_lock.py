"""study/lock.py: one process per subject and per robot; a stale lock is recognised."""

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from session_process import OPERATOR, session_argv

from quadshake_cli.cli.exit_codes import exit_code_of
from quadshake_cli.study.errors import ResourceLocked
from quadshake_cli.study.lock import (
    ExclusiveLock,
    Holder,
    is_alive,
    me,
    process_start,
    robot_lock,
    subject_lock,
)

HOLD = (
    "import sys, time; from pathlib import Path; "
    "from quadshake_cli.study.lock import ExclusiveLock; "
    "lock = ExclusiveLock(Path(sys.argv[1]), 'subject 07').acquire(); "
    "print('held', flush=True); time.sleep(60)"
)


def _holder_process(path: Path) -> subprocess.Popen:
    proc = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(path)], stdout=subprocess.PIPE, text=True
    )
    assert proc.stdout.readline().strip() == "held"
    return proc


def test_a_second_holder_is_refused_naming_the_first_pid_and_start(tmp_path: Path):
    path = tmp_path / ".07.lock"
    proc = _holder_process(path)
    try:
        with pytest.raises(ResourceLocked) as refused:
            ExclusiveLock(path, "subject 07").acquire()
        message = str(refused.value)
        assert f"process {proc.pid} (started {process_start(proc.pid)})" in message
        assert "\n" not in message and exit_code_of(refused.value) == 5
    finally:
        proc.kill()
        proc.wait()
    # The kernel dropped the dead holder's flock: the next process takes the lock and says so.
    lock = ExclusiveLock(path, "subject 07").acquire()
    assert any(f"process {proc.pid}" in note and "taken over" in note for note in lock.notes)
    assert Holder.parse(path.read_text()) == me()
    lock.release()


def test_a_flock_kept_by_a_child_of_a_dead_holder_is_stale_and_taken_over(tmp_path: Path):
    """The holder forked a child (like the Go1 control process) that inherited the flock, then
    died: the lock names a dead PID, so it is stale, not obeyed forever."""
    path = tmp_path / "robot.lock"
    code = (
        "import os, sys, time; from pathlib import Path; "
        "from quadshake_cli.study.lock import ExclusiveLock; "
        "lock = ExclusiveLock(Path(sys.argv[1]), 'robot').acquire(); "
        "child = os.fork()\n"
        "if child == 0:\n    time.sleep(60); os._exit(0)\n"
        "print(child, flush=True); os._exit(0)"
    )
    proc = subprocess.Popen([sys.executable, "-c", code, str(path)], stdout=subprocess.PIPE)
    child = int(proc.stdout.readline())
    proc.wait()
    try:
        holder = Holder.parse(path.read_text())
        assert holder is not None and holder.pid == proc.pid and not is_alive(holder)
        lock = ExclusiveLock(path, "robot 127.0.0.1:8007").acquire()
        assert len(lock.notes) == 1 and f"stale lock of process {proc.pid}" in lock.notes[0]
        assert Holder.parse(path.read_text()).pid == os.getpid()
        lock.release()
    finally:
        os.kill(child, 9)


def test_a_recycled_pid_is_not_the_holder():
    assert is_alive(me())
    assert not is_alive(Holder(os.getpid(), "2001-01-01T00:00:00Z"))
    assert process_start(2**22 + 12345) is None


def test_release_lets_the_same_process_lock_again(tmp_path: Path):
    with subject_lock(tmp_path, "07") as first:
        assert first.notes == []
        with pytest.raises(ResourceLocked, match="subject 07 is in use by process"):
            subject_lock(tmp_path, "07").acquire()
    with subject_lock(tmp_path, "07"):
        pass


def test_robot_locks_are_per_address_and_shared_by_every_sessions_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("QUADSHAKE_LOCK_DIR", str(tmp_path))
    with robot_lock("127.0.0.1", 8007):
        with robot_lock("127.0.0.1", 8008):
            pass  # another robot
        with pytest.raises(ResourceLocked, match=r"robot 127\.0\.0\.1:8007 is in use"):
            robot_lock("127.0.0.1", 8007).acquire()


# --- through the CLI: `resume` twice while `start` runs ------------------------------------------

TINY = str(Path(__file__).resolve().parents[1] / "data" / "tiny.yaml")


@pytest.mark.slow
def test_start_and_two_resumes_of_one_subject_only_one_runs(tmp_path: Path):
    """The operator's start waits for T01's answer (holding the lock) while two resumes of the
    same subject are tried: both are refused with one line naming the start's process, exit 5."""
    start = subprocess.Popen(
        session_argv("start", "07", tmp_path, "--protocol", TINY, "--seed", "13", *OPERATOR),
        stdin=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    log = tmp_path / "07" / "events.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        if log.exists() and '"trial":"T01","slot":"B"' in log.read_text():
            break  # T01 performed: the start now waits for its answer
        time.sleep(0.05)
    resume = session_argv("resume", "07", tmp_path, "--virtual-subject", "6")
    others = [
        subprocess.run([*resume, "--no-input"], capture_output=True, text=True) for _ in range(2)
    ]
    start.communicate("a a h a\n", timeout=120)
    assert start.returncode == 0
    for other in others:
        assert other.returncode == 5
        lines = other.stderr.strip().splitlines()
        assert len(lines) == 1 and f"subject 07 is in use by process {start.pid}" in lines[0]
    kinds = [line.split('"type":"')[1].split('"')[0] for line in log.read_text().splitlines()]
    assert kinds.count("completed") == 1 and "resumed" not in kinds
    optimized = sorted(p.name for p in (tmp_path / "07" / "handshakes").glob("OPT*"))
    assert optimized == ["OPT.csv"]
