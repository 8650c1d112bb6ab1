import numpy as np

from quadshake_cli.handshake.params import Handshake
from quadshake_cli.learning import (
    Answer,
    IdealPointBelief,
    LearnerSettings,
    LinearBelief,
    fit_belief,
    make_belief,
    optimum,
)


def test_make_belief_follows_the_settings():
    b = make_belief(LearnerSettings(beta=7.0, samples=40, thin=3), np.random.default_rng(0))
    assert isinstance(b, LinearBelief)
    assert (b.beta, b.n_samples, b.thin, b.burnin, b.proposal_std) == (7.0, 40, 3, 200, 0.05)
    ip = make_belief(
        LearnerSettings(model="ideal_point", equal_answers="weak"), np.random.default_rng(0)
    )
    assert isinstance(ip, IdealPointBelief) and ip.equal_answers == "weak"


def test_refit_a_session_under_the_ideal_point_model(ranges):
    trials = [
        (Handshake(5, 2, 100), Handshake(9, 3.4, 190), 0),
        (Handshake(0, 0, 115), Handshake(4, 1.8, 90), 1),
        (Handshake(6, 2.2, 120), Handshake(2, 1.1, 40), None),
        (Handshake(3, 1.5, 80), Handshake(8, 3, 170), 0),
    ]
    answers = [Answer.from_handshakes(a, b, c, ranges) for a, b, c in trials]
    live = make_belief(LearnerSettings(), np.random.default_rng(5))
    for a in answers:
        live.add(a)
    assert np.array_equal(
        fit_belief(LearnerSettings(), answers, np.random.default_rng(5)).samples, live.samples
    )
    settings = LearnerSettings(model="ideal-point", optimum="continuous", beta=10.0)
    refit = fit_belief(settings, answers, np.random.default_rng(5))
    result = optimum(refit, ranges, mode=settings.optimum)
    assert isinstance(refit, IdealPointBelief) and len(refit.answers) == 4
    assert result.intervals is not None
    result.handshake().validated(ranges)
