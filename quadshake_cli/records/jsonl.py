"""JSON-lines files (events.jsonl, insilico.jsonl): one JSON object per line, UTF-8, ``\\n``-ended.

The writer appends whole lines, flushed and fsync'd; a kill or a full disk can leave only the last
line torn. The reader ignores a torn last line (unterminated and not valid JSON); the appender
first seals the file (`seal_tail`): a complete last line missing its newline gets it, a torn one
is moved aside to ``<name>.torn-<UTC>`` so that nothing is ever glued onto a partial line.
"""

from __future__ import annotations

import contextlib
import json
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from quadshake_cli.records.atomic import fsync_dir
from quadshake_cli.records.layout import torn_name


class BadLine(ValueError):
    """A line before the last that is not UTF-8 JSON: the file is corrupt, not merely torn.

    number: 1-based line number; reason: "is not UTF-8 text" or "is not valid JSON"."""

    def __init__(self, path: Path, number: int, reason: str) -> None:
        super().__init__(f"{path}: line {number} {reason}")
        self.path, self.number, self.reason = path, number, reason


def jsonable(value: Any) -> Any:
    """numpy scalars and arrays, tuples and paths as JSON (for ``json.dumps(default=...)``)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"cannot record {type(value).__name__} in an event")


def encode_line(value: dict[str, Any]) -> bytes:
    """One compact JSON line, ``\\n``-ended, UTF-8."""
    return (json.dumps(value, separators=(",", ":"), default=jsonable) + "\n").encode("utf-8")


def iter_lines(
    data: bytes, path: Path, on_bad: Callable[[BadLine], None] | None = None
) -> Iterator[tuple[int, bytes, Any]]:
    """(line number, raw line without its newline, parsed value) of every complete line of
    ``data`` (the bytes of the file at ``path``, named in errors). Blank lines are skipped; a torn
    last line is ignored; any other line that is not UTF-8 JSON raises BadLine, or with
    ``on_bad`` is passed to it and skipped (a reader that keeps what it can)."""
    lines = data.split(b"\n")
    for number, raw in enumerate(lines, 1):
        last = number == len(lines)  # non-empty only if the file does not end in a newline
        if not raw.strip():
            continue
        try:
            value = json.loads(raw.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            if last:
                return
            text = isinstance(exc, json.JSONDecodeError)
            bad = BadLine(path, number, "is not valid JSON" if text else "is not UTF-8 text")
            if on_bad is None:
                raise bad from None
            on_bad(bad)
            continue
        yield number, raw, value


def read_lines(
    path: Path, on_bad: Callable[[BadLine], None] | None = None
) -> Iterator[tuple[int, bytes, Any]]:
    """`iter_lines` of the file at ``path``; nothing if it does not exist. OSError if unreadable."""
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        return iter(())
    return iter_lines(data, Path(path), on_bad)


@dataclass(frozen=True)
class Sealed:
    """What `seal_tail` did: nothing (torn is None, newline False), added the missing newline of a
    complete last line, or moved a torn tail of ``torn_bytes`` bytes to ``torn``."""

    newline: bool = False
    torn: Path | None = None
    torn_bytes: int = 0


def seal_tail(path: Path) -> Sealed:
    """Make ``path`` end on a complete line (see the module). OSError if it cannot be written."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return Sealed()
    if not data or data.endswith(b"\n"):
        return Sealed()
    cut = data.rfind(b"\n") + 1
    tail = data[cut:]
    try:
        complete = isinstance(json.loads(tail.decode("utf-8")), dict)
    except (UnicodeDecodeError, json.JSONDecodeError):
        complete = False
    if complete:
        with open(path, "ab") as fh:
            fh.write(b"\n")
            fh.flush()
            os.fsync(fh.fileno())
        return Sealed(newline=True)
    side = path.with_name(torn_name(path.name))
    with open(side, "wb") as fh:
        fh.write(tail)
        fh.flush()
        os.fsync(fh.fileno())
    with open(path, "r+b") as fh:
        fh.truncate(cut)
        fh.flush()
        os.fsync(fh.fileno())
    fsync_dir(path.parent)
    return Sealed(torn=side, torn_bytes=len(tail))


def append_line(fd: int, line: bytes, halfway: Callable[[], None] | None = None) -> None:
    """Append ``line`` (from `encode_line`) to the file open for appending at ``fd``, fsync'd
    before returning. If the write fails (a full disk) the file is cut back to its size before
    and the OSError re-raised: no partial line is left behind.

    halfway: called after the first half is written (the crash tests kill the process there)."""
    size = os.fstat(fd).st_size
    parts = [line] if halfway is None else [line[: len(line) // 2], line[len(line) // 2 :]]
    try:
        for i, part in enumerate(parts):
            if i and halfway is not None:
                halfway()
            written = 0
            while written < len(part):
                written += os.write(fd, part[written:])
        os.fsync(fd)
    except OSError:
        with contextlib.suppress(OSError):
            os.ftruncate(fd, size)
            os.fsync(fd)
        raise
