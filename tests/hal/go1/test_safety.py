"""Go1 safety layer: clamping, the SDK-style guards, tilt, watchdog, and the property that no packet
leaving the backend carries a torque, gain or angle outside the limits."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support.go1_vectors import VECTORS

from quadshake_cli.hal.go1.safety import (
    GuardSettings,
    PowerProtect,
    Safety,
    SafetyLimits,
    TiltGuard,
    Watchdog,
    clamp_low_cmd,
    damping_cmd,
    measured_power_w,
    position_protect,
    violations,
)
from quadshake_cli.hal.go1.wire import (
    POS_STOP_F,
    VEL_STOP_F,
    Imu,
    LowCmd,
    LowState,
    MotorCmd,
    MotorState,
    decode_low_cmd,
    encode_low_cmd,
)

LIMITS = SafetyLimits.go1()
SIT_Q = (-0.123, 0.086, -1.898, -0.510, 1.285, -1.570, 0.017, 1.291, -2.522, -0.017, 1.291, -2.522)


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def state_with(
    q=SIT_Q, dq=(0.0,) * 12, tau=(0.0,) * 12, rpy=(0.0, 0.0, 0.0), temperature=40, mode=0x0A
) -> LowState:
    motors = (
        tuple(MotorState(mode, q[i], dq[i], 0.0, tau[i], temperature) for i in range(12))
        + (MotorState(),) * 8
    )
    return LowState(motors=motors, imu=Imu(rpy=rpy))


def test_damping_cmd_is_the_sdk_trip_vector() -> None:
    packet = encode_low_cmd(damping_cmd())
    assert packet.hex() == next(
        v["packet_hex"] for v in VECTORS["lowcmd_vectors"] if v["name"] == "all_damping"
    )
    assert all(m.mode == 0 and m.tau == m.kp == m.kd == 0 for m in damping_cmd().motors[:12])
    assert violations(damping_cmd(), LIMITS) == []


def test_clamp_examples() -> None:
    cmd = LowCmd()
    cmd.motors[0] = MotorCmd(0x0A, 2.0, 50.0, -100.0, 500.0, -3.0)  # FR hip
    cmd.motors[2] = MotorCmd(0x0A, -0.5, 1.0, 40.0, 10.0, 1.0)  # FR calf: q above −0.837
    cmd.motors[4] = MotorCmd(0x07, 1.0, 0.0, 1.0, 5.0, 1.0)  # FL thigh: unknown mode
    cmd.motors[5] = MotorCmd(0x0A, float("nan"), float("inf"), float("nan"), 20.0, 2.0)
    cmd.motors[13] = MotorCmd(0x0A, 0.0, 0.0, 5.0, 5.0, 5.0)  # a reserved slot
    out = clamp_low_cmd(cmd, LIMITS)
    hip, calf, thigh, calf_fl = out.motors[0], out.motors[2], out.motors[4], out.motors[5]
    assert hip.q == pytest.approx(1.047, abs=1e-6) and hip.q <= 1.047
    assert hip.dq == pytest.approx(30.1, abs=1e-5) and hip.dq <= 30.1
    assert hip.tau == pytest.approx(-23.7, abs=1e-5) and hip.tau >= -23.7
    assert hip.kp == 200.0 and hip.kd == 0.0
    assert calf.q == pytest.approx(-0.837, abs=1e-6) and calf.tau == pytest.approx(35.55, abs=1e-5)
    assert thigh.mode == 0x00  # anything but servo / damping becomes damping
    # no usable angle: no position term; no usable velocity: damp toward rest; NaN torque → 0
    assert calf_fl.q == POS_STOP_F and calf_fl.kp == 0.0
    assert calf_fl.dq == 0.0 and calf_fl.kd == 2.0 and calf_fl.tau == 0.0
    assert out.motors[13] == MotorCmd()
    assert violations(cmd, LIMITS) != [] and violations(out, LIMITS) == []


def test_torque_mode_keeps_stop_sentinels_only_without_gains() -> None:
    cmd = LowCmd()
    cmd.motors[1] = MotorCmd(0x0A, POS_STOP_F, VEL_STOP_F, 3.0, 0.0, 0.0)  # pure torque
    cmd.motors[2] = MotorCmd(0x0A, POS_STOP_F, VEL_STOP_F, 3.0, 10.0, 1.0)  # sentinel + gains
    out = clamp_low_cmd(cmd, LIMITS)
    assert out.motors[1] == MotorCmd(0x0A, POS_STOP_F, VEL_STOP_F, 3.0, 0.0, 0.0)
    # the SDK's PositionLimit would turn PosStopF into the joint maximum and pull there with Kp
    assert out.motors[2].q == POS_STOP_F and out.motors[2].kp == 0.0
    assert out.motors[2].dq == 0.0 and out.motors[2].kd == 1.0


def test_right_leg_hip_interval_is_mirrored() -> None:
    limits = SafetyLimits.go1(
        joint_min_rad=(-0.5, -0.663, -2.721), joint_max_rad=(1.0, 2.966, -0.837)
    )
    cmd = LowCmd()
    for i in (0, 3, 6, 9):
        cmd.motors[i] = MotorCmd(0x0A, 0.9, 0.0, 0.0, 10.0, 1.0)
    out = clamp_low_cmd(cmd, limits)
    assert [round(out.motors[i].q, 5) for i in (0, 3, 6, 9)] == [0.5, 0.9, 0.5, 0.9]


def test_limits_from_robot_settings() -> None:
    limits = SafetyLimits.from_mapping({"kp_max": 80, "torque_nm": [10, 10, 15]})
    assert limits.kp_max == 80.0 and limits.torque_nm == (10.0, 10.0, 15.0)
    assert limits.joint_max_rad == (1.047, 2.966, -0.837)
    with pytest.raises(ValueError):
        SafetyLimits.go1(joint_min_rad=(1.0, 0.0, 0.0), joint_max_rad=(0.0, 1.0, 1.0))


# ------------------------------------------------------------------------------- property test

any_float = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from(
    [POS_STOP_F, VEL_STOP_F, 1.047, -2.721, 2.966, 23.7, 35.55, 200.0, 10.0, 1e9, -0.0]
)
motors = st.builds(
    MotorCmd, st.integers(0, 255), any_float, any_float, any_float, any_float, any_float
)


@settings(max_examples=150, deadline=None)
@given(st.lists(motors, min_size=20, max_size=20))
def test_no_packet_leaves_outside_the_limits(wanted: list[MotorCmd]) -> None:
    # the soft start (tested below) would scale the first command: this is about the clamp
    safety = Safety(SafetyLimits.go1(soft_start_s=0.0), GuardSettings(), FakeClock())
    safety.on_state(state_with())
    sent = safety.command(LowCmd(motors=wanted))
    decoded = decode_low_cmd(encode_low_cmd(sent))  # what the robot would receive
    assert violations(decoded, LIMITS) == []
    for m, wanted_m in zip(decoded.motors[:12], wanted[:12], strict=True):
        assert abs(m.tau) <= 35.55 and 0 <= m.kp <= 200.0 and 0 <= m.kd <= 10.0
        assert -2.721 <= m.q <= 2.966 or (m.q == POS_STOP_F and m.kp == 0.0)
        if math.isfinite(wanted_m.tau) and abs(wanted_m.tau) <= 23.0:  # in range: kept ± 1 LSB
            assert abs(m.tau - wanted_m.tau) < 1 / 256 + 1e-6


# ------------------------------------------------------------------------------------- guards


def test_power_protect_counter_semantics() -> None:
    hot = state_with(dq=(1.0,) * 12, tau=(9.0,) * 12)  # 108 W
    cool = state_with()
    assert measured_power_w(hot) == pytest.approx(108.0)
    guard = PowerProtect(factor=1)
    assert [guard.check(hot) for _ in range(6)] == [True] * 5 + [False]  # trips on the 6th
    assert guard.counter == 6
    for _ in range(10):
        guard.check(hot)
    assert guard.counter == 10  # saturates
    results = [guard.check(cool) for _ in range(6)]
    assert results == [False, False, False, False, True, True] and guard.counter == 4
    assert PowerProtect(factor=0).limit_w == 100.0  # clamped to 1
    assert PowerProtect(factor=50).limit_w == 1000.0  # clamped to 10
    assert all(PowerProtect(factor=5).check(hot) for _ in range(20))


def test_position_protect() -> None:
    assert position_protect(state_with(), LIMITS) is None
    q = list(SIT_Q)
    q[8] = -2.721 + 0.05  # RR calf within 5° of its minimum
    msg = position_protect(state_with(q=q), LIMITS)
    assert msg is not None and msg.startswith("RR_2")
    q[8] = -3.0
    assert "RR_2" in position_protect(state_with(q=q), LIMITS)
    assert position_protect(state_with(q=q), LIMITS, margin_rad=0.0) is not None


def test_tilt_guard() -> None:
    guard = TiltGuard(math.radians(15))
    sit = (0.01, math.radians(-25), 0.0)
    assert guard.check(state_with(rpy=sit)) is None  # no reference: envelope only
    assert guard.check(state_with(rpy=(math.radians(35), 0.0, 0.0))) is not None
    guard.set_reference(sit[0], sit[1])
    assert guard.check(state_with(rpy=(0.01 + math.radians(14), sit[1], 0.0))) is None
    assert "roll" in guard.check(state_with(rpy=(0.01 + math.radians(16), sit[1], 0.0)))
    assert guard.check(state_with(rpy=(0.01, sit[1] - math.radians(16), 0.0))) is not None
    assert guard.check(state_with(rpy=(float("nan"), 0.0, 0.0))) is not None


def test_watchdog() -> None:
    clock = FakeClock()
    dog = Watchdog(0.02, clock)
    assert not dog.fed and dog.expired()
    dog.feed()
    clock.t = 0.019
    assert not dog.expired()
    clock.t = 0.021
    assert dog.expired() and dog.silence_s() == pytest.approx(0.021)
    with pytest.raises(ValueError):
        Watchdog(0.0, clock)


def test_safety_supervisor_latches_and_damps() -> None:
    clock = FakeClock()
    no_soft_start = SafetyLimits.go1(soft_start_s=0.0)  # the soft start is tested below
    safety = Safety(no_soft_start, GuardSettings(watchdog_s=0.02), clock)
    wanted = LowCmd()
    wanted.motors[0] = MotorCmd(0x0A, 0.0, 0.0, 1.0, 20.0, 1.0)
    assert safety.command(wanted) == damping_cmd()  # no state yet: damping, but no fault
    assert safety.fault is None
    safety.on_state(state_with())
    assert safety.command(wanted).motors[0] == MotorCmd(0x0A, 0.0, 0.0, 1.0, 20.0, 1.0)
    clock.t = 0.015
    safety.on_state(state_with())
    clock.t = 0.036  # 21 ms of silence
    assert safety.command(wanted) == damping_cmd()
    assert "no valid LowState for 21 ms" in safety.fault
    safety.on_state(state_with())  # states come back: still latched
    assert safety.command(wanted) == damping_cmd()
    safety.reset()
    assert safety.command(wanted).motors[0].mode == 0x0A


@pytest.mark.parametrize(
    ("state", "needle"),
    [
        (state_with(rpy=(math.radians(40), 0.0, 0.0)), "tipping"),
        (state_with(temperature=95), "overheating"),
        (state_with(mode=0x08), "overheating"),
    ],
)
def test_state_guards_trip_the_supervisor(state: LowState, needle: str) -> None:
    safety = Safety(LIMITS, GuardSettings(), FakeClock())
    assert safety.on_state(state) is not None
    assert needle in safety.fault
    assert safety.command(LowCmd()) == damping_cmd()


def test_power_guard_in_supervisor_and_trip_from_outside() -> None:
    safety = Safety(LIMITS, GuardSettings(power_factor=1.0), FakeClock())
    hot = state_with(dq=(1.0,) * 12, tau=(9.0,) * 12)
    faults = [safety.on_state(hot) for _ in range(6)]
    assert faults[:5] == [None] * 5 and "power protection" in faults[5]
    other = Safety(LIMITS, GuardSettings(), FakeClock())
    other.on_state(state_with())
    other.trip("operator pressed stop")
    other.trip("second reason")
    assert other.fault == "operator pressed stop"
    assert other.command(LowCmd()) == damping_cmd()


def test_guard_settings_from_robot_settings() -> None:
    g = GuardSettings.from_mapping({"watchdog_s": 0.05, "tilt_limit_deg": 10.0, "rate_hz": 1000})
    assert g.watchdog_s == 0.05 and g.tilt_limit_deg == 10.0 and g.power_factor == 2.0


def motor_law_nm(m: MotorCmd, s: MotorState) -> float:
    """The torque (N·m) a motor applies for command m at measured state s (docs/specs §6)."""
    tau = m.tau
    if m.kp and m.q != POS_STOP_F:
        tau += m.kp * (m.q - s.q)
    if m.kd:
        tau += m.kd * ((0.0 if m.dq == VEL_STOP_F else m.dq) - s.dq)
    return tau


def test_first_torque_after_enabling_each_joint_stays_within_the_bound() -> None:
    """A lying robot (calves folded) asked to stand at once with full gains: without the soft
    start the calves would get kp·Δq ≈ 100 N·m (clamped 35.55) in the first command."""
    lying = (0.0, 1.2, -2.7) * 4
    clock = FakeClock()
    limits = SafetyLimits.go1(first_torque_nm=2.0, soft_start_s=0.5)
    safety = Safety(limits, GuardSettings(position_margin_rad=None), clock)
    state = state_with(q=lying)
    safety.on_state(state)
    stand = LowCmd([MotorCmd(0x0A, q, 0.0, 0.0, 100.0, 2.0) for q in (0.0, 0.8, -1.6) * 4])
    first = safety.command(stand)
    torques = [motor_law_nm(first.motors[i], state.motors[i]) for i in range(12)]
    assert max(abs(t) for t in torques) <= 2.0 + 1e-9
    assert max(abs(t) for t in torques) > 1.9  # scaled to the bound, not zeroed
    # the bound rises linearly: 0.25 s later half of the way to the calf's 35.55 N·m
    clock.t = 0.25
    safety.on_state(state)
    half = safety.command(stand)
    calf = abs(motor_law_nm(half.motors[2], state.motors[2]))
    assert calf == pytest.approx(2.0 + 0.5 * (35.55 - 2.0), rel=1e-6)
    clock.t = 0.51
    safety.on_state(state)
    assert safety.command(stand).motors[2] == clamp_low_cmd(stand, limits).motors[2]
    # a joint that goes back to damping starts softly again when it is enabled once more
    damped = LowCmd(list(stand.motors))
    damped.motors[2] = MotorCmd(0x00)
    safety.command(damped)
    again = safety.command(stand)
    assert abs(motor_law_nm(again.motors[2], state.motors[2])) <= 2.0 + 1e-9
    assert again.motors[5] == clamp_low_cmd(stand, limits).motors[5]  # FL calf stayed enabled


def test_first_torque_bound_comes_from_the_robot_settings() -> None:
    from quadshake_cli.hal.go1.settings import load_go1_settings

    limits = load_go1_settings(bench_config="").limits
    assert limits.first_torque_nm == 2.0 and limits.soft_start_s == 0.5


def with_remote(state: LowState, *buttons: str) -> LowState:
    """state with the remote's buttons held (bits of wirelessRemote bytes 2–3)."""
    from dataclasses import replace

    from quadshake_cli.hal.go1.safety import button_mask

    mask = button_mask(buttons)
    raw = bytearray(40)
    raw[2], raw[3] = mask & 0xFF, mask >> 8
    return replace(state, wireless_remote=bytes(raw))


