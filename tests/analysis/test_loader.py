"""Sessions folder → tidy DataFrames; malformed records warn once, naming the file."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from quadshake_cli.analysis.loader import load_sessions
from quadshake_cli.analysis.synthetic_study import write_synthetic_study


@pytest.fixture(scope="module")
def pristine(tmp_path_factory):
    root = tmp_path_factory.mktemp("pristine") / "sessions"
    write_synthetic_study(root, 3, np.random.default_rng(0), training_pairs=2, validation_pairs=2)
    return root


@pytest.fixture
def sessions(pristine, tmp_path):
    """A fresh copy of the three-subject study for each test (tests edit it)."""
    return Path(shutil.copytree(pristine, tmp_path / "sessions"))


def _edit(path, **changes):
    data = yaml.safe_load(path.read_text())
    data.update(changes)
    path.write_text(yaml.safe_dump(data, sort_keys=False))


def test_rows_categories_and_choices(sessions):
    data = load_sessions(sessions, include_pilot=True, workers=1)
    h = data.handshakes
    assert len(h) == 3 * (2 * 2 + 1 + 2 * 2)
    assert data.warnings == [] and data.left_out == {}
    assert h.groupby("category").size().to_dict() == {"learning": 12, "optimized": 9, "testing": 6}
    summary = yaml.safe_load((sessions / "01" / "session.yaml").read_text())
    t1 = summary["trials"][0]
    rows = h[(h["subject"] == "01") & (h["trial_id"] == "T01")].set_index("slot")
    assert rows.loc[t1["answer"], "chosen"] is True
    assert rows.loc["A", "amplitude_cm"] == t1["handshakes"]["A"]["amplitude_cm"]
    opt = h[(h["subject"] == "01") & (h["phase"] == "optimized")].iloc[0]
    assert math.isnan(opt["chosen"]) and opt["category"] == "optimized"
    assert np.isfinite(h["dtw_m"]).all()
    s = data.subjects.set_index("subject")
    assert s.loc["01", "rating"] == summary["rating"]
    assert s.loc["01", "validation_wins"] == summary["validation"]["optimized_wins"]
    assert len(data.beliefs["01"]) == 2 and set(data.beliefs["01"][0]) == {
        "amplitude_cm",
        "frequency_hz",
        "stiffness",
        "answers",
    }
    assert [b["answers"] for b in data.beliefs["01"]] == [1, 2]


def test_pilot_and_incomplete_sessions_are_left_out_by_default(sessions):
    _edit(sessions / "02" / "session.yaml", status="interrupted")
    data = load_sessions(sessions, workers=1)
    assert data.left_out == {
        "01": "pilot / simulated",
        "02": "status 'interrupted'",
        "03": "pilot / simulated",
    }
    assert len(data.handshakes) == 0
    both = load_sessions(sessions, include_pilot=True, include_incomplete=True, workers=1)
    assert set(both.subjects["subject"]) == {"01", "02", "03"}
    only = load_sessions(sessions, include_pilot=True, subjects=["03"], workers=1)
    assert list(only.subjects["subject"]) == ["03"]


def test_malformed_summary_and_csv_each_give_one_warning_naming_the_file(sessions):
    (sessions / "02" / "session.yaml").write_text("subject: [unclosed")
    bad_csv = sessions / "03" / "handshakes" / "T01A.csv"
    bad_csv.write_text("t_s,state\n0,waiting\n")
    data = load_sessions(sessions, include_pilot=True, workers=1)
    assert len(data.warnings) == 2
    assert str(sessions / "02" / "session.yaml") in data.warnings[0]
    assert "T01A.csv" in data.warnings[1]
    assert set(data.subjects["subject"]) == {"01", "03"}
    row = data.handshakes[
        (data.handshakes["subject"] == "03")
        & (data.handshakes["trial_id"] == "T01")
        & (data.handshakes["slot"] == "A")
    ].iloc[0]
    assert math.isnan(row["dtw_m"])  # the row stays (its choice still counts), metrics empty


def test_replays_use_the_last_recording(sessions):
    path = sessions / "01" / "session.yaml"
    data = yaml.safe_load(path.read_text())
    trial = data["trials"][0]
    first = dict(trial["recordings"][0])
    trial["recordings"].append({**first, "replay": 1, "csv": "handshakes/missing-r1.csv"})
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    loaded = load_sessions(sessions, include_pilot=True, subjects=["01"], workers=1)
    row = loaded.handshakes[
        (loaded.handshakes["trial_id"] == "T01") & (loaded.handshakes["slot"] == first["slot"])
    ].iloc[0]
    assert row["replays"] == 1 and row["csv"].endswith("missing-r1.csv")
    assert any("missing-r1.csv" in w for w in loaded.warnings)
