from __future__ import annotations

import pytest
from scipy.stats import binomtest

from quadshake_cli.analysis.validation import validation_pairs, win_rate_table, win_rates


def test_perturbed_parameter_and_direction_are_recovered(study):
    handshakes, _ = study
    frame = validation_pairs(handshakes)
    assert len(frame) == 24
    first = frame[(frame["subject"] == "01")].sort_values("trial")
    assert (
        list(first["parameter"]) == ["amplitude_cm"] * 2 + ["frequency_hz"] * 2 + ["stiffness"] * 2
    )
    assert list(first["direction"]) == ["−", "+"] * 3
    assert list(first["opt_slot"]) == ["A", "B"] * 3


def test_overall_and_per_parameter_win_rates(study, spec):
    handshakes, _ = study
    outcomes = [o for v in spec.SUBJECTS.values() for o in v[5]]
    wins, decided = sum(o == 1 for o in outcomes), sum(o is not None for o in outcomes)
    rates = {r.label: r for r in win_rates(handshakes)}
    overall = rates["Overall"]
    assert (overall.wins, overall.decided, overall.ties) == (wins, decided, 1)
    assert overall.rate == pytest.approx(wins / decided)
    assert overall.p_value == pytest.approx(binomtest(wins, decided, 0.5).pvalue)
    # trial 1 (amplitude −): outcomes 1, 1, 1, 0
    assert (rates["Amplitude −"].wins, rates["Amplitude −"].decided) == (3, 4)
    # trial 3 (frequency −): 1, 1, tie, 1
    assert (rates["Frequency −"].wins, rates["Frequency −"].decided) == (3, 3)
    table = win_rate_table(handshakes)
    assert table.rows[0][:4] == (
        "Overall",
        str(wins),
        str(decided),
        f"{100 * wins / decided:.1f} %",
    )
    assert any("1 pair(s)" in n for n in table.notes)
