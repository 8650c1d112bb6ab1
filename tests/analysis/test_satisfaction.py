from __future__ import annotations

import numpy as np

from quadshake_cli.analysis.satisfaction import satisfaction_counts, satisfaction_table


def test_counts_and_shares(study):
    _, subjects = study
    counts = satisfaction_counts(subjects)
    assert counts["total"] == {"happy": 2, "neutral": 1, "displeased": 1}
    assert counts["female"] == {"happy": 1, "neutral": 1, "displeased": 0}
    table = satisfaction_table(subjects)
    assert table.rows[0] == ("Happy", "1", "1", "2", "50.0 %")
    assert table.rows[-1][-2:] == ("4", "100.0 %")


def test_unrated_subjects_are_left_out_and_noted(study):
    _, subjects = study
    subjects.loc[3, "rating"] = np.nan
    counts = satisfaction_counts(subjects)
    assert sum(counts["total"].values()) == 3
    table = satisfaction_table(subjects)
    assert table.rows[0][-1] == "66.7 %"
    assert "1 subject(s)" in table.notes[0]
