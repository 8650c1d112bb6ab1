"""The names in a sessions folder (``--sessions-dir``):

<sessions>/
  <subject>/                 one subject's records (study.records.SessionRecords)
    session.yaml             the summary, rewritten atomically after every change
    events.jsonl             the append-only event log: the source of truth
    events.jsonl.torn-<UTC>  a torn last line moved aside (a crash or a full disk mid-write)
    handshakes/<name>.csv    one recording per performed handshake, never overwritten
  insilico.jsonl             physics-free virtual subjects, one summary per line (study.compact)
  study.json                 the manifest of an in-silico study (study.simulate)
  .<subject>.lock            the lock a running session holds (study.lock)
"""

from __future__ import annotations

import datetime as _dt

SESSION_FILE = "session.yaml"
EVENTS_FILE = "events.jsonl"
HANDSHAKES_DIR = "handshakes"
STUDY_FILE = "insilico.jsonl"
MANIFEST_FILE = "study.json"
TORN_SUFFIX = ".torn-"


def utc_stamp() -> str:
    """A UTC time for file names, to the millisecond: 20261217T051502.123Z."""
    now = _dt.datetime.now(_dt.UTC)
    return f"{now:%Y%m%dT%H%M%S}.{now.microsecond // 1000:03d}Z"


def torn_name(file_name: str) -> str:
    """The name a torn tail of ``file_name`` is moved to: events.jsonl.torn-<UTC stamp>."""
    return f"{file_name}{TORN_SUFFIX}{utc_stamp()}"


def subject_lock_name(subject: str) -> str:
    """The lock file of a subject, hidden beside its folder."""
    return f".{subject}.lock"