def test_the_remote_e_stop_damps_only_with_all_its_buttons() -> None:
    from quadshake_cli.hal.go1.safety import remote_buttons

    assert remote_buttons(with_remote(state_with(), "L2", "B")) == (1 << 5) | (1 << 9)
    for held, trips in ((("L2",), False), (("B",), False), (("A", "B"), False),
                        (("L2", "B"), True), (("L2", "B", "up"), True)):  # fmt: skip
        safety = Safety(LIMITS, GuardSettings(estop_buttons=("L2", "B")), FakeClock())
        safety.on_state(with_remote(state_with(), *held))
        assert (safety.fault is not None) is trips, held
        if trips:
            assert "remote e-stop (L2+B held)" in safety.fault
            assert safety.command(LowCmd()) == damping_cmd()
    quiet = Safety(LIMITS, GuardSettings(estop_buttons=()), FakeClock())
    quiet.on_state(with_remote(state_with(), "L2", "B"))
    assert quiet.fault is None  # no e-stop configured
    with pytest.raises(ValueError, match="unknown remote button 'Z'"):
        Safety(LIMITS, GuardSettings(estop_buttons=("Z",)), FakeClock())


def test_a_low_battery_during_the_session_damps() -> None:
    from dataclasses import replace

    from quadshake_cli.hal.go1.wire import BmsState

    for soc, trips in ((90, False), (15, False), (14, True), (0, False)):  # 0 %: not reported
        safety = Safety(LIMITS, GuardSettings(battery_min_pct=15), FakeClock())
        safety.on_state(replace(state_with(), bms=BmsState(soc=soc)))
        assert (safety.fault is not None) is trips, soc
    assert "battery at 14 % (below 15 %)" in safety_fault_for(14)


