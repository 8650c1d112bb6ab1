"""The whole of `quadshake analyze` below the terminal: records in, CSVs, tables and figures out.

cli/ calls ``analyze()`` and renders ``AnalysisResult.tables`` (Rich), ``warnings`` and ``left_out``;
nothing here prints.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path

import numpy as np

from quadshake_cli.analysis.table import Table
from quadshake_cli.records.atomic import atomic_write_text


@dataclass
class AnalysisResult:
    """tables: in display order; files: everything written; warnings: one per malformed file;
    left_out: subject → reason (pilot, status); n_handshakes / n_subjects analysed;
    from_cache: handshakes whose metrics came from an earlier run's cache."""

    tables: list[Table]
    files: list[Path] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    left_out: dict[str, str] = field(default_factory=dict)
    n_handshakes: int = 0
    n_subjects: int = 0
    from_cache: int = 0


def _write_csv(frame, path: Path) -> Path:
    atomic_write_text(path, frame.to_csv(index=False, lineterminator="\n"))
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


def _sample_figure(csv: str, path: Path, title: str) -> Path:
    import pandas as pd

    from quadshake_cli.analysis import figures

    return figures.sample_handshake(pd.read_csv(csv), path, title=title)


def _correlation_figure(handshakes, subjects, path: Path) -> Path:
    from quadshake_cli.analysis import figures
    from quadshake_cli.analysis.correlation import correlation_matrix, labels, subject_features

    short = {k: v.split(" [")[0] for k, v in labels().items()}
    corr = correlation_matrix(handshakes, subjects)
    present = subject_features(handshakes, subjects)[list(corr.columns)].notna().astype(int)
    pairwise_n = present.T @ present  # subjects with both values, per pair of columns
    return figures.correlation_heatmap(corr, path, short, n=pairwise_n.to_numpy())


