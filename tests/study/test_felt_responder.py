"""The optional felt-interaction virtual subject: physics matters to its choices when asked to."""

from pathlib import Path

import numpy as np
import pytest

from quadshake_cli.hal.instant import InstantRobot, empty_recording
from quadshake_cli.hal.recording import RecordingBuffer
from quadshake_cli.handshake.params import Handshake, ParameterRanges
from quadshake_cli.learning import SimulatedUser
from quadshake_cli.study.records import SessionRecords
from quadshake_cli.study.responders import (
    FeltInteraction,
    FeltVirtualSubject,
    Question,
    VirtualSubject,
)
from quadshake_cli.study.runner import SessionRunner

RANGES = ParameterRanges()
TINY = Path(__file__).resolve().parents[1] / "data" / "tiny.yaml"


class TorqueRobot(InstantRobot):
    """Every handshake 'felt' as a torque of stiffness / 50 N·m while shaking (10 samples)."""

    def perform(self, handshake, on_state=None):
        super().perform(handshake, on_state)
        buf = RecordingBuffer(10)
        tau = np.full(3, handshake.stiffness / 50.0)
        for i in range(10):
            z = 0.01 * np.sin(i)
            buf.append(i / 1000, 1, np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3),
                       np.zeros(3), tau, z, z, 0.9, hand_z=z)  # fmt: skip
        return buf.recording(grasp_s=0.0)


def stiff_lover(seed: int = 3) -> SimulatedUser:
    """Cares only about stiffness, ideal 200 N/m, nearly never lapses."""
    return SimulatedUser(np.array([5.0, 2.0, 200.0]), np.array([0.0, 0.0, 1.0]), 50.0, 0.0, RANGES)


def ask(subject, felt, a: Handshake, b: Handshake, trial: str = "T01") -> str:
    robot = felt.wrap(TorqueRobot)()
    with robot:
        robot.prepare()
        robot.perform(a)
        robot.perform(b)
    return subject.respond(Question("pair", trial, "training", {"A": a, "B": b}))


def test_without_weights_it_answers_exactly_like_the_choice_model():
    felt = FeltInteraction()
    user = stiff_lover()
    plain = VirtualSubject(9, RANGES, user=user)
    feeling = FeltVirtualSubject(9, RANGES, felt, user=user)
    rng = np.random.default_rng(0)
    for n in range(40):
        a = Handshake(5.0, 2.0, float(rng.uniform(30, 200)))
        b = Handshake(5.0, 2.0, float(rng.uniform(30, 200)))
        q = Question("pair", f"T{n:02d}", "training", {"A": a, "B": b})
        assert ask(feeling, felt, a, b, f"T{n:02d}") == plain.respond(q)


def test_a_heavy_torque_weight_turns_the_choice_to_the_gentler_handshake():
    felt = FeltInteraction()
    soft, stiff = Handshake(5.0, 2.0, 60.0), Handshake(5.0, 2.0, 190.0)
    plain = FeltVirtualSubject(1, RANGES, felt, user=stiff_lover())
    heavy = FeltVirtualSubject(1, RANGES, felt, torque_weight=1.0, user=stiff_lover())
    picks = [ask(plain, felt, soft, stiff, f"T{n:02d}") for n in range(20)]
    assert picks.count("b") == 20  # the choice model: the stiffer one
    assert heavy.felt_cost(stiff) == pytest.approx(190 / 50) and heavy.felt_cost(
        soft
    ) == pytest.approx(1.2)
    picks = [ask(heavy, felt, soft, stiff, f"T{n:02d}") for n in range(20)]
    assert picks.count("a") == 20  # 2.6 N·m less torque outweighs the stiffness it likes


def test_it_refuses_a_handshake_nothing_was_felt_of():
    felt = FeltInteraction()
    subject = FeltVirtualSubject(1, RANGES, felt, torque_weight=1.0, user=stiff_lover())
    h = Handshake(5.0, 2.0, 100.0)
    felt.recordings[h] = empty_recording(h)  # --physics none
    with pytest.raises(ValueError, match="needs the physics"):
        subject.felt_cost(h)
    with pytest.raises(ValueError, match="≥ 0"):
        FeltVirtualSubject(1, RANGES, felt, torque_weight=-1.0)


def test_through_the_session_runner_the_felt_torque_decides_the_answers(tmp_path):
    from quadshake_cli.study.protocol import load_protocol

    protocol = load_protocol(TINY)
    chose_stiffer = {}
    for weight in (0.0, 1.0):
        felt = FeltInteraction()
        subject = FeltVirtualSubject(
            4, protocol.ranges, felt, torque_weight=weight, user=stiff_lover()
        )
        records = SessionRecords(tmp_path / f"w{weight:g}", "s1")
        runner = SessionRunner(records, felt.wrap(TorqueRobot), subject)
        runner.start(
            protocol, seed=4, backend="instant", metadata={"group": "male"}, simulated=True
        )
        session = runner.run()
        assert session.status == "complete" and len(felt.recordings) >= 5
        stiffer = []
        for t in session.trials.values():
            if t.phase == "optimized" or t.answer not in ("A", "B"):
                continue
            a, b = t.handshakes["A"].stiffness, t.handshakes["B"].stiffness
            if abs(a - b) >= 30:  # far enough apart for either cost to decide
                stiffer.append((a > b) == (t.answer == "A"))
        assert stiffer
        chose_stiffer[weight] = stiffer
    assert all(chose_stiffer[0.0])  # the choice model alone: the stiffness this person likes
    assert not any(chose_stiffer[1.0])  # feeling the torque: the gentler one, every time
