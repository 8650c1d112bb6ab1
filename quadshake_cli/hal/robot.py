"""The `Robot` interface the session runner drives; `SimRobot` and `Go1Robot` implement it."""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol, runtime_checkable

from quadshake_cli.hal.recording import Recording
from quadshake_cli.handshake.params import Handshake


class BackendUnavailable(RuntimeError):
    """The backend cannot be used here (missing address, library, or link)."""


class RobotFault(RuntimeError):
    """The robot left safe operation (tilt, lost link, limit); its legs are already damped."""


class GraspTimeout(RuntimeError):
    """No grasp was detected within the allowed waiting time; the paw is back at its waiting pose."""


#: Called by a robot as its handshake state changes: "waiting", "shaking", "returning", "done".
StateListener = Callable[[str], None]


@runtime_checkable
class Robot(Protocol):
    """One robot's lifecycle: prepare → perform … perform → relax → close.

    ``stop()`` may be called from any thread (signal handler, watchdog) and puts the legs in damping.
    """

    def prepare(self) -> None:
        """Stand, sit on the rear legs, raise the front-right paw to its waiting pose."""

    def perform(self, handshake: Handshake, on_state: StateListener | None = None) -> Recording:
        """Wait for a grasp, shake with ``handshake``, return to the waiting pose; record at 1 kHz."""

    def relax(self) -> None:
        """Lower the paw and sit still (safe for the person to step away)."""

    def stop(self) -> None:
        """Damp every motor now. Safe from any thread; idempotent."""

    def close(self) -> None:
        """Release the simulator or the network link."""

    def __enter__(self) -> Robot: ...

    def __exit__(self, *exc: object) -> None: ...
