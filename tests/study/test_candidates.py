import numpy as np
import pytest

from quadshake_cli.hal.recording import Recording
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.study.candidates import make_candidates, validation_alternatives
from quadshake_cli.study.protocol import ProtocolError, load_protocol, protocol_from_mapping

PAPER = load_protocol("chappuis2024")


def test_candidates_are_seeded_valid_and_end_with_the_passive_ones():
    a = make_candidates(PAPER, np.random.default_rng(1))
    b = make_candidates(PAPER, np.random.default_rng(1))
    c = make_candidates(PAPER, np.random.default_rng(2))
    assert a == b and a != c and len(a) == 15
    assert [h.stiffness for h in a[12:]] == [30.0, 115.0, 200.0]
    assert all(h.is_passive for h in a[12:]) and not any(h.is_passive for h in a[:12])
    for h in a[:12]:
        assert 1 <= h.amplitude_cm <= 10 and 1 <= h.frequency_hz <= 3.5 and 30 <= h.stiffness <= 200


def test_an_inner_optimum_gets_the_papers_six_perturbations():
    alts = validation_alternatives(Handshake(5.0, 2.0, 100.0), PAPER)
    got = {(a.parameter, a.direction): a.handshake for a in alts}
    assert got[("amplitude_cm", "+")] == Handshake(7.0, 2.0, 100.0)
    assert got[("amplitude_cm", "−")] == Handshake(3.0, 2.0, 100.0)
    assert got[("frequency_hz", "+")] == Handshake(5.0, 2.5, 100.0)
    assert got[("frequency_hz", "−")] == Handshake(5.0, 1.5, 100.0)
    assert got[("stiffness", "+")] == Handshake(5.0, 2.0, 140.0)
    assert got[("stiffness", "−")] == Handshake(5.0, 2.0, 60.0)
    assert all(a.note == "" for a in alts)


def test_the_issues_edge_optimum_meets_six_distinct_pairs_with_both_changes_recorded():
    alts = validation_alternatives(Handshake(9.5, 3.4, 200.0), PAPER)
    handshakes = [a.handshake for a in alts]
    assert len(handshakes) == len(set(handshakes)) == 6  # the old reflect-and-drop rule gave 3
    assert Handshake(7.5, 3.4, 200.0) in handshakes and Handshake(5.5, 3.4, 200.0) in handshakes
    assert Handshake(9.5, 2.9, 200.0) in handshakes and Handshake(9.5, 2.4, 200.0) in handshakes
    assert Handshake(9.5, 3.4, 160.0) in handshakes and Handshake(9.5, 3.4, 120.0) in handshakes
    plus = alts[0].as_dict()
    assert plus["requested_change"] == 2.0 and plus["applied_change"] == -4.0
    assert plus["at_edge"] == "inward" and "inward" in plus["note"]


def test_the_at_edge_key_selects_the_clip_rule():
    clip = PAPER.with_overrides(validation_at_edge="clip")
    alts = validation_alternatives(Handshake(9.3, 3.2, 185.0), clip)
    assert [a.handshake for a in alts][::2] == [
        Handshake(10.0, 3.2, 185.0),
        Handshake(9.3, 3.5, 185.0),
        Handshake(9.3, 3.2, 200.0),
    ]
    assert alts[0].as_dict()["applied_change"] == pytest.approx(0.7)


def test_the_protocol_reads_at_edge_and_refuses_an_unknown_rule(tmp_path):
    assert PAPER.validation_at_edge == "inward"
    file = tmp_path / "clip.yaml"
    file.write_text("base: chappuis2024\nname: clip\nvalidation: {at_edge: clip}\n")
    assert load_protocol(file).validation_at_edge == "clip"
    file.write_text("base: chappuis2024\nname: bad\nvalidation: {at_edge: mirror}\n")
    with pytest.raises(ProtocolError, match=r"validation.at_edge: found 'mirror'.*inward, clip"):
        load_protocol(file)


@pytest.mark.parametrize("k", [30.0, 115.0, 200.0])
def test_a_passive_optimum_meets_six_distinct_alternatives(k):
    optimum = Handshake(0.0, 0.0, k)
    alts = validation_alternatives(optimum, PAPER)
    handshakes = [a.handshake for a in alts]
    assert len(handshakes) == len(set(handshakes)) == 6 and optimum not in handshakes
    assert Handshake(1.0, 1.0, k) in handshakes  # the gentlest active one
    assert Handshake(3.0, 1.0, k) in handshakes and Handshake(1.0, 1.5, k) in handshakes
    assert sum(h.is_passive for h in handshakes) == 2


class ListeningRobot:
    """A test double for the hal Robot: performs nothing, returns a short still recording."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def prepare(self):
        pass

    def relax(self):
        pass

    def stop(self):
        pass

    def close(self):
        pass

    def perform(self, handshake, on_state=None):
        n = 20
        zeros3, zeros = np.zeros((n, 3)), np.zeros(n)
        return Recording(
            t=np.arange(n) / 1000.0,
            state=np.ones(n, dtype=np.int8),
            **{name: zeros3 for name in ("p_d", "p", "v", "q", "dq", "tau", "hand")},
            z_d=zeros,
            z=zeros,
            hand_z=zeros,
            pitch=zeros,
            grasp_s=0.0,
        )


@pytest.mark.slow
def test_eight_subjects_of_the_papers_protocol_each_meet_six_distinct_pairs(tmp_path):
    """Edge optima are common with the linear learner: none may lose a validation pair.

    Eight subjects suffice: with these seeds every one of them has an optimum at an edge of a
    range and three of them a passive one, so both special cases of the rule are exercised
    through the whole session runner (25 subjects took ~55 s and added nothing new)."""
    from quadshake_cli.study.records import SessionRecords
    from quadshake_cli.study.responders import VirtualSubject
    from quadshake_cli.study.runner import SessionRunner
    from quadshake_cli.study.session import OPTIMIZED_ID

    mapping = {
        **PAPER.mapping,
        "learner": {**PAPER.mapping["learner"], "samples": 20, "sampler": "single_chain"},
    }
    fast = protocol_from_mapping(mapping)
    at_edge = passive = 0
    for n in range(8):
        subject = VirtualSubject(100 + n, fast.ranges)
        runner = SessionRunner(SessionRecords(tmp_path, f"S{n:02d}"), ListeningRobot, subject)
        runner.start(fast, seed=100 + n, backend="test", metadata={}, simulated=True)
        session = runner.run()
        optimum = session.trials[OPTIMIZED_ID].handshakes["O"]
        trials = session.phase_trials("validation")
        alternatives = {
            h
            for t in trials
            for slot, h in t.handshakes.items()
            if slot != t.plan["optimized_slot"]
        }
        assert len(trials) == 6 and len(alternatives) == 6 and optimum not in alternatives
        for t in trials:
            assert t.plan["alternative"]["requested_change"] != 0
            assert t.plan["alternative"]["applied_change"] != 0
        at_edge += any(t.plan["alternative"]["note"] for t in trials)
        passive += optimum.is_passive
    print(f"{at_edge} of 8 optima at an edge, {passive} passive")
    assert at_edge >= 5  # the rule was exercised, not only inner optima
    assert passive >= 1  # and the passive optima's alternatives too
