"""The Typer application: command groups and global options. Commands live in their own modules."""

from __future__ import annotations

import typer

from quadshake_cli import __version__
from quadshake_cli.cli import analyze_cmd, protocol_cmd, robot_cmd, session_cmd, simulate_cmd
from quadshake_cli.cli.environment import env_of
from quadshake_cli.cli.help_text import complete_help

app = typer.Typer(
    name="quadshake",
    help="Handshake-preference studies with a Unitree Go1: run them at the bench, simulate, analyse.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"quadshake {__version__}")
        raise typer.Exit(0)


@app.callback()
def root(
    ctx: typer.Context,
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
    debug: bool = typer.Option(False, "--debug", help="Show tracebacks of errors."),
) -> None:
    """quadshake: handshake-preference studies with a Unitree Go1."""
    env_of(ctx).debug = debug or env_of(ctx).debug


app.add_typer(session_cmd.app, name="session")
app.add_typer(protocol_cmd.app, name="protocol")
app.add_typer(robot_cmd.app, name="robot")
app.command("analyze")(analyze_cmd.analyze)
app.add_typer(simulate_cmd.app, name="simulate")
complete_help(app)  # every --help: its full summary in the lists, and an example
