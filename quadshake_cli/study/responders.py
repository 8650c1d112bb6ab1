"""Who answers: the operator at the keyboard, or a virtual subject. One `respond()` for both.

A responder gets a `Question` and returns one key: a/b/= (pair), h/n/d (rating), or an operator
command (r replay, u undo, p pause, q stop). The runner interprets the key.
"""

from __future__ import annotations

import collections
import contextlib
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import IO, Protocol

import numpy as np

from quadshake_cli.handshake.params import Handshake, ParameterRanges
from quadshake_cli.seeds import Purpose, generator
from quadshake_cli.study.errors import MissingAnswer

PAIR_KEYS = {"a": "A", "b": "B", "=": "equal"}
RATING_KEYS = {"h": "happy", "n": "neutral", "d": "displeased"}
COMMAND_KEYS = {"r": "replay", "u": "undo", "p": "pause", "q": "stop"}
INTERRUPT = "\x03"  # Ctrl-C in raw mode


@dataclass(frozen=True)
class Question:
    """What the subject is asked. kind: "pair", "rating" or "pause"; trial: e.g. T03; phase: a
    study phase; handshakes: slot → Handshake (A and B for a pair, O for the optimized one);
    can_undo: whether `u` (take the previous answer back) is offered."""

    kind: str
    trial: str
    phase: str
    handshakes: dict[str, Handshake]
    can_undo: bool = True

    @property
    def keys(self) -> dict[str, str]:
        """The keys that answer this question; empty for a pause (any key continues)."""
        if self.kind == "pause":
            return {}
        answers = PAIR_KEYS if self.kind == "pair" else RATING_KEYS
        commands = {k: v for k, v in COMMAND_KEYS.items() if k != "u" or self.can_undo}
        return {**answers, **commands}

    def key_help(self) -> str:
        """The keys in words, for the operator's screen."""
        return "  ".join(f"[{k}] {KEY_WORDS.get(v, v)}" for k, v in self.keys.items())


#: What each key does, in the words the operator's screen uses.
KEY_WORDS = {
    "A": "A felt better",
    "B": "B felt better",
    "equal": "about equal",
    "replay": "replay",
    "undo": "undo the last answer",
    "pause": "pause",
    "stop": "stop (legs damp)",
}


class Responder(Protocol):
    """Anything that answers questions; `pilot` marks data that is not from a real subject."""

    pilot: bool

    def respond(self, question: Question) -> str: ...


class KeyboardResponder:
    """The operator types the subject's choice, one keystroke (no Enter on a terminal).

    stream: where keys come from — a terminal, or any text stream (a pipe, a file, a test's
    StringIO); no_input: never read — fail with a clear message when an answer is needed.

    On a terminal the keys are read all the time by a reader thread (echo off, nothing typed is
    ever flushed), so `q` stops the robot while it moves (see `watch`). From any other stream the
    keys are read one per question, in order, so a scripted `q` acts at its own question.
    """

    pilot = False

    def __init__(
        self,
        stream: IO[str],
        no_input: bool = False,
        pilot: bool = False,
        live: bool | None = None,
    ) -> None:
        self.stream = stream
        self.no_input = no_input
        self.pilot = pilot
        self.live = _is_terminal(stream) if live is None else live
        self._reader: KeyReader | None = None

    def respond(self, question: Question) -> str:
        """The next key typed (lower case; Ctrl-C and the end of input count as q). Keys that do
        not answer `question` are returned too: the runner says why it refuses them."""
        if self.no_input:
            raise MissingAnswer(
                f"{question.trial} needs an answer but --no-input was given "
                "(use --virtual-subject SEED for an unattended session)"
            )
        if self.live:  # a pause waits for a new key: keys typed before it answer the question
            key = self.reader().next_key(fresh=question.kind == "pause")
        else:
            key = self.read_key()
        return "q" if key == INTERRUPT else key.lower()

    def read_key(self) -> str:
        """One key from a stream that is not a terminal; EOF counts as q (stop safely)."""
        while True:
            ch = self.stream.read(1)
            if ch == "":
                return "q"
            if ch not in IGNORED:
                return ch

    # -- the terminal: keys read all the time -----------------------------------------------
    def reader(self) -> KeyReader:
        """The terminal's reader thread (started on first use, until close())."""
        if self._reader is None:
            self._reader = KeyReader(self.stream)
            self._reader.start()
        return self._reader

    def watch(self, on_stop: Callable[[], None], on_key: Callable[[str], bool]):
        """While the robot moves: `q` (or Ctrl-C as a byte, or the terminal hanging up) calls
        on_stop() at once from the reader thread; `p` asks for a pause at the waiting pose (see
        take_pause); any other key is reported through on_key(key) — from the reader thread — and
        kept for the next question if on_key returns True. A no-op off a terminal."""
        if not self.live or self.no_input:
            return contextlib.nullcontext()
        return self.reader().watching(on_stop, on_key)

    @property
    def stop_requested(self) -> bool:
        """True once q was typed while the robot moved (the robot's stop() was called)."""
        return self._reader is not None and self._reader.stop_requested

    def take_pause(self) -> bool:
        """True once after p was typed while the robot moved."""
        if self._reader is None or not self._reader.pause_requested:
            return False
        self._reader.pause_requested = False
        return True

    def close(self) -> None:
        """Stop the reader thread and give the terminal back as it was."""
        if self._reader is not None:
            self._reader.close()
            self._reader = None

    def __enter__(self) -> KeyboardResponder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


