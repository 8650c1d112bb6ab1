"""Per-handshake metrics of earlier analyses, so that analysing a study again (after one more
subject, or to redraw a table) computes only what is new.

A recording CSV is written once and never changed, so an entry is keyed by the file's
absolute path, size and modification time (ns), the passive flag and the sampling rate given;
the whole cache is dropped when the code or the libraries that compute the metrics change (a hash
of their sources and versions). It is one JSON file, written atomically; a cache that cannot be
read is ignored and rebuilt. Failed recordings are not cached: their warnings come every time.
"""

from __future__ import annotations

import functools
import hashlib
import json
from pathlib import Path

from quadshake_cli.analysis.handshake_metrics import METRIC_KEYS
from quadshake_cli.records.atomic import atomic_write_text

CACHE_FILE = ".metrics-cache.json"
#: the files whose code makes the metrics (relative to analysis/); the CSV reader is the records'
_SOURCES = (
    "metrics.py",
    "handshake_metrics.py",
    "dtw.py",
    "dtw_kernel.c",
    "../records/recording.py",
)


@functools.cache
def code_version() -> str:
    """Hash of the metric code's sources and of the numpy / scipy / pandas versions."""
    import numpy
    import pandas
    import scipy

    here = Path(__file__).parent
    digest = hashlib.sha256()
    for name in _SOURCES:
        digest.update((here / name).read_bytes())
    for module in (numpy, scipy, pandas):
        digest.update(f"{module.__name__}={module.__version__};".encode())
    return digest.hexdigest()[:16]


def entry_key(path: Path, is_passive: bool | None, fs: float | None) -> str | None:
    """The key of a recording as it is now on disk; None when it cannot be stat'ed."""
    try:
        st = Path(path).stat()
    except OSError:
        return None
    return f"{Path(path).resolve()}|{st.st_size}|{st.st_mtime_ns}|{is_passive}|{fs}"


class MetricsCache:
    """Metrics dicts by entry_key, loaded from and saved to ``path``."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.entries: dict[str, dict] = {}
        self.hits = 0
        try:
            data = json.loads(self.path.read_text(encoding="utf-8"))
            if isinstance(data, dict) and data.get("version") == code_version():
                entries = data.get("entries")
                self.entries = entries if isinstance(entries, dict) else {}
        except (OSError, ValueError):
            pass  # no cache yet, or a broken one: start empty
        self._dirty = False

    def get(self, key: str | None) -> dict | None:
        """The metrics stored for key, or None (also for an entry that is not a whole metrics
        dict: a hand-edited or truncated cache is recomputed, never trusted)."""
        found = None if key is None else self.entries.get(key)
        if not isinstance(found, dict) or set(found) != set(METRIC_KEYS):
            return None
        self.hits += 1
        return found

    def put(self, key: str | None, metrics: dict) -> None:
        if key is not None:
            self.entries[key] = metrics
            self._dirty = True

    def save(self) -> None:
        """Write the cache atomically (only when something was added)."""
        if not self._dirty:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        payload = {"version": code_version(), "entries": self.entries}
        atomic_write_text(self.path, json.dumps(payload))
        self._dirty = False
