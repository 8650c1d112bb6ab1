"""`quadshake analyze`: metrics, tables and figures from session records."""

from __future__ import annotations

from pathlib import Path

import typer

from quadshake_cli.cli.environment import Environment, env_of


def rich_table(table):
    """An analysis Table (title, columns, rows of strings, notes) as a Rich table."""
    from rich.table import Table

    rich = Table(title=table.title, caption="\n".join(table.notes) or None, caption_justify="left")
    for column in table.columns:
        rich.add_column(column)
    for row in table.rows:
        rich.add_row(*row)
    return rich


def analyze_folder(
    env: Environment,
    sessions_dir: Path,
    out: Path,
    include_pilot: bool = False,
    include_incomplete: bool = False,
    subjects: list[str] | None = None,
) -> None:
    """Load the sessions, write the CSVs, tables (Markdown, LaTeX) and figures into out, and print
    the tables."""
    from quadshake_cli.analysis.loader import load_sessions
    from quadshake_cli.analysis.report import study_tables, write_tables
    from quadshake_cli.study.errors import StudyError

    if not Path(sessions_dir).is_dir():
        raise StudyError(f"no sessions folder {sessions_dir} (give --sessions-dir)")
    data = load_sessions(
        sessions_dir,
        include_pilot=include_pilot,
        include_incomplete=include_incomplete,
        subjects=subjects or None,
    )
    for warning in data.warnings:
        env.message(f"warning: {warning}")
    for subject, why in data.left_out.items():
        env.message(f"left out: {subject} ({why})")
    if data.handshakes is None or data.handshakes.empty:
        hint = "" if include_pilot else " (pilot / simulated sessions need --include-pilot)"
        raise StudyError(f"no session to analyse in {sessions_dir}{hint}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    data.handshakes.to_csv(out / "handshakes.csv", index=False)
    data.subjects.to_csv(out / "subjects.csv", index=False)
    tables = study_tables(data.handshakes, data.subjects)
    write_tables(tables, out)
    console = env.out()
    for table in tables:
        console.print(rich_table(table))
    figures = write_figures(data, out)
    env.message(
        f"analysed {len(data.subjects)} subject(s), {len(data.handshakes)} handshakes: "
        f"handshakes.csv, subjects.csv, tables.md/.tex and {len(figures)} figures in {out}"
    )


def write_figures(data, out: Path) -> list[Path]:
    from quadshake_cli.analysis import figures
    from quadshake_cli.analysis.correlation import correlation_matrix

    paths = list(figures.belief_evolution(data.beliefs, out))
    paths.append(
        figures.correlation_heatmap(
            correlation_matrix(data.handshakes, data.subjects), out / "correlation.png"
        )
    )
    paths.append(figures.satisfaction_bars(data.subjects, out / "satisfaction.png"))
    paths.append(figures.metric_distributions(data.handshakes, out / "metrics_by_category.png"))
    for category in ("learning", "testing", "optimized"):
        rows = data.handshakes[data.handshakes["category"] == category]
        if len(rows):
            import pandas as pd

            frame = pd.read_csv(rows.iloc[0]["csv"])
            paths.append(
                figures.sample_handshake(
                    frame,
                    out / f"sample_{category}.png",
                    title=f"{category}: {rows.iloc[0]['trial_id']}",
                )
            )
    return paths


def analyze(
    ctx: typer.Context,
    sessions_dir: Path = typer.Option(
        Path("sessions"), "--sessions-dir", help="Folder of subject records."
    ),
    out: Path = typer.Option(Path("reports"), "--out", help="Where tables and figures go."),
    include_pilot: bool = typer.Option(
        False, "--include-pilot", help="Include pilot / simulated sessions."
    ),
    include_interrupted: bool = typer.Option(
        False, "--include-interrupted", help="Include interrupted sessions."
    ),
    subject: list[str] = typer.Option([], "--subject", help="Only these subjects (repeatable)."),
) -> None:
    """Compute the study's metrics, tables and figures from the records."""
    analyze_folder(env_of(ctx), sessions_dir, out, include_pilot, include_interrupted, subject)
