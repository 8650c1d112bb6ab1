"""Protocol comparison: per protocol, means with 95 % bootstrap intervals over subjects."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

BOOTSTRAP = 2000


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
    rng = np.random.default_rng([seed, 0xB007])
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
