"""`quadshake simulate`: in-silico studies with virtual subjects."""

from __future__ import annotations

import typer

app = typer.Typer(help="Whole simulated studies with virtual subjects.", no_args_is_help=True)
