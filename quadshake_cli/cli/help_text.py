"""Every command's --help ends with an example, and its one-line summary is never cut with "...".

The examples live here, one per command path, so `quadshake X --help` and docs/operator.md say the
same; a command whose docstring already has an "Example" keeps its own.
"""

from __future__ import annotations

import inspect

EXAMPLES = {
    "analyze": "quadshake analyze --sessions-dir sessions --out report",
    "session": "quadshake session start 07 --group female --age 34 --operator AB --consent",
    "session start": "quadshake session start 07 --group female --age 34 --operator AB --consent",
    "session resume": "quadshake session resume 07 --sessions-dir sessions",
    "session list": "quadshake session list --sessions-dir sessions",
    "session show": "quadshake session show 07 --sessions-dir sessions",
    "session refit": "quadshake session refit 07 --model ideal-point --save",
    "protocol": "quadshake protocol show chappuis2024",
    "protocol list": "quadshake protocol list",
    "protocol show": "quadshake protocol show chappuis2024",
    "protocol validate": "quadshake protocol validate my-study.yaml",
    "robot": "quadshake robot try --amplitude 4 --frequency 1.5 --stiffness 115",
    "robot try": "quadshake robot try --amplitude 4 --frequency 1.5 --stiffness 115",
    "robot emulate": "quadshake robot emulate --port 8007 --subject-seed 3",
    "robot check": "quadshake robot check --bench-config lab-go1.yaml",
    "simulate": "quadshake simulate --subjects 20 --out simulated",
    "simulate compare": (
        "quadshake simulate compare chappuis2024 my-study.yaml --subjects 10 --out compared"
    ),
}


def summary(text: str) -> str:
    """The first paragraph of a help text, joined into one line (what the command list shows)."""
    paragraph = inspect.cleandoc(text or "").split("\n\n")[0]
    return " ".join(paragraph.split())


def with_example(text: str, path: str) -> str:
    """text followed by its example, kept verbatim by Click (the \\b paragraph marker)."""
    example = EXAMPLES.get(path)
    text = inspect.cleandoc(text or "")
    if example is None or "Example" in text:
        return text
    return f"{text}\n\n\b\nExample:\n  {example}"


def _unset(value) -> bool:
    """None, or Typer's placeholder for a value nobody gave."""
    return value is None or type(value).__name__ == "DefaultPlaceholder"


def complete_help(app, path: str = "") -> None:
    """Give every command and group of a Typer app its full summary and its example (in place)."""
    for info in app.registered_commands:
        name = info.name or info.callback.__name__.replace("_", "-")
        full = f"{path} {name}".strip()
        text = info.help or (info.callback.__doc__ if info.callback else "") or ""
        info.help = with_example(text, full)
        if _unset(info.short_help):
            info.short_help = summary(text)
    for group in app.registered_groups:
        sub = group.typer_instance
        name = group.name or sub.info.name
        full = f"{path} {name}".strip()
        callback = sub.registered_callback.callback if sub.registered_callback else None
        text = group.help or sub.info.help or (callback.__doc__ if callback else "") or ""
        group.help = sub.info.help = with_example(text, full)
        if _unset(group.short_help):
            group.short_help = sub.info.short_help = summary(text)
        complete_help(sub, full)
