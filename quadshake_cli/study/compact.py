"""Compact records for `simulate --physics none`: one file per study instead of a folder per subject.

A physics-free virtual subject costs a few hundred milliseconds of learner updates; writing its
~200 events one fsync at a time, and rewriting its session.yaml after each, would cost more than
that. So such a subject's session runs through the same `SessionRunner` on `MemoryRecords` (the
`SessionRecords` interface, kept in memory), and when it is complete its summary — exactly what
session.yaml would hold — becomes one JSON line of ``<sessions>/insilico.jsonl``:

    {"format": "quadshake-insilico", "version": 1, "subject": "sim001", "summary": {...}}

``summary`` has the session.yaml schema (subject, status, pilot, simulated, backend "instant",
metadata with ``physics: none`` and the virtual subject's hidden truth, protocol snapshot,
candidates, trials with their answers, beliefs, optimum, rating, validation). Its recordings have
no CSV (``csv: null``): nothing physical was simulated. Only the study's process writes the file
(workers return their subject), each line written whole and fsync'd; a torn last line (a kill
mid-write) is moved aside to ``insilico.jsonl.torn-<time>`` before the next append. A subject is
in the file only once it is complete: a rerun of a killed study keeps those and runs the others
again from their seed, which gives the answers they would have given. analysis.loader reads the
file beside the subject folders.

Crash tests: QUADSHAKE_CRASH_AT=subject:N kills the process (SIGKILL) right after the N-th subject
line is written, study-line:N half-way through writing it (see records.CrashPoints).
"""

from __future__ import annotations

import fcntl
import functools
import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from quadshake_cli.records import jsonl
from quadshake_cli.records.layout import STUDY_FILE, study_line_summary
from quadshake_cli.records.layout import STUDY_FORMAT as FORMAT
from quadshake_cli.records.layout import STUDY_FORMAT_VERSION as VERSION
from quadshake_cli.records.schema import SchemaVersionError, schema_version
from quadshake_cli.study.errors import CorruptRecords, SessionExists, SessionNotFound
from quadshake_cli.study.records import CrashPoints
from quadshake_cli.study.subject import validate_subject_id

__all__ = ["FORMAT", "STUDY_FILE", "VERSION", "MemoryRecords", "StudyFile", "read_study_file"]


def plain(value: Any) -> Any:
    """value as it reads back from JSON (tuples → lists, numpy → Python), like a stored event."""
    return json.loads(json.dumps(value, default=jsonl.jsonable))


class MemoryRecords:
    """One subject's records in memory, with the interface the session runner uses.

    Events are kept (as they would read back from events.jsonl), the latest summary replaces the
    previous one, and a recording must be empty (`hal.instant`): there is nowhere to put samples.
    """

    def __init__(self, sessions_dir: Path, subject: str) -> None:
        self.subject = validate_subject_id(subject)
        self.root = Path(sessions_dir)
        self.path = self.root / STUDY_FILE  # where the subject ends up (messages name it)
        self._events: list[dict[str, Any]] = []
        self._summary: dict[str, Any] | None = None
        self.notes: list[str] = []  # notes for the operator (SessionRecords has some; none here)

    def create(self, first_event: dict[str, Any]) -> MemoryRecords:
        """Start the subject's records with their first event (as SessionRecords.create)."""
        self.ensure_new()
        self.append(first_event)
        return self

    def ensure_new(self) -> MemoryRecords:
        if self._events:
            raise SessionExists(f"subject {self.subject} already has records in memory")
        return self

    def require(self) -> MemoryRecords:
        if not self._events:
            raise SessionNotFound(f"no session for subject {self.subject} in memory")
        return self

    def append(self, event: dict[str, Any]) -> None:
        self._events.append(plain(event))

    def events(self) -> list[dict[str, Any]]:
        return [dict(e) for e in self._events]

    def write_summary(self, summary: dict[str, Any]) -> None:
        self._summary = summary

    def read_summary(self) -> dict[str, Any]:
        if self._summary is None:
            raise SessionNotFound(f"subject {self.subject} has no summary yet")
        return plain(self._summary)

    def check_summary(self) -> None:
        return None

    def summary_disagreement(self) -> str | None:
        """Never: the summary in memory is the one just written from the events."""
        return None

    def seal_tail(self) -> None:
        """Nothing to seal: an event in memory is never torn."""
        return None

    def save_recording(self, name: str, recording) -> None:
        if len(recording):
            raise ValueError(
                f"{name}: compact records keep no samples ({len(recording)} given); "
                "a recording with physics belongs in a subject folder"
            )
        return None

    def relative(self, path: Path | None) -> str | None:
        return None if path is None else str(path)


class StudyFile:
    """``<sessions>/insilico.jsonl``: the complete physics-free subjects of one study.

    Open it with `with StudyFile(folder) as f:` — it takes an exclusive lock (a second process
    writing the same study is refused with SessionExists) and repairs a torn tail first.
    """

    def __init__(self, sessions_dir: Path) -> None:
        self.folder = Path(sessions_dir)
        self.path = self.folder / STUDY_FILE
        self.torn: Path | None = None  # where a torn tail was moved, if there was one
        self.crash = CrashPoints(os.environ.get("QUADSHAKE_CRASH_AT"))
        self._fh = None

    def __enter__(self) -> StudyFile:
        self.folder.mkdir(parents=True, exist_ok=True)
        fh = open(self.path, "a+b")
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.close()
            raise SessionExists(
                f"another process is writing {self.path}; wait for it to finish "
                "or choose a new --out"
            ) from None
        self._fh = fh
        self._repair_tail()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def _repair_tail(self) -> None:
        self.torn = jsonl.seal_tail(self.path).torn

    def add(self, summary: dict[str, Any]) -> None:
        """Append one complete subject's summary as a single fsync'd line."""
        if summary.get("status") != "complete":
            raise ValueError(f"subject {summary.get('subject')}: only complete subjects are kept")
        line = {
            "format": FORMAT,
            "version": VERSION,
            "subject": summary["subject"],
            "summary": summary,
        }
        halfway = None
        if self.crash.point == "study-line":  # a kill half-way through a line (crash tests)
            halfway = functools.partial(self.crash.reach, "study-line")
        jsonl.append_line(self._fh.fileno(), jsonl.encode_line(line), halfway)
        self.crash.reach("subject")


def read_study_file(sessions_dir: Path) -> dict[str, dict[str, Any]]:
    """subject → summary of every complete subject in ``<sessions>/insilico.jsonl`` (none if there
    is no file). A torn last line is ignored; any other bad line raises CorruptRecords."""
    return dict(_iter_lines(Path(sessions_dir) / STUDY_FILE))


def _iter_lines(path: Path) -> Iterator[tuple[str, dict[str, Any]]]:
    try:
        for number, _, entry in jsonl.read_lines(path):
            summary = study_line_summary(entry)
            if summary is None:
                raise CorruptRecords(
                    f"{path}: line {number} is not a {FORMAT} line; left untouched"
                )
            schema_version(summary, f"{path}: line {number}")
            yield str(entry["subject"]), summary
    except jsonl.BadLine as exc:
        raise CorruptRecords(f"{exc}; left untouched") from None
    except SchemaVersionError as exc:
        raise CorruptRecords(str(exc)) from None
