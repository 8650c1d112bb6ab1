"""Rows of a handshakes.csv built by hand for the analysis tests: the columns the analysis reads,
in the order `analyze` writes them, with the defaults of a training pair's first slot."""

from __future__ import annotations

import math


def handshake_row(
    subject: str,
    category: str,
    amplitude_cm: float,
    frequency_hz: float,
    stiffness: float,
    *,
    group: str = "female",
    phase: str = "training",
    trial: int = 1,
    slot: str = "A",
    is_passive: bool = False,
    chosen: float | bool = math.nan,
    **metrics: float,
) -> dict:
    """One handshake (amplitude cm, frequency Hz, stiffness N/m) of subject in category;
    chosen: True/False for a pair's slot, NaN for none; metrics: e.g. dtw_m=…, in that order."""
    return dict(
        subject=subject,
        group=group,
        phase=phase,
        category=category,
        trial=trial,
        slot=slot,
        amplitude_cm=amplitude_cm,
        frequency_hz=frequency_hz,
        stiffness=stiffness,
        is_passive=is_passive,
        chosen=chosen,
        **metrics,
    )
