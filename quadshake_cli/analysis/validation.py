"""Validation (ablation) pairs: how often the optimized handshake beat a one-parameter perturbation."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadshake_cli.analysis import schema as s
from quadshake_cli.analysis.pairs import other, pairs, slot_where
from quadshake_cli.analysis.table import Table, fmt_p, fmt_share

DIRECTIONS = ("−", "+")


@dataclass(frozen=True)
class WinRate:
    """wins out of decided pairs, the rate, and the exact two-sided binomial p against 50 %."""

    label: str
    wins: int
    decided: int
    ties: int
    rate: float
    p_value: float


def _binomial(wins: int, n: int) -> float:
    from scipy.stats import binomtest

    return float(binomtest(wins, n, 0.5).pvalue) if n else float("nan")


def validation_pairs(handshakes):
    """Validation pairs with opt_slot, perturbed parameter, direction (+/−) and optimized_won."""
    s.check_handshakes(handshakes)
    frame = pairs(handshakes, phase="validation")
    opt = slot_where(frame, "category", "optimized")
    ok = opt != ""
    frame, opt = frame[ok].reset_index(drop=True), opt[ok]
    test = np.array([other(o) for o in opt])
    params, directions = [], []
    for i in range(len(frame)):
        row = frame.iloc[i]
        deltas = {
            p: float(row[f"{test[i]}_{p}"]) - float(row[f"{opt[i]}_{p}"]) for p in s.PARAMETERS
        }
        changed = max(
            deltas, key=lambda p: abs(deltas[p]) / max(abs(float(row[f"{opt[i]}_{p}"])), 1e-9)
        )
        params.append(changed if deltas[changed] != 0 else "none")
        directions.append("+" if deltas[changed] > 0 else "−")
    frame["opt_slot"] = opt
    frame["parameter"] = params
    frame["direction"] = directions
    won = np.where(opt == "A", frame["A_won"], frame["B_won"])
    frame["optimized_won"] = won.astype(bool)
    return frame


def _rate(label: str, part) -> WinRate:
    decided = int(part["decided"].sum())
    wins = int((part["optimized_won"] & part["decided"]).sum())
    return WinRate(
        label,
        wins,
        decided,
        int(len(part)) - decided,
        wins / decided if decided else float("nan"),
        _binomial(wins, decided),
    )


def win_rates(handshakes) -> list[WinRate]:
    """Overall, then per perturbed parameter and direction (amplitude −, amplitude +, ...)."""
    frame = validation_pairs(handshakes)
    rates = [_rate("Overall", frame)]
    for param in s.PARAMETERS:
        for d in DIRECTIONS:
            part = frame[(frame["parameter"] == param) & (frame["direction"] == d)]
            if len(part):
                rates.append(_rate(f"{s.PARAMETER_LABELS[param].split(' [')[0]} {d}", part))
    return rates


def win_rate_table(handshakes) -> Table:
    rates = win_rates(handshakes)
    rows = tuple(
        (r.label, str(r.wins), str(r.decided), fmt_share(r.wins, r.decided), fmt_p(r.p_value))
        for r in rates
    )
    ties = rates[0].ties
    notes = ["Exact two-sided binomial test against 50 %."]
    if ties:
        notes.append(f"{ties} pair(s) without a choice (about equal / no answer) are left out.")
    return Table(
        key="validation",
        title="Validation: optimized handshake preferred over a perturbed one",
        columns=("Perturbation", "Optimized won", "Pairs", "Rate", "p"),
        rows=rows,
        notes=tuple(notes),
    )
