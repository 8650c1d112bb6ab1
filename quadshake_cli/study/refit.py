"""Refit a finished session's training answers under another model (`session refit`)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from quadshake_cli.handshake.params import Handshake
from quadshake_cli.study.errors import StudyError
from quadshake_cli.study.learner import PARAMETERS, UNITS, StudyLearner
from quadshake_cli.study.protocol import protocol_from_mapping
from quadshake_cli.study.records import SessionRecords
from quadshake_cli.study.session import Session

MODELS = {
    "linear": "linear",
    "ideal-point": "ideal_point",
    "ideal_point": "ideal_point",
    "ideal-point-lead": "ideal_point_lead",
    "ideal_point_lead": "ideal_point_lead",
}


@dataclass(frozen=True)
class Refit:
    subject: str
    model: str
    answers: int
    optimum: Handshake
    details: dict[str, Any]
    original: dict[str, Any] | None

    def describe(self) -> str:
        lines = [
            f"subject {self.subject}: {self.answers} training answers refitted with model {self.model}",
            f"optimum: {self.optimum.label()}",
        ]
        for name, (lo, hi) in self.details.get("interval90", {}).items():
            lines.append(f"  90 % credible interval of {name}: {lo:.2f}–{hi:.2f} {UNITS[name]}")
        if self.original is not None:
            h = self.original["handshake"]
            lines.append(
                "recorded optimum ("
                + self.original.get("model", "?")
                + "): "
                + ", ".join(f"{name} {h[name]:g}" for name in PARAMETERS)
            )
        return "\n".join(lines)


def refit_session(records: SessionRecords, model: str) -> Refit:
    """The optimum of the session's training answers under `model` (linear or ideal-point)."""
    if model not in MODELS:
        raise StudyError(f"--model {model!r}: choose linear, ideal-point or ideal-point-lead")
    session = Session.from_events(records.events())
    protocol = protocol_from_mapping(session.started["protocol"], source=str(records.path))
    settings = protocol.learner_settings()
    chosen = MODELS[model]
    settings = replace(
        settings, model=chosen, optimum="candidates" if chosen == "linear" else "continuous"
    )
    learner = StudyLearner(settings, protocol.ranges, session.candidates, session.seed)
    answers = [
        (t.handshakes["A"], t.handshakes["B"], t.answer) for t in session.answered("training")
    ]
    if not answers:
        raise StudyError(f"subject {records.subject} has no training answers to refit")
    optimum, details = learner.optimum(learner.belief(answers))
    return Refit(records.subject, chosen, len(answers), optimum, details, session.optimum)
