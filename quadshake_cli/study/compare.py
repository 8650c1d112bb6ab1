"""Protocol comparison on the same virtual subjects.

Per protocol: means with 95 % bootstrap intervals over subjects (`summarize`). Between protocols:
paired differences on the same people (`paired_differences`) — the mean and 95 % interval of the
per-subject difference, the share of subjects for whom each protocol did better, whether the
interval excludes 0 (resolved) and, when it does not, how many subjects would resolve a difference
of the size seen. Tables come as `analysis.table.Table` (Markdown and LaTeX by analysis.table_format).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import combinations
from pathlib import Path

import numpy as np

from quadshake_cli.analysis.table import Table
from quadshake_cli.seeds import Purpose, generator

BOOTSTRAP = 2000
Z_95, Z_POWER_80 = 1.959964, 0.841621  # two-sided 5 % test, 80 % power
RATING_SCORE = {"displeased": 0.0, "neutral": 1.0, "happy": 2.0}

#: per-subject figure → (label, which way is better, definition shown with every comparison)
METRICS: dict[str, tuple[str, str, str]] = {
    "regret": (
        "regret",
        "lower",
        "regret = U(x*) − U(optimum): the subject's utility of their own ideal handshake x* minus "
        "that of the optimum the protocol showed in phase 2, with U(x) = −Σ_k w_k (Φ_k(x) − "
        "Φ_k(x*))² and Φ the parameters scaled to [0, 1] over the protocol's ranges; 0 = the "
        "ideal was found, larger is worse",
    ),
    "distance": (
        "distance to the ideal",
        "lower",
        "distance to the ideal = ‖Φ(optimum) − Φ(x*)‖, Euclidean in the same scaled parameters "
        "(0 … √3); it ignores how much the person cares about each parameter",
    ),
    "win_rate": (
        "validation wins",
        "higher",
        "validation wins = share of the subject's validation pairs in which they chose the "
        "optimum over a one-parameter perturbation of it",
    ),
    "satisfaction": (
        "satisfaction",
        "higher",
        "satisfaction = the rating of the optimum: displeased 0, neutral 1, happy 2",
    ),
}


@dataclass(frozen=True)
class Estimate:
    mean: float
    low: float
    high: float

    def text(self, digits: int = 3, percent: bool = False) -> str:
        f = 100.0 if percent else 1.0
        unit = " %" if percent else ""
        return f"{self.mean * f:.{digits}f} [{self.low * f:.{digits}f}, {self.high * f:.{digits}f}]{unit}"


@dataclass(frozen=True)
class ProtocolResult:
    name: str
    subjects: int
    regret: Estimate
    distance: Estimate
    win_rate: Estimate
    satisfaction: dict[str, Estimate]


def bootstrap(values: np.ndarray, rng: np.random.Generator, statistic=np.mean) -> Estimate:
    """The statistic of values with a 95 % percentile bootstrap interval (resampling subjects)."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return Estimate(float("nan"), float("nan"), float("nan"))
    idx = rng.integers(0, values.size, size=(BOOTSTRAP, values.size))
    stats = statistic(values[idx], axis=1)
    return Estimate(
        float(statistic(values)), float(np.quantile(stats, 0.025)), float(np.quantile(stats, 0.975))
    )


def summarize(name: str, rows: list[dict], seed: int) -> ProtocolResult:
    """rows: one per subject with regret, distance, validation_wins/pairs, rating."""
    rng = generator(seed, Purpose.PROTOCOL_BOOTSTRAP)
    regret = np.array([r["regret"] for r in rows])
    distance = np.array([r["distance"] for r in rows])
    # Win rate per subject (share of that subject's validation pairs won), averaged over subjects.
    wins = np.array(
        [r["validation_wins"] / r["validation_pairs"] for r in rows if r["validation_pairs"]]
    )
    satisfaction = {
        label: bootstrap(np.array([r["rating"] == label for r in rows], dtype=float), rng)
        for label in ("happy", "neutral", "displeased")
    }
    return ProtocolResult(
        name,
        len(rows),
        bootstrap(regret, rng),
        bootstrap(distance, rng),
        bootstrap(wins, rng),
        satisfaction,
    )


def subject_values(row: dict) -> dict[str, float]:
    """The per-subject figures compared (see METRICS) from one study_figures row."""
    pairs = row["validation_pairs"]
    return {
        "regret": float(row["regret"]),
        "distance": float(row["distance"]),
        "win_rate": row["validation_wins"] / pairs if pairs else math.nan,
        "satisfaction": RATING_SCORE.get(row["rating"], math.nan),
    }


