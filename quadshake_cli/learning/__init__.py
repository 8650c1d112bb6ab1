"""Preference learning: features, the softmax user model, beliefs (Metropolis–Hastings samples),
query selection, the learned optimum and a simulated user. Knows nothing of robots.

Refit a finished session under another model (what `quadshake session refit` does)::

    from dataclasses import replace
    settings = replace(protocol.learner, model="ideal_point", optimum="continuous")
    answers = [Answer.from_handshakes(a, b, choice, ranges) for a, b, choice in trials]
    belief = fit_belief(settings, answers, np.random.default_rng(seed))
    result = optimum(belief, ranges, candidates, mode=settings.optimum)
"""

from quadshake_cli.learning.belief import SampleBelief
from quadshake_cli.learning.features import (
    PARAMETER_NAMES,
    feature_scale,
    features,
    handshake_from_features,
    parameters,
)
from quadshake_cli.learning.ideal_point import IdealPointBelief, LeadingIdealPointBelief
from quadshake_cli.learning.linear import LinearBelief
from quadshake_cli.learning.model import fit_belief, make_belief
from quadshake_cli.learning.optimum import OptimumResult, optimum
from quadshake_cli.learning.query import mutual_information, pair_diversity, select_query
from quadshake_cli.learning.settings import LearnerSettings
from quadshake_cli.learning.simulated_user import SimulatedUser
from quadshake_cli.learning.user_model import Answer, log_sigmoid

__all__ = [
    "PARAMETER_NAMES",
    "Answer",
    "IdealPointBelief",
    "LeadingIdealPointBelief",
    "LearnerSettings",
    "LinearBelief",
    "OptimumResult",
    "SampleBelief",
    "SimulatedUser",
    "feature_scale",
    "features",
    "fit_belief",
    "handshake_from_features",
    "log_sigmoid",
    "make_belief",
    "mutual_information",
    "optimum",
    "pair_diversity",
    "parameters",
    "select_query",
]
