import numpy as np
import pytest
from support.dense_posterior import dense_sphere_posterior_mean

from quadshake_cli.learning.linear import LinearBelief
from quadshake_cli.learning.user_model import Answer

TRUE_W = np.array([0.7, -0.3, 0.65]) / np.linalg.norm([0.7, -0.3, 0.65])


def test_samples_and_mean_are_unit_vectors(linear_answers):
    belief = LinearBelief(3, np.random.default_rng(0))
    for a in linear_answers(TRUE_W, 5, np.random.default_rng(1), beta=10.0):
        belief.add(a)
    assert belief.samples.shape == (100, 3)
    assert np.linalg.norm(belief.samples, axis=1) == pytest.approx(np.ones(100))
    assert np.linalg.norm(belief.mean) == pytest.approx(1.0)
    phi = np.random.default_rng(2).random((4, 3))
    assert belief.reward(phi) == pytest.approx(phi @ belief.mean)
    assert isinstance(belief.reward(phi[0]), float)


@pytest.mark.parametrize("sampler", ["resample_move", "single_chain"])
def test_posterior_concentrates_on_the_true_weights(sampler, linear_answers):
    answers = linear_answers(TRUE_W, 80, np.random.default_rng(3))
    # the single chain is APReL's (checked equal to the reference); shorter here to stay fast
    kw = {"samples": 60, "burnin": 100, "thin": 5} if sampler == "single_chain" else {}
    belief = LinearBelief(3, np.random.default_rng(4), beta=10.0, sampler=sampler, **kw)
    cosines = []
    for n, a in enumerate(answers, 1):
        belief.add(a)
        if n in (5, 80):
            cosines.append(float(belief.mean @ TRUE_W))
    assert cosines[1] > 0.97
    assert cosines[1] > cosines[0]
    # most samples sit within ~25° of the truth after 80 consistent answers
    assert np.mean(belief.samples @ TRUE_W > np.cos(np.radians(25))) > 0.9


def test_posterior_mean_at_least_as_close_to_brute_force_as_aprel_defaults(linear_answers):
    """10 answers at β = 1, the paper's sizes: ours (resample-move) vs APReL's single chain."""
    ours, aprel, more = [], [], []
    for s in range(6):
        rng = np.random.default_rng(100 + s)
        w = rng.standard_normal(3)
        w /= np.linalg.norm(w)
        answers = linear_answers(w, 10, rng, beta=1.0)
        exact = dense_sphere_posterior_mean(answers, 1.0, points=100_000)
        ours.append(LinearBelief.from_answers(answers, np.random.default_rng(s)).mean @ exact)
        chain = LinearBelief.from_answers(answers, np.random.default_rng(s), sampler="single_chain")
        aprel.append(chain.mean @ exact)
        big = LinearBelief.from_answers(answers, np.random.default_rng(s), samples=1000)
        more.append(big.mean @ exact)
    assert np.mean(ours) >= np.mean(aprel)
    assert np.mean(ours) > 0.85
    assert np.mean(more) > 0.97


def test_preferred_b_mirrors_preferred_a():
    a, b = np.array([0.9, 0.1, 0.5]), np.array([0.1, 0.9, 0.5])
    one = LinearBelief.from_answers([Answer(a, b, 0)] * 3, np.random.default_rng(5), beta=5.0)
    two = LinearBelief.from_answers([Answer(b, a, 1)] * 3, np.random.default_rng(5), beta=5.0)
    assert np.array_equal(one.samples, two.samples)
    assert one.mean @ (a - b) > 0
