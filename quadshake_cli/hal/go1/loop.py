"""The Go1 control loop: a dedicated thread that runs at a fixed rate, whatever the caller does.

Every tick (1 kHz by default, 500 Hz allowed): take the newest LowState from the link, feed the
safety layer, ask the current *behaviour* for a command, pass it through ``Safety.command`` (which
clamps it, or replaces it by damping after a fault or a silent link) and send it. Then wait briefly
for the robot's answer to measure the round trip, and sleep to the next absolute deadline.

The loop never waits for the caller: behaviours are swapped atomically (``set_behaviour``), an
exception inside one trips the safety layer (legs damped) instead of killing the thread, and a
stalled caller (a slow screen, a blocked prompt) cannot stop commands going out. On ``stop()`` the
loop sends damping for a few more ticks before it ends.
"""

from __future__ import annotations

import math
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from quadshake_cli.hal.go1.link import UdpLink
from quadshake_cli.hal.go1.safety import Safety, damping_cmd
from quadshake_cli.hal.go1.wire import LowCmd, LowState

RATES_HZ = (1000.0, 500.0)
_GIL_SWITCH_S = 0.0005  # s, interpreter switch interval while a loop runs (default 5 ms)


class Behaviour(Protocol):
    """What the robot does this tick: the command (unclamped) for the latest state at t_s."""

    def __call__(self, state: LowState, t_s: float) -> LowCmd: ...


