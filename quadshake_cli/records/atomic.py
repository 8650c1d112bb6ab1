"""The one atomic write: a crash at any instant leaves the old file or the new one, never a mix.

temp file ``.<name>.tmp`` beside the target → write → flush → fsync → rename over the target →
fsync of the folder (so that the rename itself survives a power cut).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path


def fsync_dir(path: Path) -> None:
    """fsync a folder: makes the renames and creations in it durable."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def temp_path(path: Path) -> Path:
    """Where `atomic_write_bytes` builds ``path`` before renaming it into place."""
    return path.with_name(f".{path.name}.tmp")


def atomic_write_bytes(path: Path, data: bytes, halfway: Callable[[], None] | None = None) -> None:
    """Write ``data`` to ``path`` atomically and durably.

    halfway: called after the first half is written (the crash tests kill the process there).
    Raises OSError (the target untouched) if the folder cannot be written or the disk is full.
    """
    path = Path(path)
    tmp = temp_path(path)
    with open(tmp, "wb") as fh:
        if halfway is None:
            fh.write(data)
        else:
            half = len(data) // 2
            fh.write(data[:half])
            halfway()
            fh.write(data[half:])
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    fsync_dir(path.parent)


def atomic_write_text(path: Path, text: str, halfway: Callable[[], None] | None = None) -> None:
    """`atomic_write_bytes` of ``text`` as UTF-8 (no newline translation)."""
    atomic_write_bytes(path, text.encode("utf-8"), halfway)
