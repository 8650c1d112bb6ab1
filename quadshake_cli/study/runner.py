"""The session runner: the three phases on any `Robot`, with records that survive anything.

Start and resume are the same loop: the events say what has happened; the runner does what has not.
Every random choice comes from a Generator seeded by (subject seed, purpose, trial), so a resumed
session makes the same choices the uninterrupted one would have made.
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from quadshake_cli import __version__
from quadshake_cli.hal.robot import GraspTimeout, Robot
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.study.candidates import make_candidates, validation_alternatives
from quadshake_cli.study.errors import InterruptedSession, ResumeMismatch, StudyError
from quadshake_cli.study.learner import StudyLearner
from quadshake_cli.study.protocol import Protocol as StudyProtocol
from quadshake_cli.study.protocol import protocol_from_mapping
from quadshake_cli.study.records import SessionRecords
from quadshake_cli.study.responders import (
    COMMAND_KEYS,
    PAIR_KEYS,
    RATING_KEYS,
    KeyboardResponder,
    Question,
    Responder,
    VirtualSubject,
)
from quadshake_cli.study.session import (
    OPTIMIZED_ID,
    Session,
    Trial,
    handshake_from,
    training_id,
    validation_id,
)

# Purposes mixed into the seed of every Generator (never reuse one for two jobs).
SEED_CANDIDATES, SEED_ORDER, SEED_VALIDATION = 1, 2, 3


def now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="milliseconds")


def responder_identity(responder: Responder | None) -> str:
    """Who answers, as recorded: "keyboard", "virtual subject SEED" (or the class name)."""
    if isinstance(responder, VirtualSubject):
        return f"virtual subject {responder.seed}"
    if isinstance(responder, KeyboardResponder):
        return "keyboard"
    return type(responder).__name__ if responder is not None else "none"


@dataclass
class Status:
    """What the operator's screen shows; the runner updates it and calls the view."""

    subject: str
    records: str
    pilot: bool
    backend: str
    phase: str = "preparing"
    trial: str = ""
    index: int = 0
    total: int = 0
    slot: str = ""
    handshake: str = ""
    robot_state: str = ""
    belief: list[tuple[str, str]] = field(default_factory=list)
    last_answer: str = ""
    keys: str = ""
    message: str = ""


class SessionView(Protocol):
    def update(self, status: Status) -> None: ...


class NullView:
    def update(self, status: Status) -> None:
        pass


RobotFactory = Callable[[], Robot]


