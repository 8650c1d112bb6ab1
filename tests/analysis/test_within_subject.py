from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy.stats import friedmanchisquare, wilcoxon
from support.handshake_rows import handshake_row

from quadshake_cli.analysis.within_subject import (
    category_means,
    compare,
    holm,
    rank_biserial,
    within_subject_table,
)


def test_holm_adjustment():
    adjusted = holm([0.01, 0.04, 0.03, np.nan])
    assert adjusted[:3] == pytest.approx([0.03, 0.06, 0.06])
    assert np.isnan(adjusted[3])
    assert holm([0.5, 0.6]) == pytest.approx([1.0, 1.0])


def test_rank_biserial_extremes_and_a_mixed_case():
    assert rank_biserial([2, 3, 4], [1, 1, 1]) == 1.0
    assert rank_biserial([1, 1, 1], [2, 3, 4]) == -1.0
    # differences +1, −2, +3: ranks 1, 2, 3 → (4 − 2) / 6
    assert rank_biserial([1, 0, 3], [0, 2, 0]) == pytest.approx(1 / 3)


def _random_study(n: int, rng: np.random.Generator) -> pd.DataFrame:
    rows = []
    for i in range(n):
        for cat, shift in (("learning", 3.0), ("testing", 2.0), ("optimized", 0.0)):
            for _ in range(4):
                dtw_m = shift + rng.normal(0, 1.0)
                rows.append(
                    handshake_row(f"{i:02d}", cat, 1.0, 1.0, 50.0, chosen=True, dtw_m=dtw_m)
                )
    return pd.DataFrame(rows)


def test_friedman_and_wilcoxon_match_scipy_on_subject_means():
    rng = np.random.default_rng(0)
    frame = _random_study(12, rng)
    means = category_means(frame, "dtw_m")
    r = compare(frame, "dtw_m")
    chi2, p = friedmanchisquare(means["learning"], means["testing"], means["optimized"])
    assert (r.n_subjects, r.chi2, r.p_value) == (12, pytest.approx(chi2), pytest.approx(p))
    assert r.kendall_w == pytest.approx(chi2 / (12 * 2))
    raw = wilcoxon(means["learning"], means["optimized"]).pvalue
    lo = r.post_hoc[1]
    assert (lo.first, lo.second) == ("learning", "optimized")
    assert lo.p_raw == pytest.approx(raw)
    assert lo.p_holm >= lo.p_raw and lo.rank_biserial > 0.8
    assert r.p_value < 0.01


def test_subjects_missing_a_category_are_dropped(study):
    handshakes, _ = study
    drop = (handshakes["subject"] == "04") & (handshakes["category"] == "testing")
    assert compare(handshakes[~drop], "dtw_m").n_subjects == 3
    table = within_subject_table(handshakes)
    assert table.rows[0][1] == "4"


def test_a_single_subject_gets_no_tests(study):
    handshakes, _ = study
    r = compare(handshakes[handshakes["subject"] == "01"], "dtw_m")
    assert r.n_subjects == 1 and np.isnan(r.chi2)
    assert all(np.isnan(ph.p_raw) and np.isnan(ph.p_holm) for ph in r.post_hoc)
