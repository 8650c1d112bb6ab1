"""Choice shares tested per subject, not pooled over trials.

Pooling every validation (or passive-vs-active) trial of every subject into one binomial test treats
a subject's six answers as six independent people (pseudo-replication). Here each subject gives one
number, their share, and the test runs across subjects:

- Wilcoxon signed-rank test of (share − 50 %) across subjects, two-sided, subjects at exactly 50 %
  dropped (``zero_method="wilcox"``) — the test reported;
- the exact sign test (binomial on the subjects above vs below 50 %) beside it;
- the pooled binomial over trials, for comparison with the paper's way only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadshake_cli.analysis import schema as s
from quadshake_cli.analysis.table import Table, fmt, fmt_p

MIN_SUBJECTS = 2


@dataclass(frozen=True)
class ShareTest:
    """label; shares: subject → share in [0, 1] (subjects with no decided pair absent);
    n_subjects; mean / median share; ci95: t interval of the mean share over subjects, clipped to [0, 1];
    above / below: subjects over / under 50 %; p_wilcoxon, p_sign: across subjects;
    trials / successes / p_pooled: the pooled binomial over trials."""

    label: str
    shares: dict[str, float]
    mean: float
    median: float
    ci95: tuple[float, float]
    above: int
    below: int
    p_wilcoxon: float
    p_sign: float
    trials: int
    successes: int
    p_pooled: float

    @property
    def n_subjects(self) -> int:
        return len(self.shares)


def share_test(label: str, subject: np.ndarray, success: np.ndarray) -> ShareTest:
    """Per-subject share of `success` over that subject's trials, tested across subjects.
    subject: (n,) ids of the decided trials; success: (n,) booleans."""
    from scipy.stats import binomtest, t, wilcoxon

    subject = np.asarray(subject).astype(str)
    success = np.asarray(success, dtype=bool)
    ids = sorted(set(subject.tolist()))
    shares = {sid: float(success[subject == sid].mean()) for sid in ids}
    values = np.array(list(shares.values()))
    nan = float("nan")
    mean = float(values.mean()) if values.size else nan
    median = float(np.median(values)) if values.size else nan
    ci = (nan, nan)
    if values.size >= MIN_SUBJECTS:
        half = float(t.ppf(0.975, values.size - 1) * values.std(ddof=1) / np.sqrt(values.size))
        ci = (max(0.0, mean - half), min(1.0, mean + half))
    d = values - 0.5
    above, below = int((d > 0).sum()), int((d < 0).sum())
    p_w = nan
    if np.count_nonzero(d) >= MIN_SUBJECTS:
        p_w = float(wilcoxon(d, zero_method="wilcox").pvalue)
    p_sign = float(binomtest(above, above + below, 0.5).pvalue) if above + below else nan
    n, k = int(success.size), int(success.sum())
    p_pooled = float(binomtest(k, n, 0.5).pvalue) if n else nan
    return ShareTest(label, shares, mean, median, ci, above, below, p_w, p_sign, n, k, p_pooled)


def validation_share_test(handshakes) -> ShareTest:
    """Each subject's share of decided validation pairs won by the optimized handshake."""
    from quadshake_cli.analysis.validation import validation_pairs

    frame = validation_pairs(handshakes)
    frame = frame[frame["decided"]]
    return share_test(
        "Optimized preferred (validation)",
        frame["subject"].to_numpy(),
        frame["optimized_won"].to_numpy(bool),
    )


def passive_share_test(handshakes) -> ShareTest:
    """Each subject's passive choice share (the one definition: analysis.passive.PASSIVE_SHARE)."""
    from quadshake_cli.analysis.passive import mixed_pairs

    frame, chose_passive = mixed_pairs(handshakes)
    return share_test(
        "Passive chosen (training, active vs passive)",
        frame["subject"].to_numpy(),
        chose_passive,
    )


def passive_optimum_subjects(subjects) -> list[str]:
    """The subjects whose optimized handshake is passive (a = f = 0): no amplitude or frequency
    error exists for their optimized handshakes, so they drop out of those within-subject tests."""
    s.check_subjects(subjects)
    a = subjects[s.OPTIMUM["amplitude_cm"]].astype(float)
    f = subjects[s.OPTIMUM["frequency_hz"]].astype(float)
    return sorted(subjects.loc[(a == 0) & (f == 0), "subject"].astype(str))


def per_subject_table(handshakes, subjects) -> Table:
    tests = [validation_share_test(handshakes), passive_share_test(handshakes)]
    rows = []
    for r in tests:
        ci = f"[{fmt(100 * r.ci95[0], 1)}, {fmt(100 * r.ci95[1], 1)}]"
        rows.append(
            (
                r.label,
                str(r.n_subjects),
                f"{fmt(100 * r.mean, 1)} % {ci}",
                f"{fmt(100 * r.median, 1)} %",
                f"{r.above} / {r.below}",
                fmt_p(r.p_wilcoxon),
                fmt_p(r.p_sign),
                f"{r.successes}/{r.trials}, p = {fmt_p(r.p_pooled)}",
            )
        )
    passive = passive_optimum_subjects(subjects)
    notes = [
        "One share per subject (decided pairs only), tested across subjects against 50 %: "
        "Wilcoxon signed-rank of share − 50 % (two-sided, subjects at exactly 50 % dropped) is "
        "the test; the exact sign test is beside it. Interval: t interval of the mean share. "
        "The pooled binomial treats every trial as an independent subject (pseudo-replication) "
        "and is shown for comparison with the paper only.",
        f"Subjects with a passive optimum: {len(passive)}"
        + (f" ({', '.join(passive)})" if passive else "")
        + "; their validation pairs count here, their optimized handshakes have no amplitude or "
        "frequency error.",
    ]
    return Table(
        key="per_subject",
        title="Choice shares per subject (tests across subjects)",
        columns=(
            "Share",
            "Subjects",
            "Mean [95 % CI]",
            "Median",
            "> / < 50 %",
            "p Wilcoxon",
            "p sign",
            "Pooled trials",
        ),
        rows=tuple(rows),
        notes=tuple(notes),
    )
