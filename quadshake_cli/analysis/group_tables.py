"""The paper's Table II (optimized parameters by group) and Table III (metrics by category × group)."""

from __future__ import annotations

from quadshake_cli.analysis import schema as s
from quadshake_cli.analysis.table import Table, fmt_mean_std


def _group_columns(frame) -> list[tuple[str, object]]:
    """(label, boolean mask) per group column and the total."""
    cols = [(g.capitalize(), frame["group"] == g) for g in s.present_groups(frame)]
    cols.append(("Total", frame["subject"] == frame["subject"]))
    return cols


def optimized_parameters(subjects, digits: int = 2) -> Table:
    """Table II: mean ± std (ddof 1) of each subject's optimized parameters, per group and total."""
    s.check_subjects(subjects)
    cols = _group_columns(subjects)
    rows = []
    for param, label in s.PARAMETER_LABELS.items():
        values = subjects[s.OPTIMUM[param]].astype(float)
        rows.append((label, *(fmt_mean_std(values[mask], digits) for _, mask in cols)))
    counts = ", ".join(f"{name}: {int(mask.sum())}" for name, mask in cols)
    return Table(
        key="table2",
        title="Optimized handshake parameters (mean ± std over subjects)",
        columns=("Parameter", *(name for name, _ in cols)),
        rows=tuple(rows),
        notes=(f"Subjects — {counts}.",),
    )


def metrics_by_category(
    handshakes, metrics: dict[str, str] | None = None, digits: int = 2
) -> Table:
    """Table III: mean ± std (ddof 1, over handshakes) of each metric per category × group.

    Passive handshakes' amplitude/frequency errors are NaN: excluded from the means and counted in
    the notes.
    """
    metrics = dict(s.METRICS if metrics is None else metrics)
    s.check_handshakes(handshakes, metrics)
    groups = [*s.present_groups(handshakes), "total"]
    rows = []
    for metric, label in metrics.items():
        values = handshakes[metric].astype(float)
        for g in groups:
            in_group = (
                (handshakes["subject"] == handshakes["subject"])
                if g == "total"
                else (handshakes["group"] == g)
            )
            cells = [
                fmt_mean_std(values[in_group & (handshakes["category"] == c)], digits)
                for c in s.CATEGORIES
            ]
            rows.append((label, s.GROUP_LABELS[g], *cells))
    notes = []
    passive = handshakes["is_passive"].astype(bool)
    n_passive = int(passive.sum())
    if n_passive:
        notes.append(
            f"Amplitude and frequency errors are undefined for the {n_passive} passive handshakes "
            "(excluded from their means)."
        )
    if "frequency_flag" in handshakes.columns:
        flagged = int(handshakes["frequency_flag"].eq(True).sum())
        if flagged:
            notes.append(
                f"{flagged} handshake(s) flagged: spectral and zero-crossing frequencies differ "
                "by more than 10 %."
            )
    counts = ", ".join(
        f"{s.CATEGORY_LABELS[c]}: {int((handshakes['category'] == c).sum())}" for c in s.CATEGORIES
    )
    notes.append(f"Handshakes — {counts}.")
    return Table(
        key="table3",
        title="Metrics per handshake category (mean ± std over handshakes)",
        columns=("Metric", "Group", *(s.CATEGORY_LABELS[c] for c in s.CATEGORIES)),
        rows=tuple(rows),
        notes=tuple(notes),
    )
