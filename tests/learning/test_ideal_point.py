import numpy as np
import pytest

from quadshake_cli.learning.features import features
from quadshake_cli.learning.ideal_point import IdealPointBelief
from quadshake_cli.learning.simulated_user import SimulatedUser
from quadshake_cli.learning.training_loop import paper_candidates, run_training
from quadshake_cli.learning.user_model import Answer


def test_credible_intervals_cover_the_truth_at_about_their_nominal_rate(ranges):
    covered = []
    for s in range(60):
        rng = np.random.default_rng(s)
        user = SimulatedUser.sample(rng, ranges, beta=10.0, lapse_rate=0.0)
        belief = IdealPointBelief(3, np.random.default_rng(5000 + s), beta=10.0)
        run_training(user, belief, paper_candidates(rng, ranges), 10, "random", rng)
        ci = belief.credible_intervals(ranges, level=0.9)
        covered += [
            lo <= t <= hi for (lo, hi), t in zip(ci.values(), user.ideal_point, strict=True)
        ]
    rate = float(np.mean(covered))
    assert 0.8 <= rate <= 0.97, rate


def test_posterior_concentrates_with_many_consistent_answers(ranges):
    user = SimulatedUser(np.array([4.0, 2.0, 90.0]), np.array([0.6, 0.6, 0.5]), 1e4, 0.0, ranges)
    rng = np.random.default_rng(11)
    belief = IdealPointBelief(3, np.random.default_rng(12), beta=30.0)
    widths = []
    for n in range(1, 101):
        a, b = rng.random(3), rng.random(3)
        pa = user.probability_a(a * [10, 3.5, 170] + [0, 0, 30], b * [10, 3.5, 170] + [0, 0, 30])
        belief.add(Answer(a, b, 0 if pa > 0.5 else 1))
        if n in (10, 100):
            widths.append([hi - lo for lo, hi in belief.credible_intervals(ranges).values()])
    truth = features(user.ideal_point, ranges)
    assert np.abs(belief.mean_ideal_point - truth).max() < 0.08
    assert np.all(np.array(widths[1]) < np.array(widths[0]))


def test_samples_shapes_and_interval_units(ranges):
    belief = IdealPointBelief(3, np.random.default_rng(0), samples=64)
    belief.update([0.5, 0.5, 0.5], [0.1, 0.9, 0.2], 0)
    assert belief.samples.shape == (64, 6)
    assert np.all((belief.ideal_points >= 0) & (belief.ideal_points <= 1))
    assert np.all(belief.weights >= 0)
    assert np.linalg.norm(belief.weights, axis=1) == pytest.approx(np.ones(64))
    assert belief.mean.shape == (6,)
    ci = belief.credible_intervals(ranges)
    assert list(ci) == ["amplitude_cm", "frequency_hz", "stiffness"]
    assert 0 <= ci["amplitude_cm"][0] < ci["amplitude_cm"][1] <= 10
    assert 0 <= ci["frequency_hz"][0] < ci["frequency_hz"][1] <= 3.5
    assert 30 <= ci["stiffness"][0] < ci["stiffness"][1] <= 200
    wide = belief.credible_intervals(ranges, level=0.99)
    assert wide["stiffness"][1] - wide["stiffness"][0] >= ci["stiffness"][1] - ci["stiffness"][0]
    with pytest.raises(ValueError, match="level"):
        belief.credible_intervals(ranges, level=1.5)
