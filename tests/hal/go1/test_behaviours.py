"""Behaviours of the control process: robot-time stepping, the gain ramp, no PD on stale states."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from quadshake_cli.hal.go1.behaviours import FROZEN_TICKS, Glide, PawBehaviour, RobotSteps
from quadshake_cli.hal.go1.wire import Imu, LowState, MotorState
from quadshake_cli.hal.recording import RecordingBuffer
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.handshake.settings import ControllerSettings, GraspSettings
from quadshake_cli.handshake.state_machine import HandshakeStateMachine

PAW_Q = (-0.1, 0.2, -1.97)
P_NOM = (0.16, -0.08, -0.2)


def state(tick: int, q=PAW_Q) -> LowState:
    motors = tuple(MotorState(0x0A, q[i % 3], 0.0, 0.0, 1.0, 40) for i in range(12))
    return LowState(motors=motors + (MotorState(),) * 8, tick=tick)


def test_robot_steps_count_periods_of_robot_time() -> None:
    steps = RobotSteps(0.001)
    s = state(100)
    assert steps(s) == 1  # the first state
    assert steps(s) == 0  # the same state again: nothing new
    assert steps(state(101)) == 1
    assert steps(state(104)) == 3  # the robot advanced 3 ms between the states we saw
    assert steps(state(0xFFFFFFFF - 0)) == 1 and steps.gaps == 1  # a jump we cannot use
    assert steps(state(0)) == 1  # the u32 wraps by one ms
    slow = RobotSteps(0.002)  # 500 Hz against a 1 kHz tick: a fraction is carried over
    assert [slow(state(t)) for t in (10, 11, 12, 13, 14)] == [1, 0, 1, 0, 1]
    frozen = RobotSteps(0.001)  # a robot whose tick does not count: arrival time after a while
    counts = [frozen(state(7)) for _ in range(FROZEN_TICKS + 3)]
    assert counts[0] == 1 and sum(counts[1 : FROZEN_TICKS + 1]) == 0 and counts[-1] == 1


def test_glide_ramps_its_gains_before_it_moves() -> None:
    glide = Glide(None, (0.0, 0.8, -1.6) * 4, duration_s=0.2, kp=100.0, kd=2.0, ramp_s=0.1)
    first = glide(state(1, q=(0.0, 1.2, -2.7)), 0.0)
    assert first.motors[1].kp == 0.0 and first.motors[1].q == pytest.approx(1.2)
    half = glide(state(2, q=(0.0, 1.2, -2.7)), 0.05)
    assert half.motors[1].kp == pytest.approx(50.0) and half.motors[1].kd == pytest.approx(1.0)
    assert half.motors[1].q == pytest.approx(1.2)  # the target waits for the ramp
    later = glide(state(3, q=(0.0, 1.2, -2.7)), 0.2)
    assert later.motors[1].kp == 100.0 and 0.8 < later.motors[1].q < 1.2
    assert not glide.done.is_set()
    glide(state(4), 0.31)
    assert glide.done.is_set()


def test_the_handshake_advances_on_robot_time_and_repeats_on_stale_states() -> None:
    controller = ControllerSettings()
    handshake = Handshake(amplitude_cm=5.0, frequency_hz=2.0, stiffness=115.0, duration_s=1.0)
    sm = HandshakeStateMachine(handshake, P_NOM, controller, GraspSettings(), 0.2)
    buffer = RecordingBuffer(1000, 1000.0)
    paw = PawBehaviour(controller, P_NOM, PAW_Q * 4, 100.0, 2.0, machine=sm, buffer=buffer)
    s = state(500)
    first = paw(s, 0.0)
    assert paw(s, 0.001) is first  # no new state: the same command, nothing advanced
    assert buffer.n == 1 and paw.steps == 1
    paw(state(504), 0.002)  # 4 ms of robot time: 4 rows, 4 steps of the state machine
    assert buffer.n == 5 and paw.steps == 5
    rec = buffer.recording(None, {})
    assert rec.t[-1] == pytest.approx(4 * controller.dt_s)
    moved = paw(replace(state(505), motors=state(505, q=(-0.1, 0.25, -1.9)).motors), 0.003)
    assert moved is not first and moved.motors[0].kp == 0.0  # torque mode, recomputed


def test_after_the_handshake_every_tick_holds_the_paw_by_joint_pd() -> None:
    """Once the handshake is done, the paw is held by the motors' PD on every tick, also on a tick
    whose state the robot answered twice (its clock and ours beat: ticks advance 0, 2, 0, 2 …).

    Before the fix such a tick repeated the last torque-mode command (kp = 0, the shake's last
    torque, no feedback): the robot applies the newest command of its period, which under that
    beat was always the stale one, and the emulated FR leg fell to a joint limit while the
    session process (slow on a loaded machine) had not yet sent the next handshake."""
    controller = ControllerSettings()
    handshake = Handshake(amplitude_cm=5.0, frequency_hz=2.0, stiffness=115.0, duration_s=1.0)
    sm = HandshakeStateMachine(handshake, P_NOM, controller, GraspSettings(), 0.2)
    paw = PawBehaviour(controller, P_NOM, PAW_Q * 4, 100.0, 2.0, machine=sm)
    shaking = paw(state(10), 0.0)
    assert shaking.motors[0].kp == 0.0  # waiting under the Cartesian PD: torque mode
    paw.done.set()  # the handshake ended (DONE)
    ticks = [12, 12, 14, 14, 16, 16, 18]  # a beat: each state is seen twice
    held = [paw(state(t), 0.001 * i) for i, t in enumerate(ticks)]
    assert [c.motors[i].kp for c in held for i in range(3)] == [100.0] * (3 * len(ticks))
    assert [c.motors[i].kd for c in held for i in range(3)] == [2.0] * (3 * len(ticks))
    assert {c.motors[1].q for c in held} == {PAW_Q[1]}  # where the paw was when it ended


STRAIGHT = (0.0, 0.0, 0.0)  # the FR leg straight down: foot (0, −0.08, −0.426) m, by hand
P_ABOVE = (0.0, -0.08, -0.40)  # 26 mm above it
FAST = GraspSettings(settle_s=0.002, nominal_window_s=0.002, debounce_s=0.001)


def leg_state(tick: int, tau_est=(0.5, -1.0, 0.25), pitch: float = -0.5) -> LowState:
    motors = tuple(MotorState(0x0A, 0.0, 0.0, 0.0, tau_est[i % 3], 40) for i in range(12))
    return LowState(motors=motors + (MotorState(),) * 8, imu=Imu(rpy=(0.0, pitch, 0.0)), tick=tick)


def paw_handshake(timeout_s: float = 60.0) -> tuple[PawBehaviour, RecordingBuffer]:
    controller = ControllerSettings()
    handshake = Handshake(amplitude_cm=5.0, frequency_hz=2.5, stiffness=120.0, duration_s=0.004)
    sm = HandshakeStateMachine(handshake, P_ABOVE, controller, FAST, 0.003)
    buffer = RecordingBuffer(4, 1000.0)  # grows as needed
    paw = PawBehaviour(controller, P_ABOVE, PAW_Q * 4, 100.0, 2.0, machine=sm, buffer=buffer,
                       timeout_s=timeout_s)  # fmt: skip
    return paw, buffer


def test_the_paw_sends_the_control_steps_torques_and_records_the_measured_ones() -> None:
    paw, buffer = paw_handshake()
    cmd = paw(leg_state(10), 0.0)
    # waiting k = 200 N/m at rest: F = (0, 0, 5.2) N, τ = Jᵀ F = (−0.08·5.2, 0, 0) N·m
    fr = cmd.motors[:3]
    assert [m.tau for m in fr] == pytest.approx([-0.416, 0.0, 0.0], abs=1e-12)
    assert all(m.kp == 0.0 and m.kd == 0.0 for m in fr)  # pure torque
    assert cmd.motors[3].kp == 100.0 and cmd.motors[3].q == PAW_Q[0]  # the support's joint PD
    rec = buffer.recording(None)
    assert rec.tau[0].tolist() == [0.5, -1.0, 0.25]  # tauEst, as the drivers report it
    assert rec.p[0] == pytest.approx((0.0, -0.08, -0.426), abs=1e-15)
    assert rec.z[0] == pytest.approx(-0.026 * math.cos(0.5), abs=1e-15)
    assert math.isnan(rec.hand[0, 0]) and rec.pitch[0] == -0.5


def test_a_handshake_reports_its_states_then_holds_the_paw_even_on_stale_states() -> None:
    paw, buffer = paw_handshake()
    tick = 10
    while not paw.done.is_set():
        armed = paw.step.armed
        paw(leg_state(tick, (1.0, -2.0, 0.25) if armed else (0.5, -1.0, 0.25)), 0.0)
        tick += 1
    events = []
    while not paw.events.empty():
        events.append(paw.events.get())
    assert events == ["shaking", "returning", "done"]
    assert buffer.recording(paw.machine.grasp_s).state.tolist() == [0] * 5 + [1] * 4 + [2] * 3
    assert paw.machine.grasp_s == pytest.approx(0.005) and not paw.timed_out
    s = leg_state(tick)
    hold = paw(s, 0.0)
    assert hold.motors[0].kp == 100.0  # done: joint PD holds the paw where it is
    assert paw(s, 0.001) is hold  # a stale state repeats the hold, not the last torque command
    assert buffer.n == 12  # nothing more is recorded


def test_each_row_keeps_the_robot_tick_and_the_host_time_it_was_computed_at() -> None:
    paw, buffer = paw_handshake()
    paw(leg_state(100), 0.25)
    paw(leg_state(103), 0.2513)  # 3 ms of robot time seen at once: 3 rows from that state
    clock = buffer.recording(None).clock
    assert clock.tolist() == [[100, 0.25], [103, 0.2513], [103, 0.2513], [103, 0.2513]]


def test_a_wait_without_a_grasp_times_out_on_robot_time() -> None:
    paw, buffer = paw_handshake(timeout_s=0.010)
    paw(leg_state(100), 0.0)
    paw(leg_state(105), 0.0)  # 5 ms of robot time in one state
    assert not paw.done.is_set() and buffer.n == 6
    paw(leg_state(110), 0.0)
    assert paw.timed_out and paw.done.is_set() and buffer.n == 10
