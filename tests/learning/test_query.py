import numpy as np
import pytest

from quadshake_cli.learning.features import features
from quadshake_cli.learning.ideal_point import IdealPointBelief
from quadshake_cli.learning.linear import LinearBelief
from quadshake_cli.learning.query import (
    all_pairs,
    mutual_information,
    pair_diversity,
    select_query,
    unasked_pairs,
)
from quadshake_cli.learning.simulated_user import SimulatedUser
from quadshake_cli.learning.training_loop import paper_candidates


@pytest.mark.parametrize("strategy", ["information_gain", "random"])
@pytest.mark.parametrize("cls", [LinearBelief, IdealPointBelief])
def test_no_pair_repeats_while_unasked_pairs_remain(strategy, cls, ranges):
    rng = np.random.default_rng(0)
    cands = paper_candidates(rng, ranges)
    phi = features(cands, ranges)
    user = SimulatedUser.sample(rng, ranges)
    belief = cls(3, np.random.default_rng(1), samples=50, thin=5, beta=10.0)
    asked = []
    for _ in range(105):  # all 15·14/2 pairs
        i, j = select_query(strategy, belief, phi, asked, rng)
        assert i != j
        # ask it in the reversed order half the time: still the same pair
        i, j = (j, i) if rng.random() < 0.5 else (i, j)
        belief.update(phi[i], phi[j], user.choose(cands[i], cands[j], rng))
        asked.append((i, j))
    assert len({tuple(sorted(p)) for p in asked}) == 105
    i, j = select_query(strategy, belief, phi, asked, rng)  # then repeats are allowed
    assert 0 <= i < j < 15


def test_information_gain_picks_the_pair_of_highest_mutual_information():
    rng = np.random.default_rng(2)
    phi = rng.random((6, 3))
    belief = LinearBelief(3, np.random.default_rng(3), beta=4.0)
    belief.update(phi[0], phi[1], 0)
    w = belief.samples
    best, best_gain = None, -1.0
    for i in range(6):
        for j in range(i + 1, 6):
            p = 1 / (1 + np.exp(-4.0 * (w @ (phi[i] - phi[j]))))
            h = lambda q: -(q * np.log(q) + (1 - q) * np.log(1 - q))  # noqa: E731
            gain = h(p.mean()) - h(p).mean()
            if (i, j) != (0, 1) and gain > best_gain:
                best, best_gain = (i, j), gain
    assert select_query("information_gain", belief, phi, [(1, 0)], rng) == best
    gains = mutual_information(belief, phi, all_pairs(6))
    assert gains.max() == pytest.approx(max(best_gain, gains[0]))


def test_mutual_information_is_zero_for_identical_candidates_and_never_negative():
    belief = LinearBelief(3, np.random.default_rng(4))
    phi = np.array([[0.2, 0.4, 0.6], [0.2, 0.4, 0.6], [0.9, 0.1, 0.3]])
    gains = mutual_information(belief, phi, all_pairs(3))
    assert gains[0] == pytest.approx(0.0, abs=1e-12)
    assert np.all(gains >= -1e-12) and gains[1] > 0


def test_unasked_pairs_and_diversity():
    assert unasked_pairs(3, [(0, 1), (2, 0)]).tolist() == [[1, 2]]
    assert len(unasked_pairs(3, [(0, 1), (0, 2), (2, 1)])) == 3
    passive = np.array([False, False, True])
    assert pair_diversity([(0, 1), (1, 0), (0, 2)], passive) == (2, pytest.approx(1 / 3))


def test_bad_requests_are_refused():
    belief = LinearBelief(3, np.random.default_rng(5))
    with pytest.raises(ValueError, match="strategy"):
        select_query("volume", belief, np.zeros((3, 3)), [], np.random.default_rng(0))
    with pytest.raises(ValueError, match="2 candidates"):
        select_query("random", belief, np.zeros((1, 3)), [], np.random.default_rng(0))
