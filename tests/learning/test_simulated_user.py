import numpy as np
import pytest

from quadshake_cli.handshake.params import Handshake
from quadshake_cli.learning.simulated_user import SimulatedUser


def _user(ranges, beta=10.0, lapse=0.0, ideal=(5.0, 2.0, 100.0)):
    return SimulatedUser(np.array(ideal), np.array([0.5, 0.7, 0.5]), beta, lapse, ranges)


def test_utility_peaks_at_the_ideal_point(ranges):
    user = _user(ranges)
    assert user.utility([5.0, 2.0, 100.0]) == pytest.approx(0.0)
    assert user.utility(Handshake(7.0, 2.0, 100.0)) == pytest.approx(-0.5 * 0.2**2)
    assert user.utility([3.0, 2.0, 100.0]) == pytest.approx(user.utility([7.0, 2.0, 100.0]))
    grid = np.array([[a, 2.0, 100.0] for a in np.linspace(1, 10, 10)])
    assert user.utility(grid).shape == (10,)
    assert np.argmax(user.utility(grid)) == 4  # 5 cm


def test_choices_follow_the_softmax_probability(ranges):
    user = _user(ranges, beta=10.0)
    a, b = np.array([5.0, 2.0, 100.0]), np.array([8.0, 3.0, 100.0])
    p = user.probability_a(a, b)
    du = user.utility(a) - user.utility(b)
    assert p == pytest.approx(1 / (1 + np.exp(-10.0 * du)))
    rng = np.random.default_rng(0)
    share = np.mean([user.choose(a, b, rng) == 0 for _ in range(4000)])
    assert share == pytest.approx(p, abs=3 * np.sqrt(p * (1 - p) / 4000))


def test_lapses_answer_at_random(ranges):
    user = _user(ranges, beta=1e6, lapse=0.2)
    a, b = [5.0, 2.0, 100.0], [9.0, 3.0, 190.0]
    assert user.probability_a(a, b) == pytest.approx(0.9)
    rng = np.random.default_rng(1)
    wrong = np.mean([user.choose(a, b, rng) == 1 for _ in range(4000)])
    assert wrong == pytest.approx(0.1, abs=0.015)


def test_best_parameters_beat_a_grid_and_can_be_passive(ranges):
    user = _user(ranges, ideal=(12.0, 0.5, 100.0))  # beyond the ranges: clipped into them
    best = user.best_parameters()
    assert best == pytest.approx([10.0, 1.0, 100.0])
    grid = np.array(
        [
            [a, f, k]
            for a in np.linspace(1, 10, 10)
            for f in np.linspace(1, 3.5, 11)
            for k in (30, 100, 200)
        ]
    )
    assert user.utility(best) >= user.utility(grid).max() - 1e-12
    lazy = _user(ranges, ideal=(0.3, 0.2, 50.0))
    assert lazy.best_parameters() == pytest.approx([0.0, 0.0, 50.0])
    assert lazy.regret(lazy.best_parameters()) == pytest.approx(0.0)
    assert lazy.regret([5.0, 2.0, 50.0]) > 0


def test_sampled_users_and_equal_answers(ranges):
    rng = np.random.default_rng(2)
    users = [SimulatedUser.sample(rng, ranges) for _ in range(200)]
    ideals = np.array([u.ideal_point for u in users])
    assert np.all(ideals.min(axis=0) >= [0, 0, 30]) and np.all(ideals.max(axis=0) <= [10, 3.5, 200])
    assert ideals[:, 0].min() < 1.0  # some like nearly passive handshakes
    assert np.linalg.norm([u.weights for u in users], axis=1) == pytest.approx(np.ones(200))
    paper = np.array(
        [SimulatedUser.sample(rng, ranges, population="paper").ideal_point for _ in range(300)]
    )
    assert paper.mean(axis=0) == pytest.approx([4.94, 2.11, 91.0], rel=0.08)
    with pytest.raises(ValueError, match="population"):
        SimulatedUser.sample(rng, ranges, population="all")
    user = SimulatedUser(
        np.array([5.0, 2.0, 100.0]), np.ones(3) / np.sqrt(3), 10.0, 0.0, ranges, 0.01
    )
    assert user.answer([5.0, 2.0, 100.0], [5.1, 2.0, 100.0], rng) is None
    assert user.answer([5.0, 2.0, 100.0], [10.0, 3.5, 200.0], rng) in (0, 1)
    with pytest.raises(ValueError, match="weights"):
        SimulatedUser(np.zeros(3), np.array([-1.0, 0, 0]))


def test_a_person_who_leads_feels_only_the_stiffness_of_a_passive_handshake(ranges):
    follower = _user(ranges)
    leader = SimulatedUser(
        np.array([5.0, 2.0, 100.0]), np.array([0.5, 0.7, 0.5]), 10.0, 0.0, ranges, leads=True
    )
    k_gap = ((115.0 - 100.0) / (ranges.stiffness.high - ranges.stiffness.low)) ** 2
    assert leader.utility([0.0, 0.0, 115.0]) == pytest.approx(-0.5 * k_gap)
    assert follower.utility([0.0, 0.0, 115.0]) < leader.utility([0.0, 0.0, 115.0]) - 0.1
    active = [8.0, 3.0, 100.0]  # active handshakes feel the same to both
    assert leader.utility(active) == follower.utility(active)
    batch = leader.utility(np.array([[0.0, 0.0, 30.0], [0.0, 0.0, 200.0], active]))
    assert batch[0] > batch[1] and batch[2] == leader.utility(active)  # soft beats stiff
    assert (
        leader.probability_a([0.0, 0.0, 115.0], active)
        > 0.5
        > follower.probability_a([0.0, 0.0, 115.0], active)
    )
    # the ideal active handshake and the passive one at the ideal k tie: ties stay active
    assert leader.best_parameters() == pytest.approx([5.0, 2.0, 100.0])
    out_of_reach = SimulatedUser(
        np.array([12.0, 0.5, 100.0]), np.array([0.5, 0.7, 0.5]), ranges=ranges, leads=True
    )
    assert out_of_reach.best_parameters() == pytest.approx([0.0, 0.0, 100.0])
    assert out_of_reach.regret([0.0, 0.0, 100.0]) == pytest.approx(0.0)
