"""A subject's records on disk: session.yaml, events.jsonl, handshakes/*.csv.

- events.jsonl is append-only, flushed and fsync'd per event: the source of truth for resume.
- session.yaml is a summary rewritten atomically (temp file → fsync → rename) after every change.
- Every handshake CSV is written (atomically) before its answer is asked, and never overwritten.
A crash at any instant leaves loadable records; an existing subject is never overwritten.

For crash tests, QUADSHAKE_CRASH_AT=POINT[:N] kills the process with SIGKILL at the N-th time a
named point is reached (points: event, csv, yaml, create); it is read only where records are
written.
"""

from __future__ import annotations

import errno
import functools
import hashlib
import os
import shutil
import signal
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from quadshake_cli.records import jsonl
from quadshake_cli.records import summary_file as summary_format
from quadshake_cli.records.atomic import atomic_write_text as _atomic_write_text
from quadshake_cli.records.atomic import fsync_dir as _fsync_dir
from quadshake_cli.records.layout import EVENTS_FILE, HANDSHAKES_DIR, SESSION_FILE, utc_stamp
from quadshake_cli.records.recording import write_recording
from quadshake_cli.records.schema import SchemaVersionError, schema_version, versioned
from quadshake_cli.study.errors import (
    CorruptRecords,
    RecordsUnwritable,
    SessionExists,
    SessionNotFound,
    StudyError,
)
from quadshake_cli.study.subject import validate_subject_id

__all__ = ["EVENTS_FILE", "HANDSHAKES_DIR", "SESSION_FILE", "SessionRecords", "atomic_write_text"]


class CrashPoints:
    """Fault injection for the kill tests: SIGKILL at the N-th pass of a named point."""

    def __init__(self, spec: str | None) -> None:
        self.point, self.at, self.seen = None, 0, 0
        if spec:
            point, _, count = spec.partition(":")
            self.point, self.at = point, int(count or 1)

    def reach(self, point: str) -> None:
        if point == self.point:
            self.seen += 1
            if self.seen == self.at:
                os.kill(os.getpid(), signal.SIGKILL)


def atomic_write_text(path: Path, text: str, crash: CrashPoints | None = None) -> None:
    """records.atomic's write; with crash points, the "yaml" point is half-way through it."""
    _atomic_write_text(
        path, text, None if crash is None else functools.partial(crash.reach, "yaml")
    )