@dataclass(frozen=True)
class PairedDifference:
    """second − first for one metric over the subjects both protocols completed.

    mean, low, high: the mean per-subject difference and its 95 % paired bootstrap interval;
    first_better / second_better / ties: shares of those subjects; resolved: the interval
    excludes 0; subjects_needed: subjects for 80 % power at 5 % (two-sided) to resolve a
    difference of the observed size and spread (None when the mean difference is 0).
    """

    metric: str
    first: str
    second: str
    subjects: int
    mean: float
    low: float
    high: float
    sd: float
    first_better: float
    second_better: float
    ties: float
    resolved: bool
    subjects_needed: int | None

    @property
    def verdict(self) -> str:
        if not self.resolved:
            more = (
                "no difference seen"
                if self.subjects_needed is None
                else f"about {self.subjects_needed} subjects would resolve it"
            )
            return f"not resolved ({more})"
        lower_better = METRICS[self.metric][1] == "lower"
        second_wins = (self.mean < 0) == lower_better
        return f"{self.second if second_wins else self.first} better"


def subjects_needed(mean: float, sd: float) -> int | None:
    """n for a paired test of a mean difference `mean` with per-subject sd `sd` (80 %, 5 %)."""
    if mean == 0 or not math.isfinite(mean) or not math.isfinite(sd):
        return None
    return max(2, math.ceil(((Z_95 + Z_POWER_80) * sd / abs(mean)) ** 2))


def paired_difference(
    metric: str, first: str, second: str, a: np.ndarray, b: np.ndarray, rng: np.random.Generator
) -> PairedDifference:
    """second − first from the per-subject values a (first) and b (second), same subjects."""
    keep = np.isfinite(a) & np.isfinite(b)
    d = np.asarray(b, dtype=float)[keep] - np.asarray(a, dtype=float)[keep]
    n = int(d.size)
    if n == 0:
        nan = float("nan")
        return PairedDifference(
            metric, first, second, 0, nan, nan, nan, nan, nan, nan, nan, False, None
        )
    estimate = bootstrap(d, rng)
    sd = float(np.std(d, ddof=1)) if n > 1 else 0.0
    lower_better = METRICS[metric][1] == "lower"
    tol = 1e-12
    second_better = float(np.mean(d < -tol if lower_better else d > tol))
    first_better = float(np.mean(d > tol if lower_better else d < -tol))
    resolved = n > 1 and (estimate.low > 0 or estimate.high < 0)
    return PairedDifference(
        metric, first, second, n, estimate.mean, estimate.low, estimate.high, sd,
        first_better, second_better, 1.0 - first_better - second_better, resolved,
        None if resolved else subjects_needed(estimate.mean, sd),
    )  # fmt: skip


def paired_differences(
    rows_by_protocol: dict[str, list[dict]], seed: int
) -> list[PairedDifference]:
    """Every pair of protocols (in the order given) × every metric, on the subjects that
    completed under both (rows carry a "subject" key: the same ID is the same virtual person)."""
    rng = generator(seed, Purpose.PAIRED_BOOTSTRAP)
    values = {
        name: {r["subject"]: subject_values(r) for r in rows}
        for name, rows in rows_by_protocol.items()
    }
    out = []
    for first, second in combinations(list(rows_by_protocol), 2):
        common = sorted(set(values[first]) & set(values[second]))
        for metric in METRICS:
            a = np.array([values[first][s][metric] for s in common], dtype=float)
            b = np.array([values[second][s][metric] for s in common], dtype=float)
            out.append(paired_difference(metric, first, second, a, b, rng))
    return out


def _signed(x: float, digits: int) -> str:
    return "–" if not math.isfinite(x) else f"{x:+.{digits}f}"


def paired_table(differences: list[PairedDifference]) -> Table:
    """One row per protocol pair × metric: the paired difference, who did better, the verdict."""
    digits = {"regret": 4, "distance": 3, "win_rate": 3, "satisfaction": 2}
    rows = []
    for d in differences:
        label, better, _ = METRICS[d.metric]
        k = digits[d.metric]
        rows.append(
            (
                f"{d.second} − {d.first}",
                f"{label} ({better} is better)",
                str(d.subjects),
                f"{_signed(d.mean, k)} [{_signed(d.low, k)}, {_signed(d.high, k)}]",
                f"{100 * d.first_better:.0f} % / {100 * d.second_better:.0f} % / "
                f"{100 * d.ties:.0f} %",
                d.verdict,
            )
        )
    notes = tuple(definition for _, _, definition in METRICS.values()) + (
        "Differences are per subject, on the same virtual people (same seed, same cohort draw); "
        "95 % interval: percentile bootstrap over subjects (2000 resamples). Resolved: the "
        "interval excludes 0. Subjects needed: for 80 % power at 5 % two-sided, from the "
        "observed mean and standard deviation of the difference.",
    )
    return Table(
        "paired",
        "Paired differences between protocols on the same virtual subjects",
        (
            "protocols",
            "metric",
            "subjects",
            "mean difference [95 %]",
            "first / second better / tie",
            "verdict",
        ),
        tuple(rows),
        notes,
    )


