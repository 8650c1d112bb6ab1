"""The names in a sessions folder (``--sessions-dir``):

<sessions>/
  <subject>/                 one subject's records (study.records.SessionRecords)
    session.yaml             the summary, rewritten atomically after every change
    events.jsonl             the append-only event log: the source of truth
    events.jsonl.torn-<UTC>  a torn last line moved aside (a crash or a full disk mid-write)
    handshakes/<name>.csv    one recording per performed handshake, never overwritten
    raw/go1-raw-<UTC>.npy    go1 backend: every LowCmd/LowState of the control loop, one file per
                             connection (hal.go1.rawlog; for bug reports, analyze ignores it)
  insilico.jsonl             physics-free virtual subjects, one summary per line (study.compact)
  study.json                 the manifest of an in-silico study (study.insilico)
  .<subject>.lock            the lock a running session holds (study.lock)
"""

from __future__ import annotations

import datetime as _dt
from typing import Any

SESSION_FILE = "session.yaml"
EVENTS_FILE = "events.jsonl"
HANDSHAKES_DIR = "handshakes"
RAW_DIR = "raw"
STUDY_FILE = "insilico.jsonl"
#: each line of STUDY_FILE: {"format": STUDY_FORMAT, "version": STUDY_FORMAT_VERSION, "subject", "summary"}
STUDY_FORMAT = "quadshake-insilico"
STUDY_FORMAT_VERSION = 1
TORN_SUFFIX = ".torn-"


def utc_stamp() -> str:
    """A UTC time for file names, to the millisecond: 20261217T051502.123Z."""
    now = _dt.datetime.now(_dt.UTC)
    return f"{now:%Y%m%dT%H%M%S}.{now.microsecond // 1000:03d}Z"


def torn_name(file_name: str) -> str:
    """The name a torn tail of ``file_name`` is moved to: events.jsonl.torn-<UTC stamp>."""
    return f"{file_name}{TORN_SUFFIX}{utc_stamp()}"


def study_line_summary(entry: Any) -> dict[str, Any] | None:
    """The summary held by one parsed line of STUDY_FILE; None if the line is not one of those."""
    if not isinstance(entry, dict) or entry.get("format") != STUDY_FORMAT:
        return None
    summary = entry.get("summary")
    return summary if isinstance(summary, dict) else None
