"""The handshake state machine: waiting → shaking → returning → done, one control step at a time.

It decides the desired foot position and the stiffness for every step; the backend measures, runs
:func:`~quadshake_cli.handshake.controller.cartesian_pd` and feeds the torques back.
"""

from __future__ import annotations

from typing import NamedTuple

from quadshake_cli.handshake.grasp import GraspDetector
from quadshake_cli.handshake.kinematics import Vec3
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.handshake.settings import ControllerSettings, GraspSettings
from quadshake_cli.handshake.trajectory import blend, shaking_target

WAITING, SHAKING, RETURNING, DONE = "waiting", "shaking", "returning", "done"


class Target(NamedTuple):
    """What to track this step: foot p_d (m, leg frame), stiffness k (N/m), the current state.

    A NamedTuple, not a dataclass: one is made every millisecond."""

    p_d: Vec3
    stiffness: float
    state: str


class HandshakeStateMachine:
    """One handshake on one leg.

    p_nom: the nominal (waiting) foot position, m, leg frame; return_s: seconds to glide back.
    The body pitch used for the shake axis is the one measured when the grasp is detected.
    """

    def __init__(
        self,
        handshake: Handshake,
        p_nom: Vec3,
        controller: ControllerSettings,
        grasp: GraspSettings,
        return_s: float = 1.0,
    ) -> None:
        self.handshake = handshake
        self.p_nom = p_nom
        self.controller = controller
        self.dt_s = controller.dt_s
        self.detector = GraspDetector(grasp, self.dt_s)
        self.return_s = return_s
        self.state = WAITING
        self.t_s = 0.0
        self.grasp_s: float | None = None
        self.pitch_rad = 0.0
        self._phase_steps = 0
        self._shake_steps = round(handshake.duration_s / self.dt_s)
        self._return_steps = max(1, round(return_s / self.dt_s))
        self._release: Vec3 = p_nom

    @property
    def waited_s(self) -> float:
        """Seconds spent waiting for the grasp so far."""
        return self.t_s if self.grasp_s is None else self.grasp_s

    def target(self) -> Target:
        """The target for the coming step, without advancing time."""
        if self.state == SHAKING:
            t = self._phase_steps * self.dt_s
            p_d = shaking_target(self.p_nom, self.handshake, t, self.pitch_rad)
            return Target(p_d, self.handshake.stiffness, SHAKING)
        if self.state == RETURNING:
            u = self._phase_steps / self._return_steps
            k_wait = self.controller.waiting_stiffness
            k = self.handshake.stiffness + (k_wait - self.handshake.stiffness) * min(1.0, u)
            return Target(blend(self._release, self.p_nom, u), k, RETURNING)
        return Target(self.p_nom, self.controller.waiting_stiffness, self.state)

    def advance(self, tau: Vec3, pitch_rad: float) -> str:
        """Account for one step that produced torques tau (N·m) at body pitch (rad); new state."""
        self.t_s += self.dt_s
        self._phase_steps += 1
        if self.state == WAITING:
            if self.detector.feed(tau):
                self.state, self._phase_steps = SHAKING, 0
                self.grasp_s = self.t_s
                self.pitch_rad = pitch_rad
        elif self.state == SHAKING:
            if self._phase_steps >= self._shake_steps:
                self._release = self.target().p_d
                self.state, self._phase_steps = RETURNING, 0
        elif self.state == RETURNING and self._phase_steps >= self._return_steps:
            self.state = DONE
        return self.state
