"""schema_version: written by the writers, older records accepted, newer ones refused in one line."""

from __future__ import annotations

import json

import pytest
import yaml

from quadshake_cli.analysis.loader import MalformedSession, _read_summary
from quadshake_cli.records.schema import SCHEMA_VERSION, SchemaVersionError, schema_version
from quadshake_cli.records.summary_file import write_summary
from quadshake_cli.study.errors import CorruptRecords
from quadshake_cli.study.records import SessionRecords


def test_the_writers_stamp_the_version(tmp_path):
    records = SessionRecords(tmp_path, "07").create({"type": "started", "subject": "07"})
    first = json.loads((records.path / "events.jsonl").read_text().splitlines()[0])
    assert first == {"schema_version": SCHEMA_VERSION, "type": "started", "subject": "07"}
    assert records.events() == [{"type": "started", "subject": "07"}]  # a file fact, not an event's
    records.write_summary({"subject": "07", "status": "running"})
    text = (records.path / "session.yaml").read_text()
    assert text.startswith(f"schema_version: {SCHEMA_VERSION}\nsubject: '07'\n")


def test_unversioned_records_are_read_as_version_0(tmp_path):
    assert schema_version({"subject": "07"}, "x") == 0
    folder = tmp_path / "07"
    (folder / "handshakes").mkdir(parents=True)
    (folder / "events.jsonl").write_text('{"type":"started","subject":"07"}\n')
    (folder / "session.yaml").write_text("subject: '07'\nstatus: running\n")
    records = SessionRecords(tmp_path, "07")
    assert records.events() == [{"type": "started", "subject": "07"}]
    assert records.read_summary()["status"] == "running"
    assert _read_summary(folder / "session.yaml")["subject"] == "07"


def test_a_newer_schema_is_refused_in_one_line(tmp_path):
    newer = SCHEMA_VERSION + 1
    with pytest.raises(SchemaVersionError, match=f"records schema {newer}.*upgrade quadshake"):
        schema_version({"schema_version": newer}, "session.yaml")
    with pytest.raises(SchemaVersionError, match="not a whole number"):
        schema_version({"schema_version": "1"}, "session.yaml")
    folder = tmp_path / "07"
    folder.mkdir()
    line = json.dumps({"schema_version": newer, "type": "started", "subject": "07"})
    (folder / "events.jsonl").write_text(line + "\n")
    write_summary(folder / "session.yaml", {"subject": "07"})
    text = (
        (folder / "session.yaml")
        .read_text()
        .replace(f"schema_version: {SCHEMA_VERSION}", f"schema_version: {newer}")
    )
    (folder / "session.yaml").write_text(text)
    records = SessionRecords(tmp_path, "07")
    with pytest.raises(CorruptRecords, match="upgrade quadshake") as events_error:
        records.events()
    with pytest.raises(CorruptRecords, match="upgrade quadshake") as summary_error:
        records.read_summary()
    for error in (events_error, summary_error):
        assert "\n" not in str(error.value)
    with pytest.raises(MalformedSession, match="upgrade quadshake"):
        _read_summary(folder / "session.yaml")
    assert yaml.safe_load(text)["schema_version"] == newer  # left untouched
