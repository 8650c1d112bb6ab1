import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from quadshake_cli.study.errors import CorruptRecords, SessionExists, SessionNotFound
from quadshake_cli.study.records import SessionRecords, atomic_write_text

STARTED = {"type": "started", "subject": "07"}


def test_a_subject_is_created_once_and_never_overwritten(tmp_path: Path):
    records = SessionRecords(tmp_path, "07").create({"type": "started", "subject": "07"})
    records.append({"type": "performed", "trial": "T01"})
    with pytest.raises(SessionExists, match="session resume --subject 07"):
        SessionRecords(tmp_path, "07").create(STARTED)
    assert records.events() == [
        {"type": "started", "subject": "07"},
        {"type": "performed", "trial": "T01"},
    ]


def test_events_survive_a_torn_last_line(tmp_path: Path):
    records = SessionRecords(tmp_path, "07").create({"type": "started", "n": 1})
    records.append({"type": "answered", "n": 2})
    with open(records.path / "events.jsonl", "a") as fh:
        fh.write('{"type": "answ')  # the process died mid-write
    assert [e["n"] for e in records.events()] == [1, 2]


def test_a_corrupt_line_in_the_middle_is_an_error_that_touches_nothing(tmp_path: Path):
    records = SessionRecords(tmp_path, "07").create(STARTED)
    (records.path / "events.jsonl").write_text('{"type": "started"}\nnot json\n{"type": "x"}\n')
    before = (records.path / "events.jsonl").read_bytes()
    with pytest.raises(CorruptRecords, match="line 2 is not valid JSON"):
        records.events()
    assert (records.path / "events.jsonl").read_bytes() == before


def test_corrupted_summary_gives_a_clear_error_and_stays(tmp_path: Path):
    records = SessionRecords(tmp_path, "07").create(STARTED)
    (records.path / "session.yaml").write_text("subject: [07\n")
    with pytest.raises(CorruptRecords, match="not valid YAML; it was left untouched"):
        records.read_summary()
    assert (records.path / "session.yaml").read_text() == "subject: [07\n"


def test_missing_session_points_to_start(tmp_path: Path):
    with pytest.raises(SessionNotFound, match="session start --subject 09"):
        SessionRecords(tmp_path, "09").require()


def test_replays_get_new_csv_names(tmp_path: Path):
    records = SessionRecords(tmp_path, "07").create(STARTED)
    first = records.handshake_path("T01A")
    first.write_text("x")
    second = records.handshake_path("T01A")
    second.write_text("y")
    assert (first.name, second.name, records.handshake_path("T01A").name) == (
        "T01A.csv",
        "T01A-r1.csv",
        "T01A-r2.csv",
    )


def test_a_kill_during_a_rewrite_leaves_the_old_summary(tmp_path: Path):
    target = tmp_path / "session.yaml"
    atomic_write_text(target, "subject: '07'\nstatus: running\n")
    code = (
        "import sys; from pathlib import Path; "
        "from quadshake_cli.study.records import atomic_write_text, CrashPoints; "
        f"atomic_write_text(Path({str(target)!r}), 'subject: 07\\nstatus: complete\\n' * 100, "
        "CrashPoints('yaml:1'))"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True)
    assert proc.returncode == -9  # SIGKILL half-way through writing the temp file
    assert target.read_text() == "subject: '07'\nstatus: running\n"
    leftovers = [p.name for p in tmp_path.iterdir()]
    assert ".session.yaml.tmp" in leftovers  # the torn temp file; never read


def test_events_are_json_lines_with_numpy_values(tmp_path: Path):
    import numpy as np

    records = SessionRecords(tmp_path, "07").create(STARTED)
    records.append({"type": "belief", "mean": np.array([0.5, -0.5]), "n": np.int64(3)})
    first, line = (records.path / "events.jsonl").read_text().splitlines()
    assert json.loads(line) == {"type": "belief", "mean": [0.5, -0.5], "n": 3}
    assert os.path.getsize(records.path / "events.jsonl") == len(first) + len(line) + 2
