"""`Environment`: the streams and settings a command uses, so tests can swap every one of them."""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field
from typing import IO, Any


@dataclass
class Environment:
    """stdout carries data, stderr carries messages; stdin is where operator keys come from.

    width: terminal columns (None = detect); no_color: plain text (NO_COLOR or tests).
    """

    stdout: IO[str] | None = None
    stderr: IO[str] | None = None
    stdin: IO[str] | None = None
    width: int | None = None
    no_color: bool = field(default_factory=lambda: "NO_COLOR" in os.environ)
    debug: bool = False

    def _console(self, stream: IO[str] | None, default: IO[str], **kwargs: Any):
        from rich.console import Console

        width = self.width or _env_width()
        return Console(
            file=stream or default,
            width=width,
            no_color=self.no_color,
            highlight=False,
            soft_wrap=False,
            **kwargs,
        )

    def out(self):
        """A Rich console on stdout (data: tables, JSON, summaries)."""
        return self._console(self.stdout, sys.stdout)

    def err(self):
        """A Rich console on stderr (messages, progress, the live session screen)."""
        return self._console(self.stderr, sys.stderr, stderr=True)

    def message(self, text: str) -> None:
        """One unwrapped line on stderr (errors and notices must stay one line)."""
        print(text, file=self.stderr or sys.stderr, flush=True)

    def data(self, text: str) -> None:
        """Plain text on stdout (JSON, one-line results), never wrapped or styled."""
        print(text, file=self.stdout or sys.stdout, flush=True)

    def input_stream(self) -> IO[str]:
        return self.stdin or sys.stdin


def _env_width() -> int | None:
    value = os.environ.get("QUADSHAKE_WIDTH") or None
    return int(value) if value and value.isdigit() else None


def env_of(ctx) -> Environment:
    """The Environment a command runs in: main() or a test passes it as the Click context's obj."""
    root = ctx.find_root()
    if not isinstance(root.obj, Environment):
        root.obj = Environment()
    return root.obj
