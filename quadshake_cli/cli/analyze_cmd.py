"""`quadshake analyze`: metrics, tables and figures from session records."""

from __future__ import annotations

from pathlib import Path

import typer


def analyze(
    ctx: typer.Context,
    sessions_dir: Path = typer.Option(Path("sessions"), help="Folder of subject records."),
    out: Path = typer.Option(Path("reports"), help="Where tables and figures go."),
    include_pilot: bool = typer.Option(False, help="Include pilot / simulated sessions."),
    subject: list[str] = typer.Option([], help="Only these subjects (repeatable)."),
) -> None:
    """Compute the study's metrics, tables and figures from the records."""
    from quadshake_cli.study.errors import StudyError

    raise StudyError("analyze is not available yet in this build")
