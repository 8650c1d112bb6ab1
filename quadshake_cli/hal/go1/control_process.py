"""The Go1 control process: the 1 kHz loop in a process of its own, spoken to through one pipe.

The session process (screen, learner, garbage collector) may stall for a second or die: the loop
that reads LowState, runs the safety layer and the handshake core, and sends LowCmd does not live
there. ``ControlProcess`` (session side) starts ``python -m quadshake_cli.hal.go1.control_process``
(a fresh interpreter that imports nothing of the session's ``__main__``) and talks to it through
a socket pair wrapped as a ``multiprocessing`` Connection; the first message is the ControlConfig,
then small messages only:

session → control  ``("run", id, spec)`` a behaviour (GlideSpec, PawHoldSpec, HandshakeSpec);
                   ``("arm_position", bool)``; ``("tilt_reference", (roll, pitch) | None)``;
                   ``("trip", reason)`` damp now (latched); ``("close",)`` damp and end.
control → session  ``("ready", realtime_line)`` socket bound; ``("status", Status)`` ~20 Hz;
                   ``("event", id, state)`` a handshake state change; ``("done", id, result)``;
                   ``("error", message)`` the process could not start its link.

Inside the control process the loop owns the main thread; two helper threads only move bytes
(one receives, one sends), so a session that stops reading never blocks a tick: what the loop
has to say goes into a queue, pickled and written by the sender thread. When the pipe reports
end-of-file (the session process died, even by kill -9) or the parent changes, the safety layer
trips, damping goes out for ``exit_damping_s`` and the process exits. SIGINT/SIGTERM/SIGHUP sent
to it trip to damping too.

Real-time scheduling is *asked for*, never needed for safety (:func:`ask_realtime`): SCHED_FIFO,
mlockall, a pinned CPU (only with SCHED_FIFO: without priority, pinning only takes the scheduler's
freedom away), and the garbage collector frozen and disabled inside the loop. What was granted is
one line, sent with ``ready`` (the operator's screen and the recordings' meta show it).
"""

from __future__ import annotations

import contextlib
import gc
import os
import queue
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from quadshake_cli.hal.go1.link import LinkError, LinkStats, RobotAddress, UdpLink
from quadshake_cli.hal.go1.safety import GuardSettings, Safety, SafetyLimits
from quadshake_cli.hal.go1.wire import LowState
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.handshake.settings import ControllerSettings, GraspSettings

FIFO_PRIORITY = 50  # SCHED_FIFO priority asked for (1–99); below the kernel's IRQ threads
STATUS_PERIOD_S = 0.05  # s between status messages to the session process
PARENT_CHECK_PERIOD_S = 0.01  # s between checks that the session process is still our parent
SWITCH_INTERVAL_S = 0.0002  # s, the interpreter's thread switch interval in the control process
CLOSE_DAMPING_S = 0.02  # s of damping sent after the session asked to close


# ------------------------------------------------------------------------------ what is sent


RECORDING_MARGIN_S = 20.0  # s recorded beyond the grasp timeout: the shake (≤ 10 s) and the return


def recording_seconds(grasp_timeout_s: float) -> float:
    """s of recording a handshake may need: the wait for the grasp, the shake and the way back."""
    return grasp_timeout_s + RECORDING_MARGIN_S


@dataclass(frozen=True)
class ControlConfig:
    """Everything the control process needs to open the link and run the loop (picklable).

    rate_hz: 1000 or 500; realtime: ask for real-time scheduling; cpu: CPU to pin to under
    SCHED_FIFO (None: the last one); exit_damping_s: s of damping sent after the session process
    is gone or asked to close, before the process exits; raw_log_path: where the raw log of
    every tick goes (rawlog.py; None: no raw log); recording_s: s of recording the process
    allocates before its loop starts (two buffers, used in turn; a longer handshake grows one).
    """

    address: RobotAddress
    limits: SafetyLimits
    guards: GuardSettings
    controller: ControllerSettings
    local_host: str = ""
    local_port: int = 0
    encrypt_crc: bool = False
    realtime: bool = True
    cpu: int | None = None
    exit_damping_s: float = 0.5
    raw_log_path: str | None = None
    recording_s: float = recording_seconds(60.0)  # s; 60 s: Go1Robot's default grasp timeout


