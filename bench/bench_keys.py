"""How fast `q` stops the robot while it shakes: the key typed on a pseudo-terminal, read by the
KeyboardResponder's reader thread, calls SimRobot.stop() during a real PyBullet shake.

Measured: key written → stop() called (the reader thread's reaction, the 50 ms target) and key
written → perform() returned with the legs damped (the simulator's loop sees the stop at its
next 1 kHz step and damps for 200 steps). Side by side in one run: an idle machine and the same
with a CPU hog process per core. Before this reader, keys were read only at questions: the
stop came when the shake ended (shown as the remaining shake time).

Usage: python bench/bench_keys.py [--quick]
"""

from __future__ import annotations

import os
import pty
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from quadshake_cli.hal.robot import RobotFault  # noqa: E402
from quadshake_cli.hal.sim.hand import HandParams  # noqa: E402
from quadshake_cli.hal.sim.robot import SimRobot  # noqa: E402
from quadshake_cli.handshake.params import Handshake  # noqa: E402
from quadshake_cli.study.responders import KeyboardResponder  # noqa: E402

TARGET_MS = 50.0
SHAKE_S = 20.0  # s of simulated shaking: the q always lands inside it


def one_stop(robot: SimRobot, delay_s: float) -> tuple[float, float, float]:
    """Type q delay_s after the shake starts; (ms to stop(), ms to damped, s of shake left)."""
    master, slave = pty.openpty()
    stream = os.fdopen(slave, "r", closefd=False)
    responder = KeyboardResponder(stream, live=True)
    marks: dict[str, float] = {}

    def stop() -> None:
        marks["stop"] = time.perf_counter()
        robot.stop()

    def type_q() -> None:
        marks["typed"] = time.perf_counter()
        os.write(master, b"q")

    def on_state(state: str) -> None:
        if state == "shaking" and "shaking" not in marks:
            marks["shaking"] = time.perf_counter()
            threading.Timer(delay_s, type_q).start()

    try:
        with responder, responder.watch(stop, lambda key: True):
            try:
                robot.perform(Handshake(4.0, 1.5, 115.0, duration_s=SHAKE_S), on_state=on_state)
                raise SystemExit("the shake ended without the stop")
            except RobotFault:
                marks["damped"] = time.perf_counter()
    finally:
        os.close(master)
        os.close(slave)
    robot.prepare()  # the stop damped the legs: sit and raise the paw again
    to_stop = (marks["stop"] - marks["typed"]) * 1000.0
    to_damped = (marks["damped"] - marks["typed"]) * 1000.0
    return to_stop, to_damped, SHAKE_S - delay_s


def series(robot: SimRobot, runs: int) -> tuple[list[float], list[float], list[float]]:
    stops, damped, left = [], [], []
    for i in range(runs):
        a, b, c = one_stop(robot, 0.1 + 0.05 * (i % 5))
        stops.append(a)
        damped.append(b)
        left.append(c)
    return stops, damped, left


def hogs(n: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]


def row(name: str, values: list[float]) -> str:
    ordered = sorted(values)
    p90 = ordered[min(len(ordered) - 1, int(0.9 * len(ordered)))]
    return (
        f"{name:<38}{statistics.median(values):>10.2f}{p90:>10.2f}{max(values):>10.2f}"
        f"{len(values):>6}"
    )


def main() -> int:
    runs = 4 if "--quick" in sys.argv else 20
    robot = SimRobot(hand=HandParams(), seed=0, restore_between=True)
    robot.prepare()
    idle = series(robot, runs)
    running = hogs(os.cpu_count() or 2)
    try:
        loaded = series(robot, runs)
    finally:
        for p in running:
            p.kill()
            p.wait()
    robot.close()
    print(f"{'key q → (ms)':<38}{'median':>10}{'p90':>10}{'max':>10}{'n':>6}")
    print(row("stop() called, idle", idle[0]))
    print(row("stop() called, one CPU hog per core", loaded[0]))
    print(row("legs damped (perform ends), idle", idle[1]))
    print(row("legs damped, one CPU hog per core", loaded[1]))
    left_ms = statistics.median(idle[2]) * 1000.0
    print(
        f"keys read only at questions (before): the stop waited for the shake's end, "
        f"{left_ms:.0f} ms of simulated shaking left in these runs"
    )
    worst = max(idle[0] + loaded[0])
    ratio = statistics.median(loaded[0]) / max(statistics.median(idle[0]), 1e-9)
    print(f"loaded / idle median stop latency: {ratio:.2f}×")
    verdict = "ok" if worst < TARGET_MS else "MISSED"
    print(f"worst key → stop(): {worst:.2f} ms (target < {TARGET_MS:.0f} ms) -> {verdict}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
