"""Chaos: a session killed (SIGKILL) at random crash points, some of its resumes killed again, must
end with exactly the records of the uninterrupted run of the same seed.

QUADSHAKE_CHAOS_KILLS sets the number of kills (default 3, so that `make test` stays fast;
`make chaos` runs 50); QUADSHAKE_CHAOS_SEED picks them (default 2026). Kill points are
QUADSHAKE_CRASH_AT=POINT:N of study/records.py: after the N-th event, half-way through the N-th
summary rewrite, after the N-th handshake CSV, or while the subject's folder is created.
"""

import json
import os
import signal
from pathlib import Path

import numpy as np
import pytest
import yaml
from session_process import run_session

TINY = str(Path(__file__).resolve().parents[1] / "data" / "tiny.yaml")
KILLS = int(os.environ.get("QUADSHAKE_CHAOS_KILLS", "3"))
SEED = int(os.environ.get("QUADSHAKE_CHAOS_SEED", "2026"))


def _run(root: Path, command: str, subject: str, crash: str | None = None):
    return run_session(root, command, subject, TINY, crash)


def _events(folder: Path) -> list[dict]:
    return [json.loads(line) for line in (folder / "events.jsonl").read_text().splitlines()]


def _without_time(event: dict) -> dict:
    return {k: v for k, v in event.items() if k != "t"}


def _record(folder: Path) -> dict:
    """What must not differ from the uninterrupted run: answers, plans, beliefs, optimum."""
    events = _events(folder)
    summary = yaml.safe_load((folder / "session.yaml").read_text())
    plans = [_without_time(e) for e in events if e["type"] == "planned"]
    beliefs = [
        (b["answers"], tuple(np.round(b["mean"], 12))) for b in summary["beliefs"] if "mean" in b
    ]
    return {
        "status": summary["status"],
        "answers": {t["trial"]: t["answer"] for t in summary["trials"]},
        "plans": plans,
        "beliefs": beliefs,
        "optimum": summary["optimum"]["handshake"],
        "validation": summary["validation"],
    }


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> tuple[dict, dict[str, int]]:
    root = tmp_path_factory.mktemp("reference")
    assert _run(root, "start", "R").returncode == 0
    folder = root / "R"
    counts = {
        "event": len(_events(folder)),
        "csv": len(list((folder / "handshakes").glob("*.csv"))),
        "yaml": len(_events(folder)),  # one summary rewrite per event
    }
    return _record(folder), counts


def _kill_plan(rng: np.random.Generator, counts: dict[str, int]) -> tuple[str, str | None]:
    """(the start's crash point, a crash point of the first resume or None)."""
    point = str(rng.choice(["event", "event", "event", "csv", "yaml", "create"]))
    first = "create:1" if point == "create" else f"{point}:{rng.integers(1, counts[point] + 1)}"
    second = None
    if rng.random() < 0.35:  # kill the resume too, somewhere in what it still has to do
        second = f"event:{rng.integers(1, counts['event'] // 2 + 1)}"
    return first, second


@pytest.mark.slow
def test_random_kills_and_resumes_end_with_the_uninterrupted_records(tmp_path, reference):
    expected, counts = reference
    rng = np.random.default_rng(SEED)
    failures = []
    for k in range(KILLS):
        subject = f"K{k:02d}"
        first, second = _kill_plan(rng, counts)
        killed = _run(tmp_path, "start", subject, crash=first)
        assert killed.returncode == -signal.SIGKILL, (first, killed.stderr)
        folder = tmp_path / subject
        for crash in [second, None] if second else [None]:
            command = "resume" if folder.exists() else "start"  # "create" kills leave no folder
            done = _run(tmp_path, command, subject, crash=crash)
            if done.returncode == -signal.SIGKILL:
                continue  # the second kill hit: resume once more
            if done.returncode == 1 and "already complete" in done.stderr:
                break  # killed right after `completed`: the resume repaired the summary
            assert done.returncode == 0, (subject, first, crash, done.stderr)
            break
        got = _record(folder)
        if got != expected:
            diff = {key: (got[key], expected[key]) for key in got if got[key] != expected[key]}
            failures.append((subject, first, second, diff))
            continue
        events = _events(folder)
        first_shakes = [(e["trial"], e["slot"]) for e in events if e["type"] == "performed"]
        answered = [e["trial"] for e in events if e["type"] == "answered"]
        planned = [e["trial"] for e in events if e["type"] == "planned"]
        for what, items in (("handshake", first_shakes), ("answer", answered), ("plan", planned)):
            if len(items) != len(set(items)):
                failures.append((subject, first, second, f"a duplicate {what}: {items}"))
        shaken = {(p["trial"], slot) for p in expected["plans"] for slot in p["handshakes"]}
        if set(first_shakes) != shaken:
            failures.append((subject, first, second, f"handshakes {sorted(first_shakes)}"))
        for e in events:
            if e["type"] == "performed" and not (folder / e["csv"]).is_file():
                failures.append((subject, first, second, f"missing {e['csv']}"))
    assert failures == [], failures
