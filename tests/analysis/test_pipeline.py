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
