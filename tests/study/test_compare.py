"""Paired protocol comparison on the same virtual subjects: differences, shares, resolution."""

import math

import numpy as np
import pytest

from quadshake_cli.study.compare import (
    METRICS,
    paired_difference,
    paired_differences,
    paired_table,
    subjects_needed,
    summarize,
)


def row(subject: str, regret: float, wins: int = 3, rating: str = "neutral") -> dict:
    return {
        "subject": subject,
        "regret": regret,
        "distance": regret * 2,
        "validation_wins": wins,
        "validation_pairs": 6,
        "rating": rating,
    }


def test_a_clear_paired_difference_is_resolved_with_shares():
    rng = np.random.default_rng(0)
    a = np.full(40, 0.30)
    b = 0.10 + rng.normal(0, 0.02, 40)  # the second protocol's regret is lower for everyone
    d = paired_difference("regret", "P1", "P2", a, b, np.random.default_rng(1))
    assert d.subjects == 40 and d.mean == pytest.approx(np.mean(b - a))
    assert d.low < d.mean < d.high < 0
    assert d.resolved and d.subjects_needed is None
    assert (d.first_better, d.second_better, d.ties) == (0.0, 1.0, 0.0)
    assert d.verdict == "P2 better"
    up = paired_difference("win_rate", "P1", "P2", np.full(40, 0.5), np.full(40, 0.8), rng)
    assert up.verdict == "P2 better" and up.second_better == 1.0  # higher is better here


def test_overlapping_marginal_intervals_can_still_be_a_resolved_paired_difference():
    """Subjects differ a lot from each other, but each does a little better under P2: the
    marginal intervals overlap, the paired difference does not include 0."""
    rng = np.random.default_rng(2)
    people = rng.uniform(0.0, 1.0, 60)
    first = [row(f"s{i}", float(x + 0.05)) for i, x in enumerate(people)]
    second = [row(f"s{i}", float(x)) for i, x in enumerate(people)]
    m1, m2 = summarize("P1", first, 0), summarize("P2", second, 0)
    assert m2.regret.high > m1.regret.low  # overlapping marginal intervals
    d = next(x for x in paired_differences({"P1": first, "P2": second}, 0) if x.metric == "regret")
    assert d.mean == pytest.approx(-0.05) and d.high < 0 and d.resolved
    assert d.second_better == 1.0


def test_an_unresolved_difference_says_how_many_subjects_would_resolve_it():
    rng = np.random.default_rng(3)
    a = rng.normal(0.2, 0.1, 12)
    b = a + rng.normal(0.01, 0.1, 12)
    d = paired_difference("regret", "P1", "P2", a, b, np.random.default_rng(4))
    assert d.low < 0 < d.high and not d.resolved
    expected = math.ceil(((1.959964 + 0.841621) * d.sd / abs(d.mean)) ** 2)
    assert d.subjects_needed == expected and expected > 12
    assert d.verdict == f"not resolved (about {expected} subjects would resolve it)"
    assert subjects_needed(0.1, 0.5) == 197  # (2.8016 · 5)² = 196.2
    assert subjects_needed(0.0, 0.5) is None
    same = paired_difference("regret", "P1", "P2", a, a.copy(), np.random.default_rng(5))
    assert same.ties == 1.0 and same.verdict == "not resolved (no difference seen)"


def test_only_subjects_both_protocols_completed_are_paired_and_the_table_defines_its_terms():
    first = [row("s1", 0.3), row("s2", 0.4), row("s3", 0.5)]
    second = [row("s1", 0.1, rating="happy"), row("s3", 0.2, rating="happy")]  # s2 failed here
    diffs = paired_differences({"P1": first, "P2": second}, 0)
    assert [d.metric for d in diffs] == list(METRICS)
    regret = diffs[0]
    assert regret.subjects == 2 and regret.mean == pytest.approx(-0.25)
    satisfaction = next(d for d in diffs if d.metric == "satisfaction")
    assert satisfaction.mean == pytest.approx(1.0) and satisfaction.second_better == 1.0
    table = paired_table(diffs)
    assert table.rows[0][0] == "P2 − P1" and table.rows[0][2] == "2"
    assert "-0.2500" in table.rows[0][3]
    assert any(n.startswith("regret = U(x*) − U(optimum)") for n in table.notes)
    assert any(n.startswith("distance to the ideal = ") for n in table.notes)
    three = paired_differences({"A": first, "B": second, "C": first}, 0)
    assert {(d.first, d.second) for d in three} == {("A", "B"), ("A", "C"), ("B", "C")}
