"""The keyboard responder: keys from a stream in order; on a terminal, read all the time."""

import io
import os
import pty
import termios
import threading
import time

import pytest

from quadshake_cli.study.responders import KeyboardResponder, Question

PAIR = Question("pair", "T01", "training", {}, can_undo=False)


def test_a_stream_gives_its_keys_one_per_question_and_eof_is_q():
    responder = KeyboardResponder(io.StringIO(" a\nX\t="))
    assert not responder.live
    assert [responder.respond(PAIR) for _ in range(4)] == ["a", "x", "=", "q"]
    assert "u" not in PAIR.keys and "[u]" not in PAIR.key_help()


@pytest.fixture
def terminal():
    master, slave = pty.openpty()
    stream = os.fdopen(slave, "r", closefd=False)
    responder = KeyboardResponder(stream)
    yield master, slave, responder
    responder.close()
    os.close(master)
    os.close(slave)


def _wait(predicate, timeout_s: float = 10.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate() and time.monotonic() < deadline:
        time.sleep(0.005)


def test_on_a_terminal_q_during_a_motion_stops_at_once_and_other_keys_are_kept(terminal):
    master, slave, responder = terminal
    assert responder.live
    stopped = threading.Event()
    seen: list[str] = []

    def on_key(key: str) -> bool:
        seen.append(key)
        return key != "z"  # the runner refuses z: not kept

    reader = responder.reader()
    assert not termios.tcgetattr(slave)[3] & termios.ECHO  # no echo while the session runs
    with responder.watch(stopped.set, on_key):
        os.write(master, b"bzp")
        _wait(lambda: len(seen) == 3)
        assert not stopped.is_set() and responder.take_pause() and not responder.take_pause()
        os.write(master, b"q")
        assert stopped.wait(10.0)
    assert seen == ["b", "z", "p", "q"] and responder.stop_requested
    assert reader.next_key() == "b"  # kept for the question; z refused, p and q not queued
    os.write(master, b"a")
    assert responder.respond(PAIR) == "a"
    responder.close()
    assert termios.tcgetattr(slave)[3] & termios.ECHO  # the terminal is given back


def test_a_pause_takes_a_key_typed_while_still_and_leaves_the_motion_answer_for_the_question(
    terminal,
):
    master, _, responder = terminal
    reader = responder.reader()
    with responder.watch(lambda: None, lambda key: True):
        os.write(master, b"b")
        _wait(lambda: len(reader._keys) == 1)
    os.write(master, b"c")  # typed before the pause is asked: still the key that ends it
    _wait(lambda: len(reader._keys) == 2)
    assert responder.respond(Question("pause", "T01", "training", {})) == "c"
    assert responder.respond(PAIR) == "b"


def test_q_outside_a_motion_is_an_answer_like_any_key(terminal):
    master, _, responder = terminal
    os.write(master, b"q")
    assert responder.respond(PAIR) == "q" and not responder.stop_requested
