"""One control step of a handshake on the FR leg: the wiring both backends drive.

Every control period (1 kHz) a backend measures the FR joints and the trunk, then calls, in order:

1. :meth:`ControlStep.command` with the joint angles q (rad), rates q̇ (rad/s) and the trunk pitch
   θ (rad): the state machine's target for this step → the Cartesian PD → the FR joint torques to
   send (N·m, clamped), with the foot's position, velocity and height on the shake axis;
2. its own physics or wire: send the torques, step the simulator, or wait for the robot's next state;
3. :meth:`ControlStep.advance` with the torque estimate τ̂ (N·m) the drivers report for this step
   (and, where known, the hand): one record row of the step, then the state machine and grasp
   detector advance on τ̂, the shake axis is frozen at the first shaking step, the waiting time-out
   is checked, and a state change goes to ``on_state``.

A backend whose state arrives less often than the control period (a late Go1 packet) calls
``advance`` once per period of robot time elapsed: one row and one state-machine step each, under
the same command, and stops at the first state change (the next state's target needs a new command).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple, Protocol

from quadshake_cli.handshake.controller import cartesian_pd
from quadshake_cli.handshake.kinematics import Vec3
from quadshake_cli.handshake.state_machine import SHAKING, WAITING, HandshakeStateMachine
from quadshake_cli.handshake.trajectory import height_on_axis
from quadshake_cli.records.recording import STATES

_STATE_INDEX = {name: i for i, name in enumerate(STATES)}


class Recorder(Protocol):
    """Where the rows go (hal.recording.RecordingBuffer): the columns of records/recording.py."""

    def append(
        self, t: float, state: int, p_d: Vec3, p: Vec3, v: Vec3, q: Vec3, dq: Vec3, tau: Vec3,
        z_d: float, z: float, pitch: float, hand: Vec3 | None = None, hand_z: float = math.nan,
    ) -> None: ...  # fmt: skip


class StepCommand(NamedTuple):
    """What one step commands: FR joint torques tau (N·m, clamped) to send; the desired foot p_d,
    the measured foot p (m, leg frame) and its velocity v (m/s); z: the measured foot's height on
    the shake axis relative to the nominal paw (m). A NamedTuple: one is made every millisecond."""

    tau: Vec3
    p_d: Vec3
    p: Vec3
    v: Vec3
    z: float


class WaitPoint(NamedTuple):
    """Where a wait stands once the grasp detector knows its nominal torques: steps taken, the
    state machine's clock (s) and the nominal torques (N·m). See :meth:`ControlStep.resume`."""

    steps: int
    clock_s: float
    nominal: Vec3


class ControlStep:
    """One handshake, one control step at a time (see the module docstring for the call order).

    machine: the handshake's state machine (it owns the grasp detector); recorder: where each step's
    row goes; timeout_s: seconds of waiting after which ``timed_out`` is set (inf: never);
    on_state: called with each new state (shaking, returning, done); free_air: shake as soon as the
    detector knows its nominal torques, as if it had tripped (tracking checks without a hand).

    The shake axis (the world vertical in the leg frame, (−sin θ, 0, cos θ)) follows the measured
    pitch while waiting and is frozen at the pitch of the grasp from the first shaking step on, as
    the state machine's trajectory is.
    """

    def __init__(
        self,
        machine: HandshakeStateMachine,
        recorder: Recorder,
        timeout_s: float = math.inf,
        on_state: Callable[[str], object] | None = None,
        free_air: bool = False,
    ) -> None:
        self.machine = machine
        self.recorder = recorder
        self.dt_s = machine.dt_s
        self.timeout_steps = math.inf if math.isinf(timeout_s) else round(timeout_s / self.dt_s)
        self.on_state = on_state
        self.free_air = free_air
        self.steps = 0
        self.timed_out = False
        self.state = machine.state
        self._state_index = _STATE_INDEX[self.state]
        self._axis_pitch: float | None = (
            None  # the grasp's pitch (rad), from the first shaking step
        )
        self._wait_target = machine.target()  # constant while waiting
        self._row: tuple | None = None

    @property
    def t_s(self) -> float:
        """Time of the coming step (s since the wait began)."""
        return self.steps * self.dt_s

    @property
    def armed(self) -> bool:
        """True once the grasp detector knows its nominal torques."""
        return self.machine.detector.ready

    def command(self, q: Vec3, dq: Vec3, pitch_rad: float) -> StepCommand:
        """This step's command for joint angles q (rad), rates dq (rad/s), trunk pitch (rad)."""
        sm = self.machine
        target = self._wait_target if self.state == WAITING else sm.target()
        p_d = target.p_d
        out = cartesian_pd(q, dq, p_d, target.stiffness, sm.controller)
        axis = pitch_rad if self._axis_pitch is None else self._axis_pitch
        z_d = height_on_axis(p_d, sm.p_nom, axis)
        z = height_on_axis(out.p, sm.p_nom, axis)
        self._row = (p_d, out.p, out.v, q, dq, z_d, z, pitch_rad)
        return StepCommand(out.tau, p_d, out.p, out.v, z)

    def advance(
        self, tau_est: Vec3, hand: Vec3 | None = None, hand_z: float = math.nan
    ) -> str | None:
        """Record the step last commanded and account for it; the new state if it changed.

        tau_est: the FR joint torques (N·m) the drivers report for the step (what the grasp
        detector and the record see); hand: the hand in the leg frame (m) and hand_z: its own
        motion on the shake axis (m), NaN where unknown.
        """
        row = self._row
        if row is None:
            raise RuntimeError("ControlStep.advance before command: no step to account for")
        p_d, p, v, q, dq, z_d, z, pitch = row
        self.recorder.append(
            self.steps * self.dt_s, self._state_index, p_d, p, v, q, dq, tau_est, z_d, z, pitch,
            hand, hand_z,
        )  # fmt: skip
        self.steps += 1
        sm = self.machine
        if self.free_air and sm.detector.ready:
            sm.detector.tripped = True  # free air: start as if grasped
        new = sm.advance(tau_est, pitch)
        if new == self.state:
            if new == WAITING and self.steps >= self.timeout_steps:
                self.timed_out = True
            return None
        if new == SHAKING:
            self._axis_pitch = sm.pitch_rad
        self.state = new
        self._state_index = _STATE_INDEX.get(new, self._state_index)
        if self.on_state is not None:
            self.on_state(new)
        return new

    def wait_point(self) -> WaitPoint:
        """Where this wait stands (only meaningful once ``armed``, while waiting)."""
        nominal = self.machine.detector.nominal
        if nominal is None or self.state != WAITING:
            raise RuntimeError("a wait point exists only while waiting with the detector armed")
        return WaitPoint(self.steps, self.machine.t_s, tuple(nominal))  # type: ignore[arg-type]

    def resume(self, point: WaitPoint) -> None:
        """Continue a fresh step from ``point`` of an identical earlier wait (the recorder already
        holds that wait's rows): the same steps, clock and nominal torques, detector armed."""
        if self.steps != 0 or self.state != WAITING:
            raise RuntimeError("only a fresh ControlStep can resume a wait point")
        self.steps = point.steps
        self.machine.t_s = point.clock_s
        self.machine.detector.nominal = point.nominal
