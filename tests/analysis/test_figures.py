"""Figures show what they claim: the data on their axes, their labels, their panel count."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from quadshake_cli.analysis import figures
from quadshake_cli.analysis.correlation import correlation_matrix
from quadshake_cli.analysis.synthetic import ToyHand, synthetic_frame
from quadshake_cli.analysis.validation import validation_pairs
from tests.analysis.conftest import PERTURB, SUBJECTS


def _png_ok(path) -> None:
    import matplotlib.image as mpimg

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = mpimg.imread(path)
    assert img.shape[0] > 100 and img.shape[1] > 100
    assert np.std(img[..., :3]) > 0.02  # something was drawn


def _texts(fig) -> str:
    return " ".join(t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text")))


def _belief(a, f, k, answers):
    return {"amplitude_cm": a, "frequency_hz": f, "stiffness": k, "answers": answers}


def test_belief_path_drops_undone_updates_and_counts_answers():
    # T01 answered, undone (0 answers), answered again, then T02 and T03.
    trials = [_belief(9, 2, 100, 1), _belief(5, 2, 80, 0), _belief(4, 1.5, 70, 1),
              _belief(3, 1.2, 60, 2), _belief(2, 1.1, 50, 3)]  # fmt: skip
    x, values = figures.belief_path(trials)
    assert x.tolist() == [0, 1, 2, 3]
    assert values[:, 0].tolist() == [5, 4, 3, 2]  # the undone 9 cm is gone


def test_belief_overlay_of_20_subjects_is_readable():
    beliefs = {
        f"{n:02d}": [_belief(2 + 0.3 * n + 0.1 * i, 1.5, 60 + 5 * i, i) for i in range(1, 11)]
        for n in range(20)
    }
    beliefs["07"][3] = _belief(0.0, 0.0, 200.0, 4)  # a passive best candidate at answer 4
    fig = figures.belief_overlay_figure(beliefs)
    axes = fig.axes
    assert len(axes) == 3
    assert [ax.get_ylabel() for ax in axes] == [
        "Amplitude [cm]",
        "Frequency [Hz]",
        "Stiffness [N/m]",
    ]
    legend = fig.legends[0]
    assert len(legend.get_texts()) == 20
    subject_lines = [line for line in axes[0].get_lines() if not line.get_label().startswith("_")]
    colours = {tuple(np.round(line.get_color(), 3)) for line in subject_lines}
    assert len(colours) == 20  # no colour repeats
    ticks = [
        t for t in axes[-1].get_xticks() if axes[-1].get_xlim()[0] <= t <= axes[-1].get_xlim()[1]
    ]
    assert ticks and all(float(t).is_integer() and t >= 1 for t in ticks)
    assert axes[-1].get_xlabel() == "Training answers taken into account"
    # the passive point is no line to 0 cm: blanked, and marked × on the lower edge
    line_07 = next(line for line in axes[0].get_lines() if line.get_label() == "07")
    y = np.asarray(line_07.get_ydata(), dtype=float)
    assert np.isnan(y[3]) and np.nanmin(y) > 0
    assert any(line.get_marker() == "x" for line in axes[0].get_lines())
    assert "passive best (a = f = 0)" in _texts(fig)


def test_belief_evolution_writes_one_file_per_subject_and_the_overlay(tmp_path):
    beliefs = {
        sid: [_belief(5 + 0.1 * i * s, 2.0 - 0.05 * i, 100 + 3 * i * s, i) for i in range(1, 11)]
        for s, sid in enumerate(("01", "02"), start=1)
    }
    paths = figures.belief_evolution(beliefs, tmp_path)
    assert [p.name for p in paths] == ["beliefs_01.png", "beliefs_02.png", "beliefs_all.png"]
    for p in paths:
        _png_ok(p)


def test_sample_handshake_labels_units_and_room_for_them(tmp_path):
    frame = synthetic_frame(3.5, 1.53, 114.87, ToyHand(0.045, 1.53, 0.3), np.random.default_rng(0))
    fig = figures.sample_handshake_figure(frame, title="x (3.5 cm, 1.53 Hz, k 115 N/m)")
    z, tau = fig.axes
    assert z.get_ylabel() == "Foot height [cm]" and tau.get_ylabel() == "Joint torque [N·m]"
    assert "N/m" in fig._suptitle.get_text()
    fig.canvas.draw()
    label_box = z.yaxis.label.get_window_extent()
    assert label_box.x0 >= 0  # the y label is inside the figure, not clipped
    _png_ok(figures.sample_handshake(frame, tmp_path / "hs.png", title="A"))


def test_correlation_cells_carry_r_p_and_readable_colours(study):
    handshakes, subjects = study
    corr = correlation_matrix(handshakes, subjects)
    fig = figures.correlation_figure(corr, n=len(subjects))
    ax = fig.axes[0]
    cells = [t for t in ax.texts]
    assert len(cells) == int(np.isfinite(corr.to_numpy()).sum())
    off_diagonal = [t.get_text() for t in cells if "\n" in t.get_text()]
    assert off_diagonal and all("p " in text for text in off_diagonal)
    for t in cells:
        r = float(t.get_text().split("\n")[0])
        assert t.get_color() == ("white" if abs(r) > 0.6 else "black")
    assert "n = 4 subjects" in ax.get_title()
    p = figures.correlation_p_values(pd.DataFrame([[1.0, 0.9], [0.9, 1.0]]), 10)
    assert p[0, 1] == pytest.approx(0.000386, rel=0.01)  # r = 0.9, n = 10


def test_satisfaction_counts_whole_subjects_and_labels_groups_with_n(study):
    _, subjects = study
    fig = figures.satisfaction_figure(subjects)
    ax = fig.axes[0]
    ticks = ax.get_yticks()
    assert all(float(t).is_integer() for t in ticks)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["Female (n = 2)", "Male (n = 2)", "Total (n = 4)"]
    heights = [round(p.get_height()) for p in ax.patches]
    # female: happy 1, neutral 1, displeased 0; male: 1, 0, 1; total: 2, 1, 1
    assert heights == [1, 1, 0, 1, 0, 1, 2, 1, 1]


def test_metrics_are_split_by_group_with_n(study):
    handshakes, _ = study
    fig = figures.metric_figure(handshakes)
    assert len(fig.axes) == 5
    ax = fig.axes[0]
    ticks = [t.get_text() for t in ax.get_xticklabels()]
    assert len(ticks) == 3 * 2  # categories × groups
    assert ticks[0].startswith("F n=") and ticks[1].startswith("M n=")
    # learning, female: 20 handshakes of 2 subjects, minus the passive ones (amplitude NaN)
    n_learning_f = int(ticks[0].split("n=")[1])
    rows = (handshakes["category"] == "learning") & (handshakes["group"] == "female")
    assert n_learning_f == int(np.isfinite(handshakes.loc[rows, "amplitude_error_pct"]).sum())


def test_optimum_scatter_colours_groups_and_sets_passive_apart(study):
    _, subjects = study
    subjects = subjects.copy()
    subjects.loc[subjects["subject"] == "04", ["optimum_amplitude_cm", "optimum_frequency_hz"]] = (
        0.0
    )
    fig = figures.optimum_figure(subjects)
    assert len(fig.axes) == 4
    ax = fig.axes[0]
    points = np.vstack([c.get_offsets() for c in ax.collections])
    expected = {(5.0, 2.0), (6.0, 2.5), (4.0, 1.5)}  # 04 is passive: not among the active ones
    assert {tuple(p) for p in points.tolist()} == expected
    assert ax.get_xlabel() == "Amplitude [cm]" and ax.get_ylabel() == "Frequency [Hz]"
    passive = np.vstack([c.get_offsets() for c in fig.axes[3].collections if len(c.get_offsets())])
    assert passive[:, 1].tolist() == [80.0]
    assert "passive optima (n = 1)" in fig.axes[3].get_title()
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend == ["female (n = 2)", "male (n = 1)"]


def test_validation_bars_are_the_win_share_per_parameter_and_direction(study):
    handshakes, _ = study
    fig = figures.validation_figure(validation_pairs(handshakes))
    ax = fig.axes[0]
    bars = [p.get_height() for p in ax.patches]
    expected = []
    for trial in range(1, 7):  # PERTURB order: a −, a +, f −, f +, k −, k +
        outcomes = [o[5][trial - 1] for o in SUBJECTS.values() if o[5][trial - 1] is not None]
        expected.append(sum(outcomes) / len(outcomes))
    assert [PERTURB[t][1] < 0 for t in range(1, 7)] == [True, False] * 3
    assert bars == pytest.approx(expected)
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels == ["Amplitude −", "Amplitude +", "Frequency −", "Frequency +",
                      "Stiffness −", "Stiffness +"]  # fmt: skip
    dots = sum(len(c.get_offsets()) for c in ax.collections)
    assert dots == sum(
        len({s for s, o in SUBJECTS.items() if o[5][t] is not None}) for t in range(6)
    )
    assert "4 subjects" in ax.get_title()


def test_one_subject_says_why_the_correlation_is_not_drawn(study, tmp_path):
    from types import SimpleNamespace

    from quadshake_cli.analysis.pipeline import figure_tasks

    handshakes, subjects = study
    handshakes = handshakes.assign(plv_phase_rad=0.0, csv="not-read.csv", trial_id="V01")
    one = SimpleNamespace(
        handshakes=handshakes[handshakes["subject"] == "01"],
        subjects=subjects[subjects["subject"] == "01"],
    )
    tasks = {
        next(a.name for a in t.args if isinstance(a, Path)): t for t in figure_tasks(one, tmp_path)
    }
    note = tasks["correlation.png"]
    assert note.func is figures.not_drawn and "at least 3 subjects; here 1" in note.args[2]
    _png_ok(note())