@dataclass(frozen=True)
class GlideSpec:
    """A Glide (behaviours.py): joint targets start → end (rad) over duration_s, Kp/Kd ramped."""

    start: tuple[float, ...] | None
    end: tuple[float, ...]
    duration_s: float
    kp: float
    kd: float
    ramp_s: float = 0.0


@dataclass(frozen=True)
class PawHoldSpec:
    """Hold the paw at p_nom (m, leg frame) under the Cartesian PD for hold_s (s)."""

    p_nom: tuple[float, float, float]
    support: tuple[float, ...]
    kp: float
    kd: float
    hold_s: float


@dataclass(frozen=True)
class HandshakeSpec:
    """One handshake: wait for the grasp (up to timeout_s), shake, return (return_s)."""

    handshake: Handshake
    p_nom: tuple[float, float, float]
    support: tuple[float, ...]
    kp: float
    kd: float
    grasp: GraspSettings
    return_s: float
    timeout_s: float


@dataclass(frozen=True)
class Status:
    """The control process's state as last reported. fault: the latched reason (None: none);
    state: the newest LowState (None before the first); link: the link's counters; timing: the
    loop's LoopStats.summary; host_s: time.monotonic() in the control process when sent."""

    fault: str | None
    state: LowState | None
    link: LinkStats
    timing: dict[str, float]
    host_s: float


@dataclass
class HandshakeResult:
    """What a finished HandshakeSpec hands back: the recording, grasp time, timeout flag."""

    recording: object
    grasp_s: float | None
    timed_out: bool
    link: dict = field(default_factory=dict)


# ------------------------------------------------------------------------ real-time scheduling


def ask_realtime(
    enabled: bool = True, cpu: int | None = None, priority: int = FIFO_PRIORITY,
    who: str = "control process",
) -> str:  # fmt: skip
    """Ask the OS for what a 1 kHz loop likes; one line saying what was granted.

    cpu: the CPU to pin to under SCHED_FIFO (None: the last one); priority: SCHED_FIFO's (1–99).
    Nothing here is needed for safety: a refusal is reported, never raised.
    """
    parts: list[str] = []
    fifo = False
    if not enabled:
        parts.append("real-time not asked for")
    else:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
            fifo = True
            parts.append(f"SCHED_FIFO {priority}")
        except (AttributeError, PermissionError, OSError) as exc:
            parts.append(f"SCHED_FIFO refused ({type(exc).__name__})")
        parts.append("mlockall" if _mlockall() else "mlockall refused")
        if fifo and hasattr(os, "sched_setaffinity"):
            cpus = sorted(os.sched_getaffinity(0))
            target = cpus[-1] if cpu is None else cpu
            try:
                os.sched_setaffinity(0, {target})
                parts.append(f"pinned to CPU {target}")
            except OSError as exc:
                parts.append(f"CPU pin refused ({type(exc).__name__})")
        else:
            parts.append("not pinned")
    gc.collect()
    gc.freeze()
    gc.disable()
    parts.append("gc frozen")
    return f"{who}: " + ", ".join(parts)


def _mlockall() -> bool:
    """mlockall(MCL_CURRENT | MCL_FUTURE) through libc; False when refused or unavailable."""
    try:
        import ctypes
        import ctypes.util

        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        return libc.mlockall(3) == 0
    except (OSError, AttributeError):
        return False


# --------------------------------------------------------------------- the control process side


class RecordingBuffers:
    """The handshakes' recording buffers, allocated once before the loop starts, used in turn.

    Allocating one per handshake inside the loop would stall it: with mlockall every page of a
    minute's buffer (≈ 15 MB) is locked in at allocation, 8–11 ms with the interpreter held (the
    watchdog is 20 ms). Two, in turn: the previous handshake's rows are still being copied into its
    result by the sending thread while the next one starts."""

    def __init__(self, seconds: float, rate_hz: float, count: int = 2) -> None:
        from quadshake_cli.hal.recording import RecordingBuffer

        rows = max(1, round(seconds * rate_hz))
        self.buffers = [RecordingBuffer(rows, rate_hz, realtime=True) for _ in range(count)]
        self._next = 0

    def take(self):
        """The next buffer, emptied."""
        buffer = self.buffers[self._next]
        self._next = (self._next + 1) % len(self.buffers)
        buffer.clear()
        return buffer


