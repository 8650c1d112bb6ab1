"""Can the paper's Table II come from an argmax over candidates under a linear reward?

Under R = wᵀΦ with Φ affine in (a, f, k), the candidate that maximizes R for some w is a vertex of
the convex hull of the candidate set (feature scaling does not change which). So whatever the
learner and the answers, a subject's optimum is a hull vertex of their 15 candidates (12 uniform +
3 passive). This script measures, over seeded random candidate sets:

1. per weight direction (a cohort sharing one w): the expected optimum, and the one closest to
   Table II's means (4.94 cm, 2.11 Hz, 91.0 N/m) in units of the parameters' ranges;
2. q = P(some hull vertex lies inside Table II's mean ± 2 std box), an upper bound, for any w and
   any learner, on the chance that one subject's optimum lies there. Chebyshev puts at least 75 %
   of any sample within mean ± 2 std on each parameter, so at least 25 % of the 25 subjects (7)
   within the box; P(Binomial(25, q) ≥ 7) bounds how likely Table II is under an argmax.

3. the favourable case, run through our linear learner (APReL's model, random pairs, β 10
   answers): cohorts of 25 virtual people whose ideal points are drawn from Table II itself
   (mean ± std); the cohort's mean ± std of the learnt optima over several cohorts.

Usage: python bench/table2_argmax.py [--sets 4000] [--directions 3000] [--cohorts 4] [--seed 14]
"""

from __future__ import annotations

import argparse

import numpy as np

LOW = np.array([1.0, 1.0, 30.0])
HIGH = np.array([10.0, 3.5, 200.0])
PASSIVE_K = (30.0, 115.0, 200.0)
TABLE2_MEAN = np.array([4.94, 2.11, 91.02])
TABLE2_STD = np.array([1.15, 0.39, 21.72])


def candidate_sets(rng: np.random.Generator, n_sets: int) -> np.ndarray:
    """(n_sets, 15, 3) candidate parameters: 12 uniform active + 3 passive (a = f = 0)."""
    active = LOW + rng.random((n_sets, 12, 3)) * (HIGH - LOW)
    passive = np.tile(np.array([[0.0, 0.0, k] for k in PASSIVE_K]), (n_sets, 1, 1))
    return np.concatenate([active, passive], axis=1)


def features(x: np.ndarray) -> np.ndarray:
    return (x - np.array([0.0, 0.0, 30.0])) / np.array([10.0, 3.5, 170.0])


def fibonacci_sphere(n: int) -> np.ndarray:
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    r = np.sqrt(1 - z * z)
    phi = np.pi * (1 + 5**0.5) * i
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def main() -> None:
    from scipy.spatial import ConvexHull
    from scipy.stats import binom

    parser = argparse.ArgumentParser()
    parser.add_argument("--sets", type=int, default=4000)
    parser.add_argument("--directions", type=int, default=3000)
    parser.add_argument("--cohorts", type=int, default=4)
    parser.add_argument("--seed", type=int, default=14)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    sets = candidate_sets(rng, args.sets)
    phi = features(sets)

    directions = fibonacci_sphere(args.directions)
    scores = np.einsum("snd,wd->wsn", phi, directions)  # (directions, sets, candidates)
    best = np.argmax(scores, axis=2)
    chosen = np.take_along_axis(sets[None], best[..., None, None].repeat(3, -1), axis=2)[:, :, 0]
    expected = chosen.mean(axis=1)  # (directions, 3)
    distance = np.linalg.norm((expected - TABLE2_MEAN) / (HIGH - LOW), axis=1)
    k = int(np.argmin(distance))
    in_box_w = np.all(np.abs(chosen - TABLE2_MEAN) <= 2 * TABLE2_STD, axis=2).mean(axis=1)

    low, high = TABLE2_MEAN - 2 * TABLE2_STD, TABLE2_MEAN + 2 * TABLE2_STD
    hits = 0
    for s in range(args.sets):
        vertices = sets[s][ConvexHull(phi[s]).vertices]
        hits += bool(np.any(np.all((vertices >= low) & (vertices <= high), axis=1)))
    q = hits / args.sets
    need = 7
    print(f"{args.sets} seeded candidate sets (seed {args.seed}), {args.directions} directions")
    print(
        "closest expected optimum of one direction: "
        f"({expected[k, 0]:.2f} cm, {expected[k, 1]:.2f} Hz, {expected[k, 2]:.1f} N/m), "
        f"range-scaled distance {distance[k]:.3f} to Table II's (4.94, 2.11, 91.0)"
    )
    print(
        f"best direction's P(optimum within Table II mean ± 2 std): {in_box_w.max():.3f}; "
        f"any direction (hull vertex in the box), q = {q:.3f}"
    )
    print(
        f"P(at least {need} of 25 subjects in the box) ≤ P(Binomial(25, q) ≥ {need}) = "
        f"{binom.sf(need - 1, 25, q):.2e}"
    )

    means, stds, active_stds, passive = learnt_cohorts(args.cohorts, args.seed)
    lo, hi = means.min(axis=0), means.max(axis=0)
    print(
        f"linear learner, {args.cohorts} cohorts of 25 people with Table II ideal points: cohort "
        f"means a {lo[0]:.2f}–{hi[0]:.2f} cm, f {lo[1]:.2f}–{hi[1]:.2f} Hz, "
        f"k {lo[2]:.1f}–{hi[2]:.1f} N/m; mean stds ({stds[:, 0].mean():.2f}, "
        f"{stds[:, 1].mean():.2f}, {stds[:, 2].mean():.1f}) against Table II's (1.15, 0.39, 21.7)"
    )
    print(
        f"  passive optima {passive:.0%}; stds of the active optima alone "
        f"({active_stds[:, 0].mean():.2f}, {active_stds[:, 1].mean():.2f}, "
        f"{active_stds[:, 2].mean():.1f})"
    )


def learnt_cohorts(n_cohorts: int, seed: int):
    """(n_cohorts, 3) means and stds (ddof 1) of 25 learnt optima per cohort (cm, Hz, N/m), the
    stds of the active optima alone, and the share of passive optima."""
    from quadshake_cli.handshake.params import ParameterRanges
    from quadshake_cli.learning import LearnerSettings, SimulatedUser, make_belief, optimum
    from quadshake_cli.learning.training_loop import paper_candidates, run_training

    ranges = ParameterRanges()
    settings = LearnerSettings()
    means, stds, active_stds, passive = [], [], [], []
    for c in range(n_cohorts):
        optima = []
        for n in range(25):
            rng = np.random.default_rng([seed, c, n])
            user = SimulatedUser.sample(rng, ranges, beta=10.0, population="paper")
            candidates = paper_candidates(rng, ranges)
            belief = make_belief(settings, np.random.default_rng([seed, c, n, 1]))
            run_training(user, belief, candidates, 10, "random", rng)
            result = optimum(belief, ranges, candidates)
            optima.append(
                [result.parameters[p] for p in ("amplitude_cm", "frequency_hz", "stiffness")]
            )
        optima = np.array(optima)
        means.append(optima.mean(axis=0))
        stds.append(optima.std(axis=0, ddof=1))
        active = optima[optima[:, 0] > 0]
        active_stds.append(active.std(axis=0, ddof=1))
        passive.append(1 - len(active) / len(optima))
    return np.array(means), np.array(stds), np.array(active_stds), float(np.mean(passive))


if __name__ == "__main__":
    main()
