"""The ideal-point belief with a lead term: its likelihood, its optimum, and what it learns from
people who lead a passive robot and from people who do not."""

import numpy as np
import pytest

from quadshake_cli.learning import LeadingIdealPointBelief, SimulatedUser, make_belief, optimum
from quadshake_cli.learning.features import features
from quadshake_cli.learning.ideal_point import IdealPointBelief
from quadshake_cli.learning.optimum import maximize_separable_quadratic
from quadshake_cli.learning.settings import LearnerSettings
from quadshake_cli.learning.training_loop import paper_candidates, run_training
from quadshake_cli.learning.user_model import Answer, AnswerArrays


def _answers(ranges, rng, count=12):
    cands = paper_candidates(rng, ranges)
    out = []
    for _ in range(count):
        i, j = rng.choice(len(cands), 2, replace=False)
        out.append(Answer(features(cands[i], ranges), features(cands[j], ranges), int(i < j)))
    return out


def test_reward_difference_is_the_difference_of_rewards_and_lambda_zero_is_the_plain_model(
    ranges,
):
    rng = np.random.default_rng(3)
    belief = LeadingIdealPointBelief(3, np.random.default_rng(4), samples=50)
    arrays = AnswerArrays.build(_answers(ranges, rng), 3, "ignore")
    assert np.any(arrays.passive_difference != 0)  # some pairs are active vs passive
    theta = belief.theta
    delta = belief._reward_difference(theta, arrays)
    direct = belief.rewards(arrays.first) - belief.rewards(arrays.second)
    np.testing.assert_allclose(delta, direct, atol=1e-12)
    plain = IdealPointBelief(3, np.random.default_rng(4), samples=50)
    plain._theta = theta[:, :6].copy()
    theta0 = theta.copy()
    theta0[:, 6] = 0.0
    np.testing.assert_allclose(
        belief._reward_difference(theta0, arrays), plain._reward_difference(theta[:, :6], arrays)
    )
    # λ = 1: a passive handshake costs only its stiffness term
    theta1 = theta.copy()
    theta1[:, 6] = 1.0
    belief._theta = theta1
    w, x = belief.weights, belief.ideal_points
    passive = np.array([[0.0, 0.0, 0.4]])
    np.testing.assert_allclose(belief.rewards(passive)[:, 0], -w[:, 2] * (0.4 - x[:, 2]) ** 2)
    assert belief.samples.shape == (50, 7) and belief.mean.shape == (7,)


def test_a_passive_bonus_moves_the_closed_form_optimum_to_the_passive_line(ranges):
    curvature = np.array([0.6, 0.6, 0.5])
    linear = curvature * np.array([0.5, 0.6, 0.4])
    active, value = maximize_separable_quadratic(curvature, linear, ranges)
    assert np.all(active[:2] > 0)
    on_passive = np.array([0.0, 0.0, active[2]])
    cost = value - float(np.sum(2 * linear * on_passive - curvature * on_passive**2))
    passive, _ = maximize_separable_quadratic(curvature, linear, ranges, passive_bonus=cost + 1e-9)
    assert passive.tolist() == on_passive.tolist()
    same, _ = maximize_separable_quadratic(curvature, linear, ranges, passive_bonus=cost)
    assert same.tolist() == active.tolist()  # ties go to the active handshake


@pytest.mark.parametrize("leads", [True, False])
def test_it_learns_who_leads_and_keeps_a_leaders_optimum_active(ranges, leads):
    """Eight virtual people with the same taste (4.9 cm, 2.1 Hz, 91 N/m), 30 random pairs each of
    the paper's candidates: the plain ideal-point belief reads a leader's passive wins as a taste
    for small, slow handshakes; the lead term learns λ instead."""
    lam, amp_lead, amp_plain = [], [], []
    for s in range(8):
        user = SimulatedUser(
            np.array([4.9, 2.1, 91.0]), np.array([0.6, 0.6, 0.5]), 20.0, 0.0, ranges, leads=leads
        )
        for cls, out in ((LeadingIdealPointBelief, amp_lead), (IdealPointBelief, amp_plain)):
            rng = np.random.default_rng(s)
            belief = cls(3, np.random.default_rng(100 + s), beta=20.0)
            run_training(user, belief, paper_candidates(rng, ranges), 30, "random", rng)
            out.append(optimum(belief, ranges, mode="continuous").parameters["amplitude_cm"])
            if cls is LeadingIdealPointBelief:
                lam.append(float(belief.leads.mean()))
    if leads:
        assert np.mean(lam) > 0.55
        assert abs(np.mean(amp_lead) - 4.9) < abs(np.mean(amp_plain) - 4.9) - 0.5
    else:
        assert np.mean(lam) < 0.4
        assert abs(np.mean(amp_lead) - np.mean(amp_plain)) < 0.5  # no harm to those who follow


def test_it_is_a_protocol_model(ranges):
    settings = LearnerSettings(model="ideal_point_lead", optimum="continuous")
    belief = make_belief(settings, np.random.default_rng(0))
    assert isinstance(belief, LeadingIdealPointBelief) and belief.parameter_dim == 7
    with pytest.raises(ValueError, match="ideal_point_lead"):
        LearnerSettings(model="ideal_point_leading")
