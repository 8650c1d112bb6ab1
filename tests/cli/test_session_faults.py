"""Records that nothing can lose or falsify (issue 12): torn lines, crashes between two events,
a summary that disagrees with the log, refused commands, half-made folders, broken records.

Each test reproduces one finding through the CLI; the subprocess ones kill the session with
QUADSHAKE_CRASH_AT=POINT:N (study/records.py) at a chosen event boundary.
"""

import io
import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from session_process import OPERATOR, run_session

from quadshake_cli.cli.environment import Environment
from quadshake_cli.cli.main import run

DATA = Path(__file__).resolve().parents[1] / "data"
TINY = str(DATA / "tiny.yaml")  # 2 training pairs, OPT, 1 validation pair
SHORT = str(DATA / "short_quick.yaml")  # 3 training pairs, OPT, 2 validation pairs; 0.6 s


def summary(folder: Path) -> dict:
    return yaml.safe_load((folder / "session.yaml").read_text())


def events(folder: Path) -> list[dict]:
    return [json.loads(line) for line in (folder / "events.jsonl").read_text().splitlines()]


def kinds(folder: Path) -> list[str]:
    return [e["type"] for e in events(folder)]


def snapshot(folder: Path) -> dict[str, bytes]:
    """Every file under folder, by relative path (to prove that nothing changed)."""
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


def _interrupted_keyboard_session(cli, root: Path, subject: str = "07", keys: str = "a") -> Path:
    """A real subject's session (keyboard) stopped after the keys given (input ends: q)."""
    r = cli(
        "session", "start", "--subject", subject, "--protocol", TINY,
        "--sessions-dir", str(root), "--seed", "5", *OPERATOR, keys=keys,
    )  # fmt: skip
    assert r.code == 130, r.err
    return root / subject


@pytest.fixture(scope="module")
def _keyboard_templates(tmp_path_factory) -> dict[str, Path]:
    """The interrupted keyboard sessions made so far in this module, by the keys typed."""
    return {}


@pytest.fixture
def keyboard_session(cli, tmp_path_factory, _keyboard_templates):
    """_interrupted_keyboard_session, simulated once per keys for the whole module and copied
    into the test's folder (each test breaks or resumes its own copy): these tests judge what
    is done with the records, so the ~4 simulated handshakes of the same seed and keys need not
    be redone by every test."""

    def make(root: Path, keys: str = "a") -> Path:
        if keys not in _keyboard_templates:
            made = tmp_path_factory.mktemp("keyboard")
            _interrupted_keyboard_session(cli, made, keys=keys)
            _keyboard_templates[keys] = made
        shutil.copytree(_keyboard_templates[keys], root, dirs_exist_ok=True)
        return root / "07"

    return make


# --- subprocess helpers: a virtual subject, killed at a crash point --------------------------------


def _session(root: Path, command: str, subject: str, protocol: str, crash: str | None = None):
    return run_session(root, command, subject, protocol, crash)


