"""An ideal-point belief: R(x) = −Σ_k w_k (x_k − x*_k)² over normalized parameters x = Φ.

Unlike the linear reward, its optimum can lie inside the ranges. Prior: x* uniform on [0, 1]^dim (for
the paper's protocol: a ∈ [0, 10] cm, f ∈ [0, 3.5] Hz, k ∈ [30, 200] N/m, so a preference for passive
handshakes is expressible), w uniform on the positive part of the unit sphere. The sampler state is
θ = (x*, u) with w = |u|; x* moves by a reflected Gaussian step, u by APReL's sphere step.
"""

from __future__ import annotations

import numpy as np

from quadshake_cli.handshake.params import ParameterRanges
from quadshake_cli.learning.belief import SampleBelief
from quadshake_cli.learning.features import PARAMETER_NAMES, parameters
from quadshake_cli.learning.mcmc import reflect_unit_interval, sphere_step, unit_rows
from quadshake_cli.learning.user_model import (
    AnswerArrays,
    ideal_point_reward,
    ideal_point_reward_difference,
    passive_mask,
)


class IdealPointBelief(SampleBelief):
    """Posterior samples of the ideal point x* (normalized features) and the weights w ≥ 0 (unit norm).

    Same constructor and update/from_answers as LinearBelief. `.samples` is (n × 2·dim): x* then w.
    """

    def _prior_draw(self, n: int) -> np.ndarray:
        ideal = self.rng.random((n, self.dim))
        u = unit_rows(self.rng.standard_normal((n, self.dim)))
        return np.hstack([ideal, u])

    def _propose(self, theta: np.ndarray, step: np.ndarray) -> np.ndarray:
        d = self.dim
        out = np.empty_like(theta)
        out[:, :d] = reflect_unit_interval(theta[:, :d] + step[:, :d])
        out[:, d:] = sphere_step(theta[:, d:], step[:, d:])
        return out

    def _reward_difference(self, theta: np.ndarray, arrays: AnswerArrays) -> np.ndarray:
        d = self.dim
        return ideal_point_reward_difference(theta[:, :d], np.abs(theta[:, d:]), arrays)

    def _mean_theta(self) -> np.ndarray:
        return self.mean

    @property
    def parameter_dim(self) -> int:  # type: ignore[override]
        return 2 * self.dim

    @property
    def ideal_points(self) -> np.ndarray:
        """Samples of x*, normalized features in [0, 1], (n_samples × dim)."""
        return self._theta[:, : self.dim].copy()

    @property
    def weights(self) -> np.ndarray:
        """Samples of w, non-negative, unit norm, (n_samples × dim)."""
        return np.abs(self._theta[:, self.dim :])

    @property
    def samples(self) -> np.ndarray:
        """Samples (n_samples × 2·dim): the ideal point x* then the weights w."""
        return np.hstack([self.ideal_points, self.weights])

    @property
    def mean_ideal_point(self) -> np.ndarray:
        """Posterior mean of x*, normalized features (dim,)."""
        return self._theta[:, : self.dim].mean(axis=0)

    @property
    def mean_weights(self) -> np.ndarray:
        """Normalized posterior mean of w (dim,)."""
        m = self.weights.mean(axis=0)
        return m / np.linalg.norm(m)

    @property
    def mean(self) -> np.ndarray:
        """(2·dim,): the mean ideal point, then the unit-norm mean weights."""
        return np.concatenate([self.mean_ideal_point, self.mean_weights])

    def rewards(self, phi: np.ndarray) -> np.ndarray:
        """Reward of each candidate under each sample: phi (k, dim) → (n_samples, k)."""
        return ideal_point_reward(np.atleast_2d(phi), self.ideal_points, self.weights)

    def passive_bonus(self) -> float:
        """How much more a passive handshake is worth than the ideal-point formula says, in
        posterior mean (0 for this model; see LeadingIdealPointBelief)."""
        return 0.0

    def reward(self, phi: np.ndarray) -> np.ndarray | float:
        """Posterior-mean reward: phi (dim,) → float, (k, dim) → (k,)."""
        r = self.expected_reward(phi)
        return float(r[0]) if np.ndim(phi) == 1 else r

    def credible_intervals(
        self, ranges: ParameterRanges, level: float = 0.9
    ) -> dict[str, tuple[float, float]]:
        """Equal-tailed credible interval of each ideal parameter in physical units
        (amplitude_cm in cm, frequency_hz in Hz, stiffness in N/m); dim must be 3."""
        if self.dim != 3:
            raise ValueError(f"physical intervals need the 3 handshake features, dim = {self.dim}")
        if not 0 < level < 1:
            raise ValueError(f"level = {level}, expected 0 < level < 1")
        physical = parameters(self.ideal_points, ranges)
        tail = 100 * (1 - level) / 2
        low = np.percentile(physical, tail, axis=0)
        high = np.percentile(physical, 100 - tail, axis=0)
        return {
            n: (float(lo), float(hi)) for n, lo, hi in zip(PARAMETER_NAMES, low, high, strict=True)
        }


