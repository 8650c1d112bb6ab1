"""session.yaml: the summary of one subject's session (its schema: docs/records.md).

The one writer (YAML, keys in reading order, atomically) and the one reader of the file, for the
study's records and for synthetic studies alike.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from quadshake_cli.records.atomic import atomic_write_text
from quadshake_cli.records.schema import versioned


def summary_text(summary: dict[str, Any]) -> str:
    """The YAML of a summary, stamped with the current ``schema_version``."""
    import yaml

    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)  # libyaml when present: 10× faster
    return yaml.dump(
        versioned(summary), Dumper=dumper, sort_keys=False, allow_unicode=True, width=100
    )


def write_summary(
    path: Path, summary: dict[str, Any], halfway: Callable[[], None] | None = None
) -> None:
    """Rewrite the summary at ``path`` atomically. OSError if it cannot be written."""
    atomic_write_text(Path(path), summary_text(summary), halfway)


def load_summary(path: Path) -> Any:
    """The parsed YAML at ``path`` (not yet checked). Raises FileNotFoundError, OSError,
    UnicodeDecodeError and yaml.YAMLError / ValueError / RecursionError for a garbled file."""
    import yaml

    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    return yaml.load(Path(path).read_text(encoding="utf-8"), Loader=loader)
