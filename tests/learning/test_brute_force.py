import numpy as np
import pytest
from support.dense_posterior import (
    dense_sphere_posterior,
    dense_sphere_posterior_mean,
    fibonacci_sphere,
)

from quadshake_cli.learning.user_model import Answer


def test_fibonacci_sphere_is_uniform_enough():
    p = fibonacci_sphere(20_000)
    assert np.linalg.norm(p, axis=1) == pytest.approx(np.ones(20_000))
    assert np.abs(p.mean(axis=0)).max() < 1e-3
    assert np.mean(p[:, 2] > 0.5) == pytest.approx(0.25, abs=1e-3)  # cap area fraction


def test_one_answer_posterior_mean_points_along_the_difference():
    a, b = np.array([0.9, 0.2, 0.4]), np.array([0.1, 0.5, 0.3])
    d = (a - b) / np.linalg.norm(a - b)
    mean = dense_sphere_posterior_mean([Answer(a, b, 0)], beta=3.0, points=50_000)
    assert mean @ d > 0.999
    flipped = dense_sphere_posterior_mean([Answer(a, b, 1)], beta=3.0, points=50_000)
    assert flipped @ d < -0.999
    grid, weight = dense_sphere_posterior([Answer(a, b, 0)], 3.0, points=1000)
    assert weight.sum() == pytest.approx(1.0) and grid.shape == (1000, 3)


def test_other_dimensions_need_a_generator():
    answers = [Answer(np.ones(4), np.zeros(4), 0)]
    with pytest.raises(ValueError, match="Generator"):
        dense_sphere_posterior(answers, 1.0, points=100)
    grid, weight = dense_sphere_posterior(answers, 1.0, 5000, rng=np.random.default_rng(0))
    mean = weight @ grid
    assert mean / np.linalg.norm(mean) == pytest.approx(np.full(4, 0.5), abs=0.05)
