"""A sessions folder → the two tidy DataFrames (handshakes, subjects) and the belief histories.

Reads each ``<sessions>/<subject>/session.yaml`` (the summary the session runner rewrites atomically)
and the handshake CSVs it lists; it never imports the study package, only its file format:

- ``subject``, ``status`` (running / interrupted / complete), ``pilot``, ``simulated``,
  ``metadata.group`` (female / male / undisclosed);
- ``trials``: ``trial`` (T01…, OPT, V01…), ``phase``, ``answer`` ("A", "B", "equal", a rating for
  OPT, or null), ``handshakes`` {slot: {amplitude_cm, frequency_hz, stiffness}}, ``optimized_slot``
  (validation), ``recordings`` [{slot, csv, replay}];
- ``beliefs``: one entry per update, physical-unit parameters in ``ideal_point`` or ``best``;
- ``optimum.handshake``, ``rating``.

A study simulated without physics (`simulate --physics none`) keeps its complete subjects in one
file, ``<sessions>/insilico.jsonl``: one JSON line per subject, ``{"format": "quadshake-insilico",
"version": 1, "subject": …, "summary": {…}}`` where ``summary`` has the session.yaml schema, its
``metadata.physics`` is ``none`` and its recordings have no CSV. Its handshakes get the ``physics``
column "none" and no metrics (NaN): choice outcomes only, never mixed with physical metrics.

A handshake replayed at the subject's request has several recordings; its row uses the last one (what
the answer was given after) and counts the replays. A malformed summary skips its subject; an
unreadable CSV leaves its row's metrics NaN. Either way one warning names the file.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

from quadshake_cli.analysis import schema as s
from quadshake_cli.analysis.batch import Job, analyse_files
from quadshake_cli.analysis.handshake_metrics import METRIC_KEYS
from quadshake_cli.analysis.metrics_cache import MetricsCache
from quadshake_cli.records import jsonl
from quadshake_cli.records.layout import (
    EVENTS_FILE,
    SESSION_FILE,
    STUDY_FILE,
    STUDY_FORMAT,
    study_line_summary,
)
from quadshake_cli.records.schema import SchemaVersionError, schema_version
from quadshake_cli.records.summary_file import load_summary

NO_PHYSICS = "none"


@dataclass
class StudyData:
    """handshakes / subjects: the tidy DataFrames (see schema); beliefs: subject → list of
    {amplitude_cm, frequency_hz, stiffness} per update; left_out: subject → why it was not
    analysed; warnings: one message per malformed file, naming it."""

    handshakes: Any
    subjects: Any
    beliefs: dict[str, list[dict[str, float]]] = field(default_factory=dict)
    left_out: dict[str, str] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)


class MalformedSession(ValueError):
    """A session.yaml that cannot be turned into rows."""


def _trial_number(trial_id: str) -> int:
    digits = re.findall(r"\d+", str(trial_id))
    return int(digits[-1]) if digits else 1


def _params(values: dict) -> dict[str, float]:
    try:
        return {p: float(values[p]) for p in s.PARAMETERS}
    except (KeyError, TypeError, ValueError) as exc:
        raise MalformedSession(f"handshake parameters {values!r} are incomplete ({exc})") from None


def _category(phase: str, slot: str, optimized_slot: str | None) -> str:
    if phase == "training":
        return "learning"
    if phase == "optimized":
        return "optimized"
    return "optimized" if slot == optimized_slot else "testing"


def _chosen(phase: str, slot: str, answer) -> float | bool:
    if phase == "optimized" or answer not in ("A", "B"):
        return math.nan  # no choice applies, "equal", or not answered
    return answer == slot


def session_rows(summary: dict, folder: Path) -> tuple[list[dict], dict, list[dict[str, float]]]:
    """(handshake rows with their CSV paths, the subject row, the belief history) of one summary."""
    subject = str(summary["subject"])
    metadata = summary.get("metadata") or {}
    group = metadata.get("group") or "undisclosed"
    physics = physics_of(summary)
    if group not in s.GROUPS:
        raise MalformedSession(f"group {group!r} is not one of {', '.join(s.GROUPS)}")
    rows = []
    for trial in summary.get("trials") or []:
        phase = trial["phase"]
        if phase not in s.PHASES:
            raise MalformedSession(f"trial {trial.get('trial')!r} has unknown phase {phase!r}")
        last: dict[str, dict] = {}
        replays: dict[str, int] = {}
        for rec in trial.get("recordings") or []:
            slot = rec["slot"]
            replays[slot] = replays.get(slot, -1) + 1
            if slot not in last or int(rec.get("replay", 0)) >= int(last[slot].get("replay", 0)):
                last[slot] = rec
        for slot, values in (trial.get("handshakes") or {}).items():
            if slot not in last:
                continue  # planned but never performed (an interrupted session)
            params = _params(values)
            rows.append(
                {
                    "subject": subject,
                    "group": group,
                    "phase": phase,
                    "category": _category(phase, slot, trial.get("optimized_slot")),
                    "trial": _trial_number(trial["trial"]),
                    "trial_id": str(trial["trial"]),
                    "slot": "A" if slot == "O" else slot,
                    **params,
                    "is_passive": params["amplitude_cm"] == 0.0 and params["frequency_hz"] == 0.0,
                    "chosen": _chosen(phase, slot, trial.get("answer")),
                    "replays": replays.get(slot, 0),
                    "csv": "" if physics == NO_PHYSICS else str(folder / last[slot]["csv"]),
                    "physics": physics,
                }
            )
    validation = [r for r in rows if r["phase"] == "validation" and r["category"] == "optimized"]
    decided = [r for r in validation if isinstance(r["chosen"], bool)]
    optimum = ((summary.get("optimum") or {}).get("handshake")) or {}
    rating = summary.get("rating")
    subject_row = {
        "subject": subject,
        "group": group,
        **{s.OPTIMUM[p]: float(optimum[p]) if p in optimum else math.nan for p in s.PARAMETERS},
        "rating": rating if rating in s.RATINGS else math.nan,
        "validation_wins": sum(1 for r in decided if r["chosen"]),
        "validation_pairs": len(decided),
        "status": summary.get("status"),
        "pilot": bool(summary.get("pilot")),
        "simulated": bool(summary.get("simulated")),
        "setup_changed": bool(summary.get("setup_changes")),
        "physics": physics,
    }
    beliefs = []
    for b in summary.get("beliefs") or []:
        point = b.get("ideal_point") or b.get("best") or {}
        if all(p in point for p in s.PARAMETERS):
            answers = int(b.get("answers", len(beliefs) + 1))  # undone updates: fewer answers
            beliefs.append({**{p: float(point[p]) for p in s.PARAMETERS}, "answers": answers})
    return rows, subject_row, beliefs


def physics_of(summary: dict) -> str:
    """What performed the handshakes: ``metadata.physics`` when the session records it ("none"
    for `simulate --physics none`, "pybullet"), else the backend (sim, go1; a toy study's backend
    "none" wrote synthetic recordings: "synthetic")."""
    recorded = (summary.get("metadata") or {}).get("physics")
    if recorded:
        return str(recorded)
    backend = str(summary.get("backend") or "unknown")
    return "synthetic" if backend == NO_PHYSICS else backend


def _study_file_summaries(path: Path, warnings: list[str]) -> list[tuple[str, dict]]:
    """(subject, summary) of each line of an insilico.jsonl; a torn last line is ignored, any other
    bad line is skipped with one warning."""

    def skip(bad: jsonl.BadLine) -> None:
        warnings.append(f"{path}: line {bad.number} skipped ({bad.reason})")

    try:
        lines = list(jsonl.read_lines(path, on_bad=skip))
    except OSError as exc:
        warnings.append(f"{path}: skipped, cannot read it ({type(exc).__name__})")
        return []
    out = []
    for number, _, entry in lines:
        summary = study_line_summary(entry)
        if summary is None:
            warnings.append(f"{path}: line {number} skipped (not a {STUDY_FORMAT} line)")
            continue
        try:
            schema_version(summary, f"line {number}")
        except SchemaVersionError as exc:
            warnings.append(f"{path}: {exc}; skipped")
            continue
        out.append((str(summary.get("subject", entry.get("subject"))), summary))
    return out


def _read_truth(
    summaries: Callable[[Path], tuple[dict, list[str]]], folder: Path, warnings: list[str]
) -> dict:
    """A subject's summary from the study's own reader (its one-line errors: MalformedSession)."""
    try:
        summary, notes = summaries(folder)
    except Exception as exc:  # the reader's own one-line errors (corrupt records)
        raise MalformedSession(str(exc)) from None
    warnings.extend(notes)
    return summary


def _read_summary(path: Path) -> dict:
    import yaml

    try:
        data = load_summary(path)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise MalformedSession(f"cannot read it ({type(exc).__name__})") from None
    if not isinstance(data, dict) or "subject" not in data:
        raise MalformedSession("it is not a session summary")
    try:
        schema_version(data, "session.yaml")
    except SchemaVersionError as exc:
        raise MalformedSession(str(exc)) from None
    return data


def load_sessions(
    sessions_dir: Path,
    *,
    include_pilot: bool = False,
    include_incomplete: bool = False,
    subjects: list[str] | None = None,
    workers: int | None = None,
    while_computing: Callable[[StudyData], None] | None = None,
    cache: MetricsCache | None = None,
    announce: Callable[[int, int], None] | None = None,
    summaries: Callable[[Path], tuple[dict, list[str]]] | None = None,
) -> StudyData:
    """Every session under sessions_dir with the metrics of every handshake it recorded.

    By default only complete, non-pilot, non-simulated sessions are analysed; the others are listed
    in ``left_out``. subjects: only these IDs. workers: processes for the metrics (None: one per CPU).
    while_computing: called with the StudyData whose ``beliefs``, ``left_out`` and ``warnings`` are
    filled (``handshakes`` / ``subjects`` still None) while the workers compute the metrics.
    cache: metrics computed before are taken from it, new ones added; announce: told how many
    recordings will be computed and how many came from the cache (both: batch.analyse_files).
    summaries: reads a subject folder into (summary, warnings) instead of its session.yaml — the
    study's rebuilt truth (study.truth.session_truth), which also finds a subject whose
    session.yaml is missing; its errors skip the subject with one warning.
    """
    import pandas as pd

    root = Path(sessions_dir)
    rows: list[dict] = []
    subject_rows: list[dict] = []
    data = StudyData(handshakes=None, subjects=None)
    wanted = set(subjects) if subjects else None
    found = {p.parent for p in root.glob(f"*/{SESSION_FILE}")}
    if summaries is not None:
        found |= {p.parent for p in root.glob(f"*/{EVENTS_FILE}")}
    sources: list[tuple[str, Path, Callable[[], dict]]] = []
    for folder in sorted(f for f in found if not f.name.startswith(".")):
        path = folder / SESSION_FILE
        if summaries is None:
            read = partial(_read_summary, path)
        else:
            read = partial(_read_truth, summaries, folder, data.warnings)
        sources.append((folder.name, path, read))
    study_file = root / STUDY_FILE
    if study_file.is_file():
        for sid, summary in sorted(_study_file_summaries(study_file, data.warnings)):
            sources.append((sid, study_file, partial(dict, summary)))
    for sid, path, read in sources:
        if wanted is not None and sid not in wanted:
            continue
        try:
            summary = read()
            if summary.get("status") != "complete" and not include_incomplete:
                data.left_out[sid] = f"status {summary.get('status')!r}"
                continue
            if (summary.get("pilot") or summary.get("simulated")) and not include_pilot:
                data.left_out[sid] = "pilot / simulated"
                continue
            hs, subject_row, beliefs = session_rows(summary, path.parent)
        except (MalformedSession, KeyError, TypeError, ValueError) as exc:
            data.warnings.append(f"{path}: skipped, malformed session summary ({exc})")
            continue
        for change in summary.get("setup_changes") or []:
            said = "; ".join(f"{k} {v[0]} → {v[1]}" for k, v in change.items() if k != "t")
            data.warnings.append(f"{sid}: resumed with another setup ({said}); flagged")
        rows.extend(hs)
        subject_rows.append(subject_row)
        data.beliefs[str(summary["subject"])] = beliefs
    physical = [r for r in rows if r["physics"] != NO_PHYSICS]
    outcomes = analyse_files(
        [Job(Path(r["csv"]), bool(r["is_passive"])) for r in physical],
        workers=workers,
        while_waiting=None if while_computing is None else lambda: while_computing(data),
        cache=cache,
        announce=announce,
    )
    for row in rows:
        if row["physics"] == NO_PHYSICS:
            row.update({k: math.nan for k in METRIC_KEYS})  # nothing physical was simulated
    for row, outcome in zip(physical, outcomes, strict=True):
        if outcome.metrics is None:
            data.warnings.append(f"{outcome.error}; its metrics are left empty")
            row.update({k: math.nan for k in METRIC_KEYS})
        else:
            row.update(outcome.metrics)
    columns = [*s.HANDSHAKE_COLUMNS, "trial_id", "replays", "csv", "physics", *METRIC_KEYS]
    data.handshakes = pd.DataFrame(rows, columns=columns)
    data.subjects = pd.DataFrame(
        subject_rows,
        columns=[
            *s.SUBJECT_COLUMNS,
            "validation_wins",
            "validation_pairs",
            "status",
            "pilot",
            "simulated",
            "setup_changed",
            "physics",
        ],
    )
    return data
