"""The import contract (DESIGN.md's arrows), checked over the source with ``ast``; `make lint` runs it.

    cli → study → {hal, learning, analysis} → handshake → {records, robot model, seeds, paths, pool}

Layers from top to bottom; a module may import its own component and any layer below it, never one
above. Siblings on one layer are independent of each other: hal, learning and analysis know nothing
of one another, and hal/go1 and hal/sim do not import each other (both may use the shared hal
interface). Every import counts, also those inside functions (the package imports heavy or
optional modules lazily) and relative ones.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "quadshake_cli"

#: rank of each component: an import may only go to a component of lower rank (or its own).
RANK = {
    "__main__": 5,
    "cli": 4,
    "study": 3,
    "hal": 2,
    "hal/go1": 2,
    "hal/sim": 2,
    "hal/emulator": 2,
    "learning": 2,
    "analysis": 2,
    "handshake": 1,
    "records": 0,
    "robot_model": 0,
    "seeds": 0,
    "paths": 0,
    "process_pool": 0,
    "__init__": 0,  # the package itself: __version__
}
#: same-rank imports that are allowed (a backend uses the shared hal interface; the robot model
#: finds the shipped robots/ folder through paths).
ALLOWED_SIDEWAYS = {
    ("hal/go1", "hal"),
    ("hal/sim", "hal"),
    ("robot_model", "paths"),
    # the emulator (a simulated Go1 behind the Go1's wire) is where the two backends meet;
    # neither backend imports it, `robot emulate` (cli) runs it
    ("hal/emulator", "hal"),
    ("hal/emulator", "hal/go1"),
    ("hal/emulator", "hal/sim"),
}

#: Known violations (importing file, imported module): none left. The test fails when a listed one
#: is gone (so the list only shrinks) and when a violation not listed appears.
KNOWN_VIOLATIONS: set[tuple[str, str]] = set()


def component(parts: tuple[str, ...]) -> str:
    """The component of a module path inside the package (``("hal", "go1", "link")`` → hal/go1,
    ``()`` or ``("__init__",)`` → the package itself)."""
    if not parts or parts == ("__init__",):
        return "__init__"
    if parts[0] == "hal" and len(parts) >= 2 and parts[1] in ("go1", "sim", "emulator"):
        return f"hal/{parts[1]}"
    return parts[0]


def _is_module(name: str, root: Path = PACKAGE) -> bool:
    """True when ``quadshake_cli.a.b`` is a module or package of the tree under root."""
    rel = Path(*name.split(".")[1:]) if "." in name else Path()
    return (root / rel).with_suffix(".py").is_file() or (root / rel / "__init__.py").is_file()


def _absolute(node: ast.ImportFrom, path: Path, root: Path) -> str | None:
    """The absolute module a ``from`` import names (resolving ``from . import x``)."""
    if node.level == 0:
        return node.module
    here = ["quadshake_cli", *path.relative_to(root).with_suffix("").parts]
    base = here[: len(here) - node.level]  # level 1: the package the file is in
    if not base:
        return None  # above the package: not one of ours
    return ".".join(base + ([node.module] if node.module else []))


def imports(path: Path, root: Path = PACKAGE) -> list[tuple[int, str]]:
    """(line, imported module) for every import of a quadshake_cli module in the file: the module
    of ``from M import a``, or M.a when a is itself a module; relative imports resolved."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            module = _absolute(node, path, root)
            if module is None:
                continue
            subs = [f"{module}.{a.name}" for a in node.names]
            names = [module] + [s for s in subs if _is_module(s, root)]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        for name in names:
            if name == "quadshake_cli" or name.startswith("quadshake_cli."):
                found.append((node.lineno, name))
    return found


def edges(root: Path = PACKAGE) -> dict[tuple[str, str], str]:
    """Every import that breaks the contract: (importing file, imported module) → a description."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).with_suffix("").parts
        src = component(rel)
        for line, name in imports(path, root):
            dst = component(tuple(name.split(".")[1:]))
            if dst == src or (src, dst) in ALLOWED_SIDEWAYS:
                continue
            where = f"quadshake_cli/{path.relative_to(root).as_posix()}"
            if dst not in RANK or src not in RANK:
                out[(where, name)] = f"{where}:{line}: {name}: a component with no layer in RANK"
            elif RANK[dst] >= RANK[src]:
                out[(where, name)] = f"{where}:{line}: {src} imports {dst} ({name})"
    return out


def test_the_import_contract_holds() -> None:
    found = edges()
    new = sorted(found[e] for e in set(found) - KNOWN_VIOLATIONS)
    assert new == [], "imports against the layers (DESIGN.md), fix the import:\n" + "\n".join(new)


def test_the_known_violations_only_shrink() -> None:
    gone = sorted(KNOWN_VIOLATIONS - set(edges()))
    assert gone == [], f"no longer imported: remove from KNOWN_VIOLATIONS in {__file__}: {gone}"


def test_every_component_of_the_package_has_a_layer() -> None:
    names = {component(p.relative_to(PACKAGE).with_suffix("").parts) for p in PACKAGE.rglob("*.py")}
    names |= {f"hal/{d.name}" for d in (PACKAGE / "hal").iterdir() if (d / "__init__.py").is_file()}
    assert names - set(RANK) == set()


def _tree(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "quadshake_cli"
    for rel, text in {"__init__.py": "", **files}.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text, encoding="utf-8")
    return root


def test_the_checker_sees_upward_sideways_lazy_and_relative_imports(tmp_path: Path) -> None:
    root = _tree(
        tmp_path,
        {
            "study/__init__.py": "",
            "study/runner.py": "X = 1\n",
            "hal/__init__.py": "",
            "hal/robot.py": "",
            "hal/go1/__init__.py": "",
            "hal/go1/link.py": "from quadshake_cli.hal.robot import Robot\n",  # allowed
            "hal/sim/__init__.py": "",
            "hal/sim/world.py": "def f():\n    from quadshake_cli.hal.go1 import link\n",
            "learning/__init__.py": "",
            "learning/belief.py": "from quadshake_cli.study.runner import X\n",
            "analysis/__init__.py": "",
            "analysis/m.py": "from ..learning import belief\nfrom .. import seeds\n",
            "seeds.py": "",
        },
    )
    assert sorted(edges(root)) == [
        ("quadshake_cli/analysis/m.py", "quadshake_cli.learning"),
        ("quadshake_cli/analysis/m.py", "quadshake_cli.learning.belief"),
        ("quadshake_cli/hal/sim/world.py", "quadshake_cli.hal.go1"),
        ("quadshake_cli/hal/sim/world.py", "quadshake_cli.hal.go1.link"),
        ("quadshake_cli/learning/belief.py", "quadshake_cli.study.runner"),
    ]
    assert imports(root / "analysis" / "m.py", root) == [
        (1, "quadshake_cli.learning"),
        (1, "quadshake_cli.learning.belief"),
        (2, "quadshake_cli"),
        (2, "quadshake_cli.seeds"),
    ]
