"""Every table of `quadshake analyze` from the two tidy DataFrames, and their Markdown/LaTeX files."""

from __future__ import annotations

from pathlib import Path

from quadshake_cli.analysis.correlation import correlation_table
from quadshake_cli.analysis.exclusions import (
    ExclusionRule,
    apply_exclusions,
    exclusions_table,
    find_exclusions,
)
from quadshake_cli.analysis.group_tables import metrics_by_category, optimized_parameters
from quadshake_cli.analysis.mixed import mixed_model_table
from quadshake_cli.analysis.passive import passive_table
from quadshake_cli.analysis.per_subject import per_subject_table
from quadshake_cli.analysis.satisfaction import satisfaction_table
from quadshake_cli.analysis.table import Table
from quadshake_cli.analysis.table_format import to_latex, to_markdown
from quadshake_cli.analysis.torque import torque_table
from quadshake_cli.analysis.validation import win_rate_table
from quadshake_cli.analysis.within_subject import within_subject_table
from quadshake_cli.records.atomic import atomic_write_text


def study_tables(
    handshakes, subjects, exclusions: list[ExclusionRule] | None = None
) -> list[Table]:
    """Table II, Table III (with the exclusions applied), the exclusions, with its within-subject
    statistics and mixed models, both torque definitions, satisfaction, validation win rate, the
    per-subject tests, passive vs active, correlation — in that order.

    The physical tables (III, exclusions, within-subject, mixed models, torque, correlation) use
    only the handshakes that were physically performed: those of a study run without physics
    (``physics`` "none") have no metrics and count in the choice outcomes only; with no physical
    handshake at all, those tables are left out."""
    physical, physical_subjects = handshakes, subjects
    if "physics" in handshakes.columns:
        physical = handshakes[handshakes["physics"] != "none"]
        physical_subjects = subjects[subjects["subject"].isin(set(physical["subject"]))]
    rules = list(exclusions or [])
    excluded = find_exclusions(physical, rules)
    kept = apply_exclusions(physical, excluded)
    metric_tables = (
        [
            metrics_by_category(kept),
            exclusions_table(excluded, rules),
            within_subject_table(kept, subjects=physical_subjects),
            mixed_model_table(kept),
            torque_table(kept),
        ]
        if not physical.empty
        else []
    )
    return [
        optimized_parameters(subjects),
        *metric_tables,
        satisfaction_table(subjects),
        win_rate_table(handshakes),
        per_subject_table(handshakes, subjects),
        passive_table(handshakes),
        *([correlation_table(kept, physical_subjects)] if not physical.empty else []),
    ]


def write_table_files(folder: Path, groups: list[tuple[str, list[Table]]]) -> list[Path]:
    """For each (stem, tables) of groups, ``<stem>.md`` and ``<stem>.tex`` in folder: the tables
    one after another with their notes. The paths in writing order: every .md, then every .tex."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for suffix, render in (("md", to_markdown), ("tex", to_latex)):
        for stem, group in groups:
            path = folder / f"{stem}.{suffix}"
            atomic_write_text(path, "\n".join(render(t) for t in group))
            paths.append(path)
    return paths


def write_tables(tables: list[Table], out_dir: Path) -> list[Path]:
    """``tables.md`` (all tables) and ``tables.tex`` in out_dir, plus one ``<key>.md``/``.tex`` each."""
    return write_table_files(out_dir, [("tables", tables), *((t.key, [t]) for t in tables)])
