"""The softmax (Bradley–Terry) user model and its likelihood, vectorized over samples and answers.

For a query (A, B) the user prefers A with probability σ(β·(R(A) − R(B))), σ the logistic function —
APReL's softmax over two options. An "about equal" answer is always recorded; with
equal_answers = "weak" it enters the likelihood as half a vote each way,
log L = ½·log σ(βΔ) + ½·log σ(−βΔ), which favours rewards that barely separate A and B; with
"ignore" it contributes nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadshake_cli.handshake.params import Handshake, ParameterRanges
from quadshake_cli.learning.features import features

A_PREFERRED = 0
B_PREFERRED = 1


def sigmoid(x: np.ndarray | float) -> np.ndarray | float:
    """σ(x) = 1 / (1 + e^(−x)), computed as ½(1 + tanh(x/2)) so it never overflows."""
    return 0.5 * (1.0 + np.tanh(0.5 * np.asarray(x)))


def log_sigmoid(x: np.ndarray) -> np.ndarray:
    """log σ(x) = −log(1 + e^(−x)) = min(x, 0) − log(1 + e^(−|x|)), stable for large |x|."""
    return np.minimum(x, 0.0) - np.log1p(np.exp(-np.abs(x)))


@dataclass(frozen=True, eq=False)
class Answer:
    """One training answer: features of A and B (dimensionless, shape (dim,)) and the choice
    (0 = A, 1 = B, None = about equal)."""

    phi_a: np.ndarray
    phi_b: np.ndarray
    preferred: int | None

    def __post_init__(self) -> None:
        if self.preferred not in (A_PREFERRED, B_PREFERRED, None):
            raise ValueError(
                f"preferred = {self.preferred!r}, expected 0 (A), 1 (B) or None (equal)"
            )
        a = np.asarray(self.phi_a, dtype=float).reshape(-1)
        b = np.asarray(self.phi_b, dtype=float).reshape(-1)
        if a.shape != b.shape:
            raise ValueError(f"feature shapes differ: A {a.shape}, B {b.shape}")
        object.__setattr__(self, "phi_a", a)
        object.__setattr__(self, "phi_b", b)

    @classmethod
    def from_handshakes(
        cls, a: Handshake, b: Handshake, preferred: int | None, ranges: ParameterRanges
    ) -> Answer:
        """An answer about two handshakes in physical units (features computed with `ranges`)."""
        return cls(features(a, ranges), features(b, ranges), preferred)


@dataclass(frozen=True)
class AnswerArrays:
    """Answers stacked for the vectorized likelihood, oriented winner-first.

    first, second: (m, dim) features — the preferred option first (A first for equal answers);
    strict: (m,) weight of log σ(βΔ) with Δ = R(first) − R(second); tie: (m,) weight of the
    symmetric term ½·[log σ(βΔ) + log σ(−βΔ)]. difference = (first − second)ᵀ and
    square_difference = (second² − first²)ᵀ, (dim, m), are cached for the reward differences;
    passive_difference (m,): 1 if only the first option is passive (amplitude and frequency
    features 0), −1 if only the second is, else 0.
    """

    first: np.ndarray
    second: np.ndarray
    strict: np.ndarray
    tie: np.ndarray
    difference: np.ndarray
    square_difference: np.ndarray
    all_strict: bool = True
    passive_difference: np.ndarray | None = None

    @property
    def count(self) -> int:
        return int(self.first.shape[0])

    @classmethod
    def build(cls, answers: list[Answer], dim: int, equal_answers: str) -> AnswerArrays:
        """Stack the answers that enter the likelihood (equal ones only when equal_answers='weak')."""
        used = [a for a in answers if a.preferred is not None or equal_answers == "weak"]
        first = np.empty((len(used), dim))
        second = np.empty((len(used), dim))
        strict = np.zeros(len(used))
        tie = np.zeros(len(used))
        for i, ans in enumerate(used):
            if ans.preferred == B_PREFERRED:
                first[i], second[i] = ans.phi_b, ans.phi_a
            else:
                first[i], second[i] = ans.phi_a, ans.phi_b
            if ans.preferred is None:
                tie[i] = 1.0
            else:
                strict[i] = 1.0
        difference = np.ascontiguousarray((first - second).T)
        square_difference = np.ascontiguousarray((second**2 - first**2).T)
        passive = passive_mask(first).astype(float) - passive_mask(second).astype(float)
        return cls(
            first, second, strict, tie, difference, square_difference, bool(not tie.any()), passive
        )


def answers_log_likelihood(delta: np.ndarray, arrays: AnswerArrays, beta: float) -> np.ndarray:
    """Σ over answers of the log-likelihood, given Δ = R(first) − R(second) of shape (n, m) → (n,)."""
    if arrays.count == 0:
        return np.zeros(delta.shape[0])
    up = log_sigmoid(beta * delta)
    if arrays.all_strict:
        return up.sum(axis=1)
    down = log_sigmoid(-beta * delta)
    return up @ (arrays.strict + 0.5 * arrays.tie) + down @ (0.5 * arrays.tie)


def linear_reward_difference(weights: np.ndarray, arrays: AnswerArrays) -> np.ndarray:
    """Δ (n, m) for linear rewards R = wᵀΦ, weights of shape (n, dim)."""
    return weights @ arrays.difference


def ideal_point_reward(phi: np.ndarray, ideal: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """R(Φ) = −Σ_k w_k (Φ_k − x*_k)² for every sample: ideal, weights (n, dim), phi (k, dim) → (n, k)."""
    return -(
        weights @ (phi**2).T
        - 2.0 * (weights * ideal) @ phi.T
        + (weights * ideal**2).sum(axis=1)[:, None]
    )


def passive_mask(phi: np.ndarray) -> np.ndarray:
    """Which rows of phi (k, dim) are passive handshakes (amplitude and frequency features 0)."""
    return np.all(np.atleast_2d(phi)[:, :2] == 0.0, axis=1)


def ideal_point_reward_difference(
    ideal: np.ndarray, weights: np.ndarray, arrays: AnswerArrays
) -> np.ndarray:
    """Δ (n, m) for ideal-point rewards; R(a) − R(b) = Σ w (b² − a²) + 2 Σ w x* (a − b)."""
    return weights @ arrays.square_difference + 2.0 * (weights * ideal) @ arrays.difference