def _build(spec, controller: ControllerSettings, rate_hz: float, buffers: RecordingBuffers):
    """The behaviour (behaviours.py) a spec describes (a handshake records into ``buffers``)."""
    from quadshake_cli.hal.go1.behaviours import Glide, PawBehaviour

    if isinstance(spec, GlideSpec):
        return Glide(spec.start, spec.end, spec.duration_s, spec.kp, spec.kd, spec.ramp_s)
    if isinstance(spec, PawHoldSpec):
        return PawBehaviour(
            controller, spec.p_nom, spec.support, spec.kp, spec.kd, hold_s=spec.hold_s
        )
    if isinstance(spec, HandshakeSpec):
        from quadshake_cli.handshake.state_machine import HandshakeStateMachine

        sm = HandshakeStateMachine(
            spec.handshake, spec.p_nom, controller, spec.grasp, spec.return_s
        )
        return PawBehaviour(
            controller, spec.p_nom, spec.support, spec.kp, spec.kd, machine=sm,
            buffer=buffers.take(),
            timeout_s=spec.timeout_s,
        )  # fmt: skip
    raise TypeError(f"unknown behaviour spec {type(spec).__name__}")


class _Channel:
    """The control process's end of the pipe: a receiving thread and a sending thread.

    ``inbox`` holds what arrived; ``put`` queues a message (or a callable making one, run in the
    sending thread so that the loop never pickles a recording); ``gone`` is set on end-of-file.
    """

    def __init__(self, conn) -> None:
        self.conn = conn
        self.inbox: queue.SimpleQueue = queue.SimpleQueue()
        self.outbox: queue.SimpleQueue = queue.SimpleQueue()
        self.gone = threading.Event()
        threading.Thread(target=self._receive, name="go1-control-rx", daemon=True).start()
        self._sender = threading.Thread(target=self._send, name="go1-control-tx", daemon=True)
        self._sender.start()

    def _receive(self) -> None:
        try:
            while True:
                self.inbox.put(self.conn.recv())
        except (EOFError, OSError):
            self.gone.set()
        except Exception:  # noqa: BLE001 - an unreadable message: treat the session as gone
            self.gone.set()

    def _send(self) -> None:
        while True:
            msg = self.outbox.get()
            if msg is None:
                return
            try:
                self.conn.send(msg() if callable(msg) else msg)
            except (OSError, ValueError, EOFError):
                self.gone.set()
                return

    def put(self, msg) -> None:
        self.outbox.put(msg)

    def flush(self, timeout_s: float = 1.0) -> None:
        """Send what is queued, then stop the sending thread (at most timeout_s)."""
        self.outbox.put(None)
        self._sender.join(timeout_s)


