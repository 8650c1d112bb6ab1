"""The operator's screen during a session: a Rich live panel on a terminal, plain lines otherwise.

Every line is current (a message belongs to the moment it was shown and goes with it), in words a
person reads: units, what the belief's weight means, no internal state names.
"""

from __future__ import annotations

import re

from rich.console import Console, Group
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from quadshake_cli.study.runner import Status

#: The belief's parameter names in the operator's words.
PARAMETER_WORDS = {
    "amplitude_cm": "amplitude",
    "frequency_hz": "frequency",
    "stiffness": "stiffness",
    "lead": "follows the hand (λ)",
    "answers": "answers used",
    "belief": "belief",
}
BACKEND_WORDS = {"sim": "simulator (PyBullet)", "go1": "Go1 robot (UDP)"}
WEIGHT_NOTE = (
    "weight: the belief's mean weight of the parameter in the subject's liking, from −1 to +1 "
    "(+: more of it is preferred, −: less); best: the candidate the belief ranks first"
)
PILOT_LINE = "PILOT / SIMULATED DATA — not a real subject"


def belief_rows(status: Status) -> list[tuple[str, str]]:
    """The belief rows in words: `w +0.74` becomes `weight +0.74`, names lose their units."""
    if status.blind and status.phase == "validation":
        return [("belief", "hidden during blind validation (it would show the optimum)")]
    rows = []
    best = dict(status.belief)
    passive = all(
        re.search(r"best 0(\.0+)? ", best.get(name, "") + " ")
        for name in ("amplitude_cm", "frequency_hz")
    )
    for name, value in status.belief:
        value = value.replace("w ", "weight ", 1) if value.startswith("w ") else value
        if passive and name in ("amplitude_cm", "frequency_hz"):
            value = re.sub(r"best 0(\.0+)? (cm|Hz)", "best: passive (a = f = 0)", value)
        rows.append((PARAMETER_WORDS.get(name, name.replace("_", " ")), value))
    return rows


def _trial_line(status: Status) -> str:
    if not status.trial:
        return status.phase
    of = f" ({status.index} of {status.total})" if status.total else ""
    return f"{status.phase} — trial {status.trial}{of}"


def _handshake_line(status: Status) -> str:
    if not status.slot:
        return status.handshake or "—"
    replay = f" (replay {status.replay})" if status.replay else ""
    return f"{status.slot}{replay}: {status.handshake}"


def status_panel(status: Status) -> Panel:
    """The whole screen for one status: phase, trial, handshake and state, belief, keys, records."""
    head = Table.grid(padding=(0, 2))
    head.add_column(style="bold", no_wrap=True)
    head.add_column(overflow="fold")
    head.add_row("phase", _trial_line(status))
    head.add_row("handshake", _handshake_line(status))
    head.add_row("robot", status.robot_state or "—")
    if status.pending:
        head.add_row("pending", Text(status.pending, style="bold magenta"))
    head.add_row("last answer", status.last_answer or "—")
    head.add_row("records", status.records)
    belief = Table.grid(padding=(0, 2))
    belief.add_column(no_wrap=True)
    belief.add_column(overflow="fold")
    rows = belief_rows(status)
    for name, value in rows:
        belief.add_row(name, value)
    parts: list = []
    if status.pilot:
        parts.append(Text(PILOT_LINE, style="bold black on yellow"))
    parts += [head, Text(""), Text("what the answers so far say", style="bold"), belief]
    if any(value.startswith("weight ") for _, value in rows):
        parts.append(Text(WEIGHT_NOTE, style="dim"))
    if status.message:
        parts.append(Text(status.message, style="bold"))
    if status.keys:
        parts.append(Text(f"keys: {status.keys}", style="cyan"))
    backend = BACKEND_WORDS.get(status.backend, status.backend)
    title = f"quadshake · subject {status.subject} · {backend}"
    return Panel(Group(*parts), title=title, title_align="left")


def status_line(status: Status) -> str:
    """One line for a log or a pipe: what changed is readable without the panel."""
    line = f"[{_trial_line(status)}] {_handshake_line(status)} | robot: {status.robot_state or '—'}"
    if status.pending:
        line += f" | pending: {status.pending}"
    line += f" | last answer: {status.last_answer or '—'}"
    if status.message:
        line += f" | {status.message}"
    return line


class SessionScreen:
    """Implements the runner's SessionView on a console (stderr: the screen is not data)."""

    def __init__(self, console: Console) -> None:
        self.console = console
        self.live = None
        self._last_line = ""
        if console.is_terminal:
            from rich.live import Live

            # One panel, redrawn in place; keys never echo (the key reader turns echo off).
            self.live = Live(console=console, auto_refresh=False, transient=False)

    def __enter__(self) -> SessionScreen:
        if self.live is not None:
            self.live.start()
        return self

    def __exit__(self, *exc: object) -> None:
        if self.live is not None:
            self.live.stop()

    def update(self, status: Status) -> None:
        if self.live is not None:
            self.live.update(status_panel(status), refresh=True)
            return
        # Not a terminal (a log, a pipe, a test): one line per change.
        if status.pilot and not self._last_line:
            self.console.print(PILOT_LINE, markup=False)
        line = status_line(status)
        if line != self._last_line:
            self._last_line = line
            self.console.print(line, markup=False, highlight=False, soft_wrap=True)
