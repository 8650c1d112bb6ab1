"""What the beliefs share: the answers, the sampler, the update and the rebuild from answers."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Self

import numpy as np

from quadshake_cli.learning.mcmc import resample_move, single_chain
from quadshake_cli.learning.user_model import Answer, AnswerArrays, answers_log_likelihood

SAMPLERS = ("resample_move", "single_chain")


class SampleBelief:
    """A posterior over reward parameters θ held as samples, updated after every answer.

    dim: number of features. rng: the Generator every random draw of this belief comes from (the
    belief owns it; give the query selector another one). samples, burnin, thin, beta, proposal_std,
    equal_answers: see LearnerSettings. sampler:
      "resample_move" (default): `samples` chains side by side, started from exact prior draws; after
      each answer they are resampled by that answer's likelihood and each takes `thin` MH steps
      (APReL's proposal) under the full posterior. No burn-in is needed; `burnin` is unused.
      "single_chain": APReL's way, one chain of burnin + thin·samples steps per update, restarted from
      the current mean, likelihood vectorized over answers.
    adaptive (resample-move only): scale each parameter's step to the particle cloud,
    max(proposal_std, 0.5 · sample std), recomputed before each answer's moves; bigger steps
    where the posterior is broad mix faster (docs/learning.md shows it estimates it better).
    Rebuilding from answers with a Generator in the same state gives the same samples bit for bit.
    """

    parameter_dim: int

    def __init__(
        self,
        dim: int,
        rng: np.random.Generator,
        samples: int = 100,
        burnin: int = 200,
        thin: int = 20,
        beta: float = 1.0,
        proposal_std: float = 0.05,
        equal_answers: str = "ignore",
        sampler: str = "resample_move",
        adaptive: bool = False,
    ) -> None:
        if dim < 1:
            raise ValueError(f"dim = {dim}, expected ≥ 1")
        if samples < 1 or burnin < 0 or thin < 1:
            raise ValueError(
                f"samples {samples}, burnin {burnin}, thin {thin}: expected ≥ 1, ≥ 0, ≥ 1"
            )
        if not beta > 0 or not proposal_std > 0:
            raise ValueError(f"beta {beta}, proposal_std {proposal_std}: expected > 0")
        if equal_answers not in ("ignore", "weak"):
            raise ValueError(f"equal_answers = {equal_answers!r}, expected 'ignore' or 'weak'")
        if sampler not in SAMPLERS:
            raise ValueError(f"sampler = {sampler!r}, expected one of {', '.join(SAMPLERS)}")
        self.dim = dim
        self.rng = rng
        self.n_samples = samples
        self.burnin = burnin
        self.thin = thin
        self.beta = float(beta)
        self.proposal_std = float(proposal_std)
        self.equal_answers = equal_answers
        self.sampler = sampler
        self.adaptive = bool(adaptive)
        self._answers: list[Answer] = []
        self._arrays = AnswerArrays.build([], dim, equal_answers)
        self._theta = self._prior_draw(samples)
        self._log_density = np.zeros(samples)
        self._started = False
        self.acceptance_rate = float("nan")

    # --- what a model defines -------------------------------------------------------------
    def _prior_draw(self, n: int) -> np.ndarray:
        raise NotImplementedError

    def _propose(self, theta: np.ndarray, step: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _reward_difference(self, theta: np.ndarray, arrays: AnswerArrays) -> np.ndarray:
        raise NotImplementedError

    def _mean_theta(self) -> np.ndarray:
        raise NotImplementedError

    def rewards(self, phi: np.ndarray) -> np.ndarray:
        """Reward of each candidate under each sample: phi (k, dim) → (n_samples, k)."""
        raise NotImplementedError

    # --- shared ---------------------------------------------------------------------------
    @property
    def answers(self) -> tuple[Answer, ...]:
        """Every answer given so far, equal ones included, in order."""
        return tuple(self._answers)

    @property
    def theta(self) -> np.ndarray:
        """The raw sampler state (n_samples × parameter_dim), a copy."""
        return self._theta.copy()

    def log_likelihood(self, theta: np.ndarray) -> np.ndarray:
        """Log-likelihood of all answers so far for each row of theta (n × parameter_dim) → (n,)."""
        return answers_log_likelihood(
            self._reward_difference(theta, self._arrays), self._arrays, self.beta
        )

    def update(self, phi_a: np.ndarray, phi_b: np.ndarray, preferred: int | None) -> None:
        """Add one answer: features of A and B (dim,), preferred 0 = A, 1 = B, None = about equal."""
        self.add(Answer(phi_a, phi_b, preferred))

    def update_equal(self, phi_a: np.ndarray, phi_b: np.ndarray) -> None:
        """Record an "about equal" answer (used per equal_answers)."""
        self.add(Answer(phi_a, phi_b, None))

    def add(self, answer: Answer) -> None:
        """Add one Answer and update the samples."""
        if answer.phi_a.shape != (self.dim,):
            raise ValueError(f"features of shape {answer.phi_a.shape}, expected ({self.dim},)")
        self._answers.append(answer)
        if answer.preferred is None and self.equal_answers == "ignore":
            return
        self._arrays = AnswerArrays.build(self._answers, self.dim, self.equal_answers)
        if self.sampler == "single_chain":
            start = self._mean_theta() if self._started else self._prior_draw(1)[0]
            self._started = True
            self._theta, self.acceptance_rate = single_chain(
                self.log_likelihood,
                self._propose,
                start,
                self.rng,
                self.n_samples,
                self.burnin,
                self.thin,
                self.proposal_std,
            )
            self._log_density = self.log_likelihood(self._theta)
        else:
            std: float | np.ndarray = self.proposal_std
            if self.adaptive:
                spread = self._theta.std(axis=0) * 0.5
                std = np.maximum(self.proposal_std, spread)
            self._theta, self._log_density, self.acceptance_rate = resample_move(
                self._theta,
                self.log_likelihood,
                self._log_density,
                self._propose,
                self.rng,
                self.thin,
                std,
            )

    @classmethod
    def from_answers(
        cls,
        answers: Sequence[Answer],
        rng: np.random.Generator,
        dim: int | None = None,
        **kwargs: Any,
    ) -> Self:
        """A new belief given these answers in order (e.g. after an undo). With a Generator in the
        same state as the original belief's at its creation, the result equals the original's
        state after the same answers exactly."""
        if dim is None:
            if not answers:
                raise ValueError("dim is needed when there are no answers")
            dim = answers[0].phi_a.shape[0]
        belief = cls(dim, rng, **kwargs)
        for answer in answers:
            belief.add(answer)
        return belief

    def expected_reward(self, phi: np.ndarray) -> np.ndarray:
        """Posterior-mean reward of each candidate: phi (k, dim) → (k,)."""
        return self.rewards(np.atleast_2d(phi)).mean(axis=0)
