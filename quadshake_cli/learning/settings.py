"""The learner's settings, as the protocol's `learner:` section (plus `training.query`) gives them."""

from __future__ import annotations

from dataclasses import dataclass

MODELS = ("linear", "ideal_point", "ideal_point_lead")
#: the models whose optimum can lie inside the ranges (learner.optimum = "continuous")
IDEAL_POINT_MODELS = ("ideal_point", "ideal_point_lead")
EQUAL_ANSWERS = ("ignore", "weak")
OPTIMA = ("candidates", "continuous")
QUERIES = ("random", "information_gain")
SAMPLERS = ("resample_move", "single_chain")


def _canonical(value: object) -> object:
    """'ideal-point' and 'ideal_point' name the same thing (the CLI spells flags with hyphens)."""
    return value.strip().lower().replace("-", "_") if isinstance(value, str) else value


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
        for name, allowed in (
            ("model", MODELS),
            ("equal_answers", EQUAL_ANSWERS),
            ("optimum", OPTIMA),
            ("query", QUERIES),
            ("sampler", SAMPLERS),
        ):
            value = _canonical(getattr(self, name))
            if value not in allowed:
                raise ValueError(
                    f"learner.{name} = {getattr(self, name)!r}, expected one of {', '.join(allowed)}"
                )
            object.__setattr__(self, name, value)
        if not (isinstance(self.beta, int | float) and self.beta > 0):
            raise ValueError(f"learner.beta = {self.beta!r}, expected a number > 0")
        object.__setattr__(self, "beta", float(self.beta))
        for name, minimum in (("samples", 1), ("burnin", 0), ("thin", 1)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
                raise ValueError(f"learner.{name} = {value!r}, expected an integer ≥ {minimum}")
        if not (isinstance(self.proposal_std, int | float) and self.proposal_std > 0):
            raise ValueError(f"learner.proposal_std = {self.proposal_std!r}, expected a number > 0")
        object.__setattr__(self, "proposal_std", float(self.proposal_std))
        if self.optimum == "continuous" and self.model not in IDEAL_POINT_MODELS:
            raise ValueError(
                "learner.optimum = 'continuous' needs learner.model = 'ideal_point' "
                "(a linear reward has its maximum on a corner of the ranges)"
            )
