from __future__ import annotations

from quadshake_cli.analysis.pairs import pairs, slot_where


def test_one_row_per_pair_with_winner(study):
    handshakes, _ = study
    frame = pairs(handshakes, phase="training")
    assert len(frame) == 4 * 10
    t3 = frame[(frame["subject"] == "01") & (frame["trial"] == 3)].iloc[0]
    assert bool(t3["A_won"]) and not bool(t3["B_won"]) and bool(t3["decided"])


def test_ties_are_undecided_and_single_slot_phases_have_no_pairs(study):
    handshakes, _ = study
    frame = pairs(handshakes, phase="validation")
    tie = frame[(frame["subject"] == "03") & (frame["trial"] == 3)].iloc[0]
    assert not tie["decided"]
    assert len(pairs(handshakes, phase="optimized")) == 0
    assert list(slot_where(frame.head(2), "category", "optimized")) == ["A", "B"]
