"""The runner's hook for keys typed while the robot moves, with a robot that moves until stopped."""

import contextlib
import threading
from pathlib import Path

import pytest

from quadshake_cli.hal.robot import RobotFault
from quadshake_cli.study.errors import InterruptedSession
from quadshake_cli.study.protocol import load_protocol
from quadshake_cli.study.records import SessionRecords
from quadshake_cli.study.runner import SessionRunner

TINY = Path(__file__).resolve().parents[1] / "data" / "tiny.yaml"


class MovesUntilStopped:
    """prepare() (or perform(), as chosen) runs until stop() is called, then faults as a robot
    whose legs were damped does."""

    def __init__(self, moving: str) -> None:
        self.moving = moving
        self.stopped = threading.Event()
        self.stops = 0

    def _move(self, what: str) -> None:
        if what == self.moving:
            if not self.stopped.wait(30.0):
                raise AssertionError("never stopped")
            raise RobotFault("stopped: the legs are damped")

    def prepare(self) -> None:
        self._move("prepare")

    def perform(self, handshake, on_state=None):
        self._move("perform")
        raise AssertionError("not reached in these tests")

    def relax(self) -> None:
        pass

    def stop(self) -> None:
        self.stops += 1
        self.stopped.set()

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass


class TypesQWhileMoving:
    """A responder whose operator types q 50 ms into every motion."""

    pilot = False

    def __init__(self) -> None:
        self.stop_requested = False

    def watch(self, on_stop, on_key):
        def press() -> None:
            self.stop_requested = True
            on_stop()
            on_key("q")

        @contextlib.contextmanager
        def watching():
            timer = threading.Timer(0.05, press)
            timer.start()
            try:
                yield
            finally:
                timer.cancel()

        return watching()

    def take_pause(self) -> bool:
        return False

    def respond(self, question) -> str:
        return "a"


@pytest.mark.parametrize("moving", ["prepare", "perform"])
def test_q_while_the_robot_moves_is_an_operator_stop(tmp_path, moving):
    robot = MovesUntilStopped(moving)
    records = SessionRecords(tmp_path, "R1")
    runner = SessionRunner(records, lambda: robot, TypesQWhileMoving())
    runner.start(load_protocol(str(TINY)), seed=1, backend="sim", metadata={}, simulated=True)
    with pytest.raises(InterruptedSession, match="q while the robot moved"):
        runner.run()
    assert robot.stops >= 1
    reasons = [e["reason"] for e in records.events() if e["type"] == "interrupted"]
    assert reasons == ["operator stop while the robot moved"]
    assert runner.status.message.startswith("interrupted (operator stop while the robot moved)")
    assert f"--sessions-dir {tmp_path}" in runner.status.message
