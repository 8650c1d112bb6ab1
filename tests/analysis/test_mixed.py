"""The mixed-model table against statsmodels called directly on the handshakes CSV."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import statsmodels.formula.api as smf
from support.handshake_rows import handshake_row

from quadshake_cli.analysis.mixed import fit_metric, mixed_model_table


def direct_fit(csv: pd.DataFrame, metric: str):
    frame = csv[np.isfinite(csv[metric])].copy()
    frame["passive"] = frame["is_passive"].astype(float)
    formula = (
        f"{metric} ~ C(category, Treatment('learning')) + amplitude_cm + frequency_hz + stiffness"
    )
    if 0 < frame["passive"].mean() < 1:
        formula += " + passive"
    return smf.mixedlm(formula, frame, groups=frame["subject"].astype(str)).fit(reml=True)


@pytest.mark.parametrize("metric", ["dtw_m", "amplitude_error_pct"])
def test_estimates_and_intervals_equal_statsmodels_on_the_csv(study, tmp_path, metric):
    handshakes, _ = study
    handshakes.to_csv(tmp_path / "handshakes.csv", index=False)
    csv = pd.read_csv(tmp_path / "handshakes.csv", dtype={"subject": str})
    fit = fit_metric(csv, metric)
    direct = direct_fit(csv, metric)
    ci = direct.conf_int()
    for term, name in (
        ("optimized", "C(category, Treatment('learning'))[T.optimized]"),
        ("testing", "C(category, Treatment('learning'))[T.testing]"),
        ("stiffness", "stiffness"),
    ):
        e = fit.effects[term]
        assert e.estimate == pytest.approx(direct.fe_params[name], rel=1e-6, abs=1e-9)
        assert (e.low, e.high) == pytest.approx((ci.loc[name, 0], ci.loc[name, 1]), rel=1e-6)
        assert e.p_value == pytest.approx(direct.pvalues[name], rel=1e-6, abs=1e-12)
    assert fit.n_subjects == 4 and fit.n_obs == int(np.isfinite(csv[metric]).sum())
    # passive handshakes have no amplitude error: the passive term enters only for DTW
    assert ("passive" in fit.effects) == (metric == "dtw_m")


def test_the_category_effect_recovers_a_known_shift_beside_subject_intercepts():
    rng = np.random.default_rng(7)
    rows = []
    for n in range(12):
        intercept = rng.normal(0, 5)  # subjects differ a lot
        for category, shift in (("learning", 0.0), ("testing", -2.0), ("optimized", -6.0)):
            for _ in range(6):
                a, f, k = rng.uniform(1, 10), rng.uniform(1, 3.5), rng.uniform(30, 200)
                y = 50 + intercept + shift + 0.5 * a + rng.normal(0, 1)
                rows.append(handshake_row(f"{n:02d}", category, a, f, k, dtw_m=y))
    fit = fit_metric(pd.DataFrame(rows), "dtw_m")
    opt, test, slope = fit.effects["optimized"], fit.effects["testing"], fit.effects["amplitude_cm"]
    assert opt.low < -6.0 < opt.high and abs(opt.estimate + 6.0) < 0.6
    assert test.low < -2.0 < test.high
    assert abs(slope.estimate - 0.5) < 0.1
    assert fit.group_var > 5.0 and fit.converged


def test_table_rows_and_a_too_small_study(study):
    handshakes, _ = study
    table = mixed_model_table(handshakes, {"dtw_m": "DTW [m]"})
    fit = fit_metric(handshakes, "dtw_m")
    assert table.rows[0][1] == f"{fit.n_obs} / 4"
    assert table.rows[0][4].startswith(f"{fit.effects['optimized'].estimate:.2f} [")
    two = handshakes[handshakes["subject"].isin(["01", "02"])]
    small = fit_metric(two, "dtw_m")
    assert small.error and small.effects == {}