class _Supervisor:
    """Runs once per tick (ControlLoop.run's ``between``): messages in, reports out, and the
    checks that the session process is still there."""

    def __init__(
        self, loop, channel: _Channel, config: ControlConfig, stop_flag, raw_log=None
    ) -> None:
        self.loop, self.channel, self.config = loop, channel, config
        self.raw_log = raw_log
        self.buffers = RecordingBuffers(config.recording_s, loop.rate_hz)  # before the loop runs
        self._last_tick_s: float | None = None
        self.stop_flag = stop_flag  # list: [reason] once the process should end
        self.ppid = os.getppid()
        self.current: tuple[int, object] | None = None
        self.reported_done = False
        self.next_status_s = 0.0
        self.next_parent_s = 0.0
        self.ending_at: float | None = None

    def status(self, full: bool = False) -> Status:
        """The status; full: with the loop's timing percentiles (a few ms of numpy)."""
        loop = self.loop
        st = loop.stats
        timing = (
            st.summary(loop.period_s)
            if full
            else {
                "ticks": float(st.ticks),
                "missed": float(st.missed),
                "no_reply": float(st.no_reply),
            }
        )
        return Status(
            loop.safety.fault,
            loop.link.last_state,
            LinkStats(**vars(loop.link.stats)),
            timing,
            time.monotonic(),
        )

    def _handle(self, msg) -> None:
        kind = msg[0]
        loop = self.loop
        if kind == "run":
            _, ident, spec = msg
            behaviour = _build(spec, self.config.controller, loop.rate_hz, self.buffers)
            self.current = (ident, behaviour)
            self.reported_done = False
            loop.set_behaviour(behaviour)
        elif kind == "arm_position":
            loop.safety.arm_position_protect(bool(msg[1]))
        elif kind == "tilt_reference":
            if msg[1] is None:
                loop.safety.tilt.clear_reference()
            else:
                loop.safety.tilt.set_reference(*msg[1])
        elif kind == "trip":
            loop.safety.trip(str(msg[1]))
        elif kind == "timing":
            self.channel.put(lambda: ("timing", msg[1], self.status(full=True).timing))
        elif kind == "close":
            loop.set_behaviour(None)
            self.end("closed", CLOSE_DAMPING_S)

    def end(self, reason: str, damping_s: float) -> None:
        """Damp for damping_s (s), then end the loop."""
        if self.ending_at is None:
            self.stop_flag.append(reason)
            self.ending_at = time.monotonic() + damping_s

    def __call__(self) -> None:
        channel, loop = self.channel, self.loop
        if self.raw_log is not None and loop.last_sent is not None:
            t = loop.last_tick_s
            period = 0.0 if self._last_tick_s is None else t - self._last_tick_s
            self._last_tick_s = t
            self.raw_log.add(
                t - loop.t0_s, period, loop.last_new, loop.safety.fault is not None, loop.link.last_state,
                loop.last_sent,
            )  # fmt: skip
        while True:
            try:
                msg = channel.inbox.get_nowait()
            except queue.Empty:
                break
            self._handle(msg)
        now = time.monotonic()
        if now >= self.next_parent_s:
            self.next_parent_s = now + PARENT_CHECK_PERIOD_S
            if channel.gone.is_set() or os.getppid() != self.ppid:
                loop.safety.trip("the session process is gone")
                loop.set_behaviour(None)
                self.end("session process gone", self.config.exit_damping_s)
        if self.current is not None:
            self._report_behaviour()
        if now >= self.next_status_s:
            self.next_status_s = now + STATUS_PERIOD_S
            channel.put(lambda: ("status", self.status()))
        if self.ending_at is not None and now >= self.ending_at:
            loop.request_stop(damping_ticks=1)

    def _report_behaviour(self) -> None:
        ident, behaviour = self.current  # type: ignore[misc]
        events = getattr(behaviour, "events", None)
        if events is not None:
            while True:
                try:
                    name = events.get_nowait()
                except queue.Empty:
                    break
                self.channel.put(("event", ident, name))
        if self.reported_done or not behaviour.done.is_set():
            return
        self.reported_done = True
        buffer = getattr(behaviour, "buffer", None)
        if buffer is None:
            self.channel.put(("done", ident, None))
            return
        machine, link = behaviour.machine, self.loop.link

        def result() -> tuple:
            grasp_s = machine.grasp_s
            meta_link = {**vars(link.stats), "dropped": link.stats.dropped}
            recording = buffer.recording(grasp_s, {})
            return (
                "done",
                ident,
                HandshakeResult(recording, grasp_s, behaviour.timed_out, meta_link),
            )

        self.channel.put(result)