class LeadingIdealPointBelief(IdealPointBelief):
    """The ideal-point belief for people who may lead a passive robot (model "ideal_point_lead").

    A passive handshake lets the person shake at their own rhythm; λ ∈ [0, 1] is how much it feels
    like their own ideal amplitude and frequency: R(passive) = R_ideal(passive) + λ·S with
    S = w_a x*_a² + w_f x*_f² (the two terms a passive handshake otherwise costs), R(active) =
    R_ideal(active). λ = 0 is the plain ideal-point model, λ = 1 a person who leads
    (SimulatedUser(leads=True)). Prior λ uniform on [0, 1], moved by a reflected Gaussian step.
    `.samples` is (n × 2·dim + 1): x*, w, then λ.
    """

    def _prior_draw(self, n: int) -> np.ndarray:
        return np.hstack([super()._prior_draw(n), self.rng.random((n, 1))])

    def _propose(self, theta: np.ndarray, step: np.ndarray) -> np.ndarray:
        d = 2 * self.dim
        out = np.empty_like(theta)
        out[:, :d] = super()._propose(theta[:, :d], step[:, :d])
        out[:, d:] = reflect_unit_interval(theta[:, d:] + step[:, d:])
        return out

    def _cost_of_passive(self, theta: np.ndarray) -> np.ndarray:
        """S per sample (n,): what the passive handshake's amplitude and frequency cost."""
        d = self.dim
        return (np.abs(theta[:, d : d + 2]) * theta[:, :2] ** 2).sum(axis=1)

    def _reward_difference(self, theta: np.ndarray, arrays: AnswerArrays) -> np.ndarray:
        delta = super()._reward_difference(theta[:, : 2 * self.dim], arrays)
        lead = theta[:, 2 * self.dim] * self._cost_of_passive(theta)
        return delta + lead[:, None] * arrays.passive_difference[None, :]

    @property
    def parameter_dim(self) -> int:  # type: ignore[override]
        return 2 * self.dim + 1

    @property
    def weights(self) -> np.ndarray:
        """Samples of w, non-negative, unit norm, (n_samples × dim)."""
        return np.abs(self._theta[:, self.dim : 2 * self.dim])

    @property
    def leads(self) -> np.ndarray:
        """Samples of λ (n_samples,)."""
        return self._theta[:, 2 * self.dim].copy()

    @property
    def samples(self) -> np.ndarray:
        """Samples (n_samples × 2·dim + 1): x*, w, λ."""
        return np.hstack([self.ideal_points, self.weights, self.leads[:, None]])

    @property
    def mean(self) -> np.ndarray:
        """(2·dim + 1,): the mean ideal point, the unit-norm mean weights, the mean λ."""
        return np.concatenate([super().mean, [float(self.leads.mean())]])

    def rewards(self, phi: np.ndarray) -> np.ndarray:
        phi = np.atleast_2d(phi)
        base = super().rewards(phi)
        lead = self.leads * self._cost_of_passive(self._theta)
        return base + lead[:, None] * passive_mask(phi)[None, :]

    def passive_bonus(self) -> float:
        return float(np.mean(self.leads * self._cost_of_passive(self._theta)))
