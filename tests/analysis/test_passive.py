from __future__ import annotations

import pytest
from scipy.stats import binomtest

from quadshake_cli.analysis.passive import passive_summary, passive_table


def test_passive_share_and_mean_stiffness(study):
    handshakes, _ = study
    r = passive_summary(handshakes)
    # trial 1: females pick passive (k 30), males active; trial 2: all pick passive (k 200)
    assert (r.mixed, r.passive_chosen) == (8, 6)
    assert r.p_value == pytest.approx(binomtest(6, 8, 0.5).pvalue)
    assert r.k_chosen == pytest.approx((2 * 30 + 4 * 200) / 6)
    assert (r.k_discarded, r.n_discarded) == (30.0, 2)
    table = passive_table(handshakes)
    assert table.rows[1] == ("Passive chosen", "6 (75.0 %)")


def test_ties_are_not_counted(study):
    handshakes, _ = study
    tie = (
        (handshakes["trial"] == 1)
        & (handshakes["phase"] == "training")
        & (handshakes["subject"] == "01")
    )
    handshakes.loc[tie, "chosen"] = float("nan")
    assert passive_summary(handshakes).mixed == 7
