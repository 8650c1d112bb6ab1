"""Subject IDs: short, plain, and unable to reach outside the sessions folder."""

from __future__ import annotations

import re

from quadshake_cli.study.errors import InvalidSubject

MAX_LENGTH = 32
_ALLOWED = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]*")


def validate_subject_id(subject: str) -> str:
    """Return the ID if it is 1–32 letters, digits, '-' or '_' (not starting with '-' or '_')."""
    if not subject:
        raise InvalidSubject("subject ID is empty; use letters and digits, e.g. --subject 07")
    if len(subject) > MAX_LENGTH:
        raise InvalidSubject(
            f"subject ID has {len(subject)} characters; use at most {MAX_LENGTH} (e.g. 07)"
        )
    if not _ALLOWED.fullmatch(subject):
        shown = subject.encode("unicode_escape").decode("ascii")
        raise InvalidSubject(
            f"subject ID {shown!r} may only hold letters, digits, '-' and '_' "
            "(no path separators, dots or control characters)"
        )
    return subject
