"""What the Go1 does each tick of the control loop: the *behaviours* the control process runs.

* ``Glide`` — smooth-step joint targets for all 12 motors, tracked by the motors' own PD
  (q target, Kp, Kd in the command): stand → sit → paw, and back. Kp and Kd ramp in over
  ``ramp_s`` (Unitree's examples ramp their gains over hundreds of cycles), so a glide that starts
  from an unknown pose never steps the torque.
* ``PawBehaviour`` — the handshake: the shared control step (handshake/control_step.py) on the FR
  leg, sent as pure torque (Kp = Kd = 0 with the stop sentinels), joint PD holding the sit on the
  others; the step's grasp detector and record get the FR motors' *measured* torques (tauEst).

A behaviour is a callable ``(state, t_s) -> LowCmd`` (see loop.Behaviour); it runs inside the
control process (control_process.py) and reports through ``done`` and ``events``.
"""

from __future__ import annotations

import math
import queue
import threading
from collections.abc import Sequence

from quadshake_cli.hal.go1.wire import (
    MODE_SERVO,
    N_JOINTS,
    N_MOTORS,
    POS_STOP_F,
    VEL_STOP_F,
    LowCmd,
    LowState,
    MotorCmd,
)
from quadshake_cli.hal.recording import RecordingBuffer
from quadshake_cli.handshake.control_step import ControlStep
from quadshake_cli.handshake.controller import cartesian_pd
from quadshake_cli.handshake.settings import ControllerSettings
from quadshake_cli.handshake.state_machine import DONE, HandshakeStateMachine
from quadshake_cli.handshake.trajectory import smoothstep

_RESERVED = (MotorCmd(),) * (N_MOTORS - N_JOINTS)


def joint_pd_cmd(target: Sequence[float], kp: float, kd: float, first: int = 0) -> list[MotorCmd]:
    """Motor commands holding joints first..11 at ``target`` (rad) with the motors' own PD."""
    return [MotorCmd(MODE_SERVO, target[i], 0.0, 0.0, kp, kd) for i in range(first, N_JOINTS)]


class Glide:
    """Smooth-step all 12 joint targets from ``start`` (None: the measured pose at the first tick)
    to ``end`` over duration_s, then keep holding ``end``. ``done`` is set on arrival.

    ramp_s: s over which Kp (N·m/rad) and Kd (N·m·s/rad) first rise linearly from 0 to their
    values while the target stays at ``start`` (0: at once); the glide's duration_s follows.
    """

    def __init__(
        self, start: Sequence[float] | None, end: Sequence[float], duration_s: float, kp: float,
        kd: float, ramp_s: float = 0.0,
    ) -> None:  # fmt: skip
        self.start = None if start is None else tuple(start)
        self.end = tuple(end)
        self.duration_s = max(1e-9, duration_s)
        self.kp, self.kd = kp, kd
        self.ramp_s = max(0.0, ramp_s)
        self.t0: float | None = None
        self.done = threading.Event()

    def __call__(self, state: LowState, t_s: float) -> LowCmd:
        if self.t0 is None:
            self.t0 = t_s
            if self.start is None:
                self.start = tuple(m.q for m in state.motors[:N_JOINTS])
        elapsed = t_s - self.t0
        gain = 1.0 if elapsed >= self.ramp_s else elapsed / self.ramp_s
        u = max(0.0, elapsed - self.ramp_s) / self.duration_s
        if u >= 1.0:
            self.done.set()
            target = self.end
        else:
            s = smoothstep(u)
            target = tuple(a + (b - a) * s for a, b in zip(self.start, self.end, strict=True))
        return LowCmd(joint_pd_cmd(target, self.kp * gain, self.kd * gain) + list(_RESERVED))


FROZEN_TICKS = 20  # new states with an unchanged tick before each counts as one step


