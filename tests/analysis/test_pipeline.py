"""analyze(): a sessions folder becomes CSVs, tables and figures."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from quadshake_cli.analysis.pipeline import analyze, sample_handshakes
from quadshake_cli.analysis.synthetic_study import write_synthetic_study


@pytest.fixture(scope="module")
def sessions_root(tmp_path_factory):
    root = tmp_path_factory.mktemp("sessions")
    write_synthetic_study(root, 3, np.random.default_rng(4), training_pairs=2, validation_pairs=1)
    return root


@pytest.fixture(scope="module")
def result(sessions_root, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    return analyze(sessions_root, out, include_pilot=True, workers=1), out


def test_csvs_tables_and_figures_are_written(result):
    res, out = result
    assert res.n_subjects == 3 and res.n_handshakes == 3 * (4 + 1 + 2)
    assert res.warnings == []
    handshakes = pd.read_csv(out / "handshakes.csv")
    assert len(handshakes) == res.n_handshakes
    assert {"subject", "group", "phase", "category", "trial", "slot", "dtw_m", "plv"} <= set(
        handshakes.columns
    )
    assert len(pd.read_csv(out / "subjects.csv")) == 3
    for name in (
        "tables.md",
        "tables.tex",
        "table2.md",
        "table3.tex",
        "correlation.png",
        "satisfaction.png",
        "metrics.png",
        "sample_1.png",
        "beliefs/beliefs_all.png",
    ):
        assert (out / name).is_file(), name
    assert [t.key for t in res.tables][:2] == ["table2", "table3"]


def test_default_leaves_simulated_sessions_out(tmp_path):
    root = tmp_path / "s"
    write_synthetic_study(root, 1, np.random.default_rng(5), training_pairs=1, validation_pairs=1)
    res = analyze(root, tmp_path / "o", workers=1)
    assert res.left_out == {"01": "pilot / simulated"} and res.n_handshakes == 0
    assert any("no session" in w for w in res.warnings)


def test_sample_handshakes_pick_lowest_and_highest_dtw():
    frame = pd.DataFrame(
        {
            "is_passive": [False, False, True, False],
            "dtw_m": [5.0, 1.0, 0.1, 9.0],
            "plv_phase_rad": [3.0, 0.1, 0.0, 0.2],
        }
    )
    picks = sample_handshakes(frame)
    assert [row["dtw_m"] for _, row in picks] == [1.0, 9.0, 5.0]


def test_figures_drawn_by_workers_are_the_same_files_and_numbers(result, sessions_root, tmp_path):
    res, out = result
    pooled = analyze(sessions_root, tmp_path / "pooled", include_pilot=True, workers=2)
    names = sorted(p.relative_to(out).as_posix() for p in res.files)
    assert sorted(p.relative_to(tmp_path / "pooled").as_posix() for p in pooled.files) == names
    assert all(p.stat().st_size > 0 for p in pooled.files)
    a = pd.read_csv(out / "handshakes.csv").drop(columns="csv")
    b = pd.read_csv(tmp_path / "pooled" / "handshakes.csv").drop(columns="csv")
    pd.testing.assert_frame_equal(a, b)


@pytest.mark.filterwarnings("ignore::statsmodels.tools.sm_exceptions.ConvergenceWarning")
def test_analyze_writes_the_per_subject_mixed_torque_and_exclusion_tables(tmp_path):
    import statsmodels.formula.api as smf
    from scipy.stats import wilcoxon

    root = tmp_path / "sessions"
    write_synthetic_study(root, 4, np.random.default_rng(6), training_pairs=3, validation_pairs=3)
    (root / "exclusions.yaml").write_text(
        "dtw_m:\n  - subjects: ['02']\n    reason: drifted away from the paw\n"
    )
    res = analyze(root, tmp_path / "out", include_pilot=True, workers=1, figures=False)
    tables = {t.key: t for t in res.tables}
    assert tables["exclusions"].rows == (("DTW [m]", "02", "drifted away from the paw"),)
    md = (tmp_path / "out" / "tables.md").read_text()
    for title in ("Mixed-effects", "Choice shares per subject", "two readings", "Exclusions"):
        assert title in md
    csv = pd.read_csv(tmp_path / "out" / "handshakes.csv", dtype={"subject": str})
    assert {"mean_abs_torque_nm", "abs_mean_torque_nm"} <= set(csv.columns)
    assert csv.loc[csv["subject"] == "02", "dtw_m"].notna().all()  # the CSV keeps every value
    # the mixed model of DTW, refitted here on the CSV without subject 02
    kept = csv[(csv["subject"] != "02") & np.isfinite(csv["dtw_m"])].copy()
    kept["passive"] = kept["is_passive"].astype(float)
    formula = "dtw_m ~ C(category, Treatment('learning')) + amplitude_cm + frequency_hz + stiffness"
    if 0 < kept["passive"].mean() < 1:
        formula += " + passive"
    direct = smf.mixedlm(formula, kept, groups=kept["subject"]).fit(reml=True)
    estimate = direct.fe_params["C(category, Treatment('learning'))[T.optimized]"]
    row = next(r for r in tables["mixed"].rows if r[0] == "DTW [m]")
    assert row[1] == f"{len(kept)} / 3" and row[4].startswith(f"{estimate:.2f} [")
    # the per-subject validation test, redone on the CSV
    subjects = pd.read_csv(tmp_path / "out" / "subjects.csv", dtype={"subject": str})
    shares = subjects["validation_wins"] / subjects["validation_pairs"]
    d = (shares - 0.5)[shares != 0.5]
    row = tables["per_subject"].rows[0]
    if len(d) >= 2:
        from quadshake_cli.analysis.table import fmt_p

        assert row[5] == fmt_p(float(wilcoxon(d).pvalue))
    assert row[1] == "4"