class PeriodicScheduler:
    """Absolute deadlines t0 + k·period (no drift). ``wait_next`` sleeps until the next one.

    A deadline that has already passed by a whole period or more counts as missed; the schedule
    then re-bases on now instead of bursting to catch up. sleep/clock are injected (tests).
    spin_s: the last part of each wait is spent polling the clock, for precision.
    """

    def __init__(
        self,
        period_s: float,
        clock: Callable[[], float] = time.perf_counter,
        sleep: Callable[[float], None] = time.sleep,
        spin_s: float = 0.0002,
    ) -> None:
        if not period_s > 0:
            raise ValueError(f"period {period_s} s must be > 0")
        self.period_s = period_s
        self.clock = clock
        self.sleep = sleep
        self.spin_s = spin_s
        self.next_s: float | None = None
        self.missed = 0
        self.ticks = 0

    def wait_next(self) -> float:
        """Wait for the next deadline; the clock time (s) at which this tick starts."""
        now = self.clock()
        if self.next_s is None:
            self.next_s = now
        else:
            self.next_s += self.period_s
            if now - self.next_s >= self.period_s:  # overran a whole period: skip, don't burst
                self.missed += int((now - self.next_s) // self.period_s)
                self.next_s = now
        remaining = self.next_s - now
        if remaining > self.spin_s:
            self.sleep(remaining - self.spin_s)
        while self.clock() < self.next_s:
            pass
        self.ticks += 1
        return self.clock()


@dataclass
class LoopStats:
    """Timing of the loop so far: tick periods and round trips (s), preallocated ring buffers."""

    capacity: int
    ticks: int = 0
    missed: int = 0
    no_reply: int = 0

    def __post_init__(self) -> None:
        self.periods = np.zeros(self.capacity)
        self.round_trips = np.full(self.capacity, np.nan)

    def record(self, period_s: float, round_trip_s: float) -> None:
        i = self.ticks % self.capacity
        self.periods[i] = period_s
        self.round_trips[i] = round_trip_s
        self.ticks += 1

    def summary(self, period_s: float) -> dict[str, float]:
        """p50 / p99 / max of the period (µs) and its error, missed share, round trip (µs)."""
        n = min(self.ticks, self.capacity)
        per = self.periods[1:n] if n > 1 else self.periods[:0]
        rtt = self.round_trips[:n]
        rtt = rtt[np.isfinite(rtt)]
        err = np.abs(per - period_s)
        pct = lambda a, q: float(np.percentile(a, q)) * 1e6 if a.size else math.nan  # noqa: E731
        return {
            "ticks": float(self.ticks),
            "period_p50_us": pct(per, 50),
            "period_p99_us": pct(per, 99),
            "period_max_us": float(per.max()) * 1e6 if per.size else math.nan,
            "period_error_p99_us": pct(err, 99),
            "missed_share": self.missed / max(1, self.ticks + self.missed),
            "no_reply_share": self.no_reply / max(1, self.ticks),
            "round_trip_p50_us": pct(rtt, 50),
            "round_trip_p99_us": pct(rtt, 99),
        }


def _damp(_state: LowState, _t: float) -> LowCmd:
    return damping_cmd()


class ControlLoop:
    """The loop thread. link: the UDP link; safety: the safety layer (its clock should be
    ``clock``); rate_hz: 1000 or 500; reply_wait: share of a period to wait for the answer."""

    def __init__(
        self,
        link: UdpLink,
        safety: Safety,
        rate_hz: float = 1000.0,
        clock: Callable[[], float] = time.perf_counter,
        reply_wait: float = 0.9,
        stats_capacity: int = 60_000,
    ) -> None:
        if float(rate_hz) not in RATES_HZ:
            raise ValueError(f"rate {rate_hz} Hz: the Go1 loop runs at 1000 or 500 Hz")
        self.link = link
        self.safety = safety
        self.rate_hz = float(rate_hz)
        self.period_s = 1.0 / self.rate_hz
        self.clock = clock
        self.reply_wait_s = reply_wait * self.period_s
        self.stats = LoopStats(stats_capacity)
        self._behaviour: Behaviour = _damp
        self._running = threading.Event()
        self._thread: threading.Thread | None = None
        self.t0_s = 0.0
        self.error: BaseException | None = None
        self._old_switch: float | None = None
        # the last tick, for a raw log: the command sent, its start (s), whether a state came
        self.last_sent: LowCmd | None = None
        self.last_tick_s = 0.0
        self.last_new = False

    # -- control from other threads -------------------------------------------------------------
    def set_behaviour(self, behaviour: Behaviour | None) -> None:
        """Swap what the robot does from the next tick on (None = damping). Atomic."""
        self._behaviour = behaviour or _damp

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> None:
        if self.running:
            return
        self._running.set()
        self._old_switch = sys.getswitchinterval()
        sys.setswitchinterval(min(self._old_switch, _GIL_SWITCH_S))
        self._thread = threading.Thread(target=self.run, name="go1-control-loop", daemon=True)
        self._thread.start()

    def stop(self, damping_ticks: int = 20) -> None:
        """End the loop after sending damping for damping_ticks more ticks; waits for it."""
        self._damping_tail = damping_ticks
        self._running.clear()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None
        if self._old_switch is not None:
            sys.setswitchinterval(self._old_switch)
            self._old_switch = None

    def request_stop(self, damping_ticks: int = 20) -> None:
        """Ask the loop to end after damping_ticks ticks of damping (from inside the loop too)."""
        self._damping_tail = damping_ticks
        self._running.clear()

    # -- the loop ---------------------------------------------------------------------------------
    def run(self, between: Callable[[], None] | None = None) -> None:
        """Run the loop in the calling thread until ``stop()`` / ``request_stop()``.

        between: called once per tick after the command went out and the answer was awaited
        (the control process handles its channel there); an exception in it trips the safety
        layer like a broken behaviour.
        """
        if threading.current_thread() is not self._thread:  # start() already set it
            self._running.set()
        sched = PeriodicScheduler(self.period_s, clock=self.clock)
        link, safety, stats = self.link, self.safety, self.stats
        last_tick: float | None = None
        last_sent_at: float | None = None
        self.t0_s = self.clock()
        try:
            while self._running.is_set():
                tick = sched.wait_next()
                new = link.poll()
                if new is not None:
                    safety.on_state(new)
                state = link.last_state
                if state is None:
                    wanted = damping_cmd()
                else:
                    try:
                        wanted = self._behaviour(state, tick - self.t0_s)
                    except Exception as exc:  # a behaviour bug must not kill the loop
                        self.error = exc
                        safety.trip(f"control error: {type(exc).__name__}: {exc}")
                        wanted = damping_cmd()
                sent_at = self.clock()
                safety.check_sent(last_sent_at, sent_at)
                sent = safety.command(wanted)
                link.send(sent)
                self.last_sent, self.last_tick_s = sent, tick
                last_sent_at = sent_at
                # wait for the answer (fresh state for the next tick, and the round trip)
                budget = sched.next_s + self.period_s - sent_at - 2 * sched.spin_s
                got = link.wait(min(self.reply_wait_s, budget))
                self.last_new = new is not None or got is not None
                if got is not None:
                    safety.on_state(got)
                    rtt = self.clock() - sent_at
                else:
                    stats.no_reply += 1
                    rtt = math.nan
                stats.record(tick - last_tick if last_tick is not None else 0.0, rtt)
                stats.missed = sched.missed
                last_tick = tick
                if between is not None:
                    try:
                        between()
                    except Exception as exc:
                        self.error = exc
                        safety.trip(f"control process error: {type(exc).__name__}: {exc}")
        except BaseException as exc:  # pragma: no cover - last resort: damp and report
            self.error = exc
            safety.trip(f"control loop crashed: {type(exc).__name__}: {exc}")
        finally:
            damping = damping_cmd()
            for _ in range(getattr(self, "_damping_tail", 20)):
                link.send(damping)
                time.sleep(self.period_s)
