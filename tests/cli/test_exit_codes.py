import ast
import inspect
from pathlib import Path

import pytest

from quadshake_cli.cli.exit_codes import ExitCode, exit_code_of
from quadshake_cli.cli.main import classify
from quadshake_cli.hal.go1.settings import ConfigError
from quadshake_cli.hal.robot import BackendUnavailable, RobotFault
from quadshake_cli.handshake.params import ParameterError
from quadshake_cli.study import errors
from quadshake_cli.study.protocol import ProtocolError

PACKAGE = Path(__file__).resolve().parents[2] / "quadshake_cli"

#: the statuses the errors had as integers on study/errors.py (and main.py's special cases)
STUDY_ERRORS_BY_STATUS = {
    1: {"StudyError", "SessionNotFound", "RecordsUnwritable", "CorruptRecords", "MissingAnswer"},
    2: {"InvalidSubject", "ResumeMismatch"},
    5: {"SessionExists", "ResourceLocked"},
    130: {"InterruptedSession"},
}


def test_every_study_error_keeps_its_exit_status() -> None:
    found = {
        name: int(exit_code_of(kind("x")))
        for name, kind in inspect.getmembers(errors, inspect.isclass)
        if issubclass(kind, errors.StudyError)
    }
    by_status: dict[int, set[str]] = {}
    for name, status in found.items():
        by_status.setdefault(status, set()).add(name)
    assert by_status == STUDY_ERRORS_BY_STATUS


@pytest.mark.parametrize(
    ("error", "code", "message"),
    [
        (ParameterError("a"), 2, "refused: a"),
        (ProtocolError("p.yaml", "learner.beta", "0", "a number"), 3,
         "p.yaml: learner.beta: found 0, expected a number"),
        (BackendUnavailable("no link"), 4, "no link"),
        (ConfigError("bad"), 3, "bad"),
        (RobotFault("fault"), 1, "fault"),
        (KeyError("k"), 1, "internal error: KeyError: 'k' (run with --debug for details)"),
    ],
)  # fmt: skip
def test_the_cli_maps_every_error_through_the_one_table(error, code, message) -> None:
    assert classify(error) == (code, message)


def test_no_layer_below_the_cli_knows_an_exit_status() -> None:
    # the statuses live in cli/exit_codes.py alone: no `exit_code = N` on an error class
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.parts[-2] == "cli":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Assign) and any(
                getattr(t, "id", "") == "exit_code" for t in node.targets
            ):
                found.append(f"{path.relative_to(PACKAGE)}:{node.lineno}")
    assert found == []


def test_the_cli_uses_no_private_typer_module() -> None:
    text = "\n".join(p.read_text(encoding="utf-8") for p in sorted(PACKAGE.rglob("*.py")))
    assert "typer._click" not in text
    assert ExitCode.USAGE == 2
