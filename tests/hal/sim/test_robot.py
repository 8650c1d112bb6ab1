"""SimRobot on PyBullet: posture stability, tracking, grasp detection, synchronisation, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest
from support.sine_fit import sine_fit

from quadshake_cli.hal.robot import GraspTimeout, Robot
from quadshake_cli.hal.sim.hand import HandParams
from quadshake_cli.hal.sim.robot import SimRobot
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.handshake.rotation import roll_pitch
from quadshake_cli.handshake.settings import GraspSettings

# the paper's handshake A; people with a gentle tug and no entrainment, for clear comparisons
HANDSHAKE_A = Handshake(3.5, 1.53, 115.0)
STILL = HandParams(amplitude_cm=0.0, grasp_pull_cm=1.0, entrainment=0.0)


@pytest.fixture(scope="module")
def robot():
    """One prepared robot; restores the sitting state before every handshake."""
    with SimRobot(seed=0, restore_between=True) as r:
        r.prepare()
        yield r


def test_is_a_robot_and_sits_with_margin(robot: SimRobot) -> None:
    assert isinstance(robot, Robot)
    assert robot.support_margin_m >= 0.04
    roll, pitch = robot.sit_attitude
    assert abs(math.degrees(roll)) < 2.0
    assert -32.0 < math.degrees(pitch) < -20.0  # nose up


@pytest.fixture(scope="module")
def session_drift():
    """Max tilt (rad) and slide (m) of the base over 9 handshakes spanning the range, one sitting."""
    rng = np.random.default_rng(11)
    corners = [(a, f, k) for a in (1.0, 10.0) for f in (1.0, 3.5) for k in (30.0, 200.0)]
    shakes = [Handshake(*c) for c in corners] + [Handshake(0.0, 0.0, 30.0)]
    with SimRobot(rng=rng) as r:  # no restore: drift accumulates as in a session
        r.prepare()
        roll0, pitch0 = r.sit_attitude
        x0 = r.sit_position
        tilt = slide = 0.0
        for hs in shakes:
            r.hand = HandParams.sample(rng)
            rec = r.perform(hs)
            tilt = max(tilt, float(np.max(np.abs(rec.pitch - pitch0))))
            origin, quat = r.world.trunk_pose()
            roll, _ = roll_pitch(quat)
            tilt = max(tilt, abs(roll - roll0))
            slide = max(slide, math.dist(origin[:2], x0[:2]))
    return tilt, slide


def test_posture_tilt_stays_under_3_degrees(session_drift) -> None:
    assert math.degrees(session_drift[0]) < 3.0


def test_posture_slide_stays_under_5_mm(session_drift) -> None:
    assert session_drift[1] < 0.005


@pytest.mark.parametrize(("frequency", "minimum"), [(1.0, 0.85), (2.0, 0.75)])
def test_free_air_tracking_at_k200(robot: SimRobot, frequency: float, minimum: float) -> None:
    rec = robot.perform_free_air(Handshake(4.0, frequency, 200.0))
    shaking = rec.window("shaking")
    assert rec.shaking_s == pytest.approx(3.0, abs=0.002)
    amp, freq = sine_fit(rec.z[shaking], rec.rate_hz)
    amp_d, _ = sine_fit(rec.z_d[shaking], rec.rate_hz)
    assert amp_d == pytest.approx(0.04, rel=0.03)  # same estimator on both (its bias cancels)
    assert minimum <= amp / amp_d <= 1.05
    assert freq == pytest.approx(frequency, rel=0.02)


def test_a_handshake_reports_its_states_and_shakes_on_the_axis_of_the_grasp(
    robot: SimRobot,
) -> None:
    events: list[str] = []
    rec = robot.perform_free_air(Handshake(4.0, 2.0, 200.0), on_state=events.append)
    assert events == ["waiting", "shaking", "returning", "done"]
    shaking = rec.window("shaking")
    t = rec.t[shaking] - rec.t[shaking][0]
    # the commanded foot on the frozen shake axis is exactly z = a·sin(2πft), while the trunk's
    # pitch (recorded per step) moves under the shake
    np.testing.assert_allclose(rec.z_d[shaking], 0.04 * np.sin(2 * np.pi * 2.0 * t), atol=1e-12)
    assert np.ptp(rec.pitch[shaking]) > 1e-4
    assert rec.grasp_s == pytest.approx(rec.t[shaking][0])


def test_virtual_hand_grasp_trips_the_paper_rule_within_100_ms(robot: SimRobot) -> None:
    for seed in (1, 2, 3):
        robot.hand = HandParams.sample(np.random.default_rng(seed))
        rec = robot.perform(HANDSHAKE_A)
        latency = rec.grasp_s - rec.meta["hand_grasp_s"]
        assert 0.0 < latency <= 0.100
        first_shake = rec.t[np.argmax(rec.window("shaking"))]
        assert first_shake >= rec.meta["hand_grasp_s"]  # no shake before the hand holds the paw
        assert rec.meta["hand_release_s"] is not None  # they let go after the robot stopped


def test_no_hand_never_trips_and_times_out_clearly(robot: SimRobot) -> None:
    robot.hand = None
    robot.grasp_timeout_s = 10.0
    try:
        with pytest.raises(GraspTimeout, match="no grasp detected in 10 s") as caught:
            robot.perform(HANDSHAKE_A)
    finally:
        robot.grasp_timeout_s = 60.0
    # what the detector saw over those 10 s: after settling (1 s) and the nominal window (1 s),
    # every FR torque stayed within a few per cent of its nominal value, far from the 150 % rule
    rec = caught.value.recording
    assert rec.t[-1] == pytest.approx(10.0, abs=0.01)
    nominal = np.abs(rec.tau[(rec.t >= 1.0) & (rec.t < 2.0)].mean(axis=0))
    later = np.abs(rec.tau[rec.t >= 2.0])
    assert np.all(later.max(axis=0) / nominal < 1.03)


def test_deviation_detector_sees_a_push_that_unloads_gravity(robot: SimRobot) -> None:
    push_up = HandParams(amplitude_cm=0.0, grasp_pull_cm=-2.0, load_share=0.0, reach_after_s=0.2)
    robot.hand = push_up
    robot.grasp_timeout_s = 5.0
    try:
        robot.grasp = GraspSettings(detector="ratio")
        with pytest.raises(GraspTimeout):
            robot.perform(HANDSHAKE_A)
        robot.grasp = GraspSettings(detector="deviation")
        rec = robot.perform(HANDSHAKE_A)
        assert rec.grasp_s - rec.meta["hand_grasp_s"] <= 0.150
    finally:
        robot.grasp = GraspSettings()
        robot.grasp_timeout_s = 60.0


def _shake_with(robot: SimRobot, person: HandParams):
    robot.hand = person
    rec = robot.perform(HANDSHAKE_A)
    shaking = rec.window("shaking")
    error = rec.z[shaking] - rec.z_d[shaking]
    torque = float(np.abs(rec.tau[shaking]).mean(axis=0).sum())
    return float(np.sqrt(np.mean((error - error.mean()) ** 2))), torque, rec


def test_synchronisation_lowers_torque_and_deviation(robot: SimRobot) -> None:
    person = HandParams(grasp_pull_cm=1.0, entrainment=0.0)
    matched = person.with_preference(HANDSHAKE_A.amplitude_cm, HANDSHAKE_A.frequency_hz)
    mismatched = person.with_preference(8.0, 2.8)
    dev_m, tau_m, rec = _shake_with(robot, matched)
    dev_x, tau_x, _ = _shake_with(robot, mismatched)
    assert dev_m < 0.5 * dev_x
    assert tau_m < 0.8 * tau_x
    shaking = rec.window("shaking")
    assert np.all(np.isfinite(rec.hand_z[shaking]))  # the person's own motion is recorded


def test_same_seed_same_recording() -> None:
    def once():
        with SimRobot(hand=HandParams(), seed=5) as r:
            return r.perform(HANDSHAKE_A)

    a, b = once(), once()
    assert len(a) == len(b)
    np.testing.assert_array_equal(a.tau, b.tau)
    np.testing.assert_array_equal(a.hand, b.hand)


def test_ready_snapshot_gives_the_same_recording_as_simulating_every_step() -> None:
    """With restore_between, a handshake restored to "waiting, detector ready" records exactly
    what one simulated from the sitting state records."""
    second = Handshake(5.0, 2.0, 150.0)

    def session(snapshot: bool):
        with SimRobot(
            hand=HandParams(), rng=np.random.default_rng(1), restore_between=True,
            ready_snapshot=snapshot,
        ) as r:  # fmt: skip
            r.perform(HANDSHAKE_A)  # calibrates (and takes the snapshot)
            r.rng = np.random.default_rng(2)
            return r.perform(second)

    full, restored = session(False), session(True)
    assert full.meta["ready_snapshot_s"] == 0.0
    # the snapshot is taken at settle_s + nominal_window_s (2 s) into the wait
    assert restored.meta["ready_snapshot_s"] == pytest.approx(2.0)
    assert restored.grasp_s == full.grasp_s
    for name in ("t", "state", "p_d", "p", "v", "q", "dq", "tau", "hand", "z_d", "z", "hand_z"):
        np.testing.assert_array_equal(getattr(restored, name), getattr(full, name), err_msg=name)
    np.testing.assert_array_equal(restored.pitch, full.pitch)


def test_ready_snapshot_defaults_follow_restore_between() -> None:
    assert SimRobot(restore_between=True).ready_snapshot
    assert not SimRobot(restore_between=False).ready_snapshot
    assert not SimRobot(restore_between=True, realtime=True).ready_snapshot


def test_entrainment_a_passive_robot_leaves_the_frequency_a_shaking_one_pulls_it(
    robot: SimRobot,
) -> None:
    """The person perceives the paw relative to their own predicted motion (efference copy):
    their own echo no longer drags their frequency; the robot's motion pulls it part of the way."""
    person = HandParams(preferred_frequency_hz=1.6, amplitude_cm=4.0, entrainment=0.8)

    def frequency_shift(handshake: Handshake) -> tuple[float, float]:
        robot.hand = person
        robot.rng = np.random.default_rng(0)
        robot.perform(handshake)
        hand = robot.last_hand
        return hand.shaking_frequency_hz - hand.preferred_frequency_hz, hand.preferred_frequency_hz

    for k in (30.0, 200.0):
        shift, _ = frequency_shift(Handshake(0.0, 0.0, k))
        assert abs(shift) < 0.12  # Hz; the colleague's diagnosis: −0.3…−0.5 Hz before
    for f_robot in (1.2, 2.0):
        shift, pref = frequency_shift(Handshake(4.0, f_robot, 200.0))
        share = shift / (f_robot - pref)
        assert 0.15 < share < 0.8  # towards the robot, not all the way
