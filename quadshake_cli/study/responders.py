"""Who answers: the operator at the keyboard, or a virtual subject. One `respond()` for both.

A responder gets a `Question` and returns one key: a/b/= (pair), h/n/d (rating), or an operator
command (r replay, u undo, p pause, q stop). The runner interprets the key.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass
from typing import IO, Protocol

import numpy as np

from quadshake_cli.handshake.params import Handshake, ParameterRanges
from quadshake_cli.study.errors import MissingAnswer

PAIR_KEYS = {"a": "A", "b": "B", "=": "equal"}
RATING_KEYS = {"h": "happy", "n": "neutral", "d": "displeased"}
COMMAND_KEYS = {"r": "replay", "u": "undo", "p": "pause", "q": "stop"}
INTERRUPT = "\x03"  # Ctrl-C in raw mode


@dataclass(frozen=True)
class Question:
    """What the subject is asked. kind: "pair" or "rating"; trial: e.g. T03; phase: a study phase;
    handshakes: slot → Handshake (A and B for a pair, O for the optimized one)."""

    kind: str
    trial: str
    phase: str
    handshakes: dict[str, Handshake]

    @property
    def keys(self) -> dict[str, str]:
        """The keys that answer this question; empty for a pause (any key continues)."""
        if self.kind == "pause":
            return {}
        answers = PAIR_KEYS if self.kind == "pair" else RATING_KEYS
        return {**answers, **COMMAND_KEYS}


class Responder(Protocol):
    """Anything that answers questions; `pilot` marks data that is not from a real subject."""

    pilot: bool

    def respond(self, question: Question) -> str: ...


class KeyboardResponder:
    """The operator types the subject's choice, one keystroke (no Enter on a terminal).

    stream: where keys come from (a terminal in raw mode, or any text stream in tests);
    no_input: never read — fail with a clear message when an answer is needed.
    """

    pilot = False

    def __init__(self, stream: IO[str], no_input: bool = False, pilot: bool = False) -> None:
        self.stream = stream
        self.no_input = no_input
        self.pilot = pilot

    def respond(self, question: Question) -> str:
        if self.no_input:
            raise MissingAnswer(
                f"{question.trial} needs an answer but --no-input was given "
                "(use --virtual-subject SEED for an unattended session)"
            )
        while True:
            key = self.read_key()
            if key == INTERRUPT:
                return "q"
            key = key.lower()
            if not question.keys or key in question.keys:
                return key
            # Any other key asks again (the screen shows the keys).

    def read_key(self) -> str:
        """One key; EOF counts as q (stop safely)."""
        with _raw_terminal(self.stream):
            while True:
                ch = self.stream.read(1)
                if ch == "":
                    return "q"
                if ch not in ("\n", "\r", " ", "\t"):
                    return ch


@contextlib.contextmanager
def _raw_terminal(stream: IO[str]) -> Iterator[None]:
    """Single keystrokes without Enter when the stream is a terminal; nothing otherwise."""
    try:
        is_tty = stream.isatty()
        fd = stream.fileno() if is_tty else -1
    except (AttributeError, OSError, ValueError):
        is_tty, fd = False, -1
    if not is_tty:
        yield
        return
    import termios
    import tty

    saved = termios.tcgetattr(fd)
    try:
        tty.setcbreak(fd)
        yield
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)


class VirtualSubject:
    """A simulated person with hidden preferences, for pilots, demos, tests and in-silico studies.

    seed: everything about the person (preferences, hand, answer noise) follows from it. The person
    shakes with their preferred amplitude and frequency (their hand, on the simulator) and answers
    through the learning package's SimulatedUser (softmax with β, lapses).
    """

    pilot = True

    def __init__(self, seed: int, ranges: ParameterRanges, user=None, hand=None) -> None:
        from quadshake_cli.learning import SimulatedUser

        self.seed = seed
        root = np.random.default_rng([seed, 0x5EED])
        self.user = user if user is not None else SimulatedUser.sample(root, ranges)
        self._hand = hand
        self._hand_rng = np.random.default_rng([seed, 0x4A1D])
        self.ranges = ranges

    @classmethod
    def from_description(cls, seed: int, description: dict, ranges: ParameterRanges):
        """A subject drawn from a cohort (see study.cohort.Cohort.draw)."""
        from dataclasses import replace

        from quadshake_cli.hal.sim.hand import HandParams
        from quadshake_cli.learning import SimulatedUser

        user = SimulatedUser(
            np.asarray(description["ideal_point"], dtype=float),
            np.asarray(description["weights"], dtype=float),
            beta=float(description["beta"]),
            lapse_rate=float(description["lapse_rate"]),
            ranges=ranges,
            leads=bool(description.get("leads", False)),
        )
        base = HandParams.sample(np.random.default_rng([seed, 0x4A1D]))
        hand = replace(base, **description["hand"])
        return cls(seed, ranges, user=user, hand=hand)

    def describe(self) -> dict:
        """The hidden truth, recorded with simulated sessions (regret needs it)."""
        return {
            "seed": self.seed,
            "ideal_point": [float(x) for x in self.user.ideal_point],
            "weights": [float(x) for x in self.user.weights],
            "beta": float(self.user.beta),
            "lapse_rate": float(self.user.lapse_rate),
            "leads": bool(self.user.leads),
            "hand": self.hand.as_dict(),
        }

    @property
    def hand(self):
        """The person's hand for the simulator (hal.sim.hand.HandParams), matching their taste."""
        if self._hand is None:
            from quadshake_cli.hal.sim.hand import HandParams

            a, f, _ = self.user.ideal_point
            base = HandParams.sample(self._hand_rng)
            self._hand = base.with_preference(float(a), float(max(f, 1.2)))
        return self._hand

    def _rng(self, question: Question) -> np.random.Generator:
        # One stream per question: answers do not depend on what was asked before (resume-safe).
        return np.random.default_rng([self.seed, *question.trial.encode()])

    def respond(self, question: Question) -> str:
        if question.kind == "pause":
            return "c"
        rng = self._rng(question)
        if question.kind == "pair":
            a, b = question.handshakes["A"], question.handshakes["B"]
            return "a" if self.user.choose(_params(a), _params(b), rng) == 0 else "b"
        return self.rate(question.handshakes["O"])

    def rate(self, handshake: Handshake) -> str:
        """happy / neutral / displeased from where the handshake's utility falls among random ones."""
        rng = np.random.default_rng([self.seed, 0xA7E])
        r = self.ranges
        reference = np.column_stack(
            [
                rng.uniform(r.amplitude_cm.low, r.amplitude_cm.high, 200),
                rng.uniform(r.frequency_hz.low, r.frequency_hz.high, 200),
                rng.uniform(r.stiffness.low, r.stiffness.high, 200),
            ]
        )
        utilities = np.asarray(self.user.utility(reference))
        share_below = float(np.mean(utilities < float(self.user.utility(_params(handshake)))))
        if share_below >= 0.75:
            return "h"
        return "n" if share_below >= 0.4 else "d"


