"""Query selection: which two candidates to show next."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from quadshake_cli.learning.belief import SampleBelief
from quadshake_cli.learning.user_model import sigmoid

STRATEGIES = ("random", "information_gain")


def all_pairs(n: int) -> np.ndarray:
    """Every unordered pair (i, j), i < j, of n candidates: (n·(n−1)/2, 2)."""
    i, j = np.triu_indices(n, k=1)
    return np.column_stack([i, j])


def unasked_pairs(n: int, asked_pairs: Iterable[tuple[int, int]]) -> np.ndarray:
    """The pairs (i < j) not asked yet in either order; all pairs again once every one was asked."""
    pairs = all_pairs(n)
    asked = {(min(int(a), int(b)), max(int(a), int(b))) for a, b in asked_pairs}
    keep = np.array([(int(i), int(j)) not in asked for i, j in pairs], dtype=bool)
    return pairs[keep] if keep.any() else pairs


def _binary_entropy(p: np.ndarray) -> np.ndarray:
    """H(p) in nats, 0 at p ∈ {0, 1}."""
    q = np.clip(p, 1e-300, 1.0)
    r = np.clip(1.0 - p, 1e-300, 1.0)
    return -(p * np.log(q) + (1.0 - p) * np.log(r))


def mutual_information(
    belief: SampleBelief, candidate_features: np.ndarray, pairs: np.ndarray
) -> np.ndarray:
    """I(answer; θ) in nats for each pair (m, 2) under the belief's samples and softmax model:
    H(mean_s p_s) − mean_s H(p_s), with p_s = P(A preferred | sample s)."""
    rewards = belief.rewards(
        np.asarray(candidate_features, dtype=float)
    )  # (n_samples, n_candidates)
    delta = rewards[:, pairs[:, 0]] - rewards[:, pairs[:, 1]]
    p = sigmoid(belief.beta * delta)
    return _binary_entropy(p.mean(axis=0)) - _binary_entropy(p).mean(axis=0)


def select_query(
    strategy: str,
    belief: SampleBelief,
    candidate_features: np.ndarray,
    asked_pairs: Iterable[tuple[int, int]],
    rng: np.random.Generator,
) -> tuple[int, int]:
    """The next pair (i, j), i < j, of candidate indices (A/B order is the session's counterbalancing).

    strategy "random": uniform over the pairs not asked yet (the paper); "information_gain": the
    unasked pair of highest mutual information between the answer and the reward parameters (ties
    broken at random). Neither repeats a pair, in either order, while unasked pairs remain.
    candidate_features: (n, dim), n ≥ 2. rng: the selector's own Generator (not the belief's).
    """
    phi = np.asarray(candidate_features, dtype=float)
    if phi.ndim != 2 or phi.shape[0] < 2:
        raise ValueError(f"need at least 2 candidates as an (n, dim) array, got shape {phi.shape}")
    pairs = unasked_pairs(phi.shape[0], asked_pairs)
    if strategy == "random":
        i, j = pairs[rng.integers(pairs.shape[0])]
        return int(i), int(j)
    if strategy == "information_gain":
        gain = mutual_information(belief, phi, pairs)
        best = np.flatnonzero(gain >= gain.max() - 1e-12)
        i, j = pairs[best[rng.integers(best.size)]]
        return int(i), int(j)
    raise ValueError(f"query strategy {strategy!r}, expected one of {', '.join(STRATEGIES)}")


def pair_diversity(pairs: Iterable[tuple[int, int]], passive: np.ndarray) -> tuple[int, float]:
    """(distinct unordered pairs, share of queries showing at least one passive candidate);
    passive: (n,) bool mask over the candidates."""
    listed = [(min(int(a), int(b)), max(int(a), int(b))) for a, b in pairs]
    if not listed:
        return 0, 0.0
    with_passive = sum(bool(passive[a] or passive[b]) for a, b in listed)
    return len(set(listed)), with_passive / len(listed)