class SessionRunner:
    """Runs (or continues) one subject's session.

    records: the subject's folder; make_robot: builds the backend's Robot; responder: who answers;
    view: the screen. make_robot and responder may be given after `resume()` (which reads the
    protocol snapshot they may depend on), but before `run()`.
    """

    def __init__(
        self,
        records: SessionRecords,
        make_robot: RobotFactory | None = None,
        responder: Responder | None = None,
        view: SessionView | None = None,
    ) -> None:
        self.records = records
        self.make_robot = make_robot
        self.responder = responder
        self.view = view or NullView()
        self.session: Session | None = None
        self.protocol: StudyProtocol | None = None
        self.learner: StudyLearner | None = None
        self.status: Status | None = None
        #: one-line notes for the operator: repairs made on resume, stale folders set aside
        self.notices: list[str] = []

    # --- creating and loading ---------------------------------------------------------------
    def start(
        self,
        protocol: StudyProtocol,
        seed: int,
        backend: str,
        metadata: dict[str, Any],
        simulated: bool,
        pilot: bool = False,
        robot: str | None = None,
    ) -> None:
        """Create the subject's records (refusing an existing subject) and record the start.

        robot: "IP:PORT" of a Go1 (None: "sim" on the simulator). The folder appears complete
        with its first event or not at all (SessionRecords.create)."""
        rng = np.random.default_rng([seed, SEED_CANDIDATES])
        candidates = make_candidates(protocol, rng)
        setup = {
            "backend": backend,
            "robot": robot or ("sim" if backend == "sim" else None),
            "responder": responder_identity(self.responder),
        }
        self.records.create(
            {
                "type": "started",
                "t": now(),
                "subject": self.records.subject,
                "seed": seed,
                "backend": backend,
                "pilot": bool(getattr(self.responder, "pilot", False) or pilot),
                "simulated": simulated,
                "responder": type(self.responder).__name__ if self.responder else "none",
                "setup": setup,
                "tool_version": __version__,
                "metadata": metadata,
                "protocol_sha256": protocol.sha256,
                "protocol": protocol.mapping,
                "candidates": [c.as_dict() for c in candidates],
            }
        )
        self.notices.extend(self.records.notes)
        self._load()
        self.records.write_summary(self.session.summary())

    def open(self) -> None:
        """Read a session's records without changing them (before anything is validated): the
        session, its protocol snapshot, and notices of what a resume will repair."""
        self.records.require()
        self.records.check_summary()  # a corrupted summary stops here, untouched
        self._load()
        assert self.session is not None
        why = self.records.summary_disagreement()
        if why is not None:
            self.notices.append(f"{why}; session.yaml is rebuilt from events.jsonl")

    def resume(self, backend: str, robot: str | None = None, allow_change: bool = False) -> None:
        """Continue a session from its events; its protocol is the snapshot taken at the start.

        robot: "IP:PORT" of a Go1 (None: "sim" on the simulator). A backend, robot or responder
        (self.responder, if set) other than the session's is refused (ResumeMismatch) unless
        allow_change; then the change is recorded in the 'resumed' event and the summary.
        Refusals change nothing; the first write seals a torn tail of the log (seal_tail)."""
        if self.session is None:
            self.open()
        assert self.session is not None
        if self.session.status == "complete":
            if self.records.summary_disagreement() is not None:
                self.records.write_summary(self.session.summary())  # a crash after 'completed'
            raise StudyError(
                f"subject {self.records.subject} is already complete; nothing to resume"
            )
        setup = {
            "backend": backend,
            "robot": robot or ("sim" if backend == "sim" else None),
            "responder": responder_identity(self.responder) if self.responder else None,
        }
        current = self.session.setup
        changes = {
            key: [current.get(key), value]
            for key, value in setup.items()
            if value is not None and current.get(key) is not None and current[key] != value
        }
        if changes and not allow_change:
            said = "; ".join(f"{k} {old} → {new}" for k, (old, new) in changes.items())
            raise ResumeMismatch(
                f"subject {self.records.subject} was run with another setup ({said}); resume "
                "with the same backend, robot and responder, or give --allow-setup-change "
                "(the change is recorded and flagged in the analysis)"
            )
        self.records.seal_tail()
        self.notices.extend(self.records.notes)
        self._catch_up_belief()
        event: dict[str, Any] = {"type": "resumed", "backend": backend, "setup": setup}
        if changes:
            event["changes"] = changes
        self._event(event)

    def _catch_up_belief(self) -> None:
        """Record the belief update a crash cut off after a training answer (or undo)."""
        if self.session is not None and self.session.belief_pending:
            answers = self._training_answers()
            belief = self.learner.belief(answers)
            self._event(
                {
                    "type": "belief",
                    "answers": len(answers),
                    "rebuilt": True,
                    **self.learner.summary(belief),
                }
            )
            self.notices.append(
                f"the belief after {len(answers)} training answer(s) was missing (a crash); "
                "it was recomputed from the recorded answers"
            )

    def _load(self) -> None:
        self.session = Session.from_events(self.records.events())
        started = self.session.started
        self.protocol = protocol_from_mapping(
            started["protocol"],
            source=f"{self.records.path}/session.yaml (protocol snapshot)",
            sha256=started["protocol_sha256"],
        )
        self.learner = StudyLearner(
            self.protocol.learner_settings(),
            self.protocol.ranges,
            self.session.candidates,
            self.session.seed,
        )
        self.status = Status(
            subject=self.session.subject,
            records=str(self.records.path),
            pilot=bool(started["pilot"] or started["simulated"]),
            backend=started["backend"],
        )

    def _event(self, event: dict[str, Any]) -> None:
        """Record an event (fsync'd), apply it, and rewrite the summary."""
        event = {**event, "t": now()}
        self.records.append(event)
        self.session.apply(event)
        self.records.write_summary(self.session.summary())

    def _show(self, **changes: Any) -> None:
        assert self.status is not None
        for key, value in changes.items():
            setattr(self.status, key, value)
        self.view.update(self.status)

    # --- the run ----------------------------------------------------------------------------
    def run(self) -> Session:
        """All three phases; on q / Ctrl-C / a robot fault the robot is made safe and the session
        is saved as interrupted (InterruptedSession or the fault is raised)."""
        if self.session is None or self.make_robot is None or self.responder is None:
            raise RuntimeError("start() or resume(), a robot factory and a responder come first")
        robot = self.make_robot()
        try:
            with robot:
                self._show(phase="preparing", robot_state="stand → sit → paw", message="")
                robot.prepare()
                self._training(robot)
                self._optimized(robot)
                self._validation(robot)
                robot.relax()
        except InterruptedSession:
            self._interrupted(robot, "operator stop")
            raise
        except KeyboardInterrupt:
            self._interrupted(robot, "Ctrl-C")
            raise InterruptedSession(
                f"interrupted (Ctrl-C); records saved in {self.records.path}; "
                f"continue with `quadshake session resume --subject {self.records.subject}`"
            ) from None
        except BaseException as exc:
            self._interrupted(robot, f"{type(exc).__name__}: {exc}")
            raise
        self._event({"type": "completed"})
        self._show(phase="complete", robot_state="relaxed", message="session complete", keys="")
        return self.session

    def _interrupted(self, robot: Robot, reason: str) -> None:
        try:
            robot.stop()
        finally:
            self._event({"type": "interrupted", "reason": reason})
            self._show(robot_state="damped", message=f"interrupted: {reason}", keys="")

    # --- phase 1 ----------------------------------------------------------------------------
    def _training(self, robot: Robot) -> None:
        assert self.protocol is not None and self.learner is not None
        total = self.protocol.training_pairs
        n = 1
        self._show_belief()
        while n <= total:
            trial_id = training_id(n)
            trial = self.session.trials.get(trial_id) or self._plan_training(n)
            if trial.answer is not None:
                n += 1
                continue
            self._show(phase="training", trial=trial_id, index=n, total=total)
            answer = self._ask_pair(robot, trial, can_undo=n > 1)
            if answer == "undo":
                previous = training_id(n - 1)
                self._event({"type": "undone", "trial": previous})
                self._after_training_answer()
                self._show(last_answer=f"{previous}: undone, asking again")
                n -= 1
                continue
            self._event({"type": "answered", "trial": trial_id, "answer": answer})
            self._after_training_answer()
            self._show(last_answer=f"{trial_id}: {answer}")
            n += 1

    def _plan_training(self, n: int) -> Trial:
        assert self.learner is not None and self.protocol is not None
        asked = {frozenset(t.plan["candidates"]) for t in self.session.phase_trials("training")}
        belief = self.learner.belief(self._training_answers())
        i, j = self.learner.next_pair(belief, asked, n)
        if (
            self.protocol.counterbalance
            and np.random.default_rng([self.session.seed, SEED_ORDER, n]).random() < 0.5
        ):
            i, j = j, i
        cands = self.session.candidates
        self._event(
            {
                "type": "planned",
                "trial": training_id(n),
                "phase": "training",
                "candidates": [int(i), int(j)],
                "handshakes": {"A": cands[i].as_dict(), "B": cands[j].as_dict()},
            }
        )
        return self.session.trials[training_id(n)]

    def _training_answers(self) -> list[tuple[Handshake, Handshake, str]]:
        return [
            (t.handshakes["A"], t.handshakes["B"], t.answer)
            for t in self.session.answered("training")
        ]

    def _after_training_answer(self) -> None:
        assert self.learner is not None
        answers = self._training_answers()
        belief = self.learner.belief(answers)
        self._event({"type": "belief", "answers": len(answers), **self.learner.summary(belief)})
        self._show_belief()

    def _show_belief(self) -> None:
        assert self.learner is not None
        if self.session.beliefs:
            rows = self.learner.display(self.session.beliefs[-1])
        else:
            rows = [("belief", "prior (no answers yet)")]
        self._show(belief=rows)

    # --- phase 2 ----------------------------------------------------------------------------
    def _optimized(self, robot: Robot) -> None:
        assert self.learner is not None
        trial = self.session.trials.get(OPTIMIZED_ID)
        if trial is None:
            if self.session.optimum is None:  # else a crash came between optimum and its plan
                belief = self.learner.belief(self._training_answers())
                optimum, details = self.learner.optimum(belief)
                self._event({"type": "optimum", "handshake": optimum.as_dict(), **details})
            optimum = handshake_from(self.session.optimum["handshake"])
            self._event(
                {
                    "type": "planned",
                    "trial": OPTIMIZED_ID,
                    "phase": "optimized",
                    "handshakes": {"O": optimum.as_dict()},
                }
            )
            trial = self.session.trials[OPTIMIZED_ID]
        if trial.answer is not None:
            return
        self._show(phase="optimized", trial=OPTIMIZED_ID, index=1, total=1)
        while True:
            self._perform_missing(robot, trial)
            key = self._ask(Question("rating", trial.id, "optimized", trial.handshakes))
            if key in RATING_KEYS:
                rating = RATING_KEYS[key]
                self._event({"type": "answered", "trial": trial.id, "answer": rating})
                self._show(last_answer=f"optimized: {rating}")
                return
            if key == "r":
                self._replay(robot, trial)
            elif key == "u":
                self._show(
                    message="nothing to undo here: the rating is the first answer of phase 2"
                )

    # --- phase 3 ----------------------------------------------------------------------------
    def _validation(self, robot: Robot) -> None:
        assert self.protocol is not None
        if len(self.session.phase_trials("validation")) < self.protocol.validation_pairs:
            self._plan_validation()  # all of them, or those a crash left unplanned
        trials = self.session.phase_trials("validation")
        n = 0
        while n < len(trials):
            trial = self.session.trials[trials[n].id]
            if trial.answer is not None:
                n += 1
                continue
            self._show(phase="validation", trial=trial.id, index=n + 1, total=len(trials))
            answer = self._ask_pair(robot, trial, can_undo=n > 0)
            if answer == "undo":
                previous = trials[n - 1].id
                self._event({"type": "undone", "trial": previous})
                self._show(last_answer=f"{previous}: undone, asking again")
                n -= 1
                continue
            self._event({"type": "answered", "trial": trial.id, "answer": answer})
            won = answer == trial.plan["optimized_slot"]
            self._show(last_answer=f"{trial.id}: {answer} ({'optimized' if won else 'perturbed'})")
            n += 1

    def _plan_validation(self) -> None:
        """Plan the validation pairs not planned yet: the whole plan is drawn again from the same
        seeded Generator, so the pairs already planned come out the same and are skipped."""
        assert self.protocol is not None
        optimum = self.session.trials[OPTIMIZED_ID].handshakes["O"]
        rng = np.random.default_rng([self.session.seed, SEED_VALIDATION])
        alternatives = validation_alternatives(optimum, self.protocol)
        order = rng.permutation(len(alternatives))[: self.protocol.validation_pairs]
        for n, index in enumerate(order, 1):
            alt = alternatives[int(index)]
            first = bool(rng.random() < 0.5)
            if validation_id(n) in self.session.trials:
                continue
            slots = (
                {"A": optimum, "B": alt.handshake} if first else {"A": alt.handshake, "B": optimum}
            )
            self._event(
                {
                    "type": "planned",
                    "trial": validation_id(n),
                    "phase": "validation",
                    "optimized_slot": "A" if first else "B",
                    "alternative": alt.as_dict(),
                    "handshakes": {s: h.as_dict() for s, h in slots.items()},
                }
            )

    # --- asking and performing --------------------------------------------------------------
    def _ask_pair(self, robot: Robot, trial: Trial, can_undo: bool) -> str:
        """Perform what is missing, then ask until a/b/= or undo; handles r, p, q."""
        while True:
            self._perform_missing(robot, trial)
            key = self._ask(Question("pair", trial.id, trial.phase, trial.handshakes))
            if key in PAIR_KEYS:
                return PAIR_KEYS[key]
            if key == "r":
                self._replay(robot, trial)
            elif key == "u":
                if can_undo:
                    return "undo"
                self._show(message="nothing to undo: this is the first question of the phase")

    def _ask(self, question: Question) -> str:
        keys = "  ".join(f"[{k}] {v}" for k, v in question.keys.items())
        asked = " · ".join(f"{slot}: {h.label()}" for slot, h in question.handshakes.items())
        self._show(keys=keys, robot_state="waiting for the answer", slot="", handshake=asked)
        while True:
            key = self.responder.respond(question)
            if key == "p":
                self._show(
                    robot_state="paused at the waiting pose",
                    message="paused: any key resumes, q stops",
                )
                key = self.responder.respond(Question("pause", question.trial, question.phase, {}))
                self._show(message="")
                if key != "q":
                    continue
            if key == "q":
                raise InterruptedSession(
                    f"stopped by the operator; records saved in {self.records.path}; continue with "
                    f"`quadshake session resume --subject {self.records.subject}`"
                )
            if key in question.keys:
                return key

    def _perform_missing(self, robot: Robot, trial: Trial) -> None:
        trial = self.session.trials[trial.id]  # the events are newer than any Trial held
        done = trial.performed_slots()
        for slot in trial.handshakes:
            if slot not in done:
                self._perform(robot, trial, slot, replay=0)

    def _replay(self, robot: Robot, trial: Trial) -> None:
        trial = self.session.trials[trial.id]
        replays = max((p.get("replay", 0) for p in trial.performances), default=0) + 1
        for slot in trial.handshakes:
            self._perform(robot, trial, slot, replay=replays)

    def _perform(self, robot: Robot, trial: Trial, slot: str, replay: int) -> None:
        handshake = trial.handshakes[slot]
        name = trial.id if slot == "O" else f"{trial.id}{slot}"
        self._show(slot=slot, handshake=handshake.label(), robot_state="waiting for a grasp")

        def on_state(state: str) -> None:
            labels = {
                "waiting": "waiting for a grasp",
                "shaking": "shaking",
                "returning": "returning",
            }
            self._show(robot_state=labels.get(state, state))

        timeouts = 0
        while True:
            try:
                recording = robot.perform(handshake, on_state=on_state)
                break
            except GraspTimeout as exc:
                timeouts += 1
                if isinstance(self.responder, VirtualSubject) and timeouts >= 3:
                    raise  # nobody is there to try again: a simulated hand that never grasps
                self._show(message=f"{exc} — [any key] try again, [q] stop")
                key = self.responder.respond(Question("pause", trial.id, trial.phase, {}))
                if key == "q":
                    raise InterruptedSession(
                        f"stopped after a grasp timeout; records saved in {self.records.path}"
                    ) from None
        path = self.records.save_recording(name, recording)
        self._event(
            {
                "type": "performed",
                "trial": trial.id,
                "slot": slot,
                "replay": replay,
                "csv": self.records.relative(path),
                "grasp_s": recording.grasp_s,
                "handshake": handshake.as_dict(),
            }
        )
        self._show(robot_state="back at the waiting pose", message="")


__all__ = ["COMMAND_KEYS", "NullView", "SessionRunner", "SessionView", "Status"]
