"""What a simulated study of a protocol gives, with intervals, beside the paper's figures.

Runs (or reads) `quadshake simulate` once per cohort seed, pools the virtual subjects and prints,
for every figure, the pooled value with a 95 % interval from a bootstrap over subjects (seeded),
and the value of each seed. It also recomputes the virtual subjects' satisfaction under other
cut-offs (how sensitive "76 % happy" is to the rating rule of study/responders.VirtualSubject).

Usage: python bench/realism.py --out DIR [--seeds 2024 2025] [--subjects 25]
       [--protocol chappuis2024] [--cohort default] [--reuse]
Writes DIR/realism.md and prints it. Nothing here is evidence about people (docs/realism.md).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

# The paper's total (T) rows: learning phase, testing, optimized.
PAPER_TABLE3 = {
    "amplitude_error_pct": ("Amplitude error [%]", (71.36, 56.48, 49.36)),
    "frequency_error_pct": ("Frequency error [%]", (40.16, 37.20, 14.78)),
    "dtw_m": ("DTW [m]", (54.04, 41.01, 38.61)),
    "mean_abs_torque_nm": ("Mean torque Σ mean|τ| [N·m]", (2.67, 2.23, 2.22)),
}
CATEGORIES = ("learning", "testing", "optimized")
BOOTSTRAP = 2000
# VirtualSubject.rate: happy if the optimum beats ≥ 75 % of 200 random handshakes, neutral ≥ 40 %
CUTOFFS = ((0.75, 0.40), (0.60, 0.30), (0.90, 0.50), (0.50, 0.25))


def simulate(out: Path, subjects: int, protocol: str, seed: int, cohort: str) -> None:
    cmd = [sys.executable, "-m", "quadshake_cli", "simulate", "--subjects", str(subjects)]
    cmd += ["--protocol", protocol, "--out", str(out), "--seed", str(seed), "--cohort", cohort]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def load(out: Path, seed: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    hs = pd.read_csv(out / "report" / "handshakes.csv", dtype={"subject": str})
    subjects = pd.read_csv(out / "report" / "subjects.csv", dtype={"subject": str})
    for frame in (hs, subjects):
        frame["subject"] = f"{seed}:" + frame["subject"]
        frame["seed"] = seed
    subjects = subjects.merge(utility_shares(out, seed), on="subject", how="left")
    return hs, subjects


def utility_shares(out: Path, seed: int) -> pd.DataFrame:
    """Per subject, the share of 200 random handshakes whose utility is below the optimum's: the
    quantity VirtualSubject.rate cuts (the same reference draws, from the recorded subject)."""
    import yaml

    from quadshake_cli.handshake.params import ParameterRanges
    from quadshake_cli.seeds import Purpose, generator
    from quadshake_cli.study.responders import VirtualSubject

    ranges = ParameterRanges()
    rows = []
    for path in sorted((out / "sessions").glob("*/session.yaml")):
        summary = yaml.safe_load(path.read_text())
        truth = (summary.get("metadata") or {}).get("virtual_subject")
        optimum = (summary.get("optimum") or {}).get("handshake")
        if not truth or not optimum:
            continue
        user = VirtualSubject.from_description(truth["seed"], truth, ranges).user
        rng = generator(truth["seed"], Purpose.RATING_REFERENCE)
        reference = np.column_stack(
            [
                rng.uniform(ranges.amplitude_cm.low, ranges.amplitude_cm.high, 200),
                rng.uniform(ranges.frequency_hz.low, ranges.frequency_hz.high, 200),
                rng.uniform(ranges.stiffness.low, ranges.stiffness.high, 200),
            ]
        )
        x = np.array([optimum[p] for p in ("amplitude_cm", "frequency_hz", "stiffness")])
        below = float(np.mean(np.asarray(user.utility(reference)) < float(user.utility(x))))
        rows.append({"subject": f"{seed}:{summary['subject']}", "utility_share_below": below})
    return pd.DataFrame(rows, columns=["subject", "utility_share_below"])


def bootstrap(
    subjects: list[str], statistic: Callable[[list[str]], float], rng: np.random.Generator
) -> tuple[float, float, float]:
    """(estimate, 2.5 %, 97.5 %) of statistic(subject ids) under resampling subjects."""
    ids = np.asarray(subjects)
    estimate = statistic(list(ids))
    draws = [statistic(list(rng.choice(ids, ids.size, replace=True))) for _ in range(BOOTSTRAP)]
    low, high = np.nanpercentile(draws, [2.5, 97.5])
    return estimate, float(low), float(high)


def figures(hs: pd.DataFrame, subjects: pd.DataFrame) -> dict[str, Callable[[list[str]], float]]:
    """name → statistic over a (resampled) list of subject ids."""
    from quadshake_cli.analysis.passive import mixed_pairs
    from quadshake_cli.analysis.per_subject import validation_share_test

    sub = subjects.set_index("subject")
    val = validation_share_test(hs).shares
    frame, chose = mixed_pairs(hs)
    passive_of = {sid: chose[(frame["subject"] == sid).to_numpy()] for sid in sub.index}

    def table3(metric: str, category: str):
        # mean over the handshakes of the (resampled) subjects: per-subject sums and counts
        part = hs[hs["category"] == category]
        values = part[metric].astype(float)
        ok = values.notna()
        sums = values[ok].groupby(part.loc[ok, "subject"]).sum()
        counts = values[ok].groupby(part.loc[ok, "subject"]).count()

        def stat(ids):
            total = float(sum(sums.get(i, 0.0) for i in ids))
            n = int(sum(counts.get(i, 0) for i in ids))
            return total / n if n else float("nan")

        return stat

    def rating(r: str):
        return lambda ids: float(np.mean([sub.loc[i, "rating"] == r for i in ids]))

    def happy_at(h: float):
        return lambda ids: float(np.mean([sub.loc[i, "utility_share_below"] >= h for i in ids]))

    def optimum(p: str, how: str):
        col = f"optimum_{p}"
        if how == "mean":
            return lambda ids: float(np.mean([sub.loc[i, col] for i in ids]))
        return lambda ids: float(np.std([sub.loc[i, col] for i in ids], ddof=1))

    out: dict[str, Callable[[list[str]], float]] = {}
    for metric, (label, _) in PAPER_TABLE3.items():
        for c in CATEGORIES:
            out[f"{label} — {c}"] = table3(metric, c)
    out["torque Σ |mean τ| — optimized [N·m]"] = table3("abs_mean_torque_nm", "optimized")
    out["PLV commanded vs measured foot — optimized"] = table3("plv", "optimized")
    out["PLV commanded foot vs hand (simulation only) — optimized"] = table3(
        "plv_hand", "optimized"
    )
    for r in ("happy", "neutral", "displeased"):
        out[f"rated {r} [share]"] = rating(r)
    out["optimized preferred in validation [mean per-subject share]"] = lambda ids: float(
        np.nanmean([val.get(i, np.nan) for i in ids])
    )
    out["validation pairs per subject"] = lambda ids: float(
        np.mean([sub.loc[i, "validation_pairs"] for i in ids])
    )
    out["passive chosen, training active-vs-passive pairs [pooled share]"] = lambda ids: float(
        np.concatenate([passive_of[i] for i in ids]).mean()
    )
    out["passive optimum [share of subjects]"] = lambda ids: float(
        np.mean([sub.loc[i, "optimum_amplitude_cm"] == 0 for i in ids])
    )
    for p, unit in (("amplitude_cm", "cm"), ("frequency_hz", "Hz"), ("stiffness", "N/m")):
        out[f"optimum {p} mean [{unit}]"] = optimum(p, "mean")
        out[f"optimum {p} std [{unit}]"] = optimum(p, "std")
    for h, n in CUTOFFS:
        out[f"happy if optimum beats ≥ {h:.0%} of random handshakes"] = happy_at(h)
        out[f"displeased if it beats < {n:.0%}"] = lambda ids, n=n: float(
            np.mean([sub.loc[i, "utility_share_below"] < n for i in ids])
        )
    return out


PAPER = {
    "Amplitude error [%] — learning": 71.36,
    "Amplitude error [%] — testing": 56.48,
    "Amplitude error [%] — optimized": 49.36,
    "Frequency error [%] — learning": 40.16,
    "Frequency error [%] — testing": 37.20,
    "Frequency error [%] — optimized": 14.78,
    "DTW [m] — learning": 54.04,
    "DTW [m] — testing": 41.01,
    "DTW [m] — optimized": 38.61,
    "Mean torque Σ mean|τ| [N·m] — learning": 2.67,
    "Mean torque Σ mean|τ| [N·m] — testing": 2.23,
    "Mean torque Σ mean|τ| [N·m] — optimized": 2.22,
    "rated happy [share]": 0.76,
    "rated neutral [share]": 0.20,
    "rated displeased [share]": 0.04,
    "optimized preferred in validation [mean per-subject share]": 0.715,
    "passive chosen, training active-vs-passive pairs [pooled share]": 0.58,
    "optimum amplitude_cm mean [cm]": 4.94,
    "optimum amplitude_cm std [cm]": 1.15,
    "optimum frequency_hz mean [Hz]": 2.11,
    "optimum frequency_hz std [Hz]": 0.39,
    "optimum stiffness mean [N/m]": 91.02,
    "optimum stiffness std [N/m]": 21.72,
}


def report(runs: list[tuple[int, Path]]) -> str:
    loaded = [load(out, seed) for seed, out in runs]
    hs = pd.concat([h for h, _ in loaded], ignore_index=True)
    subjects = pd.concat([s for _, s in loaded], ignore_index=True)
    stats = figures(hs, subjects)
    rng = np.random.default_rng(14)
    seeds = [seed for seed, _ in runs]
    ids = list(subjects["subject"])
    by_seed = {seed: list(subjects.loc[subjects["seed"] == seed, "subject"]) for seed in seeds}
    lines = [
        f"{len(ids)} virtual subjects ({', '.join(f'seed {s}: {len(by_seed[s])}' for s in seeds)}),"
        f" {len(hs)} handshakes. Interval: 95 % bootstrap over subjects ({BOOTSTRAP} resamples, "
        "seed 14).",
        "",
        "| figure | paper | simulated [95 % interval] | "
        + " | ".join(f"seed {s}" for s in seeds)
        + " |",
        "|---|---|---|" + "---|" * len(seeds),
    ]
    for name, stat in stats.items():
        est, low, high = bootstrap(ids, stat, rng)
        per_seed = [stat(by_seed[s]) for s in seeds]
        paper = PAPER.get(name)
        lines.append(
            f"| {name} | {'' if paper is None else f'{paper:.3g}'} | {est:.3g} [{low:.3g}, "
            f"{high:.3g}] | " + " | ".join(f"{v:.3g}" for v in per_seed) + " |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--seeds", type=int, nargs="+", default=[2024, 2025])
    parser.add_argument("--subjects", type=int, default=25)
    parser.add_argument("--protocol", default="chappuis2024")
    parser.add_argument("--cohort", default="default", help="cohort name (cohorts/) or YAML")
    parser.add_argument("--reuse", action="store_true", help="read existing DIR/s<seed> runs")
    args = parser.parse_args()
    runs = []
    for seed in args.seeds:
        out = args.out / f"s{seed}"
        if not args.reuse:
            simulate(out, args.subjects, args.protocol, seed, args.cohort)
        runs.append((seed, out))
    text = report(runs)
    (args.out / "realism.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
