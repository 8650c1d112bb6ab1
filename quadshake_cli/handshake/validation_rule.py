"""The validation (ablation) rule: which handshakes an optimum is compared with, one parameter at a
time, ± its perturbation δ — always 2 distinct alternatives per perturbed parameter.

The paper perturbs the optimum by ±2 cm, ±0.5 Hz and ±40 N/m and does not say what happens when a
change would leave the parameter's range, nor what a passive optimum (a = f = 0) is compared with.
This module is the one answer (docs/paper.md, "validation edge rule"); the session runner and any
robot-free simulator use it, so that their win rates are comparable.

A change that leaves the range (``at_edge``):

- ``"inward"``: the change is taken inward instead, by 2δ (the other side already takes −δ);
  e.g. a = 9.3 cm → 7.3 and 5.3 cm.
- ``"clip"``: the change is clipped to the range's edge when that differs from the optimum
  (a = 9.3 cm → 10 and 7.3 cm); at the edge itself it is taken inward by 2δ (a = 10 → 8 and 6 cm).

A passive optimum rests below both ranges: its amplitude and frequency alternatives start from the
gentlest active handshake g = (a_min, f_min, k). The "+" change is g moved up by δ in that
parameter, the "−" change is g itself; g serves once, so frequency "−" is g moved up by 2δ. Its
stiffness is perturbed like any other (a passive alternative, edges as above). Either rule yields
distinct alternatives as long as 2δ ≤ the parameter's span (the protocol checks this).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

PARAMETERS = ("amplitude_cm", "frequency_hz", "stiffness")
AT_EDGE_RULES = ("inward", "clip")
_DECIMALS = 6  # values are rounded to 1e-6 of their unit: no float fuzz in a recorded handshake
_TOLERANCE = 1e-9


@dataclass(frozen=True)
class ValidationStep:
    """One alternative: `parameter` changed, by `requested` (signed, in its unit) as asked, by
    `applied` as performed (the alternative's value − the optimum's); `values` (a cm, f Hz, k N/m);
    `note` says why applied differs from requested ("" when it does not)."""

    parameter: str
    requested: float
    applied: float
    values: tuple[float, float, float]
    note: str = ""


def _inside(value: float, low: float, high: float) -> bool:
    return low - _TOLERANCE <= value <= high + _TOLERANCE


def validation_steps(
    optimum: Sequence[float],
    lows: Sequence[float],
    highs: Sequence[float],
    perturbations: Mapping[str, float],
    at_edge: str = "inward",
) -> list[ValidationStep]:
    """The alternatives for `optimum` (a cm, f Hz, k N/m), in the order amplitude +, −, frequency
    +, −, stiffness +, − (parameters absent from `perturbations` are skipped).

    lows, highs: the active ranges in the same order; perturbations: δ per parameter name.
    Every alternative differs from the optimum and from every other one. Raises ValueError for an
    unknown rule or when no distinct alternative fits (2δ larger than the span).
    """
    if at_edge not in AT_EDGE_RULES:
        raise ValueError(f"validation at_edge {at_edge!r}, expected one of {AT_EDGE_RULES}")
    opt = tuple(round(float(v), _DECIMALS) for v in optimum)
    passive = opt[0] == 0.0 and opt[1] == 0.0
    used = {opt}
    out: list[ValidationStep] = []
    for index, parameter in enumerate(PARAMETERS):
        if parameter not in perturbations:
            continue
        delta = float(perturbations[parameter])
        low, high = float(lows[index]), float(highs[index])
        base = list(opt)
        from_rest = passive and index < 2
        if from_rest:
            base[0], base[1] = float(lows[0]), float(lows[1])
        b = base[index]
        for sign in (1.0, -1.0):
            requested = sign * delta
            edge = high if sign > 0 else low
            if from_rest:
                tries = [(b + delta, "")] if sign > 0 else [(b, "passive optimum: gentlest active")]
                tries.append((b + 2 * delta, "passive optimum: gentlest active moved up by 2δ"))
            else:
                tries = [(b + requested, "")]
                inward = (b - 2 * requested, f"{requested:+g} leaves the range: inward by 2δ")
                clipped = (edge, f"{requested:+g} leaves the range: clipped to the edge")
                tries += [inward, clipped] if at_edge == "inward" else [clipped, inward]
            step = _first_distinct(tries, base, index, low, high, used, opt, parameter, requested)
            used.add(step.values)
            out.append(step)
    return out


def _first_distinct(tries, base, index, low, high, used, opt, parameter, requested):
    for value, note in tries:
        if not _inside(value, low, high):
            continue
        values = list(base)
        values[index] = round(min(max(value, low), high), _DECIMALS)
        candidate = (values[0], values[1], values[2])
        if candidate in used:
            continue
        applied = round(candidate[index] - opt[index], _DECIMALS)
        return ValidationStep(parameter, requested, applied, candidate, note)
    raise ValueError(
        f"no distinct {parameter} alternative to {opt} within [{low:g}, {high:g}]: "
        f"the perturbation {abs(requested):g} must be at most half the range"
    )
