"""A plain reference for the linear belief, written the way APReL computes it: the log-likelihood is
summed answer by answer in a Python loop and one Metropolis–Hastings chain of burnin + thin·samples
steps is rerun after every answer from the current mean. It is slow on purpose; it exists to
benchmark against and to check the vectorized code (same Generator state → same samples)."""

from __future__ import annotations

import numpy as np

from quadshake_cli.learning.user_model import Answer


def answer_log_likelihood(w: np.ndarray, answer: Answer, beta: float, equal_answers: str) -> float:
    """log P(answer | w) for one answer under the softmax model, computed directly."""
    r_a = beta * float(np.dot(w, answer.phi_a))
    r_b = beta * float(np.dot(w, answer.phi_b))
    norm = float(np.logaddexp(r_a, r_b))
    if answer.preferred == 0:
        return r_a - norm
    if answer.preferred == 1:
        return r_b - norm
    if equal_answers == "weak":
        return 0.5 * (r_a - norm) + 0.5 * (r_b - norm)
    return 0.0


def dataset_log_likelihood(
    w: np.ndarray, answers: list[Answer], beta: float, equal_answers: str = "ignore"
) -> float:
    """Σ over answers, one at a time (APReL's loglikelihood_dataset)."""
    total = 0.0
    for answer in answers:
        total += answer_log_likelihood(w, answer, beta, equal_answers)
    return total


class ReferenceLinearBelief:
    """APReL-style linear belief: same constructor defaults, same update/samples/mean."""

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
    ) -> None:
        self.dim = dim
        self.rng = rng
        self.n_samples = samples
        self.burnin = burnin
        self.thin = thin
        self.beta = beta
        self.proposal_std = proposal_std
        self.equal_answers = equal_answers
        self.answers: list[Answer] = []
        initial = rng.standard_normal((samples, dim))
        self._samples = initial / np.linalg.norm(initial, axis=1, keepdims=True)
        self._started = False

    @property
    def samples(self) -> np.ndarray:
        return self._samples.copy()

    @property
    def mean(self) -> np.ndarray:
        m = self._samples.mean(axis=0)
        return m / np.linalg.norm(m)

    def update(self, phi_a: np.ndarray, phi_b: np.ndarray, preferred: int | None) -> None:
        answer = Answer(phi_a, phi_b, preferred)
        self.answers.append(answer)
        if preferred is None and self.equal_answers == "ignore":
            return
        if self._started:
            start = self.mean
        else:
            start = self.rng.standard_normal((1, self.dim))[0]
            start = start / np.linalg.norm(start)
            self._started = True
        steps = self.burnin + self.thin * self.n_samples - 1
        noise = self.rng.standard_normal((steps, self.dim)) * self.proposal_std
        log_u = np.log(self.rng.random(steps))
        current = start
        current_lp = dataset_log_likelihood(current, self.answers, self.beta, self.equal_answers)
        chain = [current]
        for i in range(steps):
            candidate = current + noise[i]
            candidate = candidate / np.linalg.norm(candidate)
            candidate_lp = dataset_log_likelihood(
                candidate, self.answers, self.beta, self.equal_answers
            )
            if log_u[i] < candidate_lp - current_lp:
                current, current_lp = candidate, candidate_lp
            chain.append(current)
        self._samples = np.array(chain[self.burnin :: self.thin])
