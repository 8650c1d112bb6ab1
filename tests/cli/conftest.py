import io

import pytest

from quadshake_cli.cli.environment import Environment
from quadshake_cli.cli.main import run


class Result:
    def __init__(self, code: int, out: str, err: str) -> None:
        self.code, self.out, self.err = code, out, err


@pytest.fixture
def cli():
    """Run quadshake in-process with a fixed 100-column, colourless terminal and typed input."""

    def invoke(*argv: str, keys: str = "") -> Result:
        out, err = io.StringIO(), io.StringIO()
        env = Environment(stdout=out, stderr=err, stdin=io.StringIO(keys), width=100, no_color=True)
        code = run(list(argv), env)
        return Result(code, out.getvalue(), err.getvalue())

    return invoke
