import math

import numpy as np
import pytest

from quadshake_cli.learning.user_model import (
    Answer,
    AnswerArrays,
    answers_log_likelihood,
    ideal_point_reward,
    ideal_point_reward_difference,
    linear_reward_difference,
    log_sigmoid,
)


def _answers(rng, m, with_equal=False):
    out = []
    for i in range(m):
        pref = None if with_equal and i % 3 == 0 else int(rng.integers(2))
        out.append(Answer(rng.random(3), rng.random(3), pref))
    return out


def _direct_linear(w, answers, beta, weak):
    total = 0.0
    for a in answers:
        ra, rb = beta * float(w @ a.phi_a), beta * float(w @ a.phi_b)
        pa = math.exp(ra) / (math.exp(ra) + math.exp(rb))
        if a.preferred == 0:
            total += math.log(pa)
        elif a.preferred == 1:
            total += math.log(1 - pa)
        elif weak:
            total += 0.5 * math.log(pa) + 0.5 * math.log(1 - pa)
    return total


@pytest.mark.parametrize("equal_answers", ["ignore", "weak"])
def test_vectorized_linear_likelihood_equals_direct_computation(equal_answers):
    rng = np.random.default_rng(0)
    answers = _answers(rng, 12, with_equal=True)
    arrays = AnswerArrays.build(answers, 3, equal_answers)
    w = rng.standard_normal((7, 3))
    got = answers_log_likelihood(linear_reward_difference(w, arrays), arrays, 2.5)
    want = [_direct_linear(row, answers, 2.5, equal_answers == "weak") for row in w]
    assert got == pytest.approx(want, rel=1e-12, abs=1e-12)


def test_vectorized_ideal_point_likelihood_equals_direct_computation():
    rng = np.random.default_rng(1)
    answers = _answers(rng, 9)
    arrays = AnswerArrays.build(answers, 3, "ignore")
    ideal, weights = rng.random((5, 3)), np.abs(rng.standard_normal((5, 3)))
    got = answers_log_likelihood(ideal_point_reward_difference(ideal, weights, arrays), arrays, 4.0)
    for n in range(5):
        total = 0.0
        for a in answers:
            ra = -float(weights[n] @ (a.phi_a - ideal[n]) ** 2)
            rb = -float(weights[n] @ (a.phi_b - ideal[n]) ** 2)
            chosen = ra if a.preferred == 0 else rb
            total += 4.0 * chosen - math.log(math.exp(4.0 * ra) + math.exp(4.0 * rb))
        assert got[n] == pytest.approx(total, rel=1e-12)
    r = ideal_point_reward(answers[0].phi_a[None, :], ideal, weights)[:, 0]
    assert r == pytest.approx(-((answers[0].phi_a - ideal) ** 2 * weights).sum(axis=1))


def test_log_sigmoid_is_stable_and_exact():
    x = np.array([-800.0, -30.0, -1.0, 0.0, 1.0, 30.0, 800.0])
    got = log_sigmoid(x)
    assert np.all(np.isfinite(got))
    assert got[0] == pytest.approx(-800.0)
    assert got[3] == pytest.approx(math.log(0.5))
    assert got[4] == pytest.approx(-math.log1p(math.exp(-1.0)))
    assert got[-1] == pytest.approx(0.0, abs=1e-300)


def test_equal_answers_ignored_or_weak():
    a = Answer([0.1, 0.2, 0.3], [0.5, 0.5, 0.5], None)
    assert AnswerArrays.build([a], 3, "ignore").count == 0
    weak = AnswerArrays.build([a], 3, "weak")
    assert weak.count == 1 and weak.tie[0] == 1.0 and not weak.all_strict
    # a weak answer prefers rewards that do not separate A and B
    w_flat = np.zeros((1, 3))
    w_apart = np.array([[-1.0, -1.0, -1.0]])
    lik = answers_log_likelihood(
        linear_reward_difference(np.vstack([w_flat, w_apart]), weak), weak, 3.0
    )
    assert lik[0] > lik[1]


def test_answer_validation():
    with pytest.raises(ValueError, match="preferred"):
        Answer([0, 0, 0], [1, 1, 1], 2)
    with pytest.raises(ValueError, match="shapes"):
        Answer([0, 0, 0], [1, 1], 0)