@pytest.fixture(scope="module")
def reference_short(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("reference")
    assert _session(root, "start", "R", SHORT).returncode == 0
    return root / "R"


def _index(folder: Path, predicate) -> int:
    """1-based position of the first event matching predicate (the N of event:N)."""
    return next(n for n, e in enumerate(events(folder), 1) if predicate(e))


def _answers(folder: Path) -> dict[str, str]:
    return {t["trial"]: t["answer"] for t in summary(folder)["trials"]}


# --- item 2: a torn last line ------------------------------------------------------------------


def test_a_torn_last_line_is_moved_aside_never_glued_onto(cli, tmp_path: Path, keyboard_session):
    folder = keyboard_session(tmp_path)
    log = folder / "events.jsonl"
    complete = log.read_bytes()
    torn = b'{"type":"belief","answers":1,"mean":[-0.180443'  # a full disk mid-write
    log.write_bytes(complete + torn)
    r = cli("session", "resume", "--subject", "07", "--sessions-dir", str(tmp_path), keys="a h a")
    assert r.code == 0, r.err
    assert "moved to events.jsonl.torn-" in r.err
    sides = list(folder.glob("events.jsonl.torn-*"))
    assert len(sides) == 1 and sides[0].read_bytes() == torn
    assert log.read_bytes().startswith(complete)
    assert kinds(folder).count("resumed") == 1  # every line parses: nothing glued
    assert summary(folder)["status"] == "complete"
    shown = cli("session", "show", "07", "--sessions-dir", str(tmp_path))
    assert shown.code == 0 and "V01" in shown.out, shown.err


def test_a_complete_last_event_without_its_newline_is_kept(cli, tmp_path, keyboard_session):
    folder = keyboard_session(tmp_path)
    log = folder / "events.jsonl"
    log.write_bytes(log.read_bytes().rstrip(b"\n"))
    before = len(events(folder))
    r = cli("session", "resume", "--subject", "07", "--sessions-dir", str(tmp_path), keys="a h a")
    assert r.code == 0, r.err
    assert not list(folder.glob("events.jsonl.torn-*"))
    assert kinds(folder)[before - 1] == "interrupted" and kinds(folder)[before] == "resumed"


# --- item 3: validation pairs lost by a crash ----------------------------------------------------


@pytest.mark.slow
def test_a_crash_between_two_validation_plans_still_asks_every_pair(tmp_path, reference_short):
    n = _index(reference_short, lambda e: e["type"] == "planned" and e["trial"] == "V01")
    killed = _session(tmp_path, "start", "R", SHORT, crash=f"event:{n}")
    assert killed.returncode == -signal.SIGKILL
    resumed = _session(tmp_path, "resume", "R", SHORT)
    assert resumed.returncode == 0, resumed.stderr
    folder = tmp_path / "R"
    s = summary(folder)
    assert s["validation"]["pairs"] == 2
    assert _answers(folder) == _answers(reference_short)
    plans = [e for e in events(folder) if e["type"] == "planned" and e["phase"] == "validation"]
    reference = [
        e for e in events(reference_short) if e["type"] == "planned" and e["phase"] == "validation"
    ]
    strip = lambda e: {k: v for k, v in e.items() if k != "t"}  # noqa: E731
    assert [strip(e) for e in plans] == [strip(e) for e in reference]


@pytest.mark.slow
def test_a_crash_between_the_optimum_and_its_plan_keeps_one_optimum(tmp_path, reference_short):
    n = _index(reference_short, lambda e: e["type"] == "optimum")
    assert _session(tmp_path, "start", "R", SHORT, crash=f"event:{n}").returncode == -9
    assert _session(tmp_path, "resume", "R", SHORT).returncode == 0
    assert kinds(tmp_path / "R").count("optimum") == 1
    assert _answers(tmp_path / "R") == _answers(reference_short)


# --- item 4: a crash between an answer and its belief; a crash right after `completed` -------------


@pytest.mark.slow
@pytest.mark.parametrize("which", [1, 3])
def test_a_crash_between_an_answer_and_its_belief_leaves_no_gap(tmp_path, reference_short, which):
    n = _index(reference_short, lambda e: e["type"] == "answered" and e["trial"] == f"T0{which}")
    assert _session(tmp_path, "start", "R", SHORT, crash=f"event:{n}").returncode == -9
    # Before any resume, `show` and `analyze` read the belief recomputed from the answers.
    from quadshake_cli.study.truth import session_truth

    truth, notes = session_truth(tmp_path / "R")
    assert [b["answers"] for b in truth["beliefs"]] == list(range(1, which + 1))
    assert truth["beliefs"][-1]["mean"] == pytest.approx(
        summary(reference_short)["beliefs"][which - 1]["mean"], abs=1e-12
    )
    assert sum("recomputed from the recorded answers" in note for note in notes) == 1
    resumed = _session(tmp_path, "resume", "R", SHORT)
    assert resumed.returncode == 0, resumed.stderr
    assert "recomputed from the recorded answers" in resumed.stderr
    s, ref = summary(tmp_path / "R"), summary(reference_short)
    assert [b["answers"] for b in s["beliefs"]] == [1, 2, 3]
    for mine, theirs in zip(s["beliefs"], ref["beliefs"], strict=True):
        assert mine["mean"] == pytest.approx(theirs["mean"], abs=1e-12)
    assert s["optimum"]["handshake"] == ref["optimum"]["handshake"]


@pytest.mark.slow
def test_a_crash_right_after_completed_is_a_complete_subject(cli, tmp_path, reference_short):
    n = len(events(reference_short))
    assert _session(tmp_path, "start", "R", SHORT, crash=f"event:{n}").returncode == -9
    folder = tmp_path / "R"
    assert summary(folder)["status"] == "running"  # the summary was not rewritten
    shown = cli("session", "show", "R", "--sessions-dir", str(tmp_path))
    assert shown.code == 0 and "complete" in shown.out
    assert "session.yaml summarises" in shown.err
    out = tmp_path / "report"
    args = ("--sessions-dir", str(tmp_path), "--out", str(out), "--include-pilot", "--workers", "1")
    analysed = cli("analyze", *args)
    assert analysed.code == 0, analysed.err
    assert (
        "left out: R" not in analysed.err and "analysed 1 subject(s), 11 handshakes" in analysed.err
    )
    resumed = _session(tmp_path, "resume", "R", SHORT)
    assert resumed.returncode == 1 and "already complete" in resumed.stderr
    assert summary(folder)["status"] == "complete"  # repaired from the log


# --- item 5: session.yaml checked against the log ----------------------------------------------


@pytest.fixture(scope="module")
def _complete_template(tmp_path_factory) -> Path:
    """A complete virtual subject's session of the tiny protocol, simulated once per module."""
    root = tmp_path_factory.mktemp("complete")
    out, err = io.StringIO(), io.StringIO()
    env = Environment(stdout=out, stderr=err, stdin=io.StringIO(""), width=100, no_color=True)
    code = run(
        ["session", "start", "--subject", "21", "--protocol", TINY, "--sessions-dir", str(root),
         "--virtual-subject", "4", "--no-input", "--seed", "9"], env,
    )  # fmt: skip
    assert code == 0, err.getvalue()
    return root


@pytest.fixture
def complete_subject(tmp_path: Path, _complete_template: Path) -> Path:
    """The complete subject, copied into the test's folder (the tests cut or delete its
    summary)."""
    shutil.copytree(_complete_template, tmp_path, dirs_exist_ok=True)
    return tmp_path / "21"


def _analyze(cli, root: Path):
    out = root.parent / f"{root.name}-report"
    return cli(
        "analyze", "--sessions-dir", str(root), "--out", str(out), "--include-pilot",
        "--workers", "1", "--no-cache",
    )  # fmt: skip


def test_a_summary_cut_in_half_is_rebuilt_from_the_log(cli, complete_subject: Path):
    path = complete_subject / "session.yaml"
    text = path.read_text()
    half = text[: text.index("\ntrials:")] + "\n"  # still valid YAML: the trials are gone
    path.write_text(half)
    assert yaml.safe_load(half)["subject"] == "21"
    r = _analyze(cli, complete_subject.parent)
    assert r.code == 0, r.err
    assert "analysed 1 subject(s), 7 handshakes" in r.err
    warnings = [line for line in r.err.splitlines() if "rebuilt from events.jsonl" in line]
    assert len(warnings) == 1 and "21" in warnings[0]
    report = complete_subject.parent.parent / f"{complete_subject.parent.name}-report"
    import pandas as pd

    subjects = pd.read_csv(report / "subjects.csv")
    assert subjects.loc[0, "rating"] in ("happy", "neutral", "displeased")
    assert path.read_text() == half  # analyze reads records, it does not rewrite them


def test_a_deleted_summary_does_not_make_the_subject_vanish(cli, complete_subject: Path):
    (complete_subject / "session.yaml").unlink()
    r = _analyze(cli, complete_subject.parent)
    assert r.code == 0, r.err
    assert "analysed 1 subject(s), 7 handshakes" in r.err and "session.yaml is missing" in r.err
    shown = cli("session", "show", "21", "--sessions-dir", str(complete_subject.parent))
    assert shown.code == 0 and "OPT" in shown.out


# --- item 6: resume with another backend / robot / responder ------------------------------------


def test_resume_with_another_responder_or_backend_is_refused_and_changes_nothing(
    cli, tmp_path, monkeypatch, keyboard_session
):
    monkeypatch.setenv("QUADSHAKE_LOCK_DIR", str(tmp_path / "locks"))
    folder = keyboard_session(tmp_path)
    before = snapshot(folder)
    virtual = cli(
        "session", "resume", "--subject", "07", "--sessions-dir", str(tmp_path),
        "--virtual-subject", "3", "--no-input",
    )  # fmt: skip
    assert virtual.code == 2
    assert "responder keyboard → virtual subject 3" in one_line(virtual.err)
    go1 = cli(
        "session", "resume", "--subject", "07", "--sessions-dir", str(tmp_path),
        "--backend", "go1", "--robot-ip", "127.0.0.1", "--robot-port", "9",
    )  # fmt: skip
    assert go1.code == 2 and "backend sim → go1" in one_line(go1.err)
    assert snapshot(folder) == before


def test_an_allowed_setup_change_is_recorded_and_flagged_in_analyze(
    cli, tmp_path, keyboard_session
):
    folder = keyboard_session(tmp_path)
    r = cli(
        "session", "resume", "--subject", "07", "--sessions-dir", str(tmp_path),
        "--virtual-subject", "3", "--no-input", "--allow-setup-change",
    )  # fmt: skip
    assert r.code == 0, r.err
    resumed = next(e for e in events(folder) if e["type"] == "resumed")
    assert resumed["changes"] == {"responder": ["keyboard", "virtual subject 3"]}
    s = summary(folder)
    assert s["setup_changes"][0]["responder"] == ["keyboard", "virtual subject 3"]
    assert s["pilot"] is True  # part of it was answered by a virtual subject
    out = tmp_path.parent / f"{tmp_path.name}-report"
    real_only = cli("analyze", "--sessions-dir", str(tmp_path), "--out", str(out), "--workers", "1")
    assert "left out: 07 (pilot / simulated)" in real_only.err
    flagged = _analyze(cli, tmp_path)
    assert flagged.code == 0, flagged.err
    assert "07: resumed with another setup (responder keyboard → virtual subject 3)" in flagged.err
    import pandas as pd

    assert bool(pd.read_csv(out / "subjects.csv").loc[0, "setup_changed"])


# --- item 7: refused commands change no records -------------------------------------------------


def test_a_refused_resume_changes_nothing(cli, tmp_path: Path, keyboard_session):
    folder = keyboard_session(tmp_path)
    before = snapshot(folder)
    r = cli(
        "session", "resume", "--subject", "07", "--sessions-dir", str(tmp_path), "--backend", "go1"
    )
    assert r.code == 4 and "needs the robot's address" in one_line(r.err)
    assert snapshot(folder) == before
    assert summary(folder)["status"] == "interrupted"


@pytest.mark.parametrize(
    "flags, code, said",
    [
        (("--robot-ip", "127.0.0.1", "--robot-port", "0"), 4, "robot port 0 is not a UDP port"),
        (("--robot-ip", "127.0.0.1", "--robot-port", "70000"), 4, "robot port 70000"),
        (("--robot-ip", "", "--robot-port", "8007"), 4, "robot address '' is empty"),
        (("--robot-ip", "0.0.0.0", "--robot-port", "8007"), 4, "names no single robot"),
        (("--robot-ip", "255.255.255.255", "--robot-port", "8007"), 4, "names no single robot"),
        (("--robot-ip", "127.0.0.1", "--robot-port", "8007", "--bench-config", "BAD"), 3, "BAD"),
    ],
)
def test_a_refused_start_leaves_no_subject(cli, tmp_path: Path, flags, code, said):
    bad = tmp_path / "bench.yaml"
    bad.write_text("network: [not, a, mapping]\n")
    flags = tuple(str(bad) if f == "BAD" else f for f in flags)
    said = str(bad) if said == "BAD" else said
    root = tmp_path / "sessions"
    r = cli(
        "session", "start", "--subject", "07", "--sessions-dir", str(root), "--backend", "go1",
        *flags, *OPERATOR,
    )  # fmt: skip
    assert r.code == code and said in one_line(r.err)
    assert not (root / "07").exists()


def test_a_start_that_performed_no_handshake_may_be_started_again(cli, tmp_path: Path):
    """A start whose robot never answered (a silent port: started, then interrupted before any
    handshake) leaves a subject that `start` sets aside and reuses."""
    root = tmp_path
    folder = root / "07"
    folder.mkdir()
    (folder / "handshakes").mkdir()
    started = {"type": "started", "subject": "07", "seed": 1, "backend": "go1"}
    (folder / "events.jsonl").write_text(
        json.dumps(started) + "\n" + json.dumps({"type": "interrupted", "reason": "no link"}) + "\n"
    )
    r = cli(
        "session", "start", "--subject", "07", "--protocol", TINY, "--sessions-dir", str(root),
        "--virtual-subject", "4", "--no-input", "--seed", "9",
    )  # fmt: skip
    assert r.code == 0, r.err
    assert "set aside as .07.unused-" in r.err
    assert summary(folder)["status"] == "complete"
    aside = list(root.glob(".07.unused-*"))
    assert len(aside) == 1 and (aside[0] / "events.jsonl").read_text().count("\n") == 2
    listed = cli("session", "list", "--sessions-dir", str(root))
    assert "unused" not in listed.out and "unreadable" not in listed.out


def test_a_subject_with_a_performed_handshake_is_never_reused(cli, tmp_path, keyboard_session):
    folder = keyboard_session(tmp_path, keys="")
    assert "performed" in kinds(folder)
    before = snapshot(folder)
    r = cli(
        "session", "start", "--subject", "07", "--protocol", TINY, "--sessions-dir", str(tmp_path),
        "--virtual-subject", "4", "--no-input",
    )  # fmt: skip
    assert r.code == 5 and snapshot(folder) == before


# --- item 8: a kill between creating the folder and the first event ---------------------------


@pytest.mark.slow
def test_a_kill_while_creating_the_subject_leaves_nothing_half_made(tmp_path: Path):
    killed = _session(tmp_path, "start", "R", TINY, crash="create:1")
    assert killed.returncode == -signal.SIGKILL
    assert not (tmp_path / "R").exists()  # the half-made folder is hidden aside, never the subject
    again = _session(tmp_path, "start", "R", TINY)
    assert again.returncode == 0, again.stderr
    assert summary(tmp_path / "R")["status"] == "complete"
    assert not list(tmp_path.glob(".R.new-*"))


def test_a_folder_with_only_handshakes_from_an_older_version_is_reused(cli, tmp_path: Path):
    (tmp_path / "07" / "handshakes").mkdir(parents=True)
    resumed = cli("session", "resume", "--subject", "07", "--sessions-dir", str(tmp_path))
    assert resumed.code == 1 and "session start --subject 07" in one_line(resumed.err)
    r = cli(
        "session", "start", "--subject", "07", "--protocol", TINY, "--sessions-dir", str(tmp_path),
        "--virtual-subject", "4", "--no-input",
    )  # fmt: skip
    assert r.code == 0, r.err


# --- item 14: broken records: one line each, a named exit code, nothing changed -----------------


def _break(folder: Path, how: str) -> None:
    log = folder / "events.jsonl"
    lines = log.read_bytes().splitlines(keepends=True)
    if how == "empty":
        log.write_bytes(b"")
    elif how == "torn first event":
        log.write_bytes(lines[0][:40])
    elif how == "unknown trial":
        log.write_bytes(b"".join(lines) + b'{"type":"performed","trial":"T99","slot":"A"}\n')
    elif how == "missing field":
        event = json.loads(lines[1])
        del event["handshakes"]
        log.write_bytes(lines[0] + json.dumps(event).encode() + b"\n" + b"".join(lines[2:]))
    elif how == "not UTF-8":
        log.write_bytes(lines[0] + b'{"type":"answered","trial":"T01","answer":"\xff\xfe"}\n')
    elif how == "events is a folder":
        log.unlink()
        log.mkdir()
    elif how == "summary is a folder":
        (folder / "session.yaml").unlink()
        (folder / "session.yaml").mkdir()


@pytest.mark.parametrize(
    "how, said",
    [
        ("empty", "does not begin with a complete 'started' event"),
        ("torn first event", "does not begin with a complete 'started' event"),
        ("unknown trial", "names an unknown trial or lacks the field 'T99'"),
        ("missing field", "lacks the field 'handshakes'"),
        ("not UTF-8", "line 2 is not UTF-8 text"),
        ("events is a folder", "events.jsonl is not a file"),
        ("summary is a folder", "session.yaml cannot be read"),
    ],
)
def test_broken_records_are_one_line_exit_1_and_left_untouched(
    cli, tmp_path, how, said, keyboard_session
):
    folder = keyboard_session(tmp_path)
    _break(folder, how)
    before = snapshot(folder)
    for command in (("show", "07"), ("resume", "--subject", "07")):
        r = cli("session", *command, "--sessions-dir", str(tmp_path))
        assert r.code == 1, (command, r.err)
        line = one_line(r.err)
        assert said in line and "internal error" not in line
    assert snapshot(folder) == before


def test_a_sessions_dir_that_cannot_be_written_is_one_line(cli, tmp_path: Path):
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    r = cli(
        "session", "start", "--subject", "07", "--protocol", TINY,
        "--sessions-dir", str(blocker / "sessions"), "--virtual-subject", "4", "--no-input",
    )  # fmt: skip
    assert r.code == 1
    line = one_line(r.err)
    assert "choose a writable --sessions-dir" in line and "internal error" not in line
    assert blocker.read_text() == "x"


def test_a_full_disk_during_an_event_leaves_complete_lines_only(cli, tmp_path, monkeypatch):
    """The 9th event write hits ENOSPC half-way: the log is cut back, the command says so in one
    line, and a resume after freeing space appends to a clean log."""
    import errno

    real_write = os.write
    calls = {"events": 0}

    def full_disk(fd: int, data: bytes) -> int:
        if os.readlink(f"/proc/self/fd/{fd}").endswith("events.jsonl"):
            calls["events"] += 1
            if calls["events"] == 9:
                real_write(fd, data[: len(data) // 2])
                raise OSError(errno.ENOSPC, "No space left on device")
        return real_write(fd, data)

    monkeypatch.setattr(os, "write", full_disk)
    r = cli(
        "session", "start", "--subject", "07", "--protocol", TINY, "--sessions-dir", str(tmp_path),
        "--virtual-subject", "4", "--no-input", "--seed", "9",
    )  # fmt: skip
    monkeypatch.setattr(os, "write", real_write)
    assert r.code == 1, r.err
    assert "No space left on device" in r.err and "free some space" in r.err
    raw = (tmp_path / "07" / "events.jsonl").read_bytes()
    assert raw.endswith(b"\n")
    assert all(json.loads(line) for line in raw.splitlines())
    again = cli(
        "session", "resume", "--subject", "07", "--sessions-dir", str(tmp_path),
        "--virtual-subject", "4", "--no-input",
    )  # fmt: skip
    assert again.code == 0, again.err
    assert summary(tmp_path / "07")["status"] == "complete"


# --- item 1 through the CLI: a robot driven by another process; item 7: a robot that never answers


HOLD_ROBOT = (
    "import sys, time; from quadshake_cli.study.lock import robot_lock; "
    "lock = robot_lock('127.0.0.1', int(sys.argv[1])).acquire(); "
    "print('held', flush=True); time.sleep(60)"
)


def _silent_port() -> int:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]  # closed again: nothing answers there


def test_a_robot_driven_by_another_process_is_refused_before_any_record(cli, tmp_path, monkeypatch):
    monkeypatch.setenv("QUADSHAKE_LOCK_DIR", str(tmp_path / "locks"))
    port = _silent_port()
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD_ROBOT, str(port)],
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "QUADSHAKE_LOCK_DIR": str(tmp_path / "locks")},
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        r = cli(
            "session", "start", "--subject", "07", "--protocol", TINY, "--backend", "go1",
            "--robot-ip", "127.0.0.1", "--robot-port", str(port),
            "--sessions-dir", str(tmp_path / "other-lab"), "--virtual-subject", "1", "--no-input",
        )  # fmt: skip
    finally:
        holder.kill()
        holder.wait()
    assert r.code == 5
    assert f"robot 127.0.0.1:{port} is in use by process {holder.pid}" in one_line(r.err)
    assert not (tmp_path / "other-lab" / "07").exists()


@pytest.mark.slow
@pytest.mark.udp  # a control process waits for states: one at a time with the other go1 tests
def test_a_start_on_a_silent_robot_leaves_a_subject_that_start_reuses(cli, tmp_path, monkeypatch):
    monkeypatch.setenv("QUADSHAKE_LOCK_DIR", str(tmp_path / "locks"))
    silent = cli(
        "session", "start", "--subject", "07", "--protocol", TINY, "--backend", "go1",
        "--robot-ip", "127.0.0.1", "--robot-port", str(_silent_port()),
        "--sessions-dir", str(tmp_path), "--virtual-subject", "4", "--no-input",
    )  # fmt: skip
    assert silent.code == 4, silent.err
    assert "performed" not in kinds(tmp_path / "07")
    again = cli(
        "session", "start", "--subject", "07", "--protocol", TINY, "--sessions-dir", str(tmp_path),
        "--virtual-subject", "4", "--no-input", "--seed", "9",
    )  # fmt: skip
    assert again.code == 0, again.err
    assert summary(tmp_path / "07")["status"] == "complete"
    assert summary(tmp_path / "07")["backend"] == "sim"
