"""A training loop for testing the learner alone: a SimulatedUser answers the queries a selector
picks, a belief learns (tests/learning and bench/bench_learning.py time and check the learner with
it).

It is not a simulated study: no protocol, no validation pairs, no rating, no records. There is one
definition of a simulated study — `quadshake_cli.study.insilico`, every virtual subject through the
session runner (`--physics none` or `pybullet`); the validation pairs are the study's
(`study.candidates.validation_alternatives`), never re-derived here.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from quadshake_cli.handshake.params import ParameterRanges
from quadshake_cli.learning.belief import SampleBelief
from quadshake_cli.learning.features import features
from quadshake_cli.learning.query import select_query
from quadshake_cli.learning.simulated_user import SimulatedUser
from quadshake_cli.learning.user_model import Answer


def paper_candidates(
    rng: np.random.Generator,
    ranges: ParameterRanges = ParameterRanges(),
    random_count: int = 12,
    passive_stiffness: Sequence[float] = (30.0, 115.0, 200.0),
) -> np.ndarray:
    """The paper's candidate set, (random_count + passive, 3) in cm, Hz, N/m: uniform in the active
    ranges, then passive handshakes (a = f = 0) at the given stiffnesses."""
    low = np.array([ranges.amplitude_cm.low, ranges.frequency_hz.low, ranges.stiffness.low])
    high = np.array([ranges.amplitude_cm.high, ranges.frequency_hz.high, ranges.stiffness.high])
    active = low + rng.random((random_count, 3)) * (high - low)
    passive = np.column_stack(
        [np.zeros(len(passive_stiffness)), np.zeros(len(passive_stiffness)), passive_stiffness]
    )
    return np.vstack([active, passive])


@dataclass
class TrainingRun:
    """What one simulated training phase produced: pairs as shown (A, B), answers, and the time of
    each belief update in s (wall clock, and CPU time of this process)."""

    pairs: list[tuple[int, int]] = field(default_factory=list)
    answers: list[Answer] = field(default_factory=list)
    update_s: list[float] = field(default_factory=list)
    update_cpu_s: list[float] = field(default_factory=list)


def run_training(
    user: SimulatedUser,
    belief: SampleBelief,
    candidates: np.ndarray,
    n_pairs: int,
    strategy: str,
    rng: np.random.Generator,
    counterbalance: bool = True,
) -> TrainingRun:
    """n_pairs queries picked by `strategy`, answered by `user`, learnt by `belief` (in place).
    rng drives the selector, the A/B order and the user's answers (the belief has its own)."""
    phi = features(candidates, user.ranges)
    run = TrainingRun()
    for _ in range(n_pairs):
        i, j = select_query(strategy, belief, phi, run.pairs, rng)
        if counterbalance and rng.random() < 0.5:
            i, j = j, i
        choice = user.choose(candidates[i], candidates[j], rng)
        start, start_cpu = time.perf_counter(), time.process_time()
        belief.update(phi[i], phi[j], choice)
        run.update_s.append(time.perf_counter() - start)
        run.update_cpu_s.append(time.process_time() - start_cpu)
        run.pairs.append((i, j))
        run.answers.append(Answer(phi[i], phi[j], choice))
    return run
