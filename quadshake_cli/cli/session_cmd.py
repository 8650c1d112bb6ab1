"""`quadshake session start | resume | list | show | refit`."""

from __future__ import annotations

import typer

app = typer.Typer(
    help="Run a subject's session at the bench and look at records.", no_args_is_help=True
)
