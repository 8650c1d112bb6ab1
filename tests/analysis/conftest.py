"""Fixtures: a hand-built four-subject study whose means, counts and win rates are known by
construction (``study``), and the numbers it was built from (``spec``)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pandas as pd
import pytest
from support.handshake_rows import handshake_row

# subject: (group, optimum a cm, f Hz, k, rating, validation outcomes per trial 1..6)
# outcomes: 1 = optimized won, 0 = perturbed won, None = about equal.
SUBJECTS = {
    "01": ("female", 5.0, 2.0, 90.0, "happy", (1, 1, 1, 1, 1, 1)),
    "02": ("female", 6.0, 2.5, 110.0, "neutral", (1, 0, 1, 1, 0, 1)),
    "03": ("male", 4.0, 1.5, 70.0, "happy", (1, 1, None, 0, 1, 0)),
    "04": ("male", 3.0, 2.0, 80.0, "displeased", (0, 0, 1, 0, 1, 0)),
}
# validation trial -> (parameter, delta) of the perturbed handshake
PERTURB = {
    1: ("amplitude_cm", -2.0),
    2: ("amplitude_cm", 2.0),
    3: ("frequency_hz", -0.5),
    4: ("frequency_hz", 0.5),
    5: ("stiffness", -40.0),
    6: ("stiffness", 40.0),
}
# metric value = BASE[category][group] + SPREAD * (+1 / −1 alternating): mean known, std known
BASE = {
    "learning": {"female": 60.0, "male": 40.0},
    "testing": {"female": 30.0, "male": 50.0},
    "optimized": {"female": 20.0, "male": 10.0},
}
SPREAD = 4.0


def _metrics(category: str, group: str, sign: int, passive: bool) -> dict:
    v = BASE[category][group] + SPREAD * sign
    return {
        "amplitude_error_pct": math.nan if passive else v,
        "frequency_error_pct": math.nan if passive else v / 2.0,
        "dtw_m": v / 10.0,
        "mean_abs_torque_nm": v / 20.0,
        "plv": 1.0 - v / 100.0,
        "mean_abs_power_w": v / 40.0,
    }


def build_study() -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per subject and category the ±SPREAD offsets balance, so every mean is exactly BASE."""
    rows, subjects = [], []
    for sid, (group, a, f, k, rating, outcomes) in SUBJECTS.items():
        sign = 1
        # training: 10 pairs; trial 1 = passive(k 30) vs active, trial 2 = active vs passive(k 200)
        for trial in range(1, 11):
            for slot in ("A", "B"):
                passive = (trial == 1 and slot == "A") or (trial == 2 and slot == "B")
                params = (
                    (0.0, 0.0, 30.0 if trial == 1 else 200.0)
                    if passive
                    else (1.0 + trial * 0.5, 1.0 + 0.2 * trial, 40.0 + 10 * trial)
                )
                if trial == 1:  # females choose the passive one, males the active one
                    chosen = (slot == "A") == (group == "female")
                elif trial == 2:
                    chosen = slot == "B"  # everyone chooses passive k = 200
                else:
                    chosen = slot == "A"
                rows.append(
                    handshake_row(
                        sid,
                        "learning",
                        *params,
                        group=group,
                        trial=trial,
                        slot=slot,
                        is_passive=passive,
                        chosen=chosen,
                        **_metrics("learning", group, sign, passive),
                    )
                )
                sign = -sign
        rows.append(
            handshake_row(
                sid,
                "optimized",
                a,
                f,
                k,
                group=group,
                phase="optimized",
                **_metrics("optimized", group, 0, False),
            )
        )
        for trial, outcome in zip(range(1, 7), outcomes, strict=True):
            opt_slot = "A" if trial % 2 else "B"
            param, delta = PERTURB[trial]
            for slot in ("A", "B"):
                is_opt = slot == opt_slot
                p = {"amplitude_cm": a, "frequency_hz": f, "stiffness": k}
                if not is_opt:
                    p[param] += delta
                chosen = math.nan if outcome is None else (bool(outcome) == is_opt)
                cat = "optimized" if is_opt else "testing"
                rows.append(
                    handshake_row(
                        sid,
                        cat,
                        **p,
                        group=group,
                        phase="validation",
                        trial=trial,
                        slot=slot,
                        chosen=chosen,
                        **_metrics(cat, group, sign, False),
                    )
                )
            sign = -sign
        wins = sum(1 for o in outcomes if o == 1)
        subjects.append(
            dict(
                subject=sid,
                group=group,
                optimum_amplitude_cm=a,
                optimum_frequency_hz=f,
                optimum_stiffness=k,
                rating=rating,
                validation_wins=wins,
                validation_pairs=6,
            )
        )
    return pd.DataFrame(rows), pd.DataFrame(subjects)


@pytest.fixture
def study() -> tuple[pd.DataFrame, pd.DataFrame]:
    """(handshakes, subjects) of the hand-built four-subject study, fresh for each test."""
    return build_study()


@pytest.fixture
def spec() -> SimpleNamespace:
    """What the study was built from: SUBJECTS, PERTURB, BASE, SPREAD."""
    return SimpleNamespace(SUBJECTS=SUBJECTS, PERTURB=PERTURB, BASE=BASE, SPREAD=SPREAD)
