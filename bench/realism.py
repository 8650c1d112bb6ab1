"""Does a simulated study go the paper's way? Runs (or reads) `quadshake simulate` and sets its
figures beside the paper's (Chappuis et al., Tables II–III and §V).

Usage: python bench/realism.py --out DIR [--subjects 10] [--protocol chappuis2024]
       [--cohort default] [--reuse]
Writes DIR/realism.md and prints it.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

# The paper's total (T) rows: learning phase, testing, optimized.
PAPER_TABLE3 = {
    "amplitude_error_pct": ("Amplitude error [%]", (71.36, 56.48, 49.36)),
    "frequency_error_pct": ("Frequency error [%]", (40.16, 37.20, 14.78)),
    "dtw_m": ("DTW [m]", (54.04, 41.01, 38.61)),
    "mean_abs_torque_nm": ("Mean torque [N·m]", (2.67, 2.23, 2.22)),
}
CATEGORIES = ("learning", "testing", "optimized")


def simulate(out: Path, subjects: int, protocol: str, seed: int, cohort: str = "default") -> None:
    cmd = [
        sys.executable,
        "-m",
        "quadshake_cli",
        "simulate",
        "--subjects",
        str(subjects),
        "--protocol",
        protocol,
        "--out",
        str(out),
        "--seed",
        str(seed),
        "--cohort",
        cohort,
    ]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def passive_share(handshakes: pd.DataFrame) -> tuple[float, int, float, float]:
    """Share of active-vs-passive training pairs won by the passive one; mean k chosen/discarded."""
    training = handshakes[handshakes["phase"] == "training"]
    share, n, chosen_k, discarded_k = [], 0, [], []
    for _, pair in training.groupby(["subject", "trial"]):
        if len(pair) != 2 or pair["is_passive"].sum() != 1 or pair["chosen"].isna().any():
            continue
        passive = pair[pair["is_passive"]].iloc[0]
        won = bool(passive["chosen"])
        share.append(won)
        (chosen_k if won else discarded_k).append(passive["stiffness"])
        n += 1
    mean = lambda xs: float(np.mean(xs)) if xs else float("nan")  # noqa: E731
    return (float(np.mean(share)) if share else float("nan")), n, mean(chosen_k), mean(discarded_k)


def report(out: Path) -> str:
    hs = pd.read_csv(out / "report" / "handshakes.csv")
    subjects = pd.read_csv(out / "report" / "subjects.csv")
    lines = [
        f"Simulated study: {len(subjects)} virtual subjects, {len(hs)} handshakes "
        f"(records in {out / 'sessions'}).",
        "",
        "| metric (total) | paper: learning → testing → optimized | simulated: learning → testing → "
        "optimized | same direction (learning > optimized)? |",
        "|---|---|---|---|",
    ]
    for key, (label, paper) in PAPER_TABLE3.items():
        sim = [float(hs.loc[hs["category"] == c, key].mean()) for c in CATEGORIES]
        same = (paper[0] > paper[2]) == (sim[0] > sim[2])
        lines.append(
            f"| {label} | {paper[0]:.2f} → {paper[1]:.2f} → {paper[2]:.2f} | "
            f"{sim[0]:.2f} → {sim[1]:.2f} → {sim[2]:.2f} | {'yes' if same else 'no'} |"
        )
    ratings = subjects["rating"].value_counts(normalize=True)
    wins = subjects["validation_wins"].sum() / max(1, subjects["validation_pairs"].sum())
    share, n, k_chosen, k_discarded = passive_share(hs)
    lines += [
        "",
        "| study figure | paper | simulated |",
        "|---|---|---|",
        "| happy / neutral / displeased | 76 % / 20 % / 4 % | "
        + " / ".join(
            f"{100 * ratings.get(r, 0.0):.0f} %" for r in ("happy", "neutral", "displeased")
        )
        + " |",
        f"| optimized preferred in validation pairs | 71.5 % | {100 * wins:.1f} % |",
        f"| passive chosen in active-vs-passive pairs | 58 % | {100 * share:.0f} % (n = {n}) |",
        f"| mean k of chosen / discarded passive [N/m] | 86 / 130 | {k_chosen:.0f} / {k_discarded:.0f} |",
        "| optimized amplitude / frequency / stiffness (mean) | 4.94 cm / 2.11 Hz / 91.0 | "
        f"{subjects['optimum_amplitude_cm'].mean():.2f} cm / {subjects['optimum_frequency_hz'].mean():.2f} Hz"
        f" / {subjects['optimum_stiffness'].mean():.1f} |",
        f"| PLV of optimized handshakes (hand vs command) | not given | "
        f"{hs.loc[hs['category'] == 'optimized', 'plv'].mean():.2f} |",
    ]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--subjects", type=int, default=10)
    parser.add_argument("--protocol", default="chappuis2024")
    parser.add_argument("--seed", type=int, default=2024)
    parser.add_argument("--cohort", default="default", help="cohort name (cohorts/) or YAML")
    parser.add_argument("--reuse", action="store_true", help="read an existing DIR")
    args = parser.parse_args()
    if not args.reuse:
        simulate(args.out, args.subjects, args.protocol, args.seed, args.cohort)
    text = report(args.out)
    (args.out / "realism.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