def control_main(conn, config: ControlConfig) -> None:
    """The control process's body (multiprocessing target): open the link, run the loop until
    closed or orphaned, damp, exit."""
    from quadshake_cli.hal.go1 import behaviours  # noqa: F401 - imported now, not inside a tick
    from quadshake_cli.hal.go1.loop import ControlLoop
    from quadshake_cli.hal.recording import RecordingBuffer  # noqa: F401
    from quadshake_cli.handshake.state_machine import HandshakeStateMachine  # noqa: F401

    stop_flag: list[str] = []
    try:
        link = UdpLink(
            config.address, config.local_port, config.local_host, config.encrypt_crc,
            time.perf_counter,
        )  # fmt: skip
    except LinkError as exc:
        with contextlib.suppress(OSError):
            conn.send(("error", str(exc)))
        return
    safety = Safety(config.limits, config.guards, time.perf_counter)
    loop = ControlLoop(link, safety, config.controller.rate_hz, time.perf_counter)
    # before any helper thread exists: threads inherit the scheduling policy and the CPU, so a
    # helper holding the interpreter is never preempted by an ordinary process while the loop
    # waits for it (a priority inversion through the GIL)
    line = ask_realtime(config.realtime, config.cpu)
    channel = _Channel(conn)
    raw_log = None
    if config.raw_log_path:
        from quadshake_cli.hal.go1.rawlog import RawLog

        raw_log = RawLog(config.raw_log_path)
    supervisor = _Supervisor(loop, channel, config, stop_flag, raw_log)

    def on_signal(signum: int, _frame) -> None:
        safety.trip(f"{signal.Signals(signum).name} to the control process")
        loop.set_behaviour(None)

    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, on_signal)
    # the loop thread gets the interpreter back within 0.2 ms when a helper thread holds it
    sys.setswitchinterval(SWITCH_INTERVAL_S)
    channel.put(("ready", line, link.local_address))
    try:
        loop.run(between=supervisor)
    finally:
        link.close()
        if raw_log is not None:
            raw_log.close()
        channel.put(("status", supervisor.status(full=True)))
        channel.flush()


# --------------------------------------------------------------------------- the session side


class ControlProcessGone(RuntimeError):
    """The control process is not there (it never started, or it ended)."""


