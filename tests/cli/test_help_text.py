"""Every command's --help has an example; no summary in a command list is cut with "..."."""

import pytest

from quadshake_cli.cli.help_text import EXAMPLES


def _paths() -> list[str]:
    import typer.main

    from quadshake_cli.cli.app import app

    paths = []

    def walk(command, prefix: str) -> None:
        for name, sub in getattr(command, "commands", {}).items():
            path = f"{prefix} {name}".strip()
            paths.append(path)
            walk(sub, path)

    walk(typer.main.get_command(app), "")
    return paths


def test_every_command_has_an_example_entry():
    assert sorted(_paths()) == sorted(EXAMPLES)


@pytest.mark.parametrize("path", sorted(EXAMPLES))
def test_help_shows_the_example_and_cuts_no_summary(cli, capsys, path):
    r = cli(*path.split(), "--help")
    assert r.code == 0, r.err
    out = r.out + capsys.readouterr().out  # Click prints the help on the process's stdout
    assert "Example:" in out and EXAMPLES[path] in out  # verbatim, on one line
    listed = out.split("Commands:")[1].splitlines() if "Commands:" in out else []
    assert not any(line.rstrip().endswith("...") for line in listed), out


def test_the_examples_parse(cli):
    """Each example names options the command has (a typo in the help would fail here)."""
    import typer.main

    from quadshake_cli.cli.app import app

    root = typer.main.get_command(app)
    for path, example in EXAMPLES.items():
        command = root  # the command the example runs (a group's example runs a subcommand)
        for word in example.split()[1:]:
            if word not in getattr(command, "commands", {}):
                break
            command = command.commands[word]
        assert example.startswith(f"quadshake {path.split()[0]}")
        known = {opt for p in command.params for opt in getattr(p, "opts", [])}
        used = [word for word in example.split() if word.startswith("--")]
        assert set(used) <= known, (path, set(used) - known)
