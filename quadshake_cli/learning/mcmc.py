"""Metropolis–Hastings machinery shared by the beliefs: one APReL-style chain, or many short chains
as one array (resample-move). Both take the randomness from the Generator they are given."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

LogDensity = Callable[[np.ndarray], np.ndarray]
Proposal = Callable[[np.ndarray, np.ndarray], np.ndarray]


def unit_rows(x: np.ndarray) -> np.ndarray:
    """Each row divided by its Euclidean norm."""
    return x / np.sqrt((x * x).sum(axis=-1, keepdims=True))


def sphere_step(x: np.ndarray, step: np.ndarray) -> np.ndarray:
    """APReL's proposal on the unit sphere: x + Gaussian step, rescaled to unit length."""
    return unit_rows(x + step)


def reflect_unit_interval(x: np.ndarray) -> np.ndarray:
    """Fold values into [0, 1] by reflection at the ends (keeps a random walk symmetric)."""
    y = np.abs(x)
    if y.max(initial=0.0) > 2.0:  # far outside: fold the period first (rare with small steps)
        y = np.mod(y, 2.0)
    return np.where(y > 1.0, 2.0 - y, y)


def systematic_resample(weights: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Indices (n,) drawn by systematic resampling from normalized weights (n,) with one uniform."""
    n = weights.shape[0]
    positions = (rng.random() + np.arange(n)) / n
    cumulative = np.cumsum(weights)
    cumulative[-1] = 1.0
    return np.searchsorted(cumulative, positions)


def single_chain(
    log_density: LogDensity,
    propose: Proposal,
    start: np.ndarray,
    rng: np.random.Generator,
    samples: int,
    burnin: int,
    thin: int,
    proposal_std: float,
) -> tuple[np.ndarray, float]:
    """APReL's sampler: one chain of burnin + thin·samples states from `start` (p,), keeping
    states[burnin::thin]. Returns (samples × p, acceptance rate). The step noise (steps × p) and the
    log-uniforms (steps) are drawn up front, in that order."""
    steps = burnin + thin * samples - 1
    noise = rng.standard_normal((steps, start.shape[0])) * proposal_std
    log_u = np.log(rng.random(steps))
    current = start[None, :].copy()
    current_lp = float(log_density(current)[0])
    states = np.empty((steps + 1, start.shape[0]))
    states[0] = current[0]
    accepted = 0
    for i in range(steps):
        candidate = propose(current, noise[i : i + 1])
        candidate_lp = float(log_density(candidate)[0])
        if log_u[i] < candidate_lp - current_lp:
            current, current_lp = candidate, candidate_lp
            accepted += 1
        states[i + 1] = current[0]
    return states[burnin::thin][:samples].copy(), accepted / max(steps, 1)


def resample_move(
    particles: np.ndarray,
    log_density: LogDensity,
    previous_log_density: np.ndarray,
    propose: Proposal,
    rng: np.random.Generator,
    moves: int,
    proposal_std: float | np.ndarray,
) -> tuple[np.ndarray, np.ndarray, float]:
    """Many short chains as one array. `particles` (n × p) represent the posterior before the new
    answer, `previous_log_density` (n,) their log-density then; they are resampled by the new
    answer's likelihood ratio and each then takes `moves` MH steps under the new posterior.
    proposal_std is a scalar or one value per parameter (p,), fixed during the moves.
    Returns (particles, their log-density, acceptance rate)."""
    current_lp = log_density(particles)
    increment = current_lp - previous_log_density
    weights = np.exp(increment - increment.max())
    weights /= weights.sum()
    index = systematic_resample(weights, rng)
    current = particles[index]
    current_lp = current_lp[index]
    noise = rng.standard_normal((moves, *current.shape)) * proposal_std
    log_u = np.log(rng.random((moves, current.shape[0])))
    accepted = np.zeros(current.shape[0], dtype=np.int64)
    for i in range(moves):
        candidate = propose(current, noise[i])
        candidate_lp = log_density(candidate)
        accept = log_u[i] < candidate_lp - current_lp
        np.copyto(current, candidate, where=accept[:, None])
        np.copyto(current_lp, candidate_lp, where=accept)
        accepted += accept
    rate = float(accepted.sum()) / max(moves * current.shape[0], 1)
    return current, current_lp, rate