class ControlProcess:
    """The session side: start the control process, send it behaviours, mirror its status.

    Nothing here blocks the control process: a receiving thread keeps ``status``, the
    behaviours' events and results; the methods that wait do so on this side only.
    """

    def __init__(self, config: ControlConfig) -> None:
        self.config = config
        self.status: Status | None = None
        self.realtime: str = ""
        self.local_address: tuple[str, int] | None = None
        self.error: str | None = None
        self._ready = threading.Event()
        self._ended = threading.Event()
        self._done: dict[int, threading.Event] = {}
        self._results: dict[int, object] = {}
        self._events: dict[int, queue.SimpleQueue] = {}
        self._next_id = 0
        self._lock = threading.Lock()
        self._proc = None
        self._conn = None

    # -- lifecycle
    def start(self, timeout_s: float = 30.0) -> None:
        """Start the process and wait (at most timeout_s) until its socket is bound."""
        import socket
        import subprocess
        import sys
        from multiprocessing.connection import Connection
        from pathlib import Path

        ours, theirs = socket.socketpair()
        package_root = str(Path(__file__).resolve().parents[3])
        path = os.pathsep.join(p for p in (package_root, os.environ.get("PYTHONPATH")) if p)
        try:
            self._proc = subprocess.Popen(
                [sys.executable, "-m", __name__, str(theirs.fileno())],
                pass_fds=(theirs.fileno(),),
                stdin=subprocess.DEVNULL,
                env={**os.environ, "PYTHONPATH": path},
            )
        finally:
            theirs.close()
        self._conn = Connection(ours.detach())
        self.send("config", self.config)
        threading.Thread(target=self._receive, name="go1-session-rx", daemon=True).start()
        deadline = time.monotonic() + timeout_s
        while not self._ready.wait(0.01):
            if self._ended.is_set() or time.monotonic() > deadline:
                self.close(0.5)
                raise ControlProcessGone(self.error or "the control process did not start")

    @property
    def pid(self) -> int | None:
        return None if self._proc is None else self._proc.pid

    @property
    def alive(self) -> bool:
        return self._proc is not None and self._proc.poll() is None and not self._ended.is_set()

    def _receive(self) -> None:
        conn = self._conn
        try:
            while True:
                msg = conn.recv()
                kind = msg[0]
                if kind == "status":
                    self.status = msg[1]
                elif kind == "ready":
                    self.realtime, self.local_address = msg[1], msg[2]
                    self._ready.set()
                elif kind == "event":
                    self._queue(msg[1]).put(msg[2])
                elif kind == "done":
                    self._results[msg[1]] = msg[2]
                    self._event(msg[1]).set()
                elif kind == "error":
                    self.error = msg[1]
                elif kind == "timing":
                    self._results[msg[1]] = msg[2]
                    self._event(msg[1]).set()
        except (EOFError, OSError, TypeError):
            pass
        finally:
            self._ended.set()

    def _event(self, ident: int) -> threading.Event:
        with self._lock:
            return self._done.setdefault(ident, threading.Event())

    def _queue(self, ident: int) -> queue.SimpleQueue:
        with self._lock:
            return self._events.setdefault(ident, queue.SimpleQueue())

    def send(self, *msg) -> None:
        """Send one message; ControlProcessGone when the process is not there."""
        if self._conn is None or (self._ended.is_set() and msg[0] != "config"):
            raise ControlProcessGone("the control process has ended")
        try:
            with self._lock:
                self._conn.send(msg)
        except (OSError, ValueError) as exc:
            raise ControlProcessGone(f"the control process is unreachable: {exc}") from exc

    def run(self, spec) -> int:
        """Start a behaviour; its id (for ``done``, ``result``, ``events``)."""
        with self._lock:
            self._next_id += 1
            ident = self._next_id
        self._event(ident)
        self._queue(ident)
        self.send("run", ident, spec)
        return ident

    def done(self, ident: int) -> threading.Event:
        return self._event(ident)

    def result(self, ident: int):
        return self._results.pop(ident, None)

    def events(self, ident: int) -> list[str]:
        """The state changes reported for behaviour ident since the last call."""
        out, q = [], self._queue(ident)
        while True:
            try:
                out.append(q.get_nowait())
            except queue.Empty:
                return out

    def timing(self, timeout_s: float = 2.0) -> dict[str, float]:
        """The loop's timing summary (LoopStats.summary), asked of the control process; the
        last reported one when it does not answer within timeout_s (or has ended)."""
        with self._lock:
            self._next_id += 1
            ident = self._next_id
        done = self._event(ident)
        with contextlib.suppress(ControlProcessGone):
            self.send("timing", ident)
            if done.wait(timeout_s):
                return dict(self._results.pop(ident))
        return {} if self.status is None else dict(self.status.timing)

    @property
    def fault(self) -> str | None:
        return None if self.status is None else self.status.fault

    @property
    def last_state(self) -> LowState | None:
        return None if self.status is None else self.status.state

    def wait_status(self, predicate: Callable[[Status], bool], timeout_s: float) -> bool:
        """Wait (≤ timeout_s) for a status satisfying predicate; whether one came."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            s = self.status
            if s is not None and predicate(s):
                return True
            if self._ended.is_set():
                return False
            time.sleep(0.005)
        return False

    def close(self, timeout_s: float = 3.0) -> None:
        """Ask for damping and the end; wait for the process (terminate it if it hangs)."""
        proc = self._proc
        if proc is None:
            return
        with contextlib.suppress(ControlProcessGone):
            self.send("close")
        import subprocess

        try:
            proc.wait(timeout_s + self.config.exit_damping_s)
        except subprocess.TimeoutExpired:  # pragma: no cover - hung: SIGTERM damps it too
            proc.terminate()
            with contextlib.suppress(subprocess.TimeoutExpired):
                proc.wait(1.0)
        if self._conn is not None:
            self._conn.close()
        self._ended.wait(1.0)
        self._proc = None


def _main(argv: list[str]) -> int:
    """``python -m quadshake_cli.hal.go1.control_process FD``: FD is this end of the socket pair;
    the first message on it is the ControlConfig."""
    from multiprocessing.connection import Connection

    conn = Connection(int(argv[1]))
    try:
        kind, config = conn.recv()
    except (EOFError, OSError, ValueError):
        return 1
    if kind != "config" or not isinstance(config, ControlConfig):
        return 1
    control_main(conn, config)
    return 0


if __name__ == "__main__":
    import sys

    # run the package's module, not this __main__ copy: the pickled specs name its classes
    from quadshake_cli.hal.go1 import control_process

    sys.exit(control_process._main(sys.argv))
