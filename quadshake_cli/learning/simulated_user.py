"""A simulated person with hidden handshake preferences (robot-free; the study wraps it into its
VirtualSubject behind respond()).

Utility is an ideal-point function of the handshake's normalized parameters,
U(x) = −Σ_k w_k (Φ_k(x) − Φ_k(x*))², so a linear reward is a misspecified model of this person, as it
probably is of real people; the ideal-point belief is the well-specified one. Choices follow the
softmax model with rationality β, except that with probability lapse_rate the person answers at random.

A person who *leads* (``leads=True``) shakes the robot's paw at their own rhythm when the robot is
passive: a passive handshake (amplitude = frequency = 0) then feels like their ideal amplitude and
frequency, and only its stiffness counts, U = −w_k (Φ_k(x) − Φ_k(x*))². The paper's reading of its
58 % passive choices ("subjects lead the handshake with the robot", §V) is this person.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from quadshake_cli.handshake.params import Handshake, ParameterRanges
from quadshake_cli.learning.features import as_parameters, features, parameters
from quadshake_cli.learning.optimum import maximize_separable_quadratic
from quadshake_cli.learning.user_model import passive_mask, sigmoid

Params = Handshake | Sequence[float] | np.ndarray


@dataclass(frozen=True, eq=False)
class SimulatedUser:
    """ideal_point: (amplitude_cm, frequency_hz, stiffness) in cm, Hz, N/m; weights: (3,) ≥ 0,
    dimensionless (per normalized feature); beta: softmax rationality; lapse_rate: probability of a
    random answer; equal_threshold: |ΔU| below which answer() says "about equal" (0 = never);
    leads: a passive handshake feels like the person's own shake (see the module docstring)."""

    ideal_point: np.ndarray
    weights: np.ndarray
    beta: float = 10.0
    lapse_rate: float = 0.05
    ranges: ParameterRanges = ParameterRanges()
    equal_threshold: float = 0.0
    leads: bool = False

    def __post_init__(self) -> None:
        ideal = np.asarray(self.ideal_point, dtype=float).reshape(3)
        w = np.asarray(self.weights, dtype=float).reshape(3)
        if np.any(w < 0):
            raise ValueError(f"weights must be ≥ 0, got {w}")
        if not self.beta > 0 or not 0 <= self.lapse_rate <= 1:
            raise ValueError(f"beta {self.beta} (> 0), lapse_rate {self.lapse_rate} (in [0, 1])")
        object.__setattr__(self, "ideal_point", ideal)
        object.__setattr__(self, "weights", w)

    @classmethod
    def sample(
        cls,
        rng: np.random.Generator,
        ranges: ParameterRanges = ParameterRanges(),
        beta: float = 10.0,
        lapse_rate: float = 0.05,
        equal_threshold: float = 0.0,
        population: str = "uniform",
    ) -> SimulatedUser:
        """A random person; weights uniform on the positive part of the unit sphere.

        population "uniform": ideal point uniform over the feature box (a ∈ [0, a_max] cm,
        f ∈ [0, f_max] Hz, k over the protocol's range), the ideal-point belief's prior, so credible
        intervals can be checked for calibration. "paper": ideal point normal around the paper's
        learnt optima (Table II: 4.94 ± 1.15 cm, 2.11 ± 0.39 Hz, 91.0 ± 21.7 N/m), clipped to the
        active ranges.
        """
        if population == "uniform":
            ideal = parameters(rng.random(3), ranges)
        elif population == "paper":
            ideal = np.array([4.94, 2.11, 91.02]) + np.array(
                [1.15, 0.39, 21.72]
            ) * rng.standard_normal(3)
            low = [ranges.amplitude_cm.low, ranges.frequency_hz.low, ranges.stiffness.low]
            high = [ranges.amplitude_cm.high, ranges.frequency_hz.high, ranges.stiffness.high]
            ideal = np.clip(ideal, low, high)
        else:
            raise ValueError(f"population {population!r}, expected 'uniform' or 'paper'")
        u = np.abs(rng.standard_normal(3))
        return cls(ideal, u / np.linalg.norm(u), beta, lapse_rate, ranges, equal_threshold)

    @property
    def ideal_features(self) -> np.ndarray:
        return features(self.ideal_point, self.ranges)

    def utility(self, params: Params | Sequence[Handshake]) -> np.ndarray | float:
        """U of one handshake (→ float) or of an (n, 3) parameter array / Handshake list (→ (n,))."""
        phi = features(as_parameters(params), self.ranges)
        gap = (phi - self.ideal_features) ** 2
        if self.leads:  # a passive robot follows the person: only its stiffness is felt
            passive = passive_mask(phi).reshape(phi.shape[:-1])
            gap = np.where(passive[..., None], gap * np.array([0.0, 0.0, 1.0]), gap)
        u = -gap @ self.weights
        return float(u) if np.ndim(u) == 0 else u

    def probability_a(self, params_a: Params, params_b: Params) -> float:
        """P(this person prefers A over B), lapses included."""
        du = float(self.utility(params_a)) - float(self.utility(params_b))
        p = float(sigmoid(self.beta * du))
        return (1.0 - self.lapse_rate) * p + 0.5 * self.lapse_rate

    def choose(self, params_a: Params, params_b: Params, rng: np.random.Generator) -> int:
        """0 if A is preferred, 1 if B (one uniform draw from rng)."""
        return 0 if rng.random() < self.probability_a(params_a, params_b) else 1

    def answer(self, params_a: Params, params_b: Params, rng: np.random.Generator) -> int | None:
        """Like choose, but None ("about equal") when |U(A) − U(B)| < equal_threshold."""
        du = float(self.utility(params_a)) - float(self.utility(params_b))
        if abs(du) < self.equal_threshold:
            return None
        return self.choose(params_a, params_b, rng)

    def best_parameters(self) -> np.ndarray:
        """The valid handshake (active ranges or passive) of highest utility, physical units (3,)."""
        phi, _ = maximize_separable_quadratic(
            self.weights, self.weights * self.ideal_features, self.ranges
        )
        best = parameters(phi, self.ranges)
        if np.all(phi[:2] == 0.0):
            best[:2] = 0.0
        if self.leads:  # the passive handshake at the ideal stiffness (ties stay active)
            k = self.ranges.stiffness
            passive = np.array([0.0, 0.0, float(np.clip(self.ideal_point[2], k.low, k.high))])
            if float(self.utility(passive)) > float(self.utility(best)):
                best = passive
        return best

    def regret(self, params: Params) -> float:
        """U(best valid handshake) − U(params), ≥ 0 for valid params (utility units)."""
        return float(self.utility(self.best_parameters())) - float(self.utility(params))
