"""The A/B pairs of a handshakes table: one row per (subject, phase, trial) with both slots."""

from __future__ import annotations

import numpy as np

from quadshake_cli.analysis import schema as s


def _truthy(value) -> bool:
    """True for True / 1; False for False / 0 / NaN / None (no choice)."""
    return value is not None and value == value and bool(value)


def pairs(handshakes, phase: str | None = None):
    """A DataFrame with one row per pair: subject, group, phase, trial and, per slot X in {A, B},
    X_category, X_is_passive, X_chosen and the parameters X_amplitude_cm, X_frequency_hz,
    X_stiffness. decided: exactly one slot was chosen (ties and missing answers are False).
    """
    frame = handshakes if phase is None else handshakes[handshakes["phase"] == phase]
    keep = ["subject", "group", "phase", "trial"]
    fields = ["category", "is_passive", "chosen", *s.PARAMETERS]
    if "perturbation" in frame.columns:
        fields.append("perturbation")
    sides = []
    for slot in ("A", "B"):
        side = frame[frame["slot"] == slot][keep + fields]
        sides.append(side.rename(columns={f: f"{slot}_{f}" for f in fields}))
    merged = sides[0].merge(sides[1], on=keep, how="inner")
    a = merged["A_chosen"].map(_truthy).astype(bool)
    b = merged["B_chosen"].map(_truthy).astype(bool)
    merged["A_won"] = a & ~b
    merged["B_won"] = b & ~a
    merged["decided"] = merged["A_won"] | merged["B_won"]
    return merged.reset_index(drop=True)


def other(slot: str) -> str:
    return "B" if slot == "A" else "A"


def slot_where(frame, column: str, value) -> np.ndarray:
    """Per pair row, "A" or "B": the slot whose ``column`` equals value ("" where neither does)."""
    a = (frame[f"A_{column}"] == value).to_numpy()
    b = (frame[f"B_{column}"] == value).to_numpy()
    return np.where(a, "A", np.where(b, "B", ""))