def _params(h: Handshake) -> np.ndarray:
    return np.array([h.amplitude_cm, h.frequency_hz, h.stiffness])


class FeltInteraction:
    """What a virtual person felt in each handshake: the last Recording per Handshake.

    `wrap(make_robot)` gives a robot factory whose Robot keeps, after every perform(), the
    recording it returned (the session runner never knows: it still drives a Robot).
    """

    def __init__(self) -> None:
        self.recordings: dict[Handshake, object] = {}

    def wrap(self, make_robot):
        def make():
            return _FeltRobot(make_robot(), self)

        return make


class _FeltRobot:
    """A Robot that passes everything through and remembers each handshake's recording."""

    def __init__(self, robot, felt: FeltInteraction) -> None:
        self.robot, self.felt = robot, felt

    def prepare(self) -> None:
        self.robot.prepare()

    def perform(self, handshake: Handshake, on_state=None):
        recording = self.robot.perform(handshake, on_state=on_state)
        self.felt.recordings[handshake] = recording
        return recording

    def relax(self) -> None:
        self.robot.relax()

    def stop(self) -> None:
        self.robot.stop()

    def close(self) -> None:
        self.robot.close()

    def __enter__(self):
        self.robot.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        self.robot.__exit__(*exc)


class FeltVirtualSubject(VirtualSubject):
    """OPTIONAL, HYPOTHETICAL: a virtual person whose choices also weigh what they felt.

    Not part of the paper and not calibrated against people: a modelling choice for researchers
    who want the physics to matter to choices. Utility of a handshake with recording r:

        U_felt = U(x) − torque_weight · mean|τ|(r) − sync_weight · rms(z − z_hand)(r)

    U(x): the choice model (learning.SimulatedUser); mean|τ|: mean absolute FR joint torque while
    shaking, N·m (torque_weight in utility per N·m); rms(z − z_hand): how far the paw and the
    person's hand moved apart along the shake axis, m (sync_weight per m) — a cheap stand-in for
    DTW. Choices follow the same softmax with β and lapses. A pair needs both recordings
    (``--physics pybullet``): an empty one (``--physics none``) is refused. The rating stays the
    choice model's (its reference handshakes are never performed, so nothing was felt of them).
    """

    def __init__(
        self,
        seed: int,
        ranges: ParameterRanges,
        felt: FeltInteraction,
        torque_weight: float = 0.0,
        sync_weight: float = 0.0,
        user=None,
        hand=None,
    ) -> None:
        super().__init__(seed, ranges, user=user, hand=hand)
        if torque_weight < 0 or sync_weight < 0:
            raise ValueError("torque_weight and sync_weight are ≥ 0 (a cost, not a reward)")
        self.felt = felt
        self.torque_weight = float(torque_weight)
        self.sync_weight = float(sync_weight)

    def felt_cost(self, handshake: Handshake) -> float:
        """torque_weight · mean|τ| + sync_weight · rms(z − z_hand) of the handshake's recording."""
        recording = self.felt.recordings.get(handshake)
        if recording is None or len(recording) == 0:
            raise ValueError(
                f"no recording of {handshake.label()} to feel: the felt-interaction subject "
                "needs the physics (--physics pybullet)"
            )
        shaking = recording.window("shaking")
        if not shaking.any():
            shaking = np.ones(len(recording), dtype=bool)
        torque = float(np.mean(np.abs(recording.tau[shaking])))
        gap = recording.z[shaking] - np.nan_to_num(recording.hand_z[shaking])
        return self.torque_weight * torque + self.sync_weight * float(np.sqrt(np.mean(gap**2)))

    def respond(self, question: Question) -> str:
        if question.kind != "pair":
            return super().respond(question)
        a, b = question.handshakes["A"], question.handshakes["B"]
        du = float(self.user.utility(_params(a)) - self.felt_cost(a)) - float(
            self.user.utility(_params(b)) - self.felt_cost(b)
        )
        from quadshake_cli.learning.user_model import sigmoid

        p = (1.0 - self.user.lapse_rate) * float(sigmoid(self.user.beta * du))
        p += 0.5 * self.user.lapse_rate
        return "a" if self._rng(question).random() < p else "b"