IGNORED = ("\n", "\r", " ", "\t")
STOP_KEYS = ("q", "Q", INTERRUPT)


class KeyReader:
    """Reads a terminal's keys in a thread of its own, from start() to close().

    The terminal is put in non-canonical mode without echo once (TCSANOW: nothing typed is
    flushed) and restored at close(); Ctrl-C still raises SIGINT. Keys queue up in order; while
    `watching`, a stop key calls on_stop() in this thread, within one wake-up of the byte arriving.
    """

    def __init__(self, stream: IO[str]) -> None:
        self.fd = stream.fileno()
        #: (key, typed while the robot moved), oldest first
        self._keys: collections.deque[tuple[str, bool]] = collections.deque()
        self._typed_key = threading.Condition()
        self._hung_up = False
        self._closing = threading.Event()
        self._lock = threading.Lock()
        self._on_stop: Callable[[], None] | None = None
        self._on_key: Callable[[str], bool] | None = None
        self._saved: list | None = None
        self._thread = threading.Thread(target=self._run, name="quadshake-keys", daemon=True)
        self.stop_requested = False
        self.pause_requested = False

    def start(self) -> None:
        import termios

        try:
            self._saved = termios.tcgetattr(self.fd)
            mode = termios.tcgetattr(self.fd)
            mode[3] &= ~(termios.ECHO | termios.ICANON)  # lflag: no echo, one key at a time
            mode[6][termios.VMIN], mode[6][termios.VTIME] = 1, 0
            termios.tcsetattr(self.fd, termios.TCSANOW, mode)
        except termios.error:
            self._saved = None  # not a terminal after all: read the bytes as they come
        self._thread.start()

    def close(self) -> None:
        self._closing.set()
        self._thread.join(timeout=1.0)
        if self._saved is not None:
            import termios

            with contextlib.suppress(termios.error):
                termios.tcsetattr(self.fd, termios.TCSADRAIN, self._saved)
            self._saved = None

    def next_key(self, fresh: bool = False) -> str:
        """The oldest key not yet used, waiting for one if none is queued; fresh: the oldest
        key typed while the robot was still (keys typed during a motion stay for the question)."""

        def first() -> int | None:
            for i, (_, during_motion) in enumerate(self._keys):
                if not (fresh and during_motion):
                    return i
            return None

        with self._typed_key:
            self._typed_key.wait_for(lambda: first() is not None or self._hung_up)
            i = first()
            if i is None:
                return "q"  # the terminal is gone: stop safely
            key = self._keys[i][0]
            del self._keys[i]
            return key

    def _put(self, key: str, during_motion: bool) -> None:
        with self._typed_key:
            self._keys.append((key, during_motion))
            self._typed_key.notify_all()

    @contextlib.contextmanager
    def watching(
        self, on_stop: Callable[[], None], on_key: Callable[[str], bool]
    ) -> Iterator[None]:
        with self._lock:
            self._on_stop, self._on_key = on_stop, on_key
        try:
            yield
        finally:
            with self._lock:
                self._on_stop = self._on_key = None

    def _run(self) -> None:
        import os
        import select

        while not self._closing.is_set():
            try:
                ready, _, _ = select.select([self.fd], [], [], 0.05)
                if not ready:
                    continue
                data = os.read(self.fd, 64)
            except (OSError, ValueError):
                data = b""
            if not data:  # the terminal hung up: stop whatever moves, then answer q
                self._typed("q")
                with self._typed_key:
                    self._hung_up = True
                    self._typed_key.notify_all()
                return
            for ch in data.decode("utf-8", errors="replace"):
                if ch not in IGNORED:
                    self._typed(ch)

    def _typed(self, key: str) -> None:
        with self._lock:
            on_stop, on_key = self._on_stop, self._on_key
        if on_stop is not None and key in STOP_KEYS:
            if not self.stop_requested:
                self.stop_requested = True
                on_stop()
            if on_key is not None:
                on_key("q")
            return
        if on_stop is not None and key.lower() == "p":
            self.pause_requested = True
            if on_key is not None:
                on_key("p")
            return
        if on_key is None or on_key(key):
            self._put(key, during_motion=on_stop is not None)


def _is_terminal(stream: IO[str]) -> bool:
    try:
        return bool(stream.isatty()) and stream.fileno() >= 0
    except (AttributeError, OSError, ValueError):
        return False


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
        root = generator(seed, Purpose.VIRTUAL_PREFERENCES)
        self.user = user if user is not None else SimulatedUser.sample(root, ranges)
        self._hand = hand
        self.ranges = ranges

    @classmethod
    def from_description(cls, seed: int, description: dict, ranges: ParameterRanges):
        """A subject drawn from a cohort (see study.virtual_cohort.Cohort.draw)."""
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
        base = HandParams.of_virtual_subject(seed)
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
            base = HandParams.of_virtual_subject(self.seed)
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
        rng = generator(self.seed, Purpose.RATING_REFERENCE)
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
