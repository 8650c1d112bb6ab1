"""The learned optimum: the best candidate (the paper), or the best handshake anywhere in the ranges
under the ideal-point model, with credible intervals."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from quadshake_cli.handshake.params import Handshake, ParameterRanges
from quadshake_cli.learning.belief import SampleBelief
from quadshake_cli.learning.features import PARAMETER_NAMES, as_parameters, features, parameters
from quadshake_cli.learning.ideal_point import IdealPointBelief
from quadshake_cli.learning.linear import LinearBelief

MODES = ("candidates", "continuous")


@dataclass(frozen=True)
class OptimumResult:
    """The chosen handshake. parameters: amplitude_cm (cm), frequency_hz (Hz), stiffness (N/m);
    phi: its features; index: the candidate's index (candidates mode) or None; expected_reward:
    its posterior-mean reward; intervals: 90 % (level) credible intervals of the ideal parameters
    in physical units, for the ideal-point model, else None."""

    mode: str
    parameters: dict[str, float]
    phi: np.ndarray = field(repr=False)
    index: int | None
    expected_reward: float
    intervals: dict[str, tuple[float, float]] | None = None
    level: float = 0.9

    @property
    def is_passive(self) -> bool:
        return self.parameters["amplitude_cm"] == 0.0 and self.parameters["frequency_hz"] == 0.0

    def handshake(self, duration_s: float = 3.0) -> Handshake:
        """The optimum as a Handshake lasting duration_s seconds."""
        p = self.parameters
        return Handshake(p["amplitude_cm"], p["frequency_hz"], p["stiffness"], duration_s)


def active_box(ranges: ParameterRanges) -> tuple[np.ndarray, np.ndarray]:
    """Feature bounds (low, high), each (3,), of the active handshakes."""
    low = features([ranges.amplitude_cm.low, ranges.frequency_hz.low, ranges.stiffness.low], ranges)
    high = features(
        [ranges.amplitude_cm.high, ranges.frequency_hz.high, ranges.stiffness.high], ranges
    )
    return low, high


def maximize_separable_quadratic(
    curvature: np.ndarray, linear: np.ndarray, ranges: ParameterRanges, passive_bonus: float = 0.0
) -> tuple[np.ndarray, float]:
    """Maximize Σ_k (2·linear_k·x_k − curvature_k·x_k²), curvature ≥ 0, over the valid handshakes:
    the active box, or the passive line (amplitude = frequency = 0, any stiffness), which gets
    passive_bonus added. Returns (features x (3,), value). Ties go to the active handshake."""
    low, high = active_box(ranges)
    safe = np.where(curvature > 1e-12, curvature, 1.0)
    vertex = np.where(curvature > 1e-12, linear / safe, np.where(linear > 0, np.inf, -np.inf))

    def value(x: np.ndarray) -> float:
        return float(np.sum(2.0 * linear * x - curvature * x * x))

    active = np.clip(vertex, low, high)
    passive = np.array([0.0, 0.0, active[2]])
    on_passive = value(passive) + passive_bonus
    return (active, value(active)) if value(active) >= on_passive else (passive, on_passive)


def optimum(
    belief: SampleBelief,
    ranges: ParameterRanges,
    candidates: Sequence[Handshake] | np.ndarray | None = None,
    mode: str = "candidates",
    level: float = 0.9,
) -> OptimumResult:
    """The handshake the belief prefers.

    mode "candidates" (the paper): the candidate (Handshakes, or an (n, 3) array of amplitude_cm,
    frequency_hz, stiffness) with the highest posterior-mean reward — for the linear model the reward
    under the mean direction, as APReL does. mode "continuous" (ideal-point model only): the valid
    handshake (active ranges or passive) maximizing the posterior-mean reward, found in closed form:
    E[R(x)] = −Σ_k (E[w_k]·x_k² − 2·E[w_k x*_k]·x_k) + const.
    """
    if mode not in MODES:
        raise ValueError(f"optimum mode {mode!r}, expected one of {', '.join(MODES)}")
    intervals = (
        belief.credible_intervals(ranges, level) if isinstance(belief, IdealPointBelief) else None
    )
    if mode == "candidates":
        if candidates is None or len(candidates) == 0:
            raise ValueError("optimum mode 'candidates' needs the candidates")
        phi_all = features(as_parameters(candidates), ranges)
        if isinstance(belief, LinearBelief):
            scores = np.asarray(belief.reward(phi_all))
        else:
            scores = belief.expected_reward(phi_all)
        index = int(np.argmax(scores))
        phi = phi_all[index]
        reward = float(belief.expected_reward(phi)[0])
    else:
        if not isinstance(belief, IdealPointBelief):
            raise ValueError(
                "optimum mode 'continuous' needs the ideal-point model "
                "(a linear reward has its maximum on a corner of the ranges)"
            )
        w = belief.weights
        phi, _ = maximize_separable_quadratic(
            w.mean(axis=0),
            (w * belief.ideal_points).mean(axis=0),
            ranges,
            belief.passive_bonus(),
        )
        index = None
        reward = float(belief.expected_reward(phi)[0])
    physical = parameters(phi, ranges)
    if np.all(phi[:2] == 0.0):
        physical[:2] = 0.0
    params = {n: float(v) for n, v in zip(PARAMETER_NAMES, physical, strict=True)}
    return OptimumResult(mode, params, phi.copy(), index, reward, intervals, level)
