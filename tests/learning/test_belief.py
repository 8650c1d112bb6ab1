import numpy as np
import pytest

from quadshake_cli.learning.ideal_point import IdealPointBelief
from quadshake_cli.learning.linear import LinearBelief
from quadshake_cli.learning.user_model import Answer

MODELS = [LinearBelief, IdealPointBelief]


@pytest.mark.parametrize("cls", MODELS)
@pytest.mark.parametrize("sampler", ["resample_move", "single_chain"])
def test_seeded_determinism_and_rebuild_after_undo(cls, sampler, linear_answers):
    answers = linear_answers(np.array([0.5, 0.5, -0.7]), 6, np.random.default_rng(0), beta=5.0)
    kw = dict(samples=40, burnin=40, thin=5, beta=5.0, sampler=sampler)
    live = cls(3, np.random.default_rng(42), **kw)
    history = []
    for a in answers:
        live.add(a)
        history.append(live.samples)
    again = cls.from_answers(answers, np.random.default_rng(42), **kw)
    assert np.array_equal(again.samples, live.samples)
    # undo the last two answers: rebuilding from the rest gives the belief as it was then
    undone = cls.from_answers(answers[:4], np.random.default_rng(42), **kw)
    assert np.array_equal(undone.samples, history[3])
    other = cls.from_answers(answers, np.random.default_rng(43), **kw)
    assert not np.array_equal(other.samples, live.samples)


@pytest.mark.parametrize("cls", MODELS)
def test_equal_answers_are_recorded_and_used_only_when_weak(cls):
    rng = np.random.default_rng(1)
    a, b = rng.random(3), rng.random(3)
    ignoring = cls(3, np.random.default_rng(7), samples=50)
    before = ignoring.samples
    ignoring.update_equal(a, b)
    assert len(ignoring.answers) == 1 and ignoring.answers[0].preferred is None
    assert np.array_equal(ignoring.samples, before)
    weak = cls(3, np.random.default_rng(7), samples=50, equal_answers="weak")
    weak.update(a, b, None)
    assert not np.array_equal(weak.samples, before)
    assert weak.log_likelihood(weak.theta).max() < 0


@pytest.mark.parametrize("cls", MODELS)
def test_shapes_and_input_checks(cls):
    belief = cls(3, np.random.default_rng(2), samples=30)
    assert belief.samples.shape[0] == 30
    assert belief.rewards(np.random.default_rng(0).random((5, 3))).shape == (30, 5)
    assert belief.expected_reward(np.zeros((4, 3))).shape == (4,)
    with pytest.raises(ValueError, match="shape"):
        belief.update(np.zeros(2), np.zeros(2), 0)
    with pytest.raises(ValueError, match="preferred"):
        belief.update(np.zeros(3), np.ones(3), 3)
    with pytest.raises(ValueError, match="sampler"):
        cls(3, np.random.default_rng(0), sampler="gibbs")
    with pytest.raises(ValueError, match="equal_answers"):
        cls(3, np.random.default_rng(0), equal_answers="half")
    with pytest.raises(ValueError, match="dim"):
        cls.from_answers([], np.random.default_rng(0))
    assert isinstance(
        cls.from_answers([Answer(np.zeros(3), np.ones(3), 1)], np.random.default_rng(0)), cls
    )
