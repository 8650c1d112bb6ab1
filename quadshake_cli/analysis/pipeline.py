"""The whole of `quadshake analyze` below the terminal: records in, CSVs, tables and figures out.

cli/ calls ``analyze()`` and renders ``AnalysisResult.tables`` (Rich), ``warnings`` and ``left_out``;
nothing here prints.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from quadshake_cli.analysis.table import Table


@dataclass
class AnalysisResult:
    """tables: in display order; files: everything written; warnings: one per malformed file;
    left_out: subject → reason (pilot, status); n_handshakes / n_subjects analysed."""

    tables: list[Table]
    files: list[Path] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    left_out: dict[str, str] = field(default_factory=dict)
    n_handshakes: int = 0
    n_subjects: int = 0


def _write_csv(frame, path: Path) -> Path:
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", newline="", encoding="utf-8") as fh:
        frame.to_csv(fh, index=False)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)
    return path


def sample_handshakes(handshakes, n: int = 3) -> list[tuple[str, object]]:
    """Up to n contrasting active handshakes (label, row), like the paper's Fig. 5: the most
    synchronous (lowest DTW), the least synchronous (highest DTW), the most out of phase (|ψ|)."""
    active = handshakes[~handshakes["is_passive"].astype(bool) & np.isfinite(handshakes["dtw_m"])]
    if active.empty:
        return []
    picks = [
        ("synchronous (lowest DTW)", active["dtw_m"].idxmin()),
        ("asynchronous (highest DTW)", active["dtw_m"].idxmax()),
    ]
    phase = active["plv_phase_rad"].abs()
    if phase.notna().any():
        picks.append(("out of phase (largest |ψ|)", phase.idxmax()))
    seen, out = set(), []
    for label, idx in picks:
        if idx not in seen:
            seen.add(idx)
            out.append((label, handshakes.loc[idx]))
    return out[:n]


def write_belief_figures(data, out_dir: Path) -> list[Path]:
    """Belief evolution per subject and overlaid (needs no metrics: drawn while they compute)."""
    from quadshake_cli.analysis import figures

    return list(figures.belief_evolution(data.beliefs, Path(out_dir) / "beliefs"))


def write_figures(data, out_dir: Path, samples: int = 3, beliefs: bool = True) -> list[Path]:
    """Belief evolution (unless beliefs=False), sample handshakes, correlation heatmap,
    satisfaction, distributions."""
    import pandas as pd

    from quadshake_cli.analysis import figures
    from quadshake_cli.analysis.correlation import correlation_matrix, labels

    out_dir = Path(out_dir)
    paths = write_belief_figures(data, out_dir) if beliefs else []
    for n, (label, row) in enumerate(sample_handshakes(data.handshakes, samples), start=1):
        frame = pd.read_csv(row["csv"])
        title = (
            f"{label}: subject {row['subject']} {row['trial_id']}{row['slot']} "
            f"{{{row['amplitude_cm']:g} cm, {row['frequency_hz']:g} Hz, {row['stiffness']:g}}}"
        )
        paths.append(figures.sample_handshake(frame, out_dir / f"sample_{n}.png", title=title))
    if len(data.subjects) >= 3:
        corr = correlation_matrix(data.handshakes, data.subjects)
        short = {k: v.split(" [")[0] for k, v in labels().items()}
        paths.append(figures.correlation_heatmap(corr, out_dir / "correlation.png", short))
    paths.append(figures.satisfaction_bars(data.subjects, out_dir / "satisfaction.png"))
    paths.append(figures.metric_distributions(data.handshakes, out_dir / "metrics.png"))
    return paths


def analyze(
    sessions_dir: Path,
    out_dir: Path,
    *,
    include_pilot: bool = False,
    include_incomplete: bool = False,
    subjects: list[str] | None = None,
    workers: int | None = None,
    figures: bool = True,
    timings: dict[str, float] | None = None,
) -> AnalysisResult:
    """Load the sessions, compute every metric, write handshakes.csv, subjects.csv, the tables
    (tables.md, tables.tex and one file per table) and the figures into out_dir.

    The belief figures are drawn in this process while the workers compute the metrics.
    timings: if given, filled with wall seconds per phase ("load + metrics" includes the belief
    figures drawn meanwhile, also timed alone as "belief figures"; "csv", "tables", "figures").
    """
    from quadshake_cli.analysis.loader import load_sessions
    from quadshake_cli.analysis.report import study_tables, write_tables

    clock = {} if timings is None else timings
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    belief_paths: list[Path] = []

    def beliefs_meanwhile(partial) -> None:
        if figures and partial.beliefs:
            t = time.perf_counter()
            belief_paths.extend(write_belief_figures(partial, out_dir))
            clock["belief figures"] = time.perf_counter() - t

    t0 = time.perf_counter()
    data = load_sessions(
        sessions_dir,
        include_pilot=include_pilot,
        include_incomplete=include_incomplete,
        subjects=subjects,
        workers=workers,
        while_computing=beliefs_meanwhile,
    )
    t1 = time.perf_counter()
    clock["load + metrics"] = t1 - t0
    result = AnalysisResult(
        tables=[],
        warnings=list(data.warnings),
        left_out=dict(data.left_out),
        n_handshakes=len(data.handshakes),
        n_subjects=len(data.subjects),
    )
    result.files.append(_write_csv(data.handshakes, out_dir / "handshakes.csv"))
    result.files.append(_write_csv(data.subjects, out_dir / "subjects.csv"))
    result.files.extend(belief_paths)
    t2 = time.perf_counter()
    clock["csv"] = t2 - t1
    if data.handshakes.empty:
        result.warnings.append(f"no session to analyse in {sessions_dir}")
        return result
    result.tables = study_tables(data.handshakes, data.subjects)
    result.files.extend(write_tables(result.tables, out_dir))
    t3 = time.perf_counter()
    clock["tables"] = t3 - t2
    if figures:
        result.files.extend(write_figures(data, out_dir, beliefs=False))
        clock["figures"] = time.perf_counter() - t3
    return result
