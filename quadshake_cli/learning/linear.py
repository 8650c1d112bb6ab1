"""The paper's belief: a linear reward R(ξ) = wᵀΦ(ξ) with w on the unit sphere (uniform prior)."""

from __future__ import annotations

import numpy as np

from quadshake_cli.learning.belief import SampleBelief
from quadshake_cli.learning.mcmc import sphere_step, unit_rows
from quadshake_cli.learning.user_model import AnswerArrays, linear_reward_difference


class LinearBelief(SampleBelief):
    """Posterior samples of the unit weight vector w of R = wᵀΦ (APReL's model).

    LinearBelief(dim, rng, samples=100, burnin=200, thin=20, beta=1.0, proposal_std=0.05,
    equal_answers="ignore", sampler="resample_move"); see SampleBelief for the samplers.
    Before any answer the samples are prior draws (normal vectors rescaled to unit length).
    """

    def _prior_draw(self, n: int) -> np.ndarray:
        return unit_rows(self.rng.standard_normal((n, self.dim)))

    def _propose(self, theta: np.ndarray, step: np.ndarray) -> np.ndarray:
        return sphere_step(theta, step)

    def _reward_difference(self, theta: np.ndarray, arrays: AnswerArrays) -> np.ndarray:
        return linear_reward_difference(theta, arrays)

    def _mean_theta(self) -> np.ndarray:
        return self.mean

    @property
    def parameter_dim(self) -> int:  # type: ignore[override]
        return self.dim

    @property
    def samples(self) -> np.ndarray:
        """Weight samples, (n_samples × dim), each of unit norm."""
        return self._theta.copy()

    @property
    def mean(self) -> np.ndarray:
        """The belief's direction: the normalized sample mean of w, (dim,)."""
        m = self._theta.mean(axis=0)
        norm = np.linalg.norm(m)
        return m / norm if norm > 0 else m

    def reward(self, phi: np.ndarray) -> np.ndarray | float:
        """Reward under the mean direction, meanᵀΦ: phi (dim,) → float, (k, dim) → (k,)."""
        r = np.asarray(phi, dtype=float) @ self.mean
        return float(r) if np.ndim(r) == 0 else r

    def rewards(self, phi: np.ndarray) -> np.ndarray:
        """Reward of each candidate under each sample: phi (k, dim) → (n_samples, k)."""
        return self._theta @ np.atleast_2d(phi).T
