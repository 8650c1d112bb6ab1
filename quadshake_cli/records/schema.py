"""The vocabularies of the records and the versioned schema of session.yaml and events.jsonl.

SCHEMA_VERSION is written by the writers: as ``schema_version`` at the top of session.yaml and in
the first ('started') event of events.jsonl. Readers accept this version and every older one
(records made before the field existed count as version 0) and refuse a newer one with one line
saying to upgrade quadshake (docs/records.md).
"""

from __future__ import annotations

from typing import Any

SCHEMA_VERSION = 1

PHASES = ("training", "optimized", "validation")
STATUSES = ("running", "interrupted", "complete")
GROUPS = ("female", "male", "undisclosed")
RATINGS = ("happy", "neutral", "displeased")


class SchemaVersionError(ValueError):
    """Records of a schema this quadshake cannot read (newer, or not a version at all)."""


def schema_version(mapping: dict[str, Any], where: str) -> int:
    """The ``schema_version`` of a summary or 'started' event (0 if it has none, an older record).

    where: what the mapping is, for the message (a path). Raises SchemaVersionError (one line)
    for a version newer than SCHEMA_VERSION or one that is not a whole number."""
    version = mapping.get("schema_version", 0)
    if isinstance(version, bool) or not isinstance(version, int) or version < 0:
        raise SchemaVersionError(
            f"{where}: schema_version {version!r} is not a whole number >= 0; "
            "the records were left untouched"
        )
    if version > SCHEMA_VERSION:
        raise SchemaVersionError(
            f"{where} was written with records schema {version}, newer than this quadshake reads "
            f"(up to {SCHEMA_VERSION}); upgrade quadshake to read it (left untouched)"
        )
    return version


def versioned(mapping: dict[str, Any]) -> dict[str, Any]:
    """``mapping`` with ``schema_version`` first (what the writers write)."""
    return {
        "schema_version": SCHEMA_VERSION,
        **{k: v for k, v in mapping.items() if k != "schema_version"},
    }
