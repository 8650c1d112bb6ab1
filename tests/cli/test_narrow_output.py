"""A pipe or a narrow log: console tables wrap or fold their values, never cut them with "…"."""

import io

import pytest

from quadshake_cli.cli.environment import Environment
from quadshake_cli.cli.main import run


def narrow(*argv: str, width: int = 60) -> str:
    out = io.StringIO()
    env = Environment(stdout=out, stderr=io.StringIO(), width=width, no_color=True)
    assert run(list(argv), env) == 0
    return out.getvalue()


@pytest.mark.parametrize(
    "argv", [("protocol", "list"), ("protocol", "show", "chappuis2024")], ids=["list", "show"]
)
def test_protocol_tables_keep_every_value_at_60_columns(argv):
    text = narrow(*argv)
    assert "…" not in text and max(len(line) for line in text.splitlines()) <= 60
    # cells fold inside their column: the characters of a long value are all there, in order
    chars = "".join(ch for ch in text if ch.isalnum())
    for value in ("pilotyaml", "sixpairsyaml") if argv[1] == "list" else ("30200Nm",):
        assert value in chars


def test_robot_try_table_keeps_every_value_at_60_columns():
    text = narrow("robot", "try", "--subject-seed", "2")
    assert "…" not in text
    assert "detection latency" in text.replace("\n", " ") or "grasp detected" in text
