"""analyze on a physics-free study (insilico.jsonl): choice outcomes for everyone, physical metrics
only for handshakes that were physically recorded — never mixed."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from quadshake_cli.analysis.loader import load_sessions
from quadshake_cli.analysis.pipeline import analyze
from quadshake_cli.analysis.synthetic_study import write_synthetic_study

TINY = Path(__file__).resolve().parents[1] / "data" / "tiny.yaml"


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    """3 physics-free subjects (the study runner on InstantRobot) beside 2 toy subjects with CSVs."""
    from quadshake_cli.study.insilico import make_tasks, run_study
    from quadshake_cli.study.protocol import load_protocol
    from quadshake_cli.study.virtual_cohort import load_cohort

    root = tmp_path_factory.mktemp("mixed") / "sessions"
    write_synthetic_study(root, 2, np.random.default_rng(0), training_pairs=2, validation_pairs=2)
    tasks = make_tasks(load_protocol(TINY), load_cohort("default"), 3, 5, root, physics="none")
    outcomes = run_study(tasks, workers=1)
    assert all(o.ok for o in outcomes)
    return root, {o.subject: o.summary for o in outcomes}


def test_physics_free_subjects_have_choices_and_no_metrics(mixed):
    root, summaries = mixed
    data = load_sessions(root, include_pilot=True, workers=1)
    assert data.warnings == []
    h, s = data.handshakes, data.subjects.set_index("subject")
    free = h[h["physics"] == "none"]
    assert sorted(set(free["subject"])) == ["sim001", "sim002", "sim003"]
    assert len(free) == 3 * (2 * 2 + 1 + 2)  # every handshake the runner performed
    assert free["dtw_m"].isna().all() and free["mean_abs_torque_nm"].isna().all()
    assert (free["csv"] == "").all()
    toy = h[h["physics"] != "none"]
    assert len(toy) > 0 and np.isfinite(toy["dtw_m"]).all()  # the recorded ones keep theirs
    for sid, summary in summaries.items():
        assert s.loc[sid, "rating"] == summary["rating"]
        assert s.loc[sid, "physics"] == "none"
        assert s.loc[sid, "validation_wins"] == summary["validation"]["optimized_wins"]
        opt = summary["optimum"]["handshake"]
        assert s.loc[sid, "optimum_stiffness"] == opt["stiffness"]
        t1 = summary["trials"][0]
        chosen = free[(free["subject"] == sid) & (free["trial_id"] == "T01")].set_index("slot")
        assert chosen.loc[t1["answer"], "chosen"] is True
    only = load_sessions(root, include_pilot=True, workers=1, subjects=["sim002"])
    assert list(only.subjects["subject"]) == ["sim002"]
    hidden = load_sessions(root, workers=1)  # simulated subjects need --include-pilot
    assert {"sim001", "sim002", "sim003"} <= set(hidden.left_out)


def test_the_physical_tables_use_the_recorded_handshakes_only(mixed, tmp_path):
    root, _ = mixed
    both = analyze(root, tmp_path / "both", include_pilot=True, workers=1, figures=False)
    toy = analyze(
        root, tmp_path / "toy", include_pilot=True, workers=1, figures=False, subjects=["01", "02"]
    )
    by_key = {t.key: t for t in both.tables}
    toy_by_key = {t.key: t for t in toy.tables}
    # Table III and the within-subject statistics: exactly those of the recorded subjects alone
    for key in ("table3", "within_subject"):
        assert key in by_key and by_key[key].rows == toy_by_key[key].rows
    satisfaction = by_key["satisfaction"]
    total = [row for row in satisfaction.rows if row[0] == "All"][0]
    assert total[-2] == "5"  # all five subjects rated: choice outcomes for both kinds
    toy_total = [row for row in toy_by_key["satisfaction"].rows if row[0] == "All"][0]
    assert toy_total[-2] == "2"


def test_a_study_without_any_physics_reports_choice_outcomes_only(mixed, tmp_path):
    root, _ = mixed
    result = analyze(
        root, tmp_path / "free", include_pilot=True, workers=1, figures=True,
        subjects=["sim001", "sim002", "sim003"],
    )  # fmt: skip
    keys = [t.key for t in result.tables]
    assert keys == ["table2", "satisfaction", "validation", "per_subject", "passive"]
    names = {p.name for p in result.files}
    assert "satisfaction.png" in names and "metrics.png" not in names
    assert not any(n.startswith("sample_") for n in names)
    assert result.n_subjects == 3 and result.n_handshakes == 21
    assert not math.isnan(float(result.tables[0].rows[0][-1].split(" ")[0]))
