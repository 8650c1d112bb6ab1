"""The handshakes a subject meets: seeded candidates and the validation alternatives."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadshake_cli.handshake.params import Handshake
from quadshake_cli.handshake.validation_rule import validation_steps
from quadshake_cli.study.protocol import PERTURBABLE, Protocol


def make_candidates(protocol: Protocol, rng: np.random.Generator) -> list[Handshake]:
    """protocol.random_candidates uniform-random active handshakes, then the passive ones.

    Values are rounded to what an operator can read: 0.1 cm, 0.01 Hz, 1 N/m.
    """
    r = protocol.ranges
    n = protocol.random_candidates
    a = rng.uniform(r.amplitude_cm.low, r.amplitude_cm.high, n)
    f = rng.uniform(r.frequency_hz.low, r.frequency_hz.high, n)
    k = rng.uniform(r.stiffness.low, r.stiffness.high, n)
    active = [
        Handshake(round(float(ai), 1), round(float(fi), 2), float(round(ki)), r.duration_s)
        for ai, fi, ki in zip(a, f, k, strict=True)
    ]
    passive = [Handshake(0.0, 0.0, float(ks), r.duration_s) for ks in protocol.passive_stiffness]
    return [h.validated(r) for h in active + passive]


@dataclass(frozen=True)
class Alternative:
    """A validation comparison: the optimum against `handshake`, which changes `parameter`.

    direction: "+" or "−" as requested; requested / applied: the change asked for and the change
    performed (signed, in the parameter's unit; they differ at a range edge or for a passive
    optimum); rule: the protocol's ``validation.at_edge``; note: why applied differs ("" if not).
    """

    parameter: str
    direction: str
    requested: float
    handshake: Handshake
    note: str = ""
    applied: float = 0.0
    rule: str = "inward"

    def as_dict(self) -> dict:
        return {
            "parameter": self.parameter,
            "direction": self.direction,
            "requested": abs(self.requested),
            "requested_change": self.requested,
            "applied_change": self.applied,
            "at_edge": self.rule,
            "handshake": self.handshake.as_dict(),
            "note": self.note,
        }


def validation_alternatives(optimum: Handshake, protocol: Protocol) -> list[Alternative]:
    """One alternative per perturbed parameter and direction (± as in the paper), always distinct
    and never the optimum: the rule of ``handshake.validation_rule`` with the protocol's
    ``validation.at_edge`` (a change leaving the range goes inward by 2δ, or is clipped to the
    edge; a passive optimum starts from the gentlest active handshake)."""
    r = protocol.ranges
    ranges = (r.amplitude_cm, r.frequency_hz, r.stiffness)
    steps = validation_steps(
        (optimum.amplitude_cm, optimum.frequency_hz, optimum.stiffness),
        [x.low for x in ranges],
        [x.high for x in ranges],
        {p: protocol.perturbations[p] for p in PERTURBABLE if p in protocol.perturbations},
        protocol.validation_at_edge,
    )
    return [
        Alternative(
            parameter=step.parameter,
            direction="+" if step.requested > 0 else "−",
            requested=step.requested,
            handshake=Handshake(*step.values, optimum.duration_s),
            note=step.note,
            applied=step.applied,
            rule=protocol.validation_at_edge,
        )
        for step in steps
    ]
