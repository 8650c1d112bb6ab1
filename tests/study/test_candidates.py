import numpy as np

from quadshake_cli.handshake.params import Handshake
from quadshake_cli.study.candidates import make_candidates, validation_alternatives
from quadshake_cli.study.protocol import load_protocol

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


def test_changes_that_leave_the_range_are_reflected_and_never_repeated():
    alts = validation_alternatives(Handshake(9.5, 3.4, 200.0), PAPER)
    handshakes = [a.handshake for a in alts]
    assert len(handshakes) == len(set(handshakes)) == 3  # each parameter's two sides coincide
    assert Handshake(7.5, 3.4, 200.0) in handshakes and Handshake(9.5, 2.9, 200.0) in handshakes
    assert Handshake(9.5, 3.4, 160.0) in handshakes
    assert all("reflected" in a.note or a.direction == "−" for a in alts)


def test_a_passive_optimum_meets_distinct_gentle_active_alternatives():
    optimum = Handshake(0.0, 0.0, 200.0)
    alts = validation_alternatives(optimum, PAPER)
    handshakes = [a.handshake for a in alts]
    assert len(handshakes) == len(set(handshakes)) and optimum not in handshakes
    assert Handshake(1.0, 1.0, 200.0) in handshakes  # the gentlest active one
    assert Handshake(3.0, 1.0, 200.0) in handshakes and Handshake(1.0, 1.5, 200.0) in handshakes
    assert Handshake(0.0, 0.0, 160.0) in handshakes
