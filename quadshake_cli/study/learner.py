"""The study's use of the learning package: beliefs rebuilt from answers, the next pair, the optimum.

Every belief is rebuilt from the answers so far with a Generator seeded by (subject seed, number of
answers): after an undo or a resume, the belief is exactly the one an uninterrupted session had.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from quadshake_cli.handshake.params import Handshake, ParameterRanges
from quadshake_cli.seeds import Purpose, generator

ANSWER_CODES = {"A": 0, "B": 1, "equal": None}
PARAMETERS = ("amplitude_cm", "frequency_hz", "stiffness")
UNITS = {"amplitude_cm": "cm", "frequency_hz": "Hz", "stiffness": "N/m"}


class StudyLearner:
    """settings: learning.LearnerSettings; candidates: the subject's handshakes; seed: the subject's."""

    def __init__(
        self, settings, ranges: ParameterRanges, candidates: list[Handshake], seed: int
    ) -> None:
        from quadshake_cli.learning import features

        self.settings = settings
        self.ranges = ranges
        self.candidates = candidates
        self.seed = seed
        self.candidate_features = features(candidates, ranges)
        self._last: tuple[tuple, object] | None = None

    def belief(self, answers: list[tuple[Handshake, Handshake, str]]):
        """The belief after these (A, B, answer) triples, answer in A / B / equal.

        The runner asks for the same belief up to three times in a row (after an answer, to plan
        the next pair, for the optimum); being a function of the answers and the seed alone, the
        last one is kept and given again for the same answers."""
        from quadshake_cli.learning import Answer, fit_belief

        key = tuple(answers)
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        rng = generator(self.seed, Purpose.BELIEF, len(answers))
        coded = [Answer.from_handshakes(a, b, ANSWER_CODES[x], self.ranges) for a, b, x in answers]
        belief = fit_belief(self.settings, coded, rng)
        self._last = (key, belief)
        return belief

    def next_pair(self, belief, asked: set[frozenset], trial: int) -> tuple[int, int]:
        """Indices of the next pair of candidates (never one already asked while others remain)."""
        from quadshake_cli.learning import select_query

        rng = generator(self.seed, Purpose.QUERY, trial)
        pairs = [tuple(sorted(p)) for p in asked]
        i, j = select_query(self.settings.query, belief, self.candidate_features, pairs, rng)
        return int(i), int(j)

    def optimum(self, belief) -> tuple[Handshake, dict[str, Any]]:
        """The handshake to show in phase 2 and what the learner says about it."""
        from quadshake_cli.learning import optimum

        result = optimum(belief, self.ranges, self.candidates, mode=self.settings.optimum)
        if result.index is not None:
            handshake = self.candidates[result.index]
        else:
            p = result.parameters
            passive = p["amplitude_cm"] == 0.0 and p["frequency_hz"] == 0.0
            a = 0.0 if passive else round(p["amplitude_cm"], 1)
            f = 0.0 if passive else round(p["frequency_hz"], 2)
            handshake = Handshake(a, f, float(round(p["stiffness"])), self.ranges.duration_s)
            handshake = handshake.validated(self.ranges)
        details: dict[str, Any] = {
            "mode": self.settings.optimum,
            "model": self.settings.model,
            "expected_reward": float(result.expected_reward),
            "learned": {k: float(v) for k, v in result.parameters.items()},
        }
        if result.index is not None:
            details["candidate"] = int(result.index)
        if result.intervals is not None:
            details["interval90"] = {
                k: [float(lo), float(hi)] for k, (lo, hi) in result.intervals.items()
            }
        return handshake, details

    def summary(self, belief) -> dict[str, Any]:
        """What a belief event records: the mean direction (linear) or ideal point, the current best."""
        from quadshake_cli.learning import optimum, parameters

        best = optimum(belief, self.ranges, self.candidates, mode="candidates")
        out: dict[str, Any] = {
            "model": self.settings.model,
            "mean": [float(x) for x in np.atleast_1d(belief.mean)],
            "best_candidate": int(best.index),
            "best": {k: float(v) for k, v in best.parameters.items()},
        }
        if self.settings.model != "linear":
            ideal = parameters(belief.mean_ideal_point, self.ranges)
            out["ideal_point"] = dict(zip(PARAMETERS, (float(v) for v in ideal), strict=True))
        if self.settings.model == "ideal_point_lead":
            out["lead"] = float(belief.leads.mean())  # how much a passive robot feels like theirs
        return out

    def display(self, event: dict[str, Any]) -> list[tuple[str, str]]:
        """Rows for the operator's screen: per parameter, the belief's weight and the current best."""
        rows = []
        mean = event.get("mean", [])
        for n, name in enumerate(PARAMETERS):
            weight = (
                f"w {mean[n]:+.2f}" if n < len(mean) and self.settings.model == "linear" else ""
            )
            ideal = event.get("ideal_point", {}).get(name)
            best = event["best"][name]
            text = f"best {best:.2f} {UNITS[name]}"
            if ideal is not None:
                text += f", ideal {ideal:.2f}"
            rows.append((name, f"{weight}  {text}".strip()))
        if "lead" in event:  # ideal_point_lead: how much a passive robot feels like their own shake
            rows.append(("lead", f"λ {event['lead']:.2f}"))
        rows.append(("answers", str(event.get("answers", 0))))
        return rows
