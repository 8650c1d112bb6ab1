"""A Go1 on loopback: answers Unitree's low-level UDP protocol from a simulated robot.

``Go1Emulator`` binds a UDP port (127.0.0.1:8007 by default), validates every LowCmd (length,
head, level flag, CRC, bms.off), applies it to a *plant* (plant.py) for one control period and
answers one LowState from the same socket to the sender, as the real robot's board does. Fault
injection: drop rate, delay and jitter, corrupted CRCs, truncated packets, silence after N answers.
"""

from __future__ import annotations

import heapq
import math
import select
import socket
import threading
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from quadshake_cli.hal.emulator.motor import MotorModel
from quadshake_cli.hal.emulator.plant import HandTiming, Plant, PyBulletPlant
from quadshake_cli.hal.go1.safety import SafetyLimits, violations
from quadshake_cli.hal.go1.wire import (
    LOW_STATE_LENGTH,
    MODE_SERVO,
    N_JOINTS,
    BadCrc,
    LowCmd,
    LowState,
    WireError,
    decode_low_cmd,
    encode_low_state,
)
from quadshake_cli.seeds import EmulatorPurpose, generator

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8007
EMULATOR_PRIORITY = 40  # SCHED_FIFO priority the emulator asks for (the control process: 50)


@dataclass(frozen=True)
class Faults:
    """drop_rate: share of answers not sent; delay_s / jitter_s: s added to every answer (jitter
    uniform in [0, jitter_s]); corrupt_rate: share sent with a broken CRC; truncate_rate: share
    cut short; silence_after: stop answering after this many answers (None = never)."""

    drop_rate: float = 0.0
    delay_s: float = 0.0
    jitter_s: float = 0.0
    corrupt_rate: float = 0.0
    truncate_rate: float = 0.0
    silence_after: int | None = None

    def __post_init__(self) -> None:
        for name in ("drop_rate", "corrupt_rate", "truncate_rate"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must lie in [0, 1]")
        if self.delay_s < 0 or self.jitter_s < 0:
            raise ValueError("delay and jitter must be ≥ 0 s")


@dataclass
class EmulatorStats:
    """received: datagrams; rejected: invalid LowCmds (not applied); answered: LowStates sent;
    dropped / corrupted / truncated: fault injection; limit_violations: valid LowCmds that break
    the safety limits (applied anyway, as a robot would); silenced: not answered after N;
    missed_periods: periods of the real-time clock the emulator itself overran."""

    received: int = 0
    rejected: int = 0
    applied: int = 0
    answered: int = 0
    dropped: int = 0
    corrupted: int = 0
    truncated: int = 0
    limit_violations: int = 0
    silenced: int = 0
    missed_periods: int = 0


class Go1Emulator:
    """The UDP side. plant: the simulated robot; host/port: where to listen; faults: injection;
    rng: randomness of the faults; limits: what counts as a limit violation; journal: a text file
    that gets one JSON line ({"t_mono_s", "damping", "received", "answered"}) each time the
    commands switch between damping and not, and one ({"silence": true, ...}) when the injected
    silence begins (time.monotonic(): comparable across processes on one machine).

    Two ways to serve: ``serve`` (lock-step: one physics step per command received, the
    plant stands still while no command comes) and ``serve_realtime`` (the robot's own clock).
    """

    def __init__(
        self,
        plant: Plant,
        host: str = DEFAULT_HOST,
        port: int = DEFAULT_PORT,
        faults: Faults | None = None,
        rng: np.random.Generator | None = None,
        limits: SafetyLimits | None = None,
        accept_encrypted_crc: bool = True,
        journal=None,
    ) -> None:
        self.plant = plant
        self.journal = journal  # a text file: one JSON line per damping on/off change
        self._damping: bool | None = None
        self._driven = False  # a first command other than damping arrived
        self.realtime = ""  # what real-time scheduling the serving process got (run_emulator)
        self.faults = faults or Faults()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.limits = limits or SafetyLimits.go1()
        self.accept_encrypted_crc = accept_encrypted_crc
        self.stats = EmulatorStats()
        self.last_cmd: LowCmd | None = None
        self.last_state: LowState | None = None
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            sock.bind((host, port))
        except OSError:
            sock.close()
            raise
        sock.setblocking(False)
        self._sock = sock
        self._pending: list[tuple[float, int, bytes, tuple[str, int]]] = []
        self._seq = 0
        self._running = threading.Event()
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()

    @property
    def address(self) -> tuple[str, int]:
        return self._sock.getsockname()

    # -- one datagram ---------------------------------------------------------------------------
    def _decode(self, data: bytes) -> LowCmd:
        try:
            return decode_low_cmd(data)
        except BadCrc:
            if not self.accept_encrypted_crc:
                raise
            return decode_low_cmd(data, encrypt_crc=True)

    def accept(self, data: bytes) -> LowCmd | None:
        """Validate one datagram: the LowCmd, or None (counted as rejected)."""
        st = self.stats
        st.received += 1
        try:
            cmd = self._decode(data)
        except WireError:
            st.rejected += 1
            return None
        if violations(cmd, self.limits):
            st.limit_violations += 1
        self._note_damping(cmd)
        return cmd

    def _note_damping(self, cmd: LowCmd) -> None:
        """Journal each change between damping (all 12 leg motors in mode 0x00) and not."""
        damping = all(cmd.motors[i].mode != MODE_SERVO for i in range(N_JOINTS))
        if damping != self._damping:
            self._damping = damping
            self._journal({"damping": damping})

    def _journal(self, record: dict) -> None:
        """One JSON line in the journal: record + t_mono_s (time.monotonic()) and counters."""
        if self.journal is None:
            return
        import json
        import time

        st = self.stats
        record = {"t_mono_s": time.monotonic(), **record, "received": st.received,
                  "answered": st.answered}  # fmt: skip
        self.journal.write(json.dumps(record) + "\n")
        self.journal.flush()

    def handle(self, data: bytes, source: tuple[str, int], now_s: float) -> None:
        """Validate, apply and answer one datagram (the reply may be queued for later)."""
        cmd = self.accept(data)
        if cmd is None:
            return
        with self._lock:
            state = self.plant.apply(cmd)
        self.stats.applied += 1
        self.last_cmd, self.last_state = cmd, state
        self.answer(state, source, now_s)

    def answer(self, state: LowState, source: tuple[str, int], now_s: float) -> None:
        """Send one LowState to source through the fault injection (maybe later, maybe never)."""
        st, faults, rng = self.stats, self.faults, self.rng
        if faults.silence_after is not None and st.answered >= faults.silence_after:
            if st.silenced == 0:
                self._journal({"silence": True})
            st.silenced += 1
            return
        if faults.drop_rate and rng.random() < faults.drop_rate:
            st.dropped += 1
            return
        packet = encode_low_state(state)
        if faults.corrupt_rate and rng.random() < faults.corrupt_rate:
            b = bytearray(packet)
            b[int(rng.integers(22, 800))] ^= 0x5A
            packet = bytes(b)
            st.corrupted += 1
        if faults.truncate_rate and rng.random() < faults.truncate_rate:
            packet = packet[: int(rng.integers(1, LOW_STATE_LENGTH))]
            st.truncated += 1
        delay = faults.delay_s + (faults.jitter_s * rng.random() if faults.jitter_s else 0.0)
        if delay <= 0.0:
            self._send(packet, source)
        else:
            self._seq += 1
            heapq.heappush(self._pending, (now_s + delay, self._seq, packet, source))

    def _send(self, packet: bytes, to: tuple[str, int]) -> None:
        try:
            self._sock.sendto(packet, to)
            self.stats.answered += 1
        except OSError:
            pass

    def _flush_due(self, now_s: float) -> None:
        pending = self._pending
        while pending and pending[0][0] <= now_s:
            _, _, packet, to = heapq.heappop(pending)
            self._send(packet, to)

    # -- serving --------------------------------------------------------------------------------
    def serve(self, clock=None) -> None:
        """Answer datagrams until ``stop()`` (call from the thread that should serve)."""
        import time

        clock = clock or time.perf_counter
        self._running.set()
        sock = self._sock
        while self._running.is_set():
            now = clock()
            timeout = 0.05
            if self._pending:
                timeout = max(0.0, min(timeout, self._pending[0][0] - now))
            readable, _, _ = select.select([sock], [], [], timeout)
            if readable:
                for data, source in self._datagrams():
                    self.handle(data, source, clock())
            self._flush_due(clock())

    def _datagrams(self):
        """Every datagram waiting on the socket, (data, source), without blocking."""
        while True:
            try:
                yield self._sock.recvfrom(4096)
            except (BlockingIOError, InterruptedError, OSError):
                return

    def serve_realtime(self, rate_hz: float = 1000.0, hold_s: float = 0.05) -> None:
        """Serve on the robot's own clock until ``stop()``: every 1/rate_hz s the plant advances
        one step whether or not a command came, as a real robot's physics does.

        Each period the newest valid LowCmd that arrived is applied, and every valid command of
        the period is answered with the new state (one LowState per command, as the robot does,
        through the fault injection); without a new one the last command is kept
        for hold_s (s), then the motors go passive (damping): a dead client is visible, the
        robot sags. A period the emulator itself overran is skipped, not replayed. Until the
        first command that is not damping the robot stands still at its spawn pose, answering
        (physics starts with the first client that drives it; a real Go1 would lie on the floor).
        """
        import time

        from quadshake_cli.hal.go1.loop import PeriodicScheduler
        from quadshake_cli.hal.go1.safety import damping_cmd

        self._running.set()
        sched = PeriodicScheduler(1.0 / rate_hz, spin_s=0.0)  # sleep, never spin
        passive = damping_cmd()
        last_cmd: LowCmd = passive
        last_cmd_s = -math.inf
        while self._running.is_set():
            now = sched.wait_next()
            newest: LowCmd | None = None
            senders: list[tuple[str, int]] = []  # one answer per valid command, as the robot
            for data, source in self._datagrams():
                cmd = self.accept(data)
                if cmd is not None:
                    newest = cmd
                    senders.append(source)
            if newest is not None:
                last_cmd, last_cmd_s = newest, now
                self.last_cmd = newest
                self._driven = self._driven or not self._damping
            if not self._driven:  # no client has driven the motors yet: frozen at the spawn pose
                state = self.last_state or self.plant.apply(passive)
            else:
                applied = last_cmd if now - last_cmd_s <= hold_s else passive
                with self._lock:
                    state = self.plant.apply(applied)
            self.last_state = state
            for source in senders:
                self.stats.applied += 1
                self.answer(state, source, time.perf_counter())
            self._flush_due(time.perf_counter())
        self.stats.missed_periods = sched.missed

    def start(self, realtime: bool = False) -> Go1Emulator:
        """Serve in a background thread (realtime: on the robot's own clock, see serve_realtime)."""
        target = self.serve_realtime if realtime else self.serve
        self._thread = threading.Thread(target=target, name="go1-emulator", daemon=True)
        self._thread.start()
        while not self._running.is_set():
            threading.Event().wait(0.001)
        return self

    def stop(self) -> None:
        self._running.clear()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None

    def close(self) -> None:
        self.stop()
        self._sock.close()
        self.plant.close()

    def __enter__(self) -> Go1Emulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def run_emulator(
    host: str = DEFAULT_HOST,
    port: int = DEFAULT_PORT,
    faults: Faults | None = None,
    hand=None,
    seed: int = 0,
    gui: bool = False,
    timing: HandTiming | None = None,
    on_ready: Callable[[Go1Emulator], None] | None = None,
    realtime: bool = True,
    motor: MotorModel | None = None,
    journal=None,
    hold_s: float = 0.05,
) -> EmulatorStats:
    """Serve a PyBullet Go1 on host:port until interrupted; the final counters.

    hand: the person's HandParams (None: nobody grasps); timing: when they reach and let go;
    on_ready: called with the emulator once it listens (the CLI prints its status line there).
    realtime: the robot's own 1 kHz clock (serve_realtime, hold_s) rather than lock-step;
    motor: friction and tauEst noise; journal: a text file for the damping on/off journal.
    Ctrl-C (KeyboardInterrupt) closes the emulator and propagates; read the counters from the
    emulator given to on_ready.
    """
    timing = timing or HandTiming()
    rng = np.random.default_rng(seed)
    plant = PyBulletPlant(
        hand=hand,
        rng=generator(seed, EmulatorPurpose.PLANT),
        gui=gui,
        cue_quiet_s=timing.cue_quiet_s,
        hand_hold_s=timing.hand_hold_s,
        motor=motor,
    )
    # the robot's board is real-time: below the control process, on the first CPU
    from quadshake_cli.hal.go1.control_process import ask_realtime

    emulator_realtime = ask_realtime(True, cpu=0, priority=EMULATOR_PRIORITY, who="emulator")
    try:
        emulator = Go1Emulator(plant, host, port, faults, rng, journal=journal)
        emulator.realtime = emulator_realtime
    except OSError:
        plant.close()
        raise
    try:
        if on_ready is not None:
            on_ready(emulator)
        if realtime:
            emulator.serve_realtime(hold_s=hold_s)
        else:
            emulator.serve()
    finally:
        emulator.close()
    return emulator.stats
