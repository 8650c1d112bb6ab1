"""The handshakes a subject meets: seeded candidates and the validation alternatives."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadshake_cli.handshake.params import Handshake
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

    direction: "+" or "−" as applied; requested: the change asked for (in the parameter's unit);
    note: why the applied change differs from the request ("" when it does not).
    """

    parameter: str
    direction: str
    requested: float
    handshake: Handshake
    note: str = ""

    def as_dict(self) -> dict:
        return {
            "parameter": self.parameter,
            "direction": self.direction,
            "requested": self.requested,
            "handshake": self.handshake.as_dict(),
            "note": self.note,
        }


def _perturbed(optimum: Handshake, parameter: str, value: float) -> Handshake:
    values = optimum.as_dict()
    values[parameter] = value
    return Handshake(**values)


def validation_alternatives(optimum: Handshake, protocol: Protocol) -> list[Alternative]:
    """One alternative per perturbed parameter and direction (± as in the paper).

    A change that would leave the range is reflected to the other side (the protocol guarantees
    2·δ ≤ range, so one side always fits). For a passive optimum (a = f = 0) amplitude and frequency
    changes are not handshakes of the protocol: they become the gentlest active handshakes at the
    same stiffness (a = a_min, f = f_min) moved up by δ in that parameter. Duplicates are dropped.
    """
    r = protocol.ranges
    bounds = {
        "amplitude_cm": r.amplitude_cm,
        "frequency_hz": r.frequency_hz,
        "stiffness": r.stiffness,
    }
    out: list[Alternative] = []
    for parameter in PERTURBABLE:
        if parameter not in protocol.perturbations:
            continue
        delta = protocol.perturbations[parameter]
        if optimum.is_passive and parameter != "stiffness":
            gentle = Handshake(
                r.amplitude_cm.low, r.frequency_hz.low, optimum.stiffness, r.duration_s
            )
            bumped = _perturbed(gentle, parameter, bounds[parameter].low + delta)
            out.append(
                Alternative(parameter, "+", delta, gentle, "passive optimum: gentlest active")
            )
            out.append(
                Alternative(parameter, "+", delta, bumped, "passive optimum: active, moved up")
            )
            continue
        base = getattr(optimum, parameter)
        for sign, name in ((1.0, "+"), (-1.0, "−")):
            value, note, applied = base + sign * delta, "", name
            if not bounds[parameter].contains(value):
                value, applied = base - sign * delta, ("−" if name == "+" else "+")
                note = f"{name}{delta:g} leaves the range: reflected"
            out.append(
                Alternative(parameter, applied, delta, _perturbed(optimum, parameter, value), note)
            )
    return _distinct(out, optimum)


def _distinct(alternatives: list[Alternative], optimum: Handshake) -> list[Alternative]:
    """Each handshake once, never the optimum itself (a reflected change can repeat the other
    direction's: k = 200 ± 40 in a 30–200 range both give 160). A subject then meets fewer pairs
    rather than the same comparison twice."""
    seen = {optimum}
    out = []
    for alt in alternatives:
        if alt.handshake not in seen:
            seen.add(alt.handshake)
            out.append(alt)
    return out
