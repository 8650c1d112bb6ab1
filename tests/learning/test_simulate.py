import numpy as np

from quadshake_cli.learning.linear import LinearBelief
from quadshake_cli.learning.simulate import (
    paper_candidates,
    run_training,
    validation_variants,
    validation_win_rate,
)
from quadshake_cli.learning.simulated_user import SimulatedUser


def test_paper_candidates(ranges):
    c = paper_candidates(np.random.default_rng(0), ranges)
    assert c.shape == (15, 3)
    assert c[12:].tolist() == [[0, 0, 30], [0, 0, 115], [0, 0, 200]]
    assert np.all(c[:12, 0] >= 1) and np.all(c[:12, 0] <= 10)
    assert np.all(c[:12, 1] >= 1) and np.all(c[:12, 1] <= 3.5)


def test_training_run_asks_distinct_pairs_and_records_answers(ranges):
    rng = np.random.default_rng(1)
    user = SimulatedUser.sample(rng, ranges)
    belief = LinearBelief(3, np.random.default_rng(2), beta=10.0)
    run = run_training(user, belief, paper_candidates(rng, ranges), 10, "random", rng)
    assert len({tuple(sorted(p)) for p in run.pairs}) == 10
    assert len(belief.answers) == 10 and len(run.update_s) == 10
    assert [a.preferred for a in run.answers] == [a.preferred for a in belief.answers]


def test_validation_variants_perturb_one_parameter(ranges):
    v = validation_variants(np.array([5.0, 2.0, 100.0]), ranges)
    assert v.tolist() == [
        [3.0, 2.0, 100.0], [7.0, 2.0, 100.0], [5.0, 1.5, 100.0],
        [5.0, 2.5, 100.0], [5.0, 2.0, 60.0], [5.0, 2.0, 140.0],
    ]  # fmt: skip
    edge = validation_variants(np.array([10.0, 1.0, 30.0]), ranges)
    assert edge[1, 0] == 10.0 and edge[2, 1] == 1.0 and edge[4, 2] == 30.0
    passive = validation_variants(np.array([0.0, 0.0, 30.0]), ranges)
    assert passive[0, 0] == 0.0 and passive[1, 0] == 2.0


def test_the_true_optimum_wins_validation_more_than_a_bad_one(ranges):
    user = SimulatedUser(np.array([5.0, 2.0, 100.0]), np.ones(3) / np.sqrt(3), 50.0, 0.0, ranges)
    good = validation_win_rate(user, user.best_parameters())
    # an interior handshake far from the ideal loses the perturbations towards the ideal and wins
    # the others: the ablation measures local optimality, ~½ away from the optimum
    bad = validation_win_rate(user, np.array([8.0, 2.9, 160.0]))
    assert good > 0.6
    assert abs(bad - 0.5) < 0.1
