"""Compact records of physics-free studies: MemoryRecords under the runner, one study file."""

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from quadshake_cli.hal.instant import empty_recording
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.study.compact import STUDY_FILE, MemoryRecords, StudyFile, read_study_file
from quadshake_cli.study.errors import CorruptRecords, SessionExists


def summary(subject: str) -> dict:
    return {"subject": subject, "status": "complete", "rating": "happy", "x": np.float64(0.5)}


def test_memory_records_keep_events_as_they_read_back_and_refuse_samples(tmp_path):
    records = MemoryRecords(tmp_path, "sim001")
    records.create({"type": "started", "pair": (1, 2), "w": np.array([0.5, 0.25])})
    assert records.events() == [{"type": "started", "pair": [1, 2], "w": [0.5, 0.25]}]
    with pytest.raises(SessionExists):
        records.create({"type": "started"})
    assert records.summary_disagreement() is None and records.notes == []
    assert records.save_recording("T01A", empty_recording(Handshake(5, 2, 100))) is None
    assert records.relative(None) is None
    full = empty_recording(Handshake(5, 2, 100))
    full.t = np.zeros(3)
    with pytest.raises(ValueError, match="keep no samples"):
        records.save_recording("T01B", full)
    assert not list(tmp_path.iterdir())  # nothing written to disk


def test_study_file_keeps_complete_subjects_and_moves_a_torn_tail_aside(tmp_path):
    with StudyFile(tmp_path) as study:
        study.add(summary("sim001"))
        with pytest.raises(ValueError, match="only complete"):
            study.add({"subject": "sim002", "status": "running"})
    path = tmp_path / STUDY_FILE
    path.write_bytes(path.read_bytes() + b'{"format":"quadshake-insilico","subj')  # a kill
    assert list(read_study_file(tmp_path)) == ["sim001"]  # the torn line is not a subject
    with StudyFile(tmp_path) as study:
        assert study.torn is not None and study.torn.read_bytes().endswith(b'"subj')
        study.add(summary("sim002"))
    done = read_study_file(tmp_path)
    assert list(done) == ["sim001", "sim002"] and done["sim002"]["x"] == 0.5
    lines = path.read_text().splitlines()
    assert [json.loads(line)["version"] for line in lines] == [1, 1]
    path.write_text(lines[0] + "\nnot json\n" + lines[1] + "\n")
    with pytest.raises(CorruptRecords, match="line 2"):
        read_study_file(tmp_path)


def test_a_second_writer_of_the_same_study_is_refused(tmp_path):
    holder = textwrap.dedent(
        f"""
        import sys, time
        from quadshake_cli.study.compact import StudyFile
        with StudyFile({str(tmp_path)!r}):
            print("locked", flush=True)
            sys.stdin.read()
        """
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", holder], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout.readline().strip() == "locked"
        with pytest.raises(SessionExists, match="another process is writing"), StudyFile(tmp_path):
            pass
    finally:
        proc.communicate("", timeout=30)
    with StudyFile(tmp_path):  # free again once the holder is gone
        pass
