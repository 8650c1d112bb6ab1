"""Figures are written as PNG files with the expected pixel content (not blank)."""

from __future__ import annotations

import numpy as np
import pytest

from quadshake_cli.analysis import figures
from quadshake_cli.analysis.correlation import correlation_matrix
from quadshake_cli.analysis.synthetic import ToyHand, synthetic_frame


def _png_ok(path) -> None:
    import matplotlib.image as mpimg

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = mpimg.imread(path)
    assert img.shape[0] > 100 and img.shape[1] > 100
    assert np.std(img[..., :3]) > 0.02  # something was drawn


def test_belief_evolution_per_subject_and_overlay(tmp_path):
    beliefs = {
        sid: [
            {
                "amplitude_cm": 5 + 0.1 * i * s,
                "frequency_hz": 2.0 - 0.05 * i,
                "stiffness": 100 + 3 * i * s,
            }
            for i in range(11)
        ]
        for s, sid in enumerate(("01", "02"), start=1)
    }
    paths = figures.belief_evolution(beliefs, tmp_path)
    assert [p.name for p in paths] == ["beliefs_01.png", "beliefs_02.png", "beliefs_all.png"]
    for p in paths:
        _png_ok(p)


def test_sample_handshake(tmp_path):
    frame = synthetic_frame(3.5, 1.53, 114.87, ToyHand(0.045, 1.53, 0.3), np.random.default_rng(0))
    _png_ok(figures.sample_handshake(frame, tmp_path / "hs.png", title="A"))


@pytest.mark.parametrize("name", ["heatmap", "satisfaction", "distributions"])
def test_study_figures(study, tmp_path, name):
    handshakes, subjects = study
    path = tmp_path / f"{name}.png"
    if name == "heatmap":
        figures.correlation_heatmap(correlation_matrix(handshakes, subjects), path)
    elif name == "satisfaction":
        figures.satisfaction_bars(subjects, path)
    else:
        figures.metric_distributions(handshakes, path)
    _png_ok(path)


def test_heatmap_of_an_empty_matrix_says_so(tmp_path):
    import pandas as pd

    path = figures.correlation_heatmap(pd.DataFrame(), tmp_path / "empty.png")
    _png_ok(path)
