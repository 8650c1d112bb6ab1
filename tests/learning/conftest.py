"""Shared helpers for the learning tests."""

import numpy as np
import pytest

from quadshake_cli.handshake.params import ParameterRanges
from quadshake_cli.learning.user_model import Answer


@pytest.fixture
def ranges() -> ParameterRanges:
    return ParameterRanges()


def make_linear_answers(
    w: np.ndarray, count: int, rng: np.random.Generator, beta: float | None = None
) -> list[Answer]:
    """Answers to random feature pairs in [0, 1]³ from a linear user with weights w; beta None
    answers without noise."""
    out = []
    for _ in range(count):
        a, b = rng.random(3), rng.random(3)
        d = float(w @ (a - b))
        if beta is None:
            choice = 0 if d > 0 else 1
        else:
            choice = 0 if rng.random() < 1.0 / (1.0 + np.exp(-beta * d)) else 1
        out.append(Answer(a, b, choice))
    return out


@pytest.fixture
def linear_answers():
    """make_linear_answers, as a fixture (test folders are not packages)."""
    return make_linear_answers
