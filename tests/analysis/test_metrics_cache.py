"""Analysing a study again reuses the metrics of unchanged recordings, and only those."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from quadshake_cli.analysis.metrics_cache import CACHE_FILE, MetricsCache
from quadshake_cli.analysis.pipeline import analyze
from quadshake_cli.analysis.synthetic_study import write_synthetic_study


@pytest.fixture
def study(tmp_path):
    root = tmp_path / "sessions"
    write_synthetic_study(root, 2, np.random.default_rng(9), training_pairs=2, validation_pairs=1)
    return root


def run(root, out, **kw):
    return analyze(root, out, include_pilot=True, workers=1, figures=False, **kw)


def test_a_second_run_takes_every_metric_from_the_cache_and_changes_nothing(study, tmp_path):
    first = run(study, tmp_path / "out")
    assert first.from_cache == 0 and (tmp_path / "out" / CACHE_FILE).is_file()
    before = (tmp_path / "out" / "handshakes.csv").read_bytes()
    second = run(study, tmp_path / "out")
    assert second.from_cache == second.n_handshakes == first.n_handshakes == 14
    assert (tmp_path / "out" / "handshakes.csv").read_bytes() == before


def test_a_changed_or_broken_recording_is_analysed_again(study, tmp_path):
    run(study, tmp_path / "out")
    old = pd.read_csv(tmp_path / "out" / "handshakes.csv").set_index("csv")
    csvs = sorted(study.glob("*/handshakes/*.csv"))
    frame = pd.read_csv(csvs[0])
    frame["z_m"] = frame["z_m"] * 0.5  # the foot moved half as much
    frame.to_csv(csvs[0], index=False)
    csvs[1].write_text("t_s,state\n0,waiting\n")  # no longer analysable
    again = run(study, tmp_path / "out")
    assert again.from_cache == again.n_handshakes - 2
    assert any(csvs[1].name in w for w in again.warnings)
    new = pd.read_csv(tmp_path / "out" / "handshakes.csv").set_index("csv")
    changed = str(csvs[0])
    ratio = new.loc[changed, "amplitude_measured_m"] / old.loc[changed, "amplitude_measured_m"]
    assert ratio == pytest.approx(0.5, rel=0.02)
    run(study, tmp_path / "fresh", cache=False)
    pd.testing.assert_frame_equal(
        pd.read_csv(tmp_path / "out" / "handshakes.csv"),
        pd.read_csv(tmp_path / "fresh" / "handshakes.csv"),
    )
    assert not (tmp_path / "fresh" / CACHE_FILE).exists()
    # the failure is not cached: its warning comes again
    assert any(csvs[1].name in w for w in run(study, tmp_path / "out").warnings)


def test_a_broken_or_foreign_cache_is_ignored(study, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / CACHE_FILE).write_text("{not json")
    assert run(study, out).from_cache == 0
    cache = json.loads((out / CACHE_FILE).read_text())
    cache["version"] = "older code"
    (out / CACHE_FILE).write_text(json.dumps(cache))
    assert run(study, out).from_cache == 0
    assert MetricsCache(out / CACHE_FILE).entries  # rebuilt for the code of now
    cache = json.loads((out / CACHE_FILE).read_text())
    first = next(iter(cache["entries"]))
    cache["entries"][first] = {"dtw_m": 0.0}  # an entry that is not a whole metrics dict
    (out / CACHE_FILE).write_text(json.dumps(cache))
    result = run(study, out)
    assert result.from_cache == result.n_handshakes - 1 and not result.warnings