class RobotSteps:
    """Control steps of robot time between the states a behaviour sees, from LowState.tick.

    The tick is the robot's millisecond counter (u32, wraps; docs/specs/go1-lowlevel-udp.md).
    Called once per loop tick with the newest state: 0 when it is the state already seen (or its
    tick has not advanced a whole period_s), else the periods elapsed (a fraction is carried to
    the next state). A tick that jumps back or by more than max_gap_s counts as one step and as a
    gap (``gaps``): a tick this side cannot use must not make the handshake leap. New states
    whose tick stays frozen for more than FROZEN_TICKS count one step each (arrival time).
    """

    def __init__(self, period_s: float, max_gap_s: float = 0.1) -> None:
        self.period_ms = period_s * 1000.0
        self.max_gap_ms = max_gap_s * 1000.0
        self.gaps = 0
        self._last: LowState | None = None
        self._tick: int | None = None
        self._carry_ms = 0.0
        self._frozen = 0

    def __call__(self, state: LowState) -> int:
        if state is self._last:
            return 0
        self._last = state
        if self._tick is None:
            self._tick = state.tick
            return 1
        d = (state.tick - self._tick) & 0xFFFFFFFF
        self._tick = state.tick
        if d == 0:  # a second state within one ms, or a robot whose tick does not count
            self._frozen += 1
            return 1 if self._frozen > FROZEN_TICKS else 0
        self._frozen = 0
        if d > self.max_gap_ms:
            self.gaps += 1
            self._carry_ms = 0.0
            return 1
        self._carry_ms += d
        n = int(self._carry_ms // self.period_ms)
        self._carry_ms -= n * self.period_ms
        return n


class PawBehaviour:
    """The FR leg under the shared control step; the other legs hold ``support`` (rad) by joint PD.

    machine: the handshake state machine (None: just hold the paw at p_nom with waiting stiffness
    for ``hold_s`` seconds); buffer: where each step is recorded (a new one if None); timeout_s:
    waiting limit (s).

    This is the wire around handshake/control_step.py: LowState → the step's inputs (FR q, q̇,
    tauEst, IMU pitch), its torques → LowCmd. Time is the robot's (``RobotSteps`` on LowState.tick):
    the step advances, and the recording gets a row, once per control period of *robot* time; a
    tick of the loop without a new state repeats the last command (the Cartesian PD is never
    recomputed on a stale state).
    """

    def __init__(
        self,
        controller: ControllerSettings,
        p_nom: tuple[float, float, float],
        support: Sequence[float],
        kp: float,
        kd: float,
        machine: HandshakeStateMachine | None = None,
        buffer: RecordingBuffer | None = None,
        timeout_s: float = math.inf,
        hold_s: float = math.inf,
    ) -> None:
        self.controller = controller
        self.p_nom = p_nom
        self.support = joint_pd_cmd(support, kp, kd, first=3) + list(_RESERVED)
        self.machine = machine
        self.done = threading.Event()
        self.events: queue.SimpleQueue[str] = queue.SimpleQueue()
        self.step: ControlStep | None = None
        if machine is not None:
            buffer = buffer or RecordingBuffer(round(60.0 * controller.rate_hz), controller.rate_hz)
            self.step = ControlStep(machine, buffer, timeout_s, on_state=self.events.put)
        self.buffer = buffer
        self.hold_steps = math.inf if math.isinf(hold_s) else round(hold_s / controller.dt_s)
        self._held_steps = 0
        self.kp, self.kd = kp, kd
        self._last_tau = (0.0, 0.0, 0.0)
        self._hold_cmd: LowCmd | None = None
        self._cmd: LowCmd | None = None
        self.robot_steps = RobotSteps(controller.dt_s)

    @property
    def steps(self) -> int:
        """Control steps of robot time taken so far."""
        return self._held_steps if self.step is None else self.step.steps

    @property
    def timed_out(self) -> bool:
        """True when the wait for a grasp ran out (timeout_s)."""
        return self.step is not None and self.step.timed_out

    def _between(self, q: tuple[float, float, float]) -> LowCmd:
        """Once the handshake is done, until the next behaviour: hold the FR joints where they
        are with the motors' own PD (kp, kd) on top of the last torque (N·m), so the paw stays.

        Holding it by joint PD rather than in torque mode tells a waiting person (and the
        emulator's) that the robot is not waiting for a grasp yet: only ``perform`` waits in
        torque mode, so the grasp detector measures its nominal torques on a free paw.
        """
        if self._hold_cmd is None:
            tau = self._last_tau
            fr = [MotorCmd(MODE_SERVO, q[i], 0.0, tau[i], self.kp, self.kd) for i in range(3)]
            self._hold_cmd = LowCmd(fr + list(self.support))
        return self._hold_cmd

    def _torque_cmd(self, tau: tuple[float, float, float]) -> LowCmd:
        """FR in pure torque mode (N·m; Kp = Kd = 0, the stop sentinels), the support legs' PD."""
        t0, t1, t2 = tau
        return LowCmd(
            [
                MotorCmd(MODE_SERVO, POS_STOP_F, VEL_STOP_F, t0, 0.0, 0.0),
                MotorCmd(MODE_SERVO, POS_STOP_F, VEL_STOP_F, t1, 0.0, 0.0),
                MotorCmd(MODE_SERVO, POS_STOP_F, VEL_STOP_F, t2, 0.0, 0.0),
                *self.support,
            ]
        )

    def __call__(self, state: LowState, t_s: float) -> LowCmd:
        n = self.robot_steps(state)
        m = state.motors
        if self.step is not None and self.done.is_set():  # every tick, stale state or not
            return self._between((m[0].q, m[1].q, m[2].q))
        if n == 0 and self._cmd is not None:
            return self._cmd  # no new state: the same command, nothing advances
        n = max(1, n)
        q = (m[0].q, m[1].q, m[2].q)
        dq = (m[0].dq, m[1].dq, m[2].dq)
        step = self.step
        if step is None:  # holding the paw at its nominal position (prepare)
            out = cartesian_pd(
                q, dq, self.p_nom, self.controller.waiting_stiffness, self.controller
            )
            self._cmd = cmd = self._torque_cmd(out.tau)
            if not self.done.is_set():
                self._last_tau = out.tau
                self._held_steps += n
                if self._held_steps >= self.hold_steps:
                    self.done.set()
            return cmd
        tau = step.command(q, dq, state.imu.rpy[1]).tau
        self._cmd = cmd = self._torque_cmd(tau)
        self._last_tau = tau
        tau_est = (m[0].tau_est, m[1].tau_est, m[2].tau_est)
        for _ in range(n):  # one row and one step of the state machine per robot step
            new = step.advance(tau_est)
            self.buffer.stamp(state.tick, t_s)  # the row's measured clocks
            if new == DONE or step.timed_out:
                self.done.set()
            if new is not None or step.timed_out:
                break  # the next state's target comes with the next robot step
        return cmd
