"""`quadshake analyze`: metrics, tables and figures from session records."""

from __future__ import annotations

from pathlib import Path

import typer

from quadshake_cli.cli.environment import Environment, env_of
from quadshake_cli.cli.options import SESSIONS_DIR


def rich_table(table, width: int | None = None):
    """An analysis Table (title, columns, rows of strings) as a Rich table that cuts no value:
    cells fold; narrower than 100 columns, a table of more than 5 columns prints one block per
    row. Units in brackets ("Amplitude [cm]") are printed as they are."""
    from quadshake_cli.cli.console_tables import fitted_table

    rows = [dict(zip(table.columns, row, strict=True)) for row in table.rows]
    return fitted_table(table.title, rows, width, narrow_columns=5)


def _announce(env: Environment, new: int, cached: int) -> None:
    """One line before the long part (nothing when there is nothing to compute)."""
    if new:
        reused = f" ({cached} more from earlier runs' cache)" if cached else ""
        env.message(f"computing the metrics of {new} handshake(s){reused} …")


def analyze_folder(
    env: Environment,
    sessions_dir: Path,
    out: Path,
    include_pilot: bool = False,
    include_incomplete: bool = False,
    subjects: list[str] | None = None,
    workers: int | None = None,
    cache: bool = True,
) -> None:
    """Analyse a sessions folder into out (CSVs, Markdown and LaTeX tables, figures) and print the
    tables; warnings and left-out sessions are one line each on stderr. workers: processes for
    the metrics and figures (None: one per CPU); cache: reuse metrics computed into out before."""
    from quadshake_cli.analysis.pipeline import analyze
    from quadshake_cli.study.errors import StudyError
    from quadshake_cli.study.truth import session_truth

    if not Path(sessions_dir).is_dir():
        raise StudyError(f"no sessions folder {sessions_dir} (give --sessions-dir)")
    result = analyze(
        Path(sessions_dir),
        Path(out),
        include_pilot=include_pilot,
        include_incomplete=include_incomplete,
        subjects=subjects or None,
        workers=workers,
        cache=cache,
        announce=lambda new, cached: _announce(env, new, cached),
        summaries=session_truth,  # events.jsonl is the truth, whatever session.yaml says
    )
    for warning in result.warnings:
        if result.n_handshakes or not warning.startswith("no session to analyse"):
            env.message(f"warning: {warning}")
    for subject, why in result.left_out.items():
        env.message(f"left out: {subject} ({why})")
    if not result.n_handshakes:
        hint = "" if include_pilot else " (pilot / simulated sessions need --include-pilot)"
        raise StudyError(f"no session to analyse in {sessions_dir}{hint}")
    from rich.text import Text

    console = env.out()
    for table in result.tables:
        console.print(rich_table(table, width=console.width))
        for note in table.notes:
            console.print(Text(note), markup=False, highlight=False)  # wrapped, never cut
    reused = f" ({result.from_cache} from earlier runs' cache)" if result.from_cache else ""
    env.message(
        f"analysed {result.n_subjects} subject(s), {result.n_handshakes} handshakes{reused}; "
        f"{len(result.files)} files (CSVs, tables.md/.tex, figures, index.html) in {out}"
    )


def analyze(
    ctx: typer.Context,
    sessions_dir: Path = SESSIONS_DIR,
    out: Path = typer.Option(Path("reports"), "--out", help="Where tables and figures go."),
    include_pilot: bool = typer.Option(
        False, "--include-pilot", help="Include pilot / simulated sessions."
    ),
    include_interrupted: bool = typer.Option(
        False, "--include-interrupted", help="Include interrupted sessions."
    ),
    subject: list[str] = typer.Option([], "--subject", help="Only these subjects (repeatable)."),
    workers: int = typer.Option(
        None, "--workers", min=1, help="Processes for metrics and figures (default: one per CPU)."
    ),
    no_cache: bool = typer.Option(
        False, "--no-cache", help="Recompute every metric (default: reuse those of earlier runs)."
    ),
) -> None:
    """Compute the study's metrics, tables and figures from the records."""
    analyze_folder(
        env_of(ctx),
        sessions_dir,
        out,
        include_pilot,
        include_interrupted,
        subject,
        workers,
        cache=not no_cache,
    )