class SessionRecords:
    """The folder sessions_dir/<subject>/ and everything in it.

    log_count / log_sha256: the number of complete events in events.jsonl and the SHA-256 of those
    lines, as last read or written by this object; every summary carries them (``events_log``) so
    that a summary that disagrees with the log is recognised and rebuilt from it.
    notes: one-line notes for the operator (a torn tail moved aside, a stale folder set aside).
    """

    def __init__(self, sessions_dir: Path, subject: str) -> None:
        self.subject = validate_subject_id(subject)
        self.root = Path(sessions_dir)
        self.path = self.root / self.subject
        self.crash = CrashPoints(os.environ.get("QUADSHAKE_CRASH_AT"))
        self.log_count = 0
        self._digest = hashlib.sha256()
        self.notes: list[str] = []

    @property
    def log_sha256(self) -> str:
        return self._digest.hexdigest()

    # --- creation and opening ---------------------------------------------------------------
    def _exists(self) -> SessionExists:
        return SessionExists(
            f"subject {self.subject} already has records in {self.path}; "
            f"continue it with `quadshake session resume --subject {self.subject}` "
            "or choose another subject ID"
        )

    def ensure_new(self) -> SessionRecords:
        """Refuse (SessionExists) early if the subject already has records that `start` may not
        reuse (see `reusable`)."""
        if self.path.exists() and not self.reusable():
            raise self._exists()
        return self

    def reusable(self) -> bool:
        """True if the folder holds no handshake CSV and its events (if any) are a 'started' with
        neither a performed handshake nor an answer: a start refused or killed before its first
        handshake, or a half-made folder of an older version. `start` sets it aside."""
        if not self.path.is_dir() or self.path.is_symlink():
            return False
        if any((self.path / HANDSHAKES_DIR).glob("*.csv")):
            return False
        if not (self.path / EVENTS_FILE).exists():
            return True
        try:
            events = self.events()
        except StudyError:
            return False  # unreadable records are never touched
        kinds = {e["type"] for e in events}
        return (
            bool(events)
            and events[0]["type"] == "started"
            and not kinds & {"performed", "answered"}
        )

    def create(self, first_event: dict[str, Any]) -> SessionRecords:
        """Make the subject's folder with its first event, atomically: built aside as
        .<subject>.new-<pid>, then renamed into place. Refuses (SessionExists) if the subject
        has records; a reusable folder (no handshake, no answer) is first set aside as
        .<subject>.unused-<time> (kept, hidden). Raises RecordsUnwritable with nothing changed
        if the sessions folder cannot be written. Hold the subject's lock while calling it."""
        if self.path.exists() or self.path.is_symlink():
            if not self.reusable():
                raise self._exists()
            aside = self.root / f".{self.subject}.unused-{utc_stamp()}"
            os.rename(self.path, aside)
            self.notes.append(
                f"subject {self.subject} had records without any handshake (a refused or killed "
                f"start); they were set aside as {aside.name}"
            )
        staging = self.root / f".{self.subject}.new-{os.getpid()}"
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            for leftover in self.root.glob(f".{self.subject}.new-*"):
                shutil.rmtree(leftover)  # of a killed start (the caller holds the lock)
            staging.mkdir()
            (staging / HANDSHAKES_DIR).mkdir()
            line = jsonl.encode_line(versioned(first_event))
            with open(staging / EVENTS_FILE, "wb") as fh:
                fh.write(line)
                fh.flush()
                os.fsync(fh.fileno())
            _fsync_dir(staging)
            self.crash.reach("create")
            os.rename(staging, self.path)
            _fsync_dir(self.root)
        except OSError as exc:
            shutil.rmtree(staging, ignore_errors=True)
            raise _unwritable(self.root, exc) from None
        self._digest = hashlib.sha256(line)
        self.log_count = 1
        self.crash.reach("event")  # event:N counts the first event too
        return self

    def require(self) -> SessionRecords:
        if not (self.path / EVENTS_FILE).exists():
            raise SessionNotFound(
                f"no session for subject {self.subject} in {self.root} "
                f"(start one with `quadshake session start --subject {self.subject}`)"
            )
        if not (self.path / EVENTS_FILE).is_file():
            raise CorruptRecords(
                f"{self.path / EVENTS_FILE} is not a file; the records were left untouched"
            )
        return self

    # --- events -----------------------------------------------------------------------------
    def seal_tail(self) -> None:
        """Make events.jsonl end on a complete line before anything is appended: a complete last
        event missing its newline gets it; a torn tail (a crash or a full disk mid-write) is
        moved to events.jsonl.torn-<time> and noted. Never glues an event onto a partial line."""
        path = self.path / EVENTS_FILE
        try:
            sealed = jsonl.seal_tail(path)
        except OSError as exc:
            raise _unwritable(self.path, exc) from None
        if sealed.torn is not None:
            self.notes.append(
                f"{path.name} ended in a torn line ({sealed.torn_bytes} bytes, a crash or a full "
                f"disk mid-write); it was moved to {sealed.torn.name} and the session continues "
                "from the last complete event"
            )

    def append(self, event: dict[str, Any]) -> None:
        """Append one event as a JSON line, flushed and fsync'd before returning. If the write
        fails (a full disk), the log is cut back to its last complete line and RecordsUnwritable
        is raised: no partial line is left for the next event to be glued onto."""
        line = jsonl.encode_line(event)
        path = self.path / EVENTS_FILE
        try:
            fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CLOEXEC)
        except OSError as exc:
            raise _unwritable(self.path, exc) from None
        try:
            jsonl.append_line(fd, line)
        except OSError as exc:
            raise _unwritable(self.path, exc) from None
        finally:
            os.close(fd)
        self._digest.update(line)
        self.log_count += 1
        self.crash.reach("event")

    def events(self) -> list[dict[str, Any]]:
        """Every complete event; a torn last line (a crash mid-write) is ignored. Sets log_count
        and log_sha256 to those of the complete lines."""
        return list(self._iter_events())

    def _iter_events(self) -> Iterator[dict[str, Any]]:
        path = self.path / EVENTS_FILE
        self._digest, self.log_count = hashlib.sha256(), 0
        try:
            data = path.read_bytes()
        except FileNotFoundError:
            return
        except OSError as exc:
            raise CorruptRecords(
                f"{path} cannot be read ({exc.strerror}); the records were left untouched"
            ) from None
        try:
            for number, raw, event in jsonl.iter_lines(data, path):
                if not isinstance(event, dict) or not isinstance(event.get("type"), str):
                    raise CorruptRecords(f"{path}: line {number} is not an event; left untouched")
                if not self.log_count:  # the first event carries the file's schema version
                    schema_version(event, str(path))
                    event = {k: v for k, v in event.items() if k != "schema_version"}
                self._digest.update(raw + b"\n")
                self.log_count += 1
                yield event
        except jsonl.BadLine as exc:
            raise CorruptRecords(f"{exc}; the records were left untouched") from None
        except SchemaVersionError as exc:
            raise CorruptRecords(str(exc)) from None

    # --- the summary ------------------------------------------------------------------------
    def write_summary(self, summary: dict[str, Any]) -> None:
        """Rewrite session.yaml atomically, stamped with the event log it summarises."""
        summary = {**summary, "events_log": {"count": self.log_count, "sha256": self.log_sha256}}
        try:
            summary_format.write_summary(
                self.path / SESSION_FILE, summary, functools.partial(self.crash.reach, "yaml")
            )
        except OSError as exc:
            raise _unwritable(self.path, exc) from None

    def read_summary(self) -> dict[str, Any]:
        import yaml

        path = self.path / SESSION_FILE
        try:
            data = summary_format.load_summary(path)
        except FileNotFoundError:
            raise SessionNotFound(f"{path} does not exist") from None
        except (yaml.YAMLError, UnicodeDecodeError, RecursionError, ValueError):
            raise CorruptRecords(
                f"{path} is not valid YAML; it was left untouched "
                "(events.jsonl is the source of truth: `session resume` rebuilds from it)"
            ) from None
        except OSError as exc:
            raise CorruptRecords(
                f"{path} cannot be read ({exc.strerror}); it was left untouched"
            ) from None
        if not isinstance(data, dict) or "subject" not in data:
            raise CorruptRecords(f"{path} is not a session summary; it was left untouched")
        try:
            schema_version(data, str(path))
        except SchemaVersionError as exc:
            raise CorruptRecords(str(exc)) from None
        return data

    def check_summary(self) -> None:
        """Raise CorruptRecords if session.yaml exists and cannot be read (a missing one is fine:
        a crash before the first summary; it is rebuilt from the events)."""
        if (self.path / SESSION_FILE).exists():
            self.read_summary()

    def summary_disagreement(self) -> str | None:
        """Why session.yaml does not summarise the current event log (None if it does). Call
        after events(). A summary without the ``events_log`` stamp is judged by its count only."""
        if not (self.path / SESSION_FILE).exists():
            return "session.yaml is missing"
        stamp = self.read_summary().get("events_log")
        if not isinstance(stamp, dict):
            return "session.yaml carries no events_log stamp"
        if stamp.get("count") != self.log_count:
            return (
                f"session.yaml summarises {stamp.get('count')} events, "
                f"events.jsonl holds {self.log_count}"
            )
        if stamp.get("sha256") != self.log_sha256:
            return "session.yaml was made from other events than events.jsonl holds"
        return None

    # --- handshakes -------------------------------------------------------------------------
    def handshake_path(self, name: str) -> Path:
        """A new CSV path handshakes/<name>.csv; a replay gets <name>-r1.csv, -r2, … (never reused)."""
        folder = self.path / HANDSHAKES_DIR
        candidate = folder / f"{name}.csv"
        n = 0
        while candidate.exists():
            n += 1
            candidate = folder / f"{name}-r{n}.csv"
        return candidate

    def save_recording(self, name: str, recording) -> Path:
        path = self.handshake_path(name)
        try:
            write_recording(path, recording)
        except OSError as exc:  # a full disk: the CSV is written atomically, so nothing half-made
            raise _unwritable(path.parent, exc) from None
        self.crash.reach("csv")
        return path

    def relative(self, path: Path) -> str:
        return str(Path(path).relative_to(self.path))


def _unwritable(where: Path, exc: OSError) -> RecordsUnwritable:
    reason = exc.strerror or type(exc).__name__
    fix = (
        "free some space and run the command again"
        if exc.errno == errno.ENOSPC
        else "choose a writable --sessions-dir"
    )
    return RecordsUnwritable(
        f"cannot write the records in {where} ({reason}); nothing was changed; {fix}"
    )
