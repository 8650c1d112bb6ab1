"""Control loop: absolute-deadline scheduling, timing figures, and a loop that cannot be killed."""

from __future__ import annotations

import socket
import time

import numpy as np
import pytest

from quadshake_cli.hal.go1.link import RobotAddress, UdpLink
from quadshake_cli.hal.go1.loop import ControlLoop, LoopStats, PeriodicScheduler
from quadshake_cli.hal.go1.safety import GuardSettings, Safety, SafetyLimits, damping_cmd
from quadshake_cli.hal.go1.wire import LowCmd, LowState, MotorCmd, decode_low_cmd, encode_low_state

pytestmark = pytest.mark.udp  # real time against 127.0.0.1: one at a time (tests/conftest.py)


class SimClock:
    """A clock that only moves when slept on (and by ``cost`` per reading, for busy-waits)."""

    def __init__(self, cost: float = 1e-6) -> None:
        self.t = 0.0
        self.cost = cost
        self.sleeps: list[float] = []

    def __call__(self) -> float:
        self.t += self.cost
        return self.t

    def sleep(self, s: float) -> None:
        self.sleeps.append(s)
        self.t += s


def test_scheduler_keeps_absolute_deadlines() -> None:
    clock = SimClock()
    sched = PeriodicScheduler(0.001, clock=clock, sleep=clock.sleep, spin_s=0.0002)
    starts = [sched.wait_next() for _ in range(50)]
    periods = np.diff(starts)
    assert np.all(np.abs(periods - 0.001) < 5e-6)
    assert starts[-1] - starts[0] == pytest.approx(0.049, abs=5e-6)  # no drift
    assert sched.missed == 0 and sched.ticks == 50


def test_scheduler_skips_after_an_overrun_instead_of_bursting() -> None:
    clock = SimClock()
    sched = PeriodicScheduler(0.001, clock=clock, sleep=clock.sleep)
    sched.wait_next()
    sched.wait_next()
    clock.t += 0.0035  # the tick's work took 3.5 periods
    late = sched.wait_next()
    nxt = sched.wait_next()
    assert sched.missed == 2  # deadlines at +1 ms and +2 ms after the due one were lost
    assert nxt - late == pytest.approx(0.001, abs=5e-6)  # back on a regular period
    with pytest.raises(ValueError):
        PeriodicScheduler(0.0)


def test_loop_stats_summary() -> None:
    stats = LoopStats(100)
    for i in range(50):
        stats.record(0.001 + (0.0002 if i == 10 else 0.0), 0.0003 if i % 2 else float("nan"))
    stats.missed, stats.no_reply = 1, 25
    s = stats.summary(0.001)
    assert s["period_p50_us"] == pytest.approx(1000.0)
    assert s["period_max_us"] == pytest.approx(1200.0)
    assert s["missed_share"] == pytest.approx(1 / 51) and s["no_reply_share"] == 0.5
    assert s["round_trip_p50_us"] == pytest.approx(300.0)


class EchoRobot:
    """A bare loopback socket answering every command with a fixed state (network tests only)."""

    def __init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(1.0)
        self.port = self.sock.getsockname()[1]

    def answer(self, n: int, state: LowState) -> list[LowCmd]:
        got = []
        for _ in range(n):
            data, source = self.sock.recvfrom(2048)
            got.append(decode_low_cmd(data))
            self.sock.sendto(encode_low_state(state), source)
        return got


def test_loop_damps_until_state_and_survives_a_broken_behaviour() -> None:
    robot = EchoRobot()
    link = UdpLink(RobotAddress("127.0.0.1", robot.port), local_host="127.0.0.1")
    # a generous watchdog: this test answers from its own thread, which a loaded machine may stall
    guards = GuardSettings(watchdog_s=1.0, position_margin_rad=None)
    # no soft start: the command goes out as asked (test_safety.py tests the soft start)
    safety = Safety(SafetyLimits.go1(soft_start_s=0.0), guards, time.perf_counter)
    loop = ControlLoop(link, safety, rate_hz=500)
    wanted = LowCmd()
    wanted.motors[4] = MotorCmd(0x0A, 1.0, 0.0, 0.0, 20.0, 1.0)
    loop.set_behaviour(lambda state, t: wanted)
    loop.start()
    try:
        first = robot.answer(1, LowState())[0]
        assert first == damping_cmd()  # no state yet: damping
        later = robot.answer(5, LowState())
        assert later[-1].motors[4] == MotorCmd(0x0A, 1.0, 0.0, 0.0, 20.0, 1.0)

        def broken(state: LowState, t: float) -> LowCmd:
            raise ZeroDivisionError("bug")

        loop.set_behaviour(broken)
        after = robot.answer(5, LowState())
        assert after[-1] == damping_cmd()
        assert loop.running and "ZeroDivisionError" in safety.fault
    finally:
        loop.stop(damping_ticks=2)
        link.close()
        robot.sock.close()
    assert not loop.running
    with pytest.raises(ValueError):
        ControlLoop(link, safety, rate_hz=750)
