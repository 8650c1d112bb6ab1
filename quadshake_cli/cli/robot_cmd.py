"""`quadshake robot try | emulate | check`."""

from __future__ import annotations

import typer

app = typer.Typer(help="Drive the robot backends directly.", no_args_is_help=True)
