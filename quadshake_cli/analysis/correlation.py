"""Pearson correlations among per-subject metrics, optimized parameters and satisfaction (Fig. 8)."""

from __future__ import annotations

from quadshake_cli.analysis import schema as s
from quadshake_cli.analysis.table import Table, fmt

SATISFACTION = "satisfaction"


def subject_features(handshakes, subjects, category: str = "optimized"):
    """One row per subject: mean of each metric over their ``category`` handshakes, the optimum
    parameters and the satisfaction score (displeased 0, neutral 1, happy 2)."""
    s.check_subjects(subjects)
    metrics = [m for m in (*s.METRICS, "mean_abs_power_w") if m in handshakes.columns]
    s.check_handshakes(handshakes, metrics)
    part = handshakes[handshakes["category"] == category]
    means = part.groupby("subject")[metrics].mean()
    feats = subjects.set_index("subject")[list(s.OPTIMUM.values())].astype(float)
    feats[SATISFACTION] = subjects.set_index("subject")["rating"].map(s.RATING_SCORE)
    return means.join(feats, how="outer")


def labels() -> dict[str, str]:
    out = {**s.METRICS, "mean_abs_power_w": s.EXTRA_METRICS["mean_abs_power_w"]}
    out.update({s.OPTIMUM[p]: lab for p, lab in s.PARAMETER_LABELS.items()})
    out[SATISFACTION] = "Satisfaction"
    return out


def correlation_matrix(handshakes, subjects, category: str = "optimized"):
    """Pearson r between every pair of columns of subject_features (pairwise complete subjects).

    Columns without variance are dropped (r is undefined for them).
    """
    feats = subject_features(handshakes, subjects, category)
    feats = feats.loc[:, feats.std(ddof=1) > 0]
    return feats.corr(method="pearson")


def correlation_table(handshakes, subjects, category: str = "optimized") -> Table:
    corr = correlation_matrix(handshakes, subjects, category)
    names = labels()
    short = [names.get(c, c).split(" [")[0] for c in corr.columns]
    rows = tuple(
        (short[i], *(fmt(float(corr.iloc[i, j]), 2) for j in range(corr.shape[1])))
        for i in range(corr.shape[0])
    )
    return Table(
        key="correlation",
        title=f"Pearson correlation across subjects ({category} handshakes)",
        columns=("", *short),
        rows=rows,
        notes=(
            "Metrics are per-subject means over their optimized handshakes; satisfaction is "
            "displeased 0, neutral 1, happy 2.",
        ),
    )