def marginal_table(results: list[ProtocolResult]) -> Table:
    """Each protocol's figures on its own, in the order given (not a ranking: overlapping
    marginal intervals say little about which protocol is better; see paired_table)."""
    rows = tuple(
        (
            r.name,
            str(r.subjects),
            r.regret.text(4),
            r.distance.text(3),
            r.win_rate.text(1, percent=True),
            *(r.satisfaction[k].text(0, percent=True) for k in ("happy", "neutral", "displeased")),
        )
        for r in results
    )
    return Table(
        "marginal",
        "Each protocol on its own (mean [95 % bootstrap interval over subjects])",
        (
            "protocol",
            "subjects",
            "regret",
            "distance to ideal",
            "validation wins",
            "happy",
            "neutral",
            "displeased",
        ),
        rows,
    )


def protocol_table(result: ProtocolResult) -> Table:
    """One protocol's marginal figures (mean [95 % bootstrap interval] over its subjects)."""
    rows = (
        ("regret", result.regret.text(4)),
        ("distance to the ideal", result.distance.text(3)),
        ("validation wins", result.win_rate.text(1, percent=True)),
        *((f"rated {k}", result.satisfaction[k].text(0, percent=True)) for k in RATING_SCORE),
    )
    return Table(
        f"protocol-{result.name}",
        f"{result.name}: {result.subjects} virtual subjects (mean [95 % bootstrap interval])",
        ("figure", "value"),
        tuple(rows),
        tuple(definition for _, _, definition in METRICS.values()),
    )


def paired_figure(
    differences: list[PairedDifference],
    per_subject: dict[tuple[str, str, str], np.ndarray],
    path: Path,
) -> Path:
    """One panel per metric: each protocol pair's per-subject differences (dots) with the mean and
    its 95 % interval (bar); the dashed line is no difference."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    metrics = list(METRICS)
    pairs = sorted({(d.first, d.second) for d in differences}, key=lambda p: differences.index(
        next(d for d in differences if (d.first, d.second) == p)))  # fmt: skip
    fig, axes = plt.subplots(
        1, len(metrics), figsize=(3.2 * len(metrics), 1.6 + 0.6 * len(pairs)), sharey=True
    )
    rng = np.random.default_rng(0)  # only the dots' vertical jitter
    for ax, metric in zip(np.atleast_1d(axes), metrics, strict=True):
        label, better, _ = METRICS[metric]
        for y, (first, second) in enumerate(pairs):
            d = next(
                x for x in differences if (x.metric, x.first, x.second) == (metric, first, second)
            )
            dots = per_subject.get((metric, first, second), np.zeros(0))
            ax.scatter(dots, y + rng.uniform(-0.15, 0.15, dots.size), s=4, alpha=0.3, color="0.5")
            ax.errorbar(
                d.mean, y, xerr=[[d.mean - d.low], [d.high - d.mean]], fmt="o",
                color="C0" if d.resolved else "C3", capsize=4,
            )  # fmt: skip
        ax.axvline(0.0, color="k", linestyle="--", linewidth=0.8)
        ax.set_yticks(range(len(pairs)), [f"{s} − {f}" for f, s in pairs], fontsize=7)
        ax.set_ylim(-0.5, len(pairs) - 0.5)
        ax.set_title(f"{label}\n({better} is better)", fontsize=9)
    fig.suptitle("Paired differences (blue: resolved, red: not resolved)", fontsize=10)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def differences_per_subject(
    rows_by_protocol: dict[str, list[dict]],
) -> dict[tuple[str, str, str], np.ndarray]:
    """(metric, first, second) → the per-subject second − first values (for the figure)."""
    values = {
        name: {r["subject"]: subject_values(r) for r in rows}
        for name, rows in rows_by_protocol.items()
    }
    out = {}
    for first, second in combinations(list(rows_by_protocol), 2):
        common = sorted(set(values[first]) & set(values[second]))
        for metric in METRICS:
            d = np.array([values[second][s][metric] - values[first][s][metric] for s in common])
            out[(metric, first, second)] = d[np.isfinite(d)]
    return out
