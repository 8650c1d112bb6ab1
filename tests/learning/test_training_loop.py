import numpy as np

from quadshake_cli.learning.linear import LinearBelief
from quadshake_cli.learning.simulated_user import SimulatedUser
from quadshake_cli.learning.training_loop import paper_candidates, run_training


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
