"""Refit a finished session's training answers under another model (`session refit`)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from quadshake_cli.handshake.params import Handshake
from quadshake_cli.study.errors import StudyError
from quadshake_cli.study.learner import PARAMETERS, UNITS, StudyLearner
from quadshake_cli.study.protocol import protocol_from_mapping
from quadshake_cli.study.records import SessionRecords
from quadshake_cli.study.session import Session, handshake_from

MODELS = {
    "linear": "linear",
    "ideal-point": "ideal_point",
    "ideal_point": "ideal_point",
    "ideal-point-lead": "ideal_point_lead",
    "ideal_point_lead": "ideal_point_lead",
}


#: The parameters in words (the console and the saved refit say "amplitude", not "amplitude_cm").
WORDS = {"amplitude_cm": "amplitude", "frequency_hz": "frequency", "stiffness": "stiffness"}


@dataclass(frozen=True)
class Refit:
    """subject's training answers under `model`: the optimum, 90 % intervals (protocol units),
    and the optimum recorded during the session (None if the session had none yet).
    ranges: the protocol's ParameterRanges (intervals are reported inside them)."""

    subject: str
    model: str
    answers: int
    optimum: Handshake
    details: dict[str, Any]
    original: dict[str, Any] | None
    ranges: Any = None

    def intervals(self) -> dict[str, dict[str, Any]]:
        """Per parameter: the 90 % interval inside the protocol's range, and whether the
        posterior reached below the range — towards the passive line a = f = 0, which the
        protocol's candidates include but its active range excludes."""
        out = {}
        for name, (lo, hi) in self.details.get("interval90", {}).items():
            entry: dict[str, Any] = {"low": float(lo), "high": float(hi), "below_range": False}
            r = getattr(self.ranges, name, None) if self.ranges is not None else None
            if r is not None:
                entry["below_range"] = bool(lo < r.low)
                entry["low"] = float(min(max(lo, r.low), r.high))
                entry["high"] = float(min(max(hi, r.low), r.high))
                entry["range"] = [float(r.low), float(r.high)]
            out[name] = entry
        return out

    def as_dict(self) -> dict[str, Any]:
        """Everything `session refit --json` prints and `--save` writes (units: cm, Hz, N/m)."""
        return {
            "subject": self.subject,
            "model": self.model,
            "training_answers": self.answers,
            "optimum": self.optimum.as_dict(),
            "passive_optimum": bool(self.optimum.is_passive),
            "interval90": self.intervals(),
            "recorded_optimum": None
            if self.original is None
            else {
                "model": self.original.get("model"),
                "handshake": {k: float(self.original["handshake"][k]) for k in PARAMETERS},
            },
        }

    def describe(self) -> str:
        lines = [
            f"subject {self.subject}: {self.answers} training answers refitted with model {self.model}",
            f"optimum: {self.optimum.label()}",
        ]
        passive_note = False
        for name, entry in self.intervals().items():
            line = (
                f"  90 % credible interval of {WORDS.get(name, name)}: "
                f"{entry['low']:.2f}–{entry['high']:.2f} {UNITS[name]}"
            )
            if entry["below_range"]:
                line += " (and below the range: towards passive, a = f = 0)"
                passive_note = True
            lines.append(line)
        if passive_note:
            lines.append(
                "  (intervals are shown inside the protocol's ranges; the passive candidates "
                "have a = f = 0, outside them)"
            )
        if self.original is not None:
            h = handshake_from(self.original["handshake"])
            lines.append(f"recorded optimum ({self.original.get('model', '?')}): {h.label()}")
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
    return Refit(
        records.subject, chosen, len(answers), optimum, details, session.optimum, protocol.ranges
    )