def safety_fault_for(soc: int) -> str:
    from dataclasses import replace

    from quadshake_cli.hal.go1.wire import BmsState

    safety = Safety(LIMITS, GuardSettings(battery_min_pct=15), FakeClock())
    safety.on_state(replace(state_with(), bms=BmsState(soc=soc)))
    return safety.fault or ""


def test_e_stop_and_battery_come_from_the_robot_settings() -> None:
    from quadshake_cli.hal.go1.settings import load_go1_settings

    guards = load_go1_settings(bench_config="").guards
    assert guards.estop_buttons == ("L2", "B") and guards.battery_min_pct == 15


def test_a_jump_of_the_robot_tick_trips_even_when_states_keep_arriving() -> None:
    """A client that stalled reads the queued states late: they arrive 'now', but their ticks
    show the robot went unseen for longer than the watchdog."""
    from dataclasses import replace

    clock = FakeClock()
    safety = Safety(LIMITS, GuardSettings(watchdog_s=0.02), clock)
    for tick in (100, 101, 102, 120):  # gaps of 1, 1, 18 ms: within 20 ms
        safety.on_state(replace(state_with(), tick=tick))
    assert safety.fault is None
    safety.on_state(replace(state_with(), tick=145))  # 25 ms unseen
    assert "robot tick jumped 25 ms" in safety.fault
    wraps = Safety(LIMITS, GuardSettings(watchdog_s=0.02), clock)
    wraps.on_state(replace(state_with(), tick=0xFFFFFFFE))
    wraps.on_state(replace(state_with(), tick=3))  # the u32 wraps: a gap of 5 ms
    wraps.on_state(replace(state_with(), tick=1))  # a reset (backwards): not a gap
    assert wraps.fault is None


def test_a_stalled_loop_trips_on_the_next_command() -> None:
    clock = FakeClock()
    safety = Safety(LIMITS, GuardSettings(watchdog_s=0.02), clock)
    assert safety.check_sent(None, 5.0) is None  # nothing sent yet
    assert safety.check_sent(1.000, 1.015) is None
    assert "no command sent for 35 ms" in safety.check_sent(1.000, 1.035)
