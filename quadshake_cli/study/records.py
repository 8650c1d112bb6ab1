"""A subject's records on disk: session.yaml, events.jsonl, handshakes/*.csv.

- events.jsonl is append-only, flushed and fsync'd per event: the source of truth for resume.
- session.yaml is a summary rewritten atomically (temp file → fsync → rename) after every change.
- Every handshake CSV is written (atomically) before its answer is asked, and never overwritten.
A crash at any instant leaves loadable records; an existing subject is never overwritten.

For crash tests, QUADSHAKE_CRASH_AT=POINT[:N] kills the process with SIGKILL at the N-th time a
named point is reached (points: event, csv, yaml); it is read only where records are written.
"""

from __future__ import annotations

import json
import os
import signal
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from quadshake_cli.study.errors import CorruptRecords, SessionExists, SessionNotFound
from quadshake_cli.study.subject import validate_subject_id

SESSION_FILE = "session.yaml"
EVENTS_FILE = "events.jsonl"
HANDSHAKES_DIR = "handshakes"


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


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def atomic_write_text(path: Path, text: str, crash: CrashPoints | None = None) -> None:
    """Write text to path so that a crash leaves either the old file or the new one."""
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        half = len(text) // 2
        fh.write(text[:half])
        if crash:
            crash.reach("yaml")  # a crash half-way through a rewrite
        fh.write(text[half:])
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


class SessionRecords:
    """The folder sessions_dir/<subject>/ and everything in it."""

    def __init__(self, sessions_dir: Path, subject: str) -> None:
        self.subject = validate_subject_id(subject)
        self.root = Path(sessions_dir)
        self.path = self.root / self.subject
        self.crash = CrashPoints(os.environ.get("QUADSHAKE_CRASH_AT"))

    # --- creation and opening ---------------------------------------------------------------
    def _exists(self) -> SessionExists:
        return SessionExists(
            f"subject {self.subject} already has records in {self.path}; "
            f"continue it with `quadshake session resume --subject {self.subject}` "
            "or choose another subject ID"
        )

    def ensure_new(self) -> SessionRecords:
        """Refuse (SessionExists) early if the subject already has a folder."""
        if self.path.exists():
            raise self._exists()
        return self

    def create(self) -> SessionRecords:
        """Make the subject's folder; refuse (SessionExists) if it is already there."""
        self.root.mkdir(parents=True, exist_ok=True)
        try:
            self.path.mkdir()
        except FileExistsError:
            raise self._exists() from None
        (self.path / HANDSHAKES_DIR).mkdir()
        _fsync_dir(self.root)
        return self

    def require(self) -> SessionRecords:
        if not (self.path / EVENTS_FILE).is_file():
            raise SessionNotFound(
                f"no session for subject {self.subject} in {self.root} "
                f"(start one with `quadshake session start --subject {self.subject}`)"
            )
        return self

    # --- events -----------------------------------------------------------------------------
    def append(self, event: dict[str, Any]) -> None:
        """Append one event as a JSON line, flushed and fsync'd before returning."""
        line = json.dumps(event, separators=(",", ":"), default=_jsonable) + "\n"
        with open(self.path / EVENTS_FILE, "a", encoding="utf-8") as fh:
            fh.write(line)
            fh.flush()
            os.fsync(fh.fileno())
        self.crash.reach("event")

    def events(self) -> list[dict[str, Any]]:
        """Every complete event; a torn last line (a crash mid-write) is ignored."""
        return list(self._iter_events())

    def _iter_events(self) -> Iterator[dict[str, Any]]:
        path = self.path / EVENTS_FILE
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            return
        lines = text.split("\n")
        for number, line in enumerate(lines, 1):
            if not line.strip():
                continue
            try:
                event = json.loads(line)
            except json.JSONDecodeError:
                if number == len(lines):  # the unterminated last line of a crash
                    return
                raise CorruptRecords(
                    f"{path}: line {number} is not valid JSON; the records were left untouched"
                ) from None
            if not isinstance(event, dict) or "type" not in event:
                raise CorruptRecords(f"{path}: line {number} is not an event; left untouched")
            yield event

    # --- the summary ------------------------------------------------------------------------
    def write_summary(self, summary: dict[str, Any]) -> None:
        import yaml

        dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)  # libyaml when present: 10× faster
        text = yaml.dump(summary, Dumper=dumper, sort_keys=False, allow_unicode=True, width=100)
        atomic_write_text(self.path / SESSION_FILE, text, self.crash)

    def read_summary(self) -> dict[str, Any]:
        import yaml

        path = self.path / SESSION_FILE
        loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
        try:
            data = yaml.load(path.read_text(encoding="utf-8"), Loader=loader)
        except FileNotFoundError:
            raise SessionNotFound(f"{path} does not exist") from None
        except yaml.YAMLError:
            raise CorruptRecords(
                f"{path} is not valid YAML; it was left untouched "
                "(events.jsonl is the source of truth: `session resume` rebuilds from it)"
            ) from None
        if not isinstance(data, dict) or "subject" not in data:
            raise CorruptRecords(f"{path} is not a session summary; it was left untouched")
        return data

    def check_summary(self) -> None:
        """Raise CorruptRecords if session.yaml exists and cannot be read (a missing one is fine:
        a crash before the first summary; it is rebuilt from the events)."""
        if (self.path / SESSION_FILE).exists():
            self.read_summary()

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
        recording.save_csv(path)
        _fsync_dir(path.parent)
        self.crash.reach("csv")
        return path

    def relative(self, path: Path) -> str:
        return str(Path(path).relative_to(self.path))


def _jsonable(value: Any) -> Any:
    """numpy scalars and arrays, tuples and paths in events."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot record {type(value).__name__} in an event")
