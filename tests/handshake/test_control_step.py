"""The one control step both backends drive: worked numbers for the command and the row, and the
transitions (grasp → shaking with the axis frozen, the waiting time-out, free air, resuming a wait).

The leg is straight down (q = 0), where the Go1 kinematics are done by hand (l1 = 0.08 m,
l2 = l3 = 0.213 m, right leg): foot p = (0, −0.08, −0.426) m and
J = [[0, −0.426, −0.213], [0.426, 0, 0], [−0.08, 0, 0]] m/rad.
"""

from __future__ import annotations

import math

import pytest

from quadshake_cli.handshake.control_step import ControlStep, StepCommand
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.handshake.settings import ControllerSettings, GraspSettings
from quadshake_cli.handshake.state_machine import HandshakeStateMachine

P_NOM = (0.0, -0.08, -0.40)  # 26 mm above the straight leg's foot
Q0 = (0.0, 0.0, 0.0)
FOOT_Q0 = (0.0, -0.08, -0.426)
TAU_NOM = (0.5, -1.0, 0.25)  # what the drivers report while waiting (N·m)
GRASPED = (1.0, -2.0, 0.25)  # two joints at 200 % of nominal
#: the detector arms after 2 settle + 2 window steps and trips after 1 step over the threshold
FAST = GraspSettings(settle_s=0.002, nominal_window_s=0.002, debounce_s=0.001)


class Rows:
    """A recorder that keeps each row as the step hands it over."""

    def __init__(self) -> None:
        self.rows: list[dict] = []

    def append(self, t, state, p_d, p, v, q, dq, tau, z_d, z, pitch, hand=None, hand_z=math.nan):
        self.rows.append(dict(t=t, state=state, p_d=p_d, p=p, v=v, q=q, dq=dq, tau=tau, z_d=z_d,
                              z=z, pitch=pitch, hand=hand, hand_z=hand_z))  # fmt: skip


def make(handshake=None, timeout_s=math.inf, free_air=False, events=None, return_s=0.003):
    handshake = handshake or Handshake(5.0, 2.5, 120.0, duration_s=0.004)
    sm = HandshakeStateMachine(handshake, P_NOM, ControllerSettings(), FAST, return_s)
    rows = Rows()
    on_state = None if events is None else events.append
    return ControlStep(sm, rows, timeout_s, on_state, free_air), rows


def test_a_waiting_step_commands_the_cartesian_pd_and_records_its_row() -> None:
    step, rows = make()
    # k = 200 N/m waiting, Kd = 4 N·s/m, Kd_joint = 0.8: v = J q̇ = (−0.426, 0, 0) m/s,
    # F = 200·(0, 0, 0.026) − 4·v = (1.704, 0, 5.2) N, τ = Jᵀ F − 0.8 q̇
    cmd = step.command(Q0, (0.0, 1.0, 0.0), -0.5)
    assert isinstance(cmd, StepCommand)
    assert cmd.tau == pytest.approx((-0.416, -1.525904, -0.362952), abs=1e-12)
    assert cmd.p == pytest.approx(FOOT_Q0, abs=1e-15)
    assert cmd.v == pytest.approx((-0.426, 0.0, 0.0), abs=1e-15)
    assert cmd.p_d == P_NOM
    assert cmd.z == pytest.approx(-0.026 * math.cos(0.5), abs=1e-15)  # on the axis at θ = −0.5
    assert rows.rows == []  # nothing is recorded before the step is accounted for
    assert step.advance(TAU_NOM) is None
    (row,) = rows.rows
    assert row["t"] == 0.0 and row["state"] == 0  # waiting
    assert row["p_d"] == P_NOM and row["q"] == Q0 and row["dq"] == (0.0, 1.0, 0.0)
    assert row["tau"] == TAU_NOM  # the drivers' estimate, not the command
    assert row["z_d"] == 0.0 and row["z"] == pytest.approx(-0.022817146, abs=1e-9)
    assert row["pitch"] == -0.5 and row["hand"] is None and math.isnan(row["hand_z"])
    step.command(Q0, (0.0, 0.0, 0.0), -0.5)
    step.advance(TAU_NOM, hand=(0.3, -0.1, -0.5), hand_z=0.01)
    assert rows.rows[1]["t"] == pytest.approx(0.001) and rows.rows[1]["hand"] == (0.3, -0.1, -0.5)
    assert rows.rows[1]["hand_z"] == 0.01


