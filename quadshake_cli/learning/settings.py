"""The learner's settings, as the protocol's `learner:` section (plus `training.query`) gives them."""

from __future__ import annotations

import math
from dataclasses import dataclass

MODELS = ("linear", "ideal_point", "ideal_point_lead")
#: the models whose optimum can lie inside the ranges (learner.optimum = "continuous")
IDEAL_POINT_MODELS = ("ideal_point", "ideal_point_lead")
EQUAL_ANSWERS = ("ignore", "weak")
OPTIMA = ("candidates", "continuous")
QUERIES = ("random", "information_gain")
SAMPLERS = ("resample_move", "single_chain")


#: (lowest, highest) of each numeric setting; samples, burnin and thin are counts (integers)
NUMBER_BOUNDS = {
    "beta": (0.0, 1000.0),  # > 0
    "samples": (1, 100_000),
    "burnin": (0, 1_000_000),
    "thin": (1, 10_000),
    "proposal_std": (0.0, 10.0),  # > 0
}
COUNTS = ("samples", "burnin", "thin")
CHOICES = {
    "model": MODELS,
    "equal_answers": EQUAL_ANSWERS,
    "optimum": OPTIMA,
    "query": QUERIES,
    "sampler": SAMPLERS,
}


class LearnerSettingError(ValueError):
    """One invalid setting: key (a field of LearnerSettings), the value found, what was expected.

    The protocol loader turns it into its one-line message at the setting's place in the file."""

    def __init__(self, key: str, value: object, expected: str) -> None:
        self.key, self.value, self.expected = key, value, expected
        super().__init__(f"learner.{key} = {value!r}, expected {expected}")


def _canonical(value: object) -> object:
    """'ideal-point' and 'ideal_point' name the same thing (the CLI spells flags with hyphens)."""
    return value.strip().lower().replace("-", "_") if isinstance(value, str) else value


def _number(key: str, value: object) -> float | int:
    """The setting as a float (an int for the counts), or LearnerSettingError."""
    low, high = NUMBER_BOUNDS[key]
    count = key in COUNTS
    kind = "an integer" if count else "a number"
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise LearnerSettingError(key, value, kind)
    if not math.isfinite(value) or (count and not float(value).is_integer()):
        raise LearnerSettingError(key, value, f"a finite {kind[2:] if count else 'number'}")
    if not count and value <= low:
        raise LearnerSettingError(key, value, f"{kind} greater than {low:g}")
    if count and value < low:
        raise LearnerSettingError(key, value, f"{kind} of at least {low:g}")
    if value > high:
        raise LearnerSettingError(key, value, f"{kind} of at most {high:g}")
    return int(value) if count else float(value)


@dataclass(frozen=True)
class LearnerSettings:
    """How the belief is modelled, sampled and used; defaults are the paper's (APReL's) values.

    model: "linear" (R = wᵀΦ, the paper), "ideal_point" (R = −Σ w_k (x_k − x*_k)²) or
    "ideal_point_lead" (the same, plus how much a passive robot feels like the person's own shake;
    see ideal_point.LeadingIdealPointBelief).
    beta: softmax rationality, dimensionless (APReL's default 1.0).
    samples: Metropolis–Hastings samples kept, count.
    burnin: chain steps discarded before keeping samples, count (single-chain sampler).
    thin: keep one step in `thin`; also the MH moves per chain per answer in the resample-move sampler.
    proposal_std: Gaussian random-walk step, in normalized feature units (dimensionless).
    equal_answers: "ignore" (recorded, not used) or "weak" (a weak comparison, see user_model).
    optimum: "candidates" (the paper) or "continuous" (ideal-point model only).
    query: "random" (the paper) or "information_gain" (from the protocol's `training.query`).
    sampler: "resample_move" (many short chains as one array; fast and closer to the exact
    posterior) or "single_chain" (APReL's one long chain per update, bit-identical to the reference).
    """

    model: str = "linear"
    beta: float = 1.0
    samples: int = 100
    burnin: int = 200
    thin: int = 20
    proposal_std: float = 0.05
    equal_answers: str = "ignore"
    optimum: str = "candidates"
    query: str = "random"
    sampler: str = "resample_move"

    def __post_init__(self) -> None:
        """Every setting checked here, once (the protocol loader relies on it); raises
        LearnerSettingError naming the first invalid one."""
        for name, allowed in CHOICES.items():
            value = _canonical(getattr(self, name))
            if value not in allowed:
                raise LearnerSettingError(name, getattr(self, name), "one of " + ", ".join(allowed))
            object.__setattr__(self, name, value)
        for name in NUMBER_BOUNDS:
            object.__setattr__(self, name, _number(name, getattr(self, name)))
        if self.optimum == "continuous" and self.model not in IDEAL_POINT_MODELS:
            raise LearnerSettingError(
                "optimum",
                self.optimum,
                "candidates, or model: ideal_point for a continuous optimum "
                "(a linear reward has its maximum on a corner of the ranges)",
            )
