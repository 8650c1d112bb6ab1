"""records/ is the bottom layer; analysis reads records without importing the robot layer."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "quadshake_cli"


def imports_of(folder: Path) -> dict[str, set[str]]:
    found: dict[str, set[str]] = {}
    for path in folder.rglob("*.py"):
        names = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.module:
                names.add(node.module)
            elif isinstance(node, ast.Import):
                names.update(a.name for a in node.names)
        found[str(path.relative_to(PACKAGE))] = {n for n in names if n.startswith("quadshake_cli")}
    return found


def test_records_import_nothing_of_quadshake_but_paths_and_themselves():
    for path, names in imports_of(PACKAGE / "records").items():
        bad = {
            n for n in names if not n.startswith(("quadshake_cli.records", "quadshake_cli.paths"))
        }
        assert not bad, f"{path} imports {bad}"


def test_analysis_imports_no_robot_and_no_study():
    for path, names in imports_of(PACKAGE / "analysis").items():
        bad = {n for n in names if n.startswith(("quadshake_cli.hal", "quadshake_cli.study"))}
        assert not bad, f"{path} imports {bad}"