def test_the_grasp_starts_the_shake_with_the_axis_frozen_at_the_grasps_pitch() -> None:
    events: list[str] = []
    step, rows = make(events=events)
    for _ in range(4):  # settle, then the nominal torques
        step.command(Q0, Q0, -0.5)
        assert step.advance(TAU_NOM) is None
    assert step.armed and step.state == "waiting"
    step.command(Q0, Q0, -0.5)
    assert step.advance(GRASPED) == "shaking"
    assert events == ["shaking"] and step.machine.grasp_s == pytest.approx(0.005)
    # the first shaking step: p_d = p_nom at the handshake's k = 120 N/m, F = (0, 0, 3.12) N
    first = step.command(Q0, Q0, -0.2)
    assert first.tau == pytest.approx((-0.08 * 3.12, 0.0, 0.0), abs=1e-12)
    step.advance(GRASPED)
    step.command(Q0, Q0, -0.2)  # the trunk tilts: the axis stays where the grasp had it
    step.advance(GRASPED)
    shaking = rows.rows[5:]
    assert [r["state"] for r in shaking] == [1, 1]
    # z_d = a·sin(2πft) on the frozen axis: a = 5 cm, f = 2.5 Hz, t = 1 ms → 0.785 mm
    assert shaking[0]["z_d"] == pytest.approx(0.0, abs=1e-15)
    assert shaking[1]["z_d"] == pytest.approx(0.05 * math.sin(2 * math.pi * 2.5 * 0.001), abs=1e-12)
    # the measured foot on the grasp's axis (θ = −0.5), not on the new pitch's
    assert shaking[1]["z"] == pytest.approx(-0.022817146, abs=1e-9)
    assert shaking[1]["pitch"] == -0.2


def test_the_whole_handshake_reports_each_state_once_and_ends_done() -> None:
    events: list[str] = []
    step, rows = make(events=events)
    returned = []
    while step.state != "done":
        step.command(Q0, Q0, -0.5)
        returned.append(step.advance(GRASPED if step.armed else TAU_NOM))
    assert events == ["shaking", "returning", "done"]
    assert [r for r in returned if r is not None] == events
    # 5 steps waiting, 4 shaking (0.004 s), 3 returning (0.003 s)
    assert [r["state"] for r in rows.rows] == [0] * 5 + [1] * 4 + [2] * 3
    assert [r["t"] for r in rows.rows] == pytest.approx([i / 1000 for i in range(12)])


def test_waiting_times_out_after_timeout_s_without_a_grasp() -> None:
    step, rows = make(timeout_s=0.003)
    for expected in (False, False, True):
        step.command(Q0, Q0, -0.5)
        assert step.advance(TAU_NOM) is None
        assert step.timed_out is expected
    assert len(rows.rows) == 3 and step.state == "waiting"


def test_a_grasp_on_the_last_waiting_step_is_a_grasp_not_a_timeout() -> None:
    step, _ = make(timeout_s=0.005)
    for i in range(5):
        step.command(Q0, Q0, -0.5)
        new = step.advance(GRASPED if i == 4 else TAU_NOM)
    assert new == "shaking" and not step.timed_out


def test_free_air_shakes_as_soon_as_the_detector_is_armed() -> None:
    free, _ = make(free_air=True)
    held, _ = make()
    states = {}
    for name, step in (("free", free), ("held", held)):
        got = []
        for _ in range(6):
            step.command(Q0, Q0, -0.5)
            got.append(step.advance(TAU_NOM))
        states[name] = got
    assert states["free"] == [None] * 4 + ["shaking", None]
    assert states["held"] == [None] * 6


def test_a_resumed_wait_continues_like_the_wait_it_was_taken_from() -> None:
    original, rows = make()
    for _ in range(4):
        original.command(Q0, Q0, -0.5)
        original.advance(TAU_NOM)
    point = original.wait_point()
    assert point.steps == 4 and point.nominal == pytest.approx(TAU_NOM)
    resumed, resumed_rows = make()
    resumed.resume(point)
    for step in (original, resumed):
        step.command(Q0, Q0, -0.5)
        assert step.advance(GRASPED) == "shaking"
    assert resumed_rows.rows[0]["t"] == rows.rows[4]["t"] == pytest.approx(0.004)
    assert resumed.machine.grasp_s == original.machine.grasp_s
    with pytest.raises(RuntimeError, match="fresh"):
        resumed.resume(point)


def test_advance_before_any_command_is_refused() -> None:
    step, _ = make()
    with pytest.raises(RuntimeError, match="before command"):
        step.advance(TAU_NOM)
