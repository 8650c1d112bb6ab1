"""Beliefs from the protocol's learner settings, and refitting recorded answers under another model."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from quadshake_cli.learning.belief import SampleBelief
from quadshake_cli.learning.ideal_point import IdealPointBelief, LeadingIdealPointBelief
from quadshake_cli.learning.linear import LinearBelief
from quadshake_cli.learning.settings import LearnerSettings
from quadshake_cli.learning.user_model import Answer


def belief_class(model: str) -> type[SampleBelief]:
    """The belief class of a learner.model value ('linear', 'ideal_point', 'ideal_point_lead')."""
    classes = {
        "linear": LinearBelief,
        "ideal_point": IdealPointBelief,
        "ideal_point_lead": LeadingIdealPointBelief,
    }
    if model not in classes:
        raise ValueError(f"learner.model = {model!r}, expected one of {', '.join(classes)}")
    return classes[model]


def make_belief(
    settings: LearnerSettings, rng: np.random.Generator, dim: int = 3, **options: Any
) -> SampleBelief:
    """An empty belief of settings.model with the settings' sampler values; options (sampler,
    adaptive) go to the constructor."""
    return belief_class(settings.model)(
        dim,
        rng,
        samples=settings.samples,
        burnin=settings.burnin,
        thin=settings.thin,
        beta=settings.beta,
        proposal_std=settings.proposal_std,
        equal_answers=settings.equal_answers,
        **options,
    )


def fit_belief(
    settings: LearnerSettings,
    answers: Sequence[Answer],
    rng: np.random.Generator,
    dim: int = 3,
    **options: Any,
) -> SampleBelief:
    """The belief after these answers, in order — for undo (same seed → same belief as live) and for
    refitting a finished session under another model."""
    belief = make_belief(settings, rng, dim, **options)
    for answer in answers:
        belief.add(answer)
    return belief
