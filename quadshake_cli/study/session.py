"""`Session`: one subject's run, rebuilt from its events (the append-only source of truth)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from quadshake_cli.handshake.params import Handshake
from quadshake_cli.records.schema import PHASES, SCHEMA_VERSION
from quadshake_cli.records.schema import STATUSES as STATUSES  # the summary's status values
from quadshake_cli.study.errors import CorruptRecords


def training_id(n: int) -> str:
    return f"T{n:02d}"


def validation_id(n: int) -> str:
    return f"V{n:02d}"


OPTIMIZED_ID = "OPT"


def handshake_from(values: dict[str, float]) -> Handshake:
    return Handshake(
        float(values["amplitude_cm"]),
        float(values["frequency_hz"]),
        float(values["stiffness"]),
        float(values.get("duration_s", 3.0)),
    )


@dataclass
class Trial:
    """One question to the subject: a pair (training, validation) or the optimized handshake."""

    id: str
    phase: str
    handshakes: dict[str, Handshake]  # slot ("A", "B" or "O") → handshake
    plan: dict[str, Any]
    performances: list[dict[str, Any]] = field(default_factory=list)
    answer: str | None = None  # "A", "B", "equal", or a rating label

    def performed_slots(self) -> set[str]:
        return {p["slot"] for p in self.performances}


@dataclass
class Session:
    """What the events say: metadata, candidates, trials in order, beliefs, optimum, status."""

    started: dict[str, Any]
    trials: dict[str, Trial] = field(default_factory=dict)
    beliefs: list[dict[str, Any]] = field(default_factory=list)
    optimum: dict[str, Any] | None = None
    status: str = "running"
    interruptions: list[dict[str, Any]] = field(default_factory=list)
    resumes: list[dict[str, Any]] = field(default_factory=list)
    #: a training answer (or undo) whose belief update was never recorded (a crash in between)
    belief_pending: bool = False
    #: resumes that changed the backend, robot or responder (allowed by the operator)
    setup_changes: list[dict[str, Any]] = field(default_factory=list)
    #: some of the session ran on the simulator / was answered by a virtual subject
    any_simulated: bool = False
    any_virtual: bool = False

    @property
    def subject(self) -> str:
        return self.started["subject"]

    @property
    def seed(self) -> int:
        return int(self.started["seed"])

    @property
    def candidates(self) -> list[Handshake]:
        return [handshake_from(c) for c in self.started["candidates"]]

    def phase_trials(self, phase: str) -> list[Trial]:
        return [t for t in self.trials.values() if t.phase == phase]

    def answered(self, phase: str) -> list[Trial]:
        return [t for t in self.phase_trials(phase) if t.answer is not None]

    @property
    def setup(self) -> dict[str, Any]:
        """The backend, robot and responder the session runs with now (the start's, or those of
        the last resume that changed them)."""
        current = started_setup(self.started)
        for event in self.resumes:
            current.update({k: v for k, v in (event.get("setup") or {}).items() if v is not None})
        return current

    @classmethod
    def from_events(cls, events: list[dict[str, Any]]) -> Session:
        """Rebuild the session; CorruptRecords (one line, naming the event) if the log is not a
        session's: no 'started' first, an event for an unknown trial, a missing field."""
        if not events or events[0].get("type") != "started":
            raise CorruptRecords(
                "events.jsonl does not begin with a complete 'started' event (empty or torn); "
                "the records were left untouched"
            )
        try:
            session = cls(started=events[0])
            session.subject  # noqa: B018  the fields every reader needs
            session.seed  # noqa: B018
            session.any_simulated = events[0]["backend"] == "sim" or bool(events[0]["simulated"])
            session.any_virtual = events[0]["responder"] == "VirtualSubject"
        except (KeyError, TypeError, ValueError) as exc:
            raise CorruptRecords(
                f"the 'started' event of events.jsonl lacks or garbles {exc}; left untouched"
            ) from None
        for number, event in enumerate(events[1:], 2):
            try:
                session.apply(event)
            except KeyError as exc:
                raise CorruptRecords(
                    f"event {number} of events.jsonl ({event.get('type')!r}) names an unknown "
                    f"trial or lacks the field {exc}; the records were left untouched"
                ) from None
            except (TypeError, ValueError, AttributeError) as exc:
                raise CorruptRecords(
                    f"event {number} of events.jsonl ({event.get('type')!r}) is malformed "
                    f"({exc}); the records were left untouched"
                ) from None
        return session

    def apply(self, event: dict[str, Any]) -> None:
        """Take one more event into account (the same as rebuilding from all of them)."""
        kind = event["type"]
        if kind == "planned":
            self.trials[event["trial"]] = Trial(
                id=event["trial"],
                phase=event["phase"],
                handshakes={s: handshake_from(v) for s, v in event["handshakes"].items()},
                plan=event,
            )
        elif kind == "performed":
            self.trials[event["trial"]].performances.append(event)
        elif kind == "answered":
            trial = self.trials[event["trial"]]
            trial.answer = event["answer"]
            self.belief_pending = self.belief_pending or trial.phase == "training"
        elif kind == "undone":
            trial = self.trials[event["trial"]]
            trial.answer = None
            self.belief_pending = self.belief_pending or trial.phase == "training"
        elif kind == "belief":
            self.beliefs.append(event)
            self.belief_pending = False
        elif kind == "optimum":
            self.optimum = event
        elif kind == "interrupted":
            self.status = "interrupted"
            self.interruptions.append(event)
        elif kind == "resumed":
            self.status = "running"
            self.resumes.append(event)
            if event.get("changes"):
                self.setup_changes.append({"t": event.get("t"), **event["changes"]})
            self.any_simulated = self.any_simulated or event.get("backend") == "sim"
            responder = (event.get("setup") or {}).get("responder") or ""
            self.any_virtual = self.any_virtual or responder.startswith("virtual")
        elif kind == "completed":
            self.status = "complete"

    def summary(self) -> dict[str, Any]:
        """The session.yaml content: everything the analysis needs, in reading order (its schema:
        docs/records.md, version records.schema.SCHEMA_VERSION)."""
        s = self.started
        trials = []
        for t in self.trials.values():
            trials.append(
                {
                    "trial": t.id,
                    "phase": t.phase,
                    "answer": t.answer,
                    "handshakes": {slot: h.as_dict() for slot, h in t.handshakes.items()},
                    **{
                        k: t.plan[k]
                        for k in ("candidates", "alternative", "optimized_slot")
                        if k in t.plan
                    },
                    "recordings": [
                        {
                            "slot": p["slot"],
                            "csv": p["csv"],
                            "grasp_s": p.get("grasp_s"),
                            "replay": p.get("replay", 0),
                        }
                        for p in t.performances
                    ],
                }
            )
        validation = [t for t in self.phase_trials("validation") if t.answer is not None]
        wins = sum(1 for t in validation if t.answer == t.plan.get("optimized_slot"))
        opt = self.phase_trials("optimized")
        return {
            "schema_version": SCHEMA_VERSION,
            "subject": self.subject,
            "status": self.status,
            "pilot": bool(s["pilot"] or self.any_virtual),
            "simulated": bool(s["simulated"] or self.any_simulated),
            "responder": s["responder"],
            "backend": s["backend"],
            "seed": self.seed,
            "tool_version": s["tool_version"],
            "started_at": s["t"],
            "metadata": s["metadata"],
            "protocol_sha256": s["protocol_sha256"],
            "protocol": s["protocol"],
            "candidates": s["candidates"],
            "answers": {phase: len(self.answered(phase)) for phase in PHASES},
            "trials": trials,
            "beliefs": [{k: v for k, v in b.items() if k not in ("type",)} for b in self.beliefs],
            "optimum": None
            if self.optimum is None
            else {k: v for k, v in self.optimum.items() if k != "type"},
            "rating": opt[0].answer if opt else None,
            "validation": {"pairs": len(validation), "optimized_wins": wins},
            "interruptions": [
                {k: v for k, v in e.items() if k != "type"} for e in self.interruptions
            ],
            "resumes": [{k: v for k, v in e.items() if k != "type"} for e in self.resumes],
            "setup_changes": list(self.setup_changes),
        }


def started_setup(started: dict[str, Any]) -> dict[str, Any]:
    """backend, robot ("sim" or "IP:PORT"; None if an older record does not say) and responder
    ("keyboard", "virtual subject SEED") of a 'started' event."""
    if isinstance(started.get("setup"), dict):
        return dict(started["setup"])
    virtual = (started.get("metadata") or {}).get("virtual_subject") or {}
    responder = (
        f"virtual subject {virtual.get('seed')}"
        if started.get("responder") == "VirtualSubject"
        else "keyboard"
    )
    robot = "sim" if started.get("backend") == "sim" else None
    return {"backend": started.get("backend"), "robot": robot, "responder": responder}
