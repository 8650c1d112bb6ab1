import numpy as np
import pytest

from quadshake_cli.handshake.params import Handshake
from quadshake_cli.learning.features import features, parameters
from quadshake_cli.learning.ideal_point import IdealPointBelief
from quadshake_cli.learning.linear import LinearBelief
from quadshake_cli.learning.optimum import active_box, maximize_separable_quadratic, optimum
from quadshake_cli.learning.simulated_user import SimulatedUser
from quadshake_cli.learning.training_loop import paper_candidates, run_training


def test_linear_candidates_optimum_is_the_truly_best_candidate(ranges, linear_answers):
    w = np.array([0.8, 0.5, -0.33])
    w /= np.linalg.norm(w)
    cands = paper_candidates(np.random.default_rng(0), ranges)
    belief = LinearBelief(3, np.random.default_rng(1), beta=10.0)
    for a in linear_answers(w, 60, np.random.default_rng(2)):
        belief.add(a)
    result = optimum(belief, ranges, cands, mode="candidates")
    assert result.index == int(np.argmax(features(cands, ranges) @ w))
    assert [result.parameters[k] for k in ("amplitude_cm", "frequency_hz", "stiffness")] == (
        pytest.approx(cands[result.index].tolist())
    )
    assert result.intervals is None
    assert result.handshake(3.0).validated(ranges).amplitude_cm == result.parameters["amplitude_cm"]
    hs = [Handshake(*c) for c in cands]
    assert optimum(belief, ranges, hs).index == result.index


def _trained_ideal_belief(ranges, ideal, seed=0, n=25):
    rng = np.random.default_rng(seed)
    user = SimulatedUser(np.array(ideal), np.array([0.6, 0.6, 0.5]), 50.0, 0.0, ranges)
    belief = IdealPointBelief(3, np.random.default_rng(seed + 1), beta=30.0)
    run_training(user, belief, paper_candidates(rng, ranges, random_count=30), n, "random", rng)
    return user, belief


def test_continuous_optimum_matches_a_grid_search_of_the_expected_reward(ranges):
    _, belief = _trained_ideal_belief(ranges, [6.0, 1.5, 150.0])
    result = optimum(belief, ranges, mode="continuous")
    low, high = active_box(ranges)
    axes = [np.linspace(lo, hi, 31) for lo, hi in zip(low, high, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    passive = np.column_stack([np.zeros(31), np.zeros(31), np.linspace(0, 1, 31)])
    best_grid = belief.expected_reward(np.vstack([grid, passive])).max()
    assert result.expected_reward >= best_grid - 1e-12
    assert result.expected_reward - best_grid < 2e-3
    assert result.index is None and set(result.intervals) == {
        "amplitude_cm",
        "frequency_hz",
        "stiffness",
    }
    for name, (lo, hi) in result.intervals.items():
        assert lo < hi, name


def test_continuous_optimum_near_the_true_ideal_and_passive_when_preferred(ranges):
    user, belief = _trained_ideal_belief(ranges, [6.0, 1.5, 150.0], n=40)
    got = optimum(belief, ranges, mode="continuous").parameters
    assert got["amplitude_cm"] == pytest.approx(6.0, abs=1.5)
    assert got["frequency_hz"] == pytest.approx(1.5, abs=0.5)
    assert got["stiffness"] == pytest.approx(150.0, abs=35.0)
    # a person who likes passive handshakes gets one, or the gentlest active one
    lazy_user, lazy = _trained_ideal_belief(ranges, [0.0, 0.0, 60.0], seed=7, n=40)
    result = optimum(lazy, ranges, mode="continuous")
    assert result.parameters["amplitude_cm"] <= 1.5
    assert result.parameters["frequency_hz"] <= 1.0
    assert result.parameters["stiffness"] == pytest.approx(60.0, abs=35.0)
    gentlest = lazy_user.regret([1.0, 1.0, 60.0])
    assert lazy_user.regret(list(result.parameters.values())) <= gentlest + 0.01
    result.handshake().validated(ranges)


def test_separable_quadratic_clips_to_the_active_box_or_goes_passive(ranges):
    x, _ = maximize_separable_quadratic(np.ones(3), np.array([2.0, 0.5, -1.0]), ranges)
    assert x == pytest.approx([1.0, 0.5, 0.0])
    x, _ = maximize_separable_quadratic(np.ones(3), np.array([-0.5, -0.5, 0.3]), ranges)
    assert x == pytest.approx([0.0, 0.0, 0.3])
    assert parameters(x, ranges)[2] == pytest.approx(30 + 0.3 * 170)


def test_bad_requests_are_refused(ranges):
    linear = LinearBelief(3, np.random.default_rng(0))
    with pytest.raises(ValueError, match="ideal-point"):
        optimum(linear, ranges, mode="continuous")
    with pytest.raises(ValueError, match="candidates"):
        optimum(linear, ranges, None, mode="candidates")
    with pytest.raises(ValueError, match="mode"):
        optimum(linear, ranges, np.zeros((2, 3)), mode="best")
