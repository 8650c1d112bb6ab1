"""`InstantRobot`: a Robot that performs a handshake without simulating it (`--physics none`).

For in-silico studies whose questions depend only on the handshake parameters (which protocol finds
each person's preferred handshake), the physics is pure cost: a virtual subject's answers and
rating never look at the recording. This robot goes through the same lifecycle as `SimRobot` and
`Go1Robot` (prepare → perform … → relax → close, `stop()` from any thread), every grasp succeeds at
once, and each `perform()` returns an *empty* Recording: zero samples, ``grasp_s`` None and
``meta["physics"] == "none"``. Its CSV is a header without rows, so nothing physical (torque,
tracking, synchrony) can ever be read from it; `analyze` knows such sessions by their
``metadata.physics: none`` and computes no physical metric for them.
"""

from __future__ import annotations

import threading

import numpy as np

from quadshake_cli.hal.recording import Recording
from quadshake_cli.hal.robot import RobotFault, StateListener
from quadshake_cli.handshake.params import Handshake

PHYSICS = "none"


def empty_recording(handshake: Handshake) -> Recording:
    """A Recording of zero samples, marked as produced without physics."""
    vector = np.zeros((0, 3))
    scalar = np.zeros(0)
    return Recording(
        t=scalar.copy(),
        state=np.zeros(0, dtype=np.int8),
        p_d=vector.copy(),
        p=vector.copy(),
        v=vector.copy(),
        q=vector.copy(),
        dq=vector.copy(),
        tau=vector.copy(),
        hand=vector.copy(),
        z_d=scalar.copy(),
        z=scalar.copy(),
        hand_z=scalar.copy(),
        pitch=scalar.copy(),
        grasp_s=None,
        meta={"physics": PHYSICS, "synthetic": True, "handshake": handshake.as_dict()},
    )


class InstantRobot:
    """A Robot without a body: every handshake is performed at once and recorded as empty.

    performed: how many handshakes it performed (for tests and benchmarks); stopped: True once
    `stop()` was called — a stopped robot refuses to perform (RobotFault), like a damped one.
    """

    def __init__(self) -> None:
        self.performed = 0
        self.prepared = False
        self._stopped = threading.Event()

    @property
    def stopped(self) -> bool:
        return self._stopped.is_set()

    def prepare(self) -> None:
        if self.stopped:
            raise RobotFault("the robot was stopped (damped); build a new one to continue")
        self.prepared = True

    def perform(self, handshake: Handshake, on_state: StateListener | None = None) -> Recording:
        if self.stopped:
            raise RobotFault("the robot was stopped (damped); build a new one to continue")
        if not self.prepared:
            raise RobotFault("perform() before prepare(): the paw is not at its waiting pose")
        if on_state is not None:
            for state in ("waiting", "shaking", "returning", "done"):
                on_state(state)
        self.performed += 1
        return empty_recording(handshake)

    def relax(self) -> None:
        self.prepared = False

    def stop(self) -> None:
        self._stopped.set()

    def close(self) -> None:
        self.prepared = False

    def __enter__(self) -> InstantRobot:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
