"""Keys typed while the robot moves, on a pseudo-terminal, as the operator types them."""

import datetime as dt
import json
import termios
from pathlib import Path

import pytest
import yaml

from tests.cli.pty_session import PtySession

PTY = str(Path(__file__).resolve().parents[1] / "data" / "pty.yaml")  # 8 s shakes, 2 + 1 pairs


def _start(folder: Path, subject: str) -> list[str]:
    return [
        "session", "start", subject, "--protocol", PTY, "--sessions-dir", str(folder),
        "--seed", "3", "--consent", "--group", "female", "--age", "30", "--operator", "AB",
    ]  # fmt: skip


def _events(folder: Path) -> list[dict]:
    return [json.loads(line) for line in (folder / "events.jsonl").read_text().splitlines()]


@pytest.fixture
def session(tmp_path: Path):
    sessions = []

    def open_session(subject: str) -> PtySession:
        s = PtySession(_start(tmp_path, subject))
        sessions.append(s)
        return s

    yield open_session
    for s in sessions:
        s.close()


def test_q_typed_during_a_shake_stops_the_robot_and_saves_the_session(session, tmp_path: Path):
    s = session("Q1")
    s.expect(r"robot\s+shaking")
    typed_at = s.type("q")
    assert s.wait() == 130
    folder = tmp_path / "Q1"
    events = _events(folder)
    interrupted = [e for e in events if e["type"] == "interrupted"]
    assert [e["reason"] for e in interrupted] == ["operator stop while the robot moved"]
    # The shake was cut: a completed handshake would have left T01A.csv and a "performed" event.
    assert not any(e["type"] == "performed" for e in events)
    assert list((folder / "handshakes").glob("*.csv")) == []
    assert yaml.safe_load((folder / "session.yaml").read_text())["status"] == "interrupted"
    # The 8 s shake (over 1 s of wall time even at full simulator speed) did not run to its end.
    stopped = dt.datetime.fromisoformat(interrupted[0]["t"]).timestamp()
    assert stopped - typed_at < 5.0  # generous: a loaded machine; bench/bench_keys.py measures it
    assert "q: stopping now" in s.text and "legs damped" in s.text
    assert f"session resume Q1 --sessions-dir {tmp_path}" in s.text


def test_an_answer_and_a_pause_typed_during_a_shake_are_kept_and_shown(session, tmp_path: Path):
    s = session("K1")
    s.expect(r"robot\s+shaking")  # T01A
    s.type("bp")
    s.expect(r"pending\s+b \(B\), typed during the handshake: it answers T01")
    s.expect(r"p: the robot pauses at the waiting pose when this handshake ends")
    s.expect(r"paused: any key continues, q stops")
    s.type("c")
    s.expect(r"T01: B preferred", timeout_s=180)  # after T01B, with no key typed at the question
    s.expect(r"robot\s+shaking")  # T02A
    s.type("x")
    s.expect(r"'x' is not a key here \(typed during the handshake\), ignored")
    s.type("q")
    assert s.wait() == 130
    answered = [e for e in _events(tmp_path / "K1") if e["type"] == "answered"]
    assert [(e["trial"], e["answer"]) for e in answered] == [("T01", "B")]


def test_the_terminal_gets_its_echo_back_and_no_key_echoes(session, tmp_path: Path):
    s = session("E1")
    s.expect(r"robot\s+shaking")
    s.type("z")  # echo is off: the screen says what happened to z, the key itself is not echoed
    s.expect(r"'z' is not a key here")
    s.type("q")
    assert s.wait() == 130
    assert "z'" in s.text and "\nz" not in s.text.replace("'z'", "")
    mode = termios.tcgetattr(s.master)
    assert mode[3] & termios.ECHO  # restored on exit (the slave's mode, seen from the master)
