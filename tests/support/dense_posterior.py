"""The exact linear posterior on small problems, by dense sampling of the unit sphere."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from quadshake_cli.learning.user_model import (
    Answer,
    AnswerArrays,
    answers_log_likelihood,
    linear_reward_difference,
)


def fibonacci_sphere(n: int) -> np.ndarray:
    """n nearly uniform points on the unit sphere S² (n × 3), the golden-angle spiral."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    r = np.sqrt(1.0 - z * z)
    phi = np.pi * (3.0 - np.sqrt(5.0)) * i
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def dense_sphere_posterior(
    answers: Sequence[Answer],
    beta: float,
    points: int = 200_000,
    equal_answers: str = "ignore",
    rng: np.random.Generator | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Grid points w (points × dim) and their normalized posterior weights under a uniform prior.

    dim 3 uses the Fibonacci sphere; other dims need `rng` for uniform random directions.
    """
    dim = answers[0].phi_a.shape[0] if answers else 3
    if dim == 3:
        grid = fibonacci_sphere(points)
    elif rng is None:
        raise ValueError(f"dim = {dim}: pass a Generator for random sphere points")
    else:
        grid = rng.standard_normal((points, dim))
        grid /= np.linalg.norm(grid, axis=1, keepdims=True)
    arrays = AnswerArrays.build(list(answers), dim, equal_answers)
    log_post = np.zeros(points)
    for start in range(0, points, 50_000):  # chunks keep memory small
        chunk = grid[start : start + 50_000]
        log_post[start : start + 50_000] = answers_log_likelihood(
            linear_reward_difference(chunk, arrays), arrays, beta
        )
    weight = np.exp(log_post - log_post.max())
    return grid, weight / weight.sum()


def dense_sphere_posterior_mean(
    answers: Sequence[Answer], beta: float, points: int = 200_000, equal_answers: str = "ignore"
) -> np.ndarray:
    """The normalized posterior mean direction of w (dim,), for dim 3."""
    grid, weight = dense_sphere_posterior(answers, beta, points, equal_answers)
    mean = weight @ grid
    return mean / np.linalg.norm(mean)
