"""Every table of `quadshake analyze` from the two tidy DataFrames, and their Markdown/LaTeX files."""

from __future__ import annotations

import os
from pathlib import Path

from quadshake_cli.analysis.cohort import metrics_by_category, optimized_parameters
from quadshake_cli.analysis.correlation import correlation_table
from quadshake_cli.analysis.passive import passive_table
from quadshake_cli.analysis.render import to_latex, to_markdown
from quadshake_cli.analysis.satisfaction import satisfaction_table
from quadshake_cli.analysis.table import Table
from quadshake_cli.analysis.validation import win_rate_table
from quadshake_cli.analysis.within_subject import within_subject_table


def study_tables(handshakes, subjects) -> list[Table]:
    """Table II, Table III with its within-subject statistics, satisfaction, validation win rate,
    passive vs active, correlation — in that order.

    The physical tables (III, within-subject, correlation) use only the handshakes that were
    physically performed: those of a study run without physics (``physics`` "none") have no
    metrics and count in the choice outcomes only; with no physical handshake at all, those
    tables are left out."""
    physical, physical_subjects = handshakes, subjects
    if "physics" in handshakes.columns:
        physical = handshakes[handshakes["physics"] != "none"]
        physical_subjects = subjects[subjects["subject"].isin(set(physical["subject"]))]
    metric_tables = not physical.empty
    return [
        optimized_parameters(subjects),
        *([metrics_by_category(physical), within_subject_table(physical)] if metric_tables else []),
        satisfaction_table(subjects),
        win_rate_table(handshakes),
        passive_table(handshakes),
        *([correlation_table(physical, physical_subjects)] if metric_tables else []),
    ]


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def write_tables(tables: list[Table], out_dir: Path) -> list[Path]:
    """``tables.md`` (all tables) and ``tables.tex`` in out_dir, plus one ``<key>.md``/``.tex`` each."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, render in (("md", to_markdown), ("tex", to_latex)):
        combined = out_dir / f"tables.{name}"
        _write_atomic(combined, "\n".join(render(t) for t in tables))
        paths.append(combined)
        for t in tables:
            single = out_dir / f"{t.key}.{name}"
            _write_atomic(single, render(t))
            paths.append(single)
    return paths
