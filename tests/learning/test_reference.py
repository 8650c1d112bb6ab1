import numpy as np
import pytest
from support.reference_belief import ReferenceLinearBelief, dataset_log_likelihood

from quadshake_cli.learning.linear import LinearBelief
from quadshake_cli.learning.user_model import Answer


@pytest.mark.parametrize("equal_answers", ["ignore", "weak"])
def test_vectorized_single_chain_equals_the_answer_by_answer_reference(
    equal_answers, linear_answers
):
    rng = np.random.default_rng(4)
    answers = linear_answers(np.array([0.6, -0.6, 0.5]), 4, rng, beta=5.0)
    answers.insert(2, Answer(rng.random(3), rng.random(3), None))
    small = dict(samples=20, burnin=30, thin=3, beta=3.0, equal_answers=equal_answers)
    ours = LinearBelief(3, np.random.default_rng(9), sampler="single_chain", **small)
    ref = ReferenceLinearBelief(3, np.random.default_rng(9), **small)
    for a in answers:
        ours.add(a)
        ref.update(a.phi_a, a.phi_b, a.preferred)
        assert ours.samples == pytest.approx(ref.samples, abs=1e-12)
    assert ours.mean == pytest.approx(ref.mean, abs=1e-12)


def test_reference_likelihood_equals_the_vectorized_one(linear_answers):
    rng = np.random.default_rng(5)
    answers = linear_answers(np.array([0.2, 0.9, -0.3]), 8, rng, beta=2.0)
    answers.append(Answer(rng.random(3), rng.random(3), None))
    belief = LinearBelief.from_answers(
        answers, np.random.default_rng(0), beta=2.0, equal_answers="weak"
    )
    w = rng.standard_normal((6, 3))
    direct = [dataset_log_likelihood(row, answers, 2.0, "weak") for row in w]
    assert belief.log_likelihood(w) == pytest.approx(direct, rel=1e-12)
