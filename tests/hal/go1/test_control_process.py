"""The control process: the session process may stall or die, the robot is safe either way.

Both processes of a real session run apart from the test: the emulator (`robot emulate`, its own
1 kHz clock) and a stand-in session process (session_script.py) whose Go1Robot starts the control
process. The test stalls (SIGSTOP) or kills (SIGKILL) the session process and judges what the
emulator saw, through its damping journal: behaviour, not timing (latencies are bounded
generously here; bench/bench_go1.py measures them).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from emulator_process import counters, read_journal, start_emulator, stop_emulator

pytestmark = pytest.mark.udp  # real time against 127.0.0.1: one at a time (tests/conftest.py)

HERE = Path(__file__).resolve().parent
TINY = HERE.parents[1] / "data" / "tiny.yaml"


def emulator(tmp_path: Path) -> tuple[subprocess.Popen, int, Path]:
    journal = tmp_path / "journal.jsonl"
    proc, port, status = start_emulator(
        "--subject-seed", "1", "--protocol", str(TINY), "--shake-s", "1.0",
        "--journal", str(journal),
    )  # fmt: skip
    assert "own 1 kHz clock" in status, status
    return proc, port, journal


def session(port: int, *args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, str(HERE / "session_script.py"), str(port), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def wait_line(proc: subprocess.Popen, prefix: str, timeout_s: float = 60.0) -> str:
    """Read the session's stdout until a line starting with prefix (the lines read before are
    dropped); fails when the session ends or the time is up."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            pytest.fail(f"session ended before {prefix!r}: {proc.stderr.read()[-2000:]}")
        if line.startswith(prefix):
            return line.strip()
    pytest.fail(f"no {prefix!r} within {timeout_s} s")


def gone(pid: int, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return True
        try:  # a zombie of ours? (the control process's parent is the killed session)
            with open(f"/proc/{pid}/stat") as fh:
                if fh.read().split()[2] == "Z":
                    return True
        except OSError:
            return True
        time.sleep(0.02)
    return False


@pytest.mark.slow
def test_session_killed_mid_handshake_the_control_process_damps_and_exits(tmp_path) -> None:
    emu, port, journal = emulator(tmp_path)
    try:
        s = session(port)
        control_pid = int(wait_line(s, "pid").split()[1])
        wait_line(s, "state shaking")
        killed_s = time.monotonic()
        s.send_signal(signal.SIGKILL)
        s.wait(10)
        assert gone(control_pid, 10.0), "the control process outlived its session by 10 s"
        time.sleep(0.3)
    finally:
        code, final = stop_emulator(emu)
    entries = read_journal(journal)
    assert entries and entries[-1]["damping"] is True  # the last commands were damping
    before = [e for e in entries if e["t_mono_s"] < killed_s]
    assert before and before[-1]["damping"] is False  # the robot was active when killed
    damped = [e for e in entries if e["t_mono_s"] >= killed_s and e["damping"]]
    latency_s = damped[0]["t_mono_s"] - killed_s
    # generous on a loaded machine; bench/bench_go1.py measures it (a few ms when idle)
    assert latency_s < 1.0
    counts = counters(final)
    assert counts["rejected"] == 0 and counts["beyond"] == 0


@pytest.mark.slow
def test_a_stalled_session_process_does_not_reach_the_robot(tmp_path) -> None:
    """SIGSTOP for 1 s while shaking: the control process keeps the handshake going, no damping,
    the handshake completes with its full shaking time."""
    emu, port, journal = emulator(tmp_path)
    try:
        s = session(port, "--handshakes", "2")
        wait_line(s, "state shaking")
        s.send_signal(signal.SIGSTOP)
        time.sleep(1.0)
        s.send_signal(signal.SIGCONT)
        first = wait_line(s, "done")
        second = wait_line(s, "done")
        assert s.wait(30) == 0
    finally:
        code, final = stop_emulator(emu)
    entries, final = read_journal(journal), counters(final)
    for line in (first, second):
        _, shaking_s, fault = line.split(maxsplit=2)
        assert float(shaking_s) == pytest.approx(1.0, abs=0.002) and fault == "None"
    # active once (after the start), damping only at the end (close): never in between
    assert [e["damping"] for e in entries] == [True, False, True]
    assert final["beyond"] == 0


def test_realtime_report_is_one_line_and_never_raises() -> None:
    """In a process of its own (it changes the scheduler, locks memory, freezes the GC)."""
    code = (
        "import gc; from quadshake_cli.hal.go1.control_process import ask_realtime; "
        "print(ask_realtime(enabled=True)); print(gc.isenabled()); "
        "print(ask_realtime(enabled=False))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True
    ).stdout.splitlines()
    assert len(out) == 3
    asked, gc_enabled, not_asked = out
    assert asked.startswith("control process: ") and "SCHED_FIFO" in asked
    assert "mlockall" in asked and "gc frozen" in asked
    # granted (root, CAP_SYS_NICE) or refused with the reason: either way one line, no exception
    assert ("SCHED_FIFO 50" in asked) != ("SCHED_FIFO refused" in asked)
    assert gc_enabled == "False"
    assert "real-time not asked for" in not_asked


def test_handshakes_record_into_buffers_allocated_before_the_loop() -> None:
    """A handshake's behaviour takes a buffer allocated when the control process started, emptied,
    the two in turn; none is allocated inside the loop (with mlockall a minute's buffer took
    8–11 ms to allocate, the interpreter held, against a 20 ms watchdog)."""
    from quadshake_cli.hal.go1.control_process import HandshakeSpec, RecordingBuffers, _build
    from quadshake_cli.handshake.params import Handshake
    from quadshake_cli.handshake.settings import ControllerSettings, GraspSettings

    controller = ControllerSettings()
    buffers = RecordingBuffers(seconds=2.0, rate_hz=1000.0)
    first, second = buffers.buffers
    spec = HandshakeSpec(
        Handshake(amplitude_cm=5.0, frequency_hz=2.0, stiffness=115.0, duration_s=1.0),
        (0.16, -0.08, -0.2), (0.0, 0.8, -1.6) * 4, 100.0, 2.0, GraspSettings(), 0.3, 60.0,
    )  # fmt: skip
    taken = [_build(spec, controller, 1000.0, buffers).buffer for _ in range(3)]
    assert taken[0] is first and taken[1] is second and taken[2] is first
    first.append(0.0, 0, *([(0.0, 0.0, 0.0)] * 6), 0.0, 0.0, 0.0)
    first.stamp(7, 0.5)
    assert buffers.take() is second and buffers.take() is first and first.n == 0  # emptied
    assert first.recording(None).clock is None  # a cleared buffer forgets its stamps
    assert first.capacity == 2000  # 2 s at 1 kHz, allocated once
