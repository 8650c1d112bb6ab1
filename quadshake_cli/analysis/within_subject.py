"""Within-subject comparison of each metric across learning, testing and optimized handshakes.

Friedman test over the per-subject category means (effect size Kendall's W = χ²/(n(k−1))), then
Wilcoxon signed-rank post-hoc tests for the three category pairs with Holm's correction, effect
size the matched-pairs rank-biserial correlation r = (W⁺ − W⁻)/(W⁺ + W⁻) (positive: the first
category is larger).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadshake_cli.analysis import schema as s
from quadshake_cli.analysis.table import DASH, Table, fmt, fmt_p

PAIRS = (("learning", "testing"), ("learning", "optimized"), ("testing", "optimized"))
MIN_SUBJECTS = 2  # below this no within-subject test is reported


@dataclass(frozen=True)
class PostHoc:
    first: str
    second: str
    p_raw: float
    p_holm: float
    rank_biserial: float


@dataclass(frozen=True)
class WithinSubject:
    metric: str
    n_subjects: int
    chi2: float
    p_value: float
    kendall_w: float
    post_hoc: tuple[PostHoc, ...]


def holm(p_values) -> np.ndarray:
    """Holm–Bonferroni adjusted p-values (step-down, monotone, capped at 1); NaN stays NaN."""
    p = np.asarray(p_values, dtype=float)
    out = np.full(p.shape, np.nan)
    ok = np.flatnonzero(np.isfinite(p))
    order = ok[np.argsort(p[ok], kind="stable")]
    m = order.shape[0]
    running = 0.0
    for rank, idx in enumerate(order):
        running = max(running, (m - rank) * p[idx])
        out[idx] = min(1.0, running)
    return out


def rank_biserial(x, y) -> float:
    """Matched-pairs rank-biserial correlation of x − y (zero differences dropped), in [−1, 1]."""
    from scipy.stats import rankdata

    d = np.asarray(x, float) - np.asarray(y, float)
    d = d[d != 0]
    if d.size == 0:
        return float("nan")
    ranks = rankdata(np.abs(d))
    w_plus, w_minus = ranks[d > 0].sum(), ranks[d < 0].sum()
    return float((w_plus - w_minus) / (w_plus + w_minus))


def category_means(handshakes, metric: str):
    """subjects × categories table of per-subject means, subjects with a missing category dropped."""
    table = handshakes.pivot_table(
        index="subject", columns="category", values=metric, aggfunc="mean"
    )
    return table.reindex(columns=list(s.CATEGORIES)).dropna()


def compare(handshakes, metric: str) -> WithinSubject:
    from scipy.stats import friedmanchisquare, wilcoxon

    s.check_handshakes(handshakes, (metric,))
    means = category_means(handshakes, metric)
    n = int(means.shape[0])
    nan = float("nan")
    chi2 = p = w = nan
    if n >= MIN_SUBJECTS:
        cols = [means[c].to_numpy() for c in s.CATEGORIES]
        if not all(np.allclose(cols[0], c) for c in cols[1:]):
            chi2, p = (float(v) for v in friedmanchisquare(*cols))
            w = chi2 / (n * (len(cols) - 1))
    raw = []
    for a, b in PAIRS:
        d = means[a].to_numpy() - means[b].to_numpy()
        testable = n >= MIN_SUBJECTS and np.count_nonzero(d) > 0
        raw.append(float(wilcoxon(means[a], means[b]).pvalue) if testable else nan)
    adjusted = holm(raw)
    post = tuple(
        PostHoc(a, b, raw[i], float(adjusted[i]), rank_biserial(means[a], means[b]))
        for i, (a, b) in enumerate(PAIRS)
    )
    return WithinSubject(metric, n, chi2, p, w, post)


def left_out_subjects(handshakes, metric: str) -> list[str]:
    """Subjects with handshakes but without a value of `metric` in some category (a passive
    optimum has no amplitude or frequency error; an exclusion removes the metric): not tested."""
    kept = set(category_means(handshakes, metric).index.astype(str))
    return sorted(set(handshakes["subject"].astype(str)) - kept)


def within_subject_table(handshakes, metrics: dict[str, str] | None = None, subjects=None) -> Table:
    """subjects (optional): the subjects table, to name those with a passive optimum."""
    metrics = dict(s.METRICS if metrics is None else metrics)
    short = {c: s.CATEGORY_LABELS[c].split()[0][0] for c in s.CATEGORIES}  # L, T, O
    pair_cols = [f"{short[a]}–{short[b]} p_Holm (r)" for a, b in PAIRS]
    rows = []
    for metric, label in metrics.items():
        r = compare(handshakes, metric)
        cells = [
            DASH if np.isnan(ph.p_holm) else f"{fmt_p(ph.p_holm)} ({fmt(ph.rank_biserial, 2)})"
            for ph in r.post_hoc
        ]
        rows.append(
            (
                label,
                str(r.n_subjects),
                fmt(r.chi2, 2),
                fmt_p(r.p_value),
                fmt(r.kendall_w, 2),
                *cells,
            )
        )
    notes = [
        "Per-subject means per category; subjects missing a category are left out. "
        "Post-hoc: Wilcoxon signed-rank, Holm-corrected over the three pairs; r is the "
        "matched-pairs rank-biserial correlation (positive: first category larger). "
        "L = learning, T = testing, O = optimized.",
    ]
    for metric, label in metrics.items():
        out = left_out_subjects(handshakes, metric)
        if out:
            notes.append(f"{label}: left out {len(out)} subject(s) ({', '.join(out)}).")
    if subjects is not None:
        from quadshake_cli.analysis.per_subject import passive_optimum_subjects

        passive = passive_optimum_subjects(subjects)
        notes.append(
            f"Subjects with a passive optimum: {len(passive)}"
            + (
                f" ({', '.join(passive)}): no amplitude/frequency error for their optimized "
                "handshakes."
                if passive
                else "."
            )
        )
    return Table(
        key="within_subject",
        title="Within-subject comparison across categories (Friedman, Wilcoxon post-hoc)",
        columns=("Metric", "n", "Friedman χ²", "p", "Kendall's W", *pair_cols),
        rows=tuple(rows),
        notes=tuple(notes),
    )
