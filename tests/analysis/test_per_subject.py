"""Per-subject share tests against scipy called directly on the handshakes CSV."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy.stats import binomtest, wilcoxon

from quadshake_cli.analysis.per_subject import (
    passive_optimum_subjects,
    passive_share_test,
    per_subject_table,
    share_test,
    validation_share_test,
)


def test_validation_shares_are_per_subject_and_tested_across_subjects(study, tmp_path):
    handshakes, _ = study
    handshakes.to_csv(tmp_path / "handshakes.csv", index=False)
    csv = pd.read_csv(tmp_path / "handshakes.csv", dtype={"subject": str})
    r = validation_share_test(csv)
    # by construction: 01 won 6/6, 02 4/6, 03 3/5 (one "about equal"), 04 2/6
    assert r.shares == pytest.approx({"01": 1.0, "02": 4 / 6, "03": 3 / 5, "04": 2 / 6})
    d = np.array([1.0, 4 / 6, 3 / 5, 2 / 6]) - 0.5
    assert r.p_wilcoxon == pytest.approx(wilcoxon(d).pvalue)
    assert (r.above, r.below) == (3, 1)
    assert r.p_sign == pytest.approx(binomtest(3, 4, 0.5).pvalue)
    # the pooled test of the paper's way: 15 of 23 decided trials
    assert (r.successes, r.trials) == (15, 23)
    assert r.p_pooled == pytest.approx(binomtest(15, 23, 0.5).pvalue)
    assert r.p_wilcoxon > r.p_pooled  # one answer per subject: less confident than pooling


def test_pooling_and_per_subject_tests_disagree_when_one_subject_dominates():
    # one subject answers 40 times "yes", nine answer 4 times each, half "yes": pooled looks
    # decisive, across subjects it is not
    subject = np.array(["00"] * 40 + [f"{i:02d}" for i in range(1, 10) for _ in range(4)])
    success = np.array([True] * 40 + [True, True, False, False] * 9)
    r = share_test("x", subject, success)
    assert r.p_pooled < 0.001
    assert r.above == 1 and r.below == 0 and np.isnan(r.p_wilcoxon)  # one subject off 50 %
    assert r.p_sign == 1.0


def test_passive_shares_per_subject(study):
    handshakes, _ = study
    r = passive_share_test(handshakes)
    # trial 1: females choose passive, males active; trial 2: everyone passive
    assert r.shares == {"01": 1.0, "02": 1.0, "03": 0.5, "04": 0.5}
    assert (r.above, r.below) == (2, 0)


def test_passive_optima_are_counted_and_shown(study):
    handshakes, subjects = study
    subjects.loc[subjects["subject"] == "03", ["optimum_amplitude_cm", "optimum_frequency_hz"]] = 0
    assert passive_optimum_subjects(subjects) == ["03"]
    table = per_subject_table(handshakes, subjects)
    assert any("passive optimum: 1 (03)" in note for note in table.notes)
    assert table.rows[0][1] == "4" and table.rows[0][4] == "3 / 1"
