"""`quadshake protocol list | show | validate`."""

from __future__ import annotations

from pathlib import Path

import typer

from quadshake_cli.cli.environment import env_of
from quadshake_cli.cli.exit_codes import ExitCode

app = typer.Typer(help="Study protocols: list, show and validate them.", no_args_is_help=True)


@app.command("list")
def list_cmd(ctx: typer.Context) -> None:
    """List the protocols shipped with quadshake."""
    from rich.table import Table

    from quadshake_cli.study.protocol import ProtocolError, list_protocols, load_protocol

    table = Table(title="Protocols")
    for column in ("name", "training pairs", "query", "model", "file"):
        table.add_column(column)
    for path in list_protocols():
        try:
            p = load_protocol(path)
            table.add_row(p.name, str(p.training_pairs), p.query, p.learner["model"], path.name)
        except ProtocolError as exc:
            table.add_row(path.stem, "—", "—", "—", f"invalid: {exc.key}")
    from quadshake_cli.cli.console_tables import uncut

    env_of(ctx).out().print(uncut(table))


@app.command("show")
def show(
    ctx: typer.Context,
    protocol: str = typer.Argument(
        ..., help="A protocol name (see `protocol list`) or a YAML file."
    ),
) -> None:
    """Show a protocol's settings as a table."""
    from quadshake_cli.cli.console_tables import protocol_table
    from quadshake_cli.study.protocol import load_protocol

    env_of(ctx).out().print(protocol_table(load_protocol(protocol)))


@app.command("validate")
def validate(
    ctx: typer.Context,
    files: list[Path] = typer.Argument(..., help="Protocol YAML files to check."),
) -> None:
    """Check protocol files; one line per file, exit 3 if any is invalid."""
    from quadshake_cli.study.protocol import ProtocolError, load_protocol

    env = env_of(ctx)
    bad = 0
    for path in files:
        try:
            protocol = load_protocol(path)
        except ProtocolError as exc:
            bad += 1
            env.message(f"invalid: {exc}")
            continue
        env.data(f"ok: {path} ({protocol.name}, sha256 {protocol.sha256[:12]})")
    if bad:
        raise typer.Exit(ExitCode.INVALID_CONFIG)
