"""Both readings of the paper's "mean torque", side by side, and which one Table III uses.

The paper: "the mean total absolute torque ... by summing the absolute mean torque of each of the
three motors". docs/specs/metrics.md reads it as Σ_j mean_t |τ_j(t)| (``mean_abs_torque_nm``); the
words taken literally give Σ_j |mean_t τ_j(t)| (``abs_mean_torque_nm``). Table III uses the first:
the paper reads a larger torque as the robot fighting a hand that moves out of step, and that
fight is an oscillating torque which the literal reading averages away (what remains is mostly
the static load of holding the paw up); the first is also the one whose magnitude is closer to the
paper's 2.2–3.0 N·m in our simulations (docs/paper.md).
"""

from __future__ import annotations

from quadshake_cli.analysis import schema as s
from quadshake_cli.analysis.table import DASH, Table, fmt_mean_std

TABLE_III_TORQUE = "mean_abs_torque_nm"


def torque_table(handshakes) -> Table:
    """Mean ± std over handshakes of each torque definition per category (all groups)."""
    present = [m for m in s.TORQUE_DEFINITIONS if m in handshakes.columns]
    s.check_handshakes(handshakes, present)
    rows = []
    for metric in present:
        values = handshakes[metric].astype(float)
        cells = [fmt_mean_std(values[handshakes["category"] == c]) for c in s.CATEGORIES]
        used = "yes" if metric == TABLE_III_TORQUE else "no"
        rows.append((s.TORQUE_DEFINITIONS[metric], metric, *cells, used))
    if len(present) == 2:
        a, b = (handshakes[m].astype(float) for m in present)
        ok = a.notna() & b.notna() & (b > 0)
        ratio = f"{float((a[ok] / b[ok]).mean()):.2f}" if ok.any() else DASH
        note = f"Mean ratio Σ mean|τ| / Σ |mean τ| per handshake: {ratio}."
    else:
        note = "Only one definition is in these records (an older analysis)."
    return Table(
        key="torque",
        title="Mean torque: the two readings of the paper [N·m]",
        columns=(
            "Definition",
            "Column",
            *(s.CATEGORY_LABELS[c] for c in s.CATEGORIES),
            "Table III",
        ),
        rows=tuple(rows),
        notes=(
            note,
            "Table III uses Σ_j mean_t|τ_j|: a hand out of step makes the robot's torque oscillate, "
            "which Σ_j|mean τ_j| averages away, leaving mostly the static holding load.",
        ),
    )
