"""Whole sessions on the simulator, through the CLI, with the short test protocol."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml

SHORT = str(Path(__file__).resolve().parents[1] / "data" / "short.yaml")
TINY = str(Path(__file__).resolve().parents[1] / "data" / "tiny.yaml")  # 2 pairs, OPT, 1 pair
# short.yaml: 3 training pairs, the optimized handshake, 2 validation pairs.
HANDSHAKES = 3 * 2 + 1 + 2 * 2


def summary(folder: Path) -> dict:
    return yaml.safe_load((folder / "session.yaml").read_text())


def events(folder: Path) -> list[dict]:
    return [json.loads(line) for line in (folder / "events.jsonl").read_text().splitlines()]


def final_answers(folder: Path) -> dict[str, str]:
    return {t["trial"]: t["answer"] for t in summary(folder)["trials"]}


def test_unattended_virtual_subject_session_leaves_complete_records(cli, tmp_path: Path):
    r = cli(
        "session",
        "start",
        "--subject",
        "07",
        "--protocol",
        SHORT,
        "--sessions-dir",
        str(tmp_path),
        "--virtual-subject",
        "1",
        "--no-input",
        "--seed",
        "5",
    )
    assert r.code == 0, r.err
    folder = tmp_path / "07"
    s = summary(folder)
    assert s["status"] == "complete"
    assert s["pilot"] is True and s["simulated"] is True and s["responder"] == "VirtualSubject"
    assert s["seed"] == 5 and len(s["protocol_sha256"]) == 64
    assert s["answers"] == {"training": 3, "optimized": 1, "validation": 2}
    assert s["rating"] in ("happy", "neutral", "displeased")
    assert len(s["candidates"]) == 15 and len(s["beliefs"]) == 3
    csvs = sorted((folder / "handshakes").glob("*.csv"))
    assert len(csvs) == HANDSHAKES
    frame = pd.read_csv(csvs[0])  # one line, as promised
    shaking = frame[frame["state"] == "shaking"]
    assert len(shaking) == 1000  # 1 s at 1 kHz
    assert frame["t_s"].diff().dropna().round(6).eq(0.001).all()
    # Validation: the optimized handshake is in every pair, on a recorded side.
    val = [t for t in s["trials"] if t["phase"] == "validation"]
    opt = next(t for t in s["trials"] if t["phase"] == "optimized")["handshakes"]["O"]
    for t in val:
        assert t["handshakes"][t["optimized_slot"]] == opt
    assert "PILOT" in r.err or "pilot" in r.err.lower() or "subject 07" in r.out
    # Every CSV is named in the records, none twice.
    named = [rec["csv"] for t in s["trials"] for rec in t["recordings"]]
    assert sorted(named) == sorted(f"handshakes/{p.name}" for p in csvs)


def test_an_existing_subject_is_refused_with_the_resume_hint(cli, tmp_path: Path):
    (tmp_path / "07").mkdir()
    (tmp_path / "07" / "events.jsonl").write_text("")
    r = cli(
        "session",
        "start",
        "--subject",
        "07",
        "--sessions-dir",
        str(tmp_path),
        "--virtual-subject",
        "1",
        "--no-input",
    )
    assert r.code == 5
    assert "session resume --subject 07" in r.err and len(r.err.strip().splitlines()) == 1


@pytest.mark.parametrize("subject", ["../x", "a/b", "", "x" * 200, "bad\x07id"])
def test_hostile_subject_ids_are_refused(cli, tmp_path: Path, subject):
    r = cli(
        "session",
        "start",
        "--subject",
        subject,
        "--sessions-dir",
        str(tmp_path),
        "--virtual-subject",
        "1",
        "--no-input",
    )
    assert r.code == 2
    assert len(r.err.strip().splitlines()) == 1 and "Traceback" not in r.err
    assert list(tmp_path.iterdir()) == []


def test_no_input_without_a_virtual_subject_fails_clearly_and_keeps_what_was_done(cli, tmp_path):
    r = cli(
        "session",
        "start",
        "--subject",
        "08",
        "--protocol",
        SHORT,
        "--sessions-dir",
        str(tmp_path),
        "--no-input",
        "--consent",
        "--group",
        "female",
    )
    assert r.code == 1
    assert "T01 needs an answer but --no-input was given" in r.err
    s = summary(tmp_path / "08")
    assert s["status"] == "interrupted"
    assert len(list((tmp_path / "08" / "handshakes").glob("*.csv"))) == 2  # both handshakes kept


def test_a_whole_session_typed_key_by_key(cli, tmp_path: Path):
    # T01: a bad key, then a. T02: replay, then undo (back to T01, answered b), T02 about equal.
    # T03: a. Rating: a wrong key then h. V01: a, V02: b.
    keys = "x a  r u b =  a  z h  a b"
    r = cli(
        "session",
        "start",
        "--subject",
        "11",
        "--protocol",
        SHORT,
        "--sessions-dir",
        str(tmp_path),
        "--seed",
        "3",
        "--group",
        "male",
        "--age",
        "30",
        "--operator",
        "AB",
        "--consent",
        keys=keys,
    )
    assert r.code == 0, r.err
    folder = tmp_path / "11"
    s = summary(folder)
    assert s["status"] == "complete" and s["pilot"] is False and s["simulated"] is True
    answers = final_answers(folder)
    assert answers == {
        "T01": "B",
        "T02": "equal",
        "T03": "A",
        "OPT": "happy",
        "V01": "A",
        "V02": "B",
    }
    assert s["metadata"]["group"] == "male" and s["metadata"]["age"] == 30
    kinds = [e["type"] for e in events(folder)]
    assert kinds.count("undone") == 1
    t02 = next(t for t in s["trials"] if t["trial"] == "T02")
    assert [rec["replay"] for rec in t02["recordings"]] == [0, 0, 1, 1]
    assert {rec["csv"] for rec in t02["recordings"]} == {
        "handshakes/T02A.csv",
        "handshakes/T02B.csv",
        "handshakes/T02A-r1.csv",
        "handshakes/T02B-r1.csv",
    }
    # T01 was not performed again by the undo: the subject is asked, not shaken again.
    t01 = next(t for t in s["trials"] if t["trial"] == "T01")
    assert len(t01["recordings"]) == 2
    # 5 belief updates: T01 a, T01 undone, T01 b, T02 =, T03 a.
    assert [b["answers"] for b in s["beliefs"]] == [1, 0, 1, 2, 3]
    v = s["validation"]
    opt_slots = [t["optimized_slot"] for t in s["trials"] if t["phase"] == "validation"]
    assert v["optimized_wins"] == sum(
        slot == ans for slot, ans in zip(opt_slots, ["A", "B"], strict=True)
    )


def test_q_stops_safely_exit_130_and_resume_finishes(cli, tmp_path: Path):
    r = cli(
        "session",
        "start",
        "--subject",
        "12",
        "--protocol",
        SHORT,
        "--sessions-dir",
        str(tmp_path),
        "--seed",
        "3",
        "--group",
        "female",
        "--age",
        "41",
        "--operator",
        "AB",
        "--consent",
        keys="a q",
    )
    assert r.code == 130
    assert summary(tmp_path / "12")["status"] == "interrupted"
    assert final_answers(tmp_path / "12")["T01"] == "A"
    r = cli(
        "session", "resume", "--subject", "12", "--sessions-dir", str(tmp_path), keys="b a h a a"
    )
    assert r.code == 0, r.err
    # the screen says what came before: the last answer, and that T02 was shaken already
    assert "last answer: T01: A preferred (before the interruption)" in r.err
    t02 = next(line for line in r.err.splitlines() if "waiting for the answer" in line)
    assert "T02" in t02 and "performed before the interruption: [r] replays them" in t02
    answers = final_answers(tmp_path / "12")
    assert answers == {"T01": "A", "T02": "B", "T03": "A", "OPT": "happy", "V01": "A", "V02": "A"}
    assert summary(tmp_path / "12")["status"] == "complete"


def test_list_show_refit_and_a_corrupted_summary(cli, tmp_path: Path):
    argv = ["session", "start", "--subject", "21", "--protocol", TINY, "--sessions-dir"]
    assert (
        cli(*argv, str(tmp_path), "--virtual-subject", "4", "--no-input", "--seed", "9").code == 0
    )
    listed = cli("session", "list", "--sessions-dir", str(tmp_path))
    assert listed.code == 0 and "21" in listed.out and "complete" in listed.out
    shown = cli("session", "show", "21", "--sessions-dir", str(tmp_path))
    assert shown.code == 0 and "T02" in shown.out and "optimum" in shown.out
    refit = cli("session", "refit", "21", "--model", "ideal-point", "--sessions-dir", str(tmp_path))
    assert refit.code == 0, refit.err
    assert "90 % credible interval of amplitude: " in refit.out
    lead = cli(
        "session", "refit", "21", "--model", "ideal-point-lead", "--sessions-dir", str(tmp_path)
    )
    assert lead.code == 0 and "refitted with model ideal_point_lead" in lead.out, lead.err
    # A corrupted summary is reported in one line and never overwritten.
    path = tmp_path / "21" / "session.yaml"
    path.write_text("status: [broken\n")
    for command in (("session", "show", "21"), ("session", "resume", "--subject", "21")):
        r = cli(*command, "--sessions-dir", str(tmp_path))
        assert r.code == 1 and "not valid YAML; it was left untouched" in r.err
    assert path.read_text() == "status: [broken\n"
    listed = cli("session", "list", "--sessions-dir", str(tmp_path))
    assert "unreadable" in listed.out or "21" in listed.out


# --- kill -9 and resume --------------------------------------------------------------------------


def _start_cmd(folder: Path, subject: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "quadshake_cli",
        "session",
        "start",
        "--subject",
        subject,
        "--protocol",
        TINY,
        "--sessions-dir",
        str(folder),
        "--virtual-subject",
        "6",
        "--no-input",
        "--seed",
        "13",
    ]


def _resume(folder: Path, subject: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "quadshake_cli",
            "session",
            "resume",
            "--subject",
            subject,
            "--sessions-dir",
            str(folder),
            "--virtual-subject",
            "6",
            "--no-input",
        ],
        capture_output=True,
        text=True,
    )


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory) -> dict[str, str]:
    folder = tmp_path_factory.mktemp("reference")
    subprocess.run(_start_cmd(folder, "K"), check=True, capture_output=True)
    return final_answers(folder / "K")


def _check_complete_and_consistent(folder: Path, reference: dict[str, str]) -> None:
    s = summary(folder)
    assert s["status"] == "complete"
    assert final_answers(folder) == reference  # nothing lost, nothing changed
    answered = [e["trial"] for e in events(folder) if e["type"] == "answered"]
    assert len(answered) == len(set(answered)) == len(reference)  # nothing duplicated
    named = [rec["csv"] for t in s["trials"] for rec in t["recordings"]]
    assert len(named) == len(set(named))
    for name in named:
        assert (folder / name).is_file()


@pytest.mark.slow
@pytest.mark.parametrize("crash", ["csv:2", "yaml:9", "event:14"])
def test_sigkill_at_a_named_point_then_resume(tmp_path: Path, crash, uninterrupted):
    env = {**os.environ, "QUADSHAKE_CRASH_AT": crash}
    killed = subprocess.run(_start_cmd(tmp_path, "K"), env=env, capture_output=True)
    assert killed.returncode == -signal.SIGKILL
    resumed = _resume(tmp_path, "K")
    assert resumed.returncode == 0, resumed.stderr
    _check_complete_and_consistent(tmp_path / "K", uninterrupted)


@pytest.mark.slow
def test_sigkill_during_a_handshake_then_resume(tmp_path: Path, uninterrupted):
    proc = subprocess.Popen(
        _start_cmd(tmp_path, "K"), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    log = tmp_path / "K" / "events.jsonl"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if log.exists() and '"trial":"T02","phase"' in log.read_text():
            break
        time.sleep(0.01)
    time.sleep(0.3)  # T02A is being performed now
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    resumed = _resume(tmp_path, "K")
    assert resumed.returncode == 0, resumed.stderr
    _check_complete_and_consistent(tmp_path / "K", uninterrupted)
