"""Satisfaction with the optimized handshake: counts and shares of happy / neutral / displeased."""

from __future__ import annotations

from quadshake_cli.analysis import schema as s
from quadshake_cli.analysis.table import Table, fmt_share


def satisfaction_counts(subjects) -> dict[str, dict[str, int]]:
    """{group or "total": {rating: count}} over the subjects that gave a rating."""
    s.check_subjects(subjects)
    rated = subjects[subjects["rating"].notna()]
    out = {}
    for g in [*s.present_groups(subjects), "total"]:
        part = rated if g == "total" else rated[rated["group"] == g]
        out[g] = {r: int((part["rating"] == r).sum()) for r in s.RATINGS}
    return out


def satisfaction_table(subjects) -> Table:
    """Counts per group and total, with the total's share of each rating."""
    counts = satisfaction_counts(subjects)
    groups = list(counts)
    total = sum(counts["total"].values())
    rows = [
        (r.capitalize(), *(str(counts[g][r]) for g in groups), fmt_share(counts["total"][r], total))
        for r in s.RATINGS
    ]
    rows.append(("All", *(str(sum(counts[g].values())) for g in groups), fmt_share(total, total)))
    unrated = int(subjects["rating"].isna().sum())
    notes = (f"{unrated} subject(s) gave no rating (left out).",) if unrated else ()
    return Table(
        key="satisfaction",
        title="Satisfaction with the optimized handshake",
        columns=("Rating", *(g.capitalize() for g in groups), "Share (total)"),
        rows=tuple(rows),
        notes=notes,
    )
