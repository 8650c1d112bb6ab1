"""The session runner: the three phases on any `Robot`, with records that survive anything.

Start and resume are the same loop: the events say what has happened; the runner does what has not.
Every random choice comes from a Generator seeded by (subject seed, purpose, trial), so a resumed
session makes the same choices the uninterrupted one would have made.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from quadshake_cli import __version__
from quadshake_cli.hal.robot import GraspTimeout, Robot, RobotFault
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.seeds import Purpose, generator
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
    #: a key typed while the robot moved, kept for the next question (shown as pending)
    pending: str = ""
    #: the handshake being performed is a replay (1, 2, …) of the pair; 0: its first time
    replay: int = 0
    #: validation answers are shown without saying which side was the optimum
    blind: bool = False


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
        self._screen_lock = threading.Lock()  # the key reader thread updates the screen too
        self._performed_now: set[str] = set()  # trials performed in this run (not before a resume)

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
        rng = generator(seed, Purpose.CANDIDATES)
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
        with self._screen_lock:
            for key, value in changes.items():
                setattr(self.status, key, value)
            self.view.update(self.status)

    def resume_hint(self) -> str:
        """The command that continues this subject, with the sessions folder when not the default."""
        folder = self.records.path.parent
        where = "" if folder == Path("sessions") else f" --sessions-dir {folder}"
        return f"quadshake session resume {self.records.subject}{where}"

    # --- the run ----------------------------------------------------------------------------
    def run(self) -> Session:
        """All three phases; on q / Ctrl-C / a robot fault the robot is made safe and the session
        is saved as interrupted (InterruptedSession or the fault is raised)."""
        if self.session is None or self.make_robot is None or self.responder is None:
            raise RuntimeError("start() or resume(), a robot factory and a responder come first")
        robot = self.make_robot()
        try:
            with robot:
                self._show(
                    phase="preparing",
                    robot_state="standing up, sitting, raising the paw",
                    message="",
                )
                self._show_resume_context()
                try:
                    with self._moving(robot):
                        robot.prepare()
                except RobotFault:
                    self._check_stop()  # q while it stood up: an operator stop, not a fault
                    raise
                self._check_stop()
                self._training(robot)
                self._optimized(robot)
                self._validation(robot)
                robot.relax()
        except InterruptedSession as exc:
            self._interrupted(robot, getattr(exc, "reason", "operator stop"))
            raise
        except KeyboardInterrupt:
            self._interrupted(robot, "Ctrl-C")
            raise InterruptedSession(
                f"interrupted (Ctrl-C); records saved in {self.records.path}; "
                f"continue with `{self.resume_hint()}`"
            ) from None
        except BaseException as exc:
            self._interrupted(robot, f"{type(exc).__name__}: {exc}")
            raise
        self._event({"type": "completed"})
        self._show(phase="complete", robot_state="relaxed", message="session complete", keys="")
        return self.session

    def _show_resume_context(self) -> None:
        """After a resume: the last answer given before the interruption, and that it was one."""
        if not self.session.resumes:
            return
        answered = [t for t in self.session.trials.values() if t.answer is not None]
        last = answered[-1] if answered else None
        self._show(
            last_answer=f"{last.id}: {_answer_words(last.answer)} (before the interruption)"
            if last
            else "none before the interruption",
            message="resumed after an interruption",
        )

    def _interrupted(self, robot: Robot, reason: str) -> None:
        try:
            robot.stop()
        finally:
            self._event({"type": "interrupted", "reason": reason})
            self._show(
                robot_state="stopped, legs damped",
                message=f"interrupted ({reason}); continue with `{self.resume_hint()}`",
                keys="",
                pending="",
            )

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
                self._show(last_answer=f"{previous}: undone, asking it again")
                n -= 1
                continue
            self._event({"type": "answered", "trial": trial_id, "answer": answer})
            self._after_training_answer()
            self._show(last_answer=f"{trial_id}: {_answer_words(answer)}")
            n += 1

    def _plan_training(self, n: int) -> Trial:
        assert self.learner is not None and self.protocol is not None
        asked = {frozenset(t.plan["candidates"]) for t in self.session.phase_trials("training")}
        belief = self.learner.belief(self._training_answers())
        i, j = self.learner.next_pair(belief, asked, n)
        if (
            self.protocol.counterbalance
            and generator(self.session.seed, Purpose.TRAINING_ORDER, n).random() < 0.5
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
            question = Question("rating", trial.id, "optimized", trial.handshakes, can_undo=False)
            key = self._ask(question)
            if key in RATING_KEYS:
                rating = RATING_KEYS[key]
                self._event({"type": "answered", "trial": trial.id, "answer": rating})
                self._show(last_answer=f"{trial.id} (optimized handshake): {rating}")
                return
            if key == "r":
                self._replay(robot, trial)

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
            blind = self.protocol.blind_validation
            self._show(
                phase="validation",
                trial=trial.id,
                index=n + 1,
                total=len(trials),
                blind=blind,
                slot="",
                handshake="",
            )
            answer = self._ask_pair(robot, trial, can_undo=n > 0)
            if answer == "undo":
                previous = trials[n - 1].id
                self._event({"type": "undone", "trial": previous})
                self._show(last_answer=f"{previous}: undone, asking it again")
                n -= 1
                continue
            self._event({"type": "answered", "trial": trial.id, "answer": answer})
            won = answer == trial.plan["optimized_slot"]
            side = "" if blind else f" ({'the optimum' if won else 'the perturbed one'})"
            self._show(last_answer=f"{trial.id}: {_answer_words(answer)}{side}")
            n += 1
        self._show(blind=False)

    def _plan_validation(self) -> None:
        """Plan the validation pairs not planned yet: the whole plan is drawn again from the same
        seeded Generator, so the pairs already planned come out the same and are skipped."""
        assert self.protocol is not None
        optimum = self.session.trials[OPTIMIZED_ID].handshakes["O"]
        rng = generator(self.session.seed, Purpose.VALIDATION)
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
            question = Question("pair", trial.id, trial.phase, trial.handshakes, can_undo=can_undo)
            key = self._ask(question)
            if key in PAIR_KEYS:
                return PAIR_KEYS[key]
            if key == "r":
                self._replay(robot, trial)
            elif key == "u":
                return "undo"

    def _ask(self, question: Question) -> str:
        """The first key that answers `question` (a wrong key is refused on screen); p pauses
        until a key, q raises InterruptedSession."""
        keys = question.key_help()
        trial = self.session.trials.get(question.trial)
        before = bool(trial and trial.performances and question.trial not in self._performed_now)
        self._show(
            keys=keys,
            robot_state="still at the waiting pose, waiting for the answer",
            slot="",
            handshake=self._asked(question),
            replay=0,
            message="these handshakes were performed before the interruption: [r] replays them "
            "if the subject does not remember them"
            if before
            else "",
        )
        while True:
            key = self.responder.respond(question)
            self._show(pending="")
            if key == "p":
                key = self._pause(question.trial, question.phase)
                self._show(robot_state="still at the waiting pose, waiting for the answer")
                if key != "q":
                    continue
            if key == "q":
                raise InterruptedSession(
                    f"stopped by the operator; records saved in {self.records.path}; continue with "
                    f"`{self.resume_hint()}`"
                )
            if key in question.keys:
                self._show(message="")
                return key
            self._show(message=f"'{key}' is not a key here, nothing was recorded; keys: {keys}")

    def _asked(self, question: Question) -> str:
        """The pair or the handshake in the question, in the screen's words (blind: no values)."""
        if self.status is not None and self.status.blind and question.phase == "validation":
            return "A and B (values hidden: blind validation)"
        return " · ".join(f"{slot}: {h.label()}" for slot, h in question.handshakes.items())

    def _pause(self, trial: str, phase: str) -> str:
        """Hold at the waiting pose until a key; returns that key (q: the caller stops)."""
        self._show(
            robot_state="paused at the waiting pose",
            message="paused: any key continues, q stops",
            pending="",
        )
        key = self.responder.respond(Question("pause", trial, phase, {}))
        self._show(message="")
        return key

    # --- keys typed while the robot moves ----------------------------------------------------
    def _moving(self, robot: Robot):
        """While the robot moves, q stops it at once (the responder's key reader calls stop())."""
        watch = getattr(self.responder, "watch", None)
        if watch is None:
            return contextlib.nullcontext()
        return watch(robot.stop, self._typed_while_moving)

    def _typed_while_moving(self, key: str) -> bool:
        """Show a key typed during a motion (reader thread); True keeps it for the next question."""
        assert self.status is not None
        trial = self.status.trial or "the first question"
        if key == "q":
            self._show(message="q: stopping now — the legs are damped", pending="")
            return False
        if key == "p":
            self._show(message="p: the robot pauses at the waiting pose when this handshake ends")
            return False
        kind = "rating" if self.status.phase == "optimized" else "pair"
        question = Question(kind, trial, self.status.phase, {}, can_undo=True)
        if key.lower() in question.keys:
            word = question.keys[key.lower()]
            self._show(
                pending=f"{key.lower()} ({word}), typed during the handshake: it answers {trial} "
                "when the robot is back (it can be undone with u)",
            )
            return True
        self._show(message=f"'{key}' is not a key here (typed during the handshake), ignored")
        return False

    def _check_stop(self) -> None:
        """After a motion: if q was typed during it, the robot is already damped; stop here."""
        if getattr(self.responder, "stop_requested", False):
            error = InterruptedSession(
                f"stopped by the operator (q while the robot moved: the legs were damped); records "
                f"saved in {self.records.path}; continue with `{self.resume_hint()}`"
            )
            error.reason = "operator stop while the robot moved"
            raise error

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
        shown = handshake.label()
        if self.status is not None and self.status.blind and trial.phase == "validation":
            shown = "values hidden (blind validation)"
        self._show(
            slot=slot,
            handshake=shown,
            robot_state="waiting for the subject to grasp the paw",
            message="",
            keys="q stops at once · p pauses after this handshake · answers typed now are kept",
            replay=replay,
        )

        def on_state(state: str) -> None:
            self._show(robot_state=ROBOT_STATE_WORDS.get(state, state))

        timeouts = 0
        while True:
            try:
                with self._moving(robot):
                    recording = robot.perform(handshake, on_state=on_state)
                self._check_stop()
                break
            except RobotFault:
                self._check_stop()  # q during the motion: an operator stop, not a fault
                raise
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
        self._performed_now.add(trial.id)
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
        self._show(robot_state="back at the waiting pose")
        take_pause = getattr(self.responder, "take_pause", None)
        if take_pause is not None and take_pause() and self._pause(trial.id, trial.phase) == "q":
            raise InterruptedSession(
                f"stopped by the operator; records saved in {self.records.path}; continue "
                f"with `{self.resume_hint()}`"
            )


#: The robot's handshake states (hal.robot.StateListener) in the operator's words.
ROBOT_STATE_WORDS = {
    "waiting": "waiting for the subject to grasp the paw",
    "shaking": "shaking",
    "returning": "returning to the waiting pose",
    "done": "back at the waiting pose",
}


def _answer_words(answer: str) -> str:
    return {"A": "A preferred", "B": "B preferred", "equal": "about equal"}.get(answer, answer)


__all__ = ["COMMAND_KEYS", "NullView", "SessionRunner", "SessionView", "Status"]