def figure_tasks(data, out_dir: Path, samples: int = 3) -> list[Callable[[], Path]]:
    """The figures that need the metrics, one picklable task each (for batch.run_parallel):
    distributions, correlation heatmap (3 subjects or more), sample handshakes, satisfaction."""
    from quadshake_cli.analysis import figures

    out_dir = Path(out_dir)
    handshakes, subjects = data.handshakes, data.subjects
    if "physics" in handshakes.columns:  # a study run without physics has no metrics to draw
        handshakes = handshakes[handshakes["physics"] != "none"]
        subjects = subjects[subjects["subject"].isin(set(handshakes["subject"]))]
    tasks: list[Callable[[], Path]] = []
    # the slowest first (~0.4 s each), so the workers finish together
    if not handshakes.empty:
        tasks.append(partial(figures.metric_distributions, handshakes, out_dir / "metrics.png"))
    path = out_dir / "correlation.png"
    if len(subjects) >= 3:
        tasks.append(partial(_correlation_figure, handshakes, subjects, path))
    else:
        why = f"correlations across subjects need at least 3 subjects; here {len(subjects)}"
        tasks.append(partial(figures.not_drawn, path, "Pearson correlation across subjects", why))
    # choice outcomes: every subject, with or without physics
    tasks.append(partial(figures.optimum_scatter, data.subjects, out_dir / "optimum.png"))
    tasks.append(partial(figures.validation_wins, data.handshakes, out_dir / "validation.png"))
    for n, (label, row) in enumerate(sample_handshakes(handshakes, samples), start=1):
        title = (
            f"{label}: subject {row['subject']} {row['trial_id']}{row['slot']} "
            f"({row['amplitude_cm']:g} cm, {row['frequency_hz']:g} Hz, k {row['stiffness']:g} N/m)"
        )
        tasks.append(partial(_sample_figure, row["csv"], out_dir / f"sample_{n}.png", title))
    tasks.append(partial(figures.satisfaction_bars, data.subjects, out_dir / "satisfaction.png"))
    return tasks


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
    cache: bool = True,
    announce: Callable[[int, int], None] | None = None,
    summaries: Callable[[Path], tuple[dict, list[str]]] | None = None,
    exclusions: list | None = None,
) -> AnalysisResult:
    """Load the sessions, compute every metric, write handshakes.csv, subjects.csv, the tables
    (tables.md, tables.tex and one file per table) and the figures into out_dir.

    The belief figures are drawn in this process while the workers compute the metrics; the other
    figures are drawn by workers while this process writes the CSVs and the tables.
    timings: if given, filled with wall seconds per phase ("load + metrics" includes the belief
    figures drawn meanwhile, also timed alone as "belief figures"; "figures" includes "csv" and
    "tables", done meanwhile and also timed alone).
    cache: reuse the metrics of recordings analysed before into this out_dir (metrics_cache;
    False computes everything and leaves the cache file alone). announce: called with (handshakes
    to compute, handshakes from the cache) once the sessions are read, before the long part.
    exclusions: per-metric exclusion rules (analysis.exclusions.ExclusionRule); None reads
    ``exclusions.yaml`` in sessions_dir (none if absent). The CSVs keep every value.
    """
    from quadshake_cli.analysis.batch import WORKER_PRELOAD
    from quadshake_cli.analysis.exclusions import EXCLUSIONS_FILE, load_exclusion_rules
    from quadshake_cli.analysis.loader import load_sessions
    from quadshake_cli.analysis.metrics_cache import CACHE_FILE, MetricsCache
    from quadshake_cli.analysis.report import study_tables, write_tables
    from quadshake_cli.process_pool import run_parallel, warm_up

    if workers is None or workers > 1:
        warm_up(WORKER_PRELOAD)  # the workers' server imports while the sessions are read
    clock = {} if timings is None else timings
    if exclusions is None:
        exclusions = load_exclusion_rules(Path(sessions_dir) / EXCLUSIONS_FILE)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    belief_paths: list[Path] = []

    def meanwhile(partial_data) -> None:
        if figures and partial_data.beliefs:
            t = time.perf_counter()
            belief_paths.extend(write_belief_figures(partial_data, out_dir))
            clock["belief figures"] = time.perf_counter() - t
        import scipy.stats  # noqa: F401  the tables' statistics: ~1 s to import, done meanwhile

    t0 = time.perf_counter()
    store = MetricsCache(out_dir / CACHE_FILE) if cache else None
    data = load_sessions(
        sessions_dir,
        include_pilot=include_pilot,
        include_incomplete=include_incomplete,
        subjects=subjects,
        workers=workers,
        while_computing=meanwhile,
        cache=store,
        announce=announce,
        summaries=summaries,  # loader.load_sessions: the study's rebuilt truth
    )
    if store is not None:
        store.save()
    t1 = time.perf_counter()
    clock["load + metrics"] = t1 - t0
    result = AnalysisResult(
        tables=[],
        warnings=list(data.warnings),
        left_out=dict(data.left_out),
        n_handshakes=len(data.handshakes),
        n_subjects=len(data.subjects),
        from_cache=0 if store is None else store.hits,
    )

    def csv_and_tables() -> None:
        t = time.perf_counter()
        result.files.append(_write_csv(data.handshakes, out_dir / "handshakes.csv"))
        result.files.append(_write_csv(data.subjects, out_dir / "subjects.csv"))
        result.files.extend(belief_paths)
        clock["csv"] = time.perf_counter() - t
        if data.handshakes.empty:
            return
        t = time.perf_counter()
        result.tables = study_tables(data.handshakes, data.subjects, exclusions)
        result.files.extend(write_tables(result.tables, out_dir))
        clock["tables"] = time.perf_counter() - t

    if data.handshakes.empty:
        csv_and_tables()
        result.warnings.append(f"no session to analyse in {sessions_dir}")
        return result
    if not figures:
        csv_and_tables()
        result.files.append(_html_report(result, data, sessions_dir, out_dir))
        return result
    t2 = time.perf_counter()
    tasks = figure_tasks(data, out_dir)
    figure_paths = run_parallel(tasks, workers, csv_and_tables, preload=WORKER_PRELOAD)
    result.files.extend(figure_paths)
    clock["figures"] = time.perf_counter() - t2
    result.files.append(_html_report(result, data, sessions_dir, out_dir))
    return result


def _html_report(result: AnalysisResult, data, sessions_dir: Path, out_dir: Path) -> Path:
    """out_dir/index.html: the tables, figures, exclusions, protocols and version in one page."""
    from quadshake_cli import __version__
    from quadshake_cli.analysis.html_report import protocols_of, write_html_report

    subjects = [str(s) for s in data.subjects["subject"]] if len(data.subjects) else []
    return write_html_report(
        out_dir,
        tables=result.tables,
        left_out=result.left_out,
        warnings=result.warnings,
        protocols=protocols_of(sessions_dir, subjects),
        n_subjects=result.n_subjects,
        n_handshakes=result.n_handshakes,
        version=__version__,
    )
