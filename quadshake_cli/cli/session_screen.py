"""The operator's screen during a session: a Rich live panel on a terminal, plain lines otherwise."""

from __future__ import annotations

from rich.console import Console, Group
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from quadshake_cli.study.runner import Status


def status_panel(status: Status) -> Panel:
    """The whole screen for one status: phase, trial, handshake and state, belief, keys, records."""
    head = Table.grid(padding=(0, 2))
    head.add_column(style="bold")
    head.add_column()
    trial = f"{status.trial}  ({status.index}/{status.total})" if status.total else status.trial
    head.add_row("phase", f"{status.phase}   trial {trial}")
    running = f"{status.slot}: {status.handshake}" if status.slot else (status.handshake or "—")
    head.add_row("handshake", running)
    head.add_row("robot", status.robot_state or "—")
    head.add_row("last answer", status.last_answer or "—")
    head.add_row("records", status.records)
    belief = Table(title="belief", title_justify="left", show_edge=False, pad_edge=False)
    belief.add_column("parameter")
    belief.add_column("estimate")
    for name, value in status.belief:
        belief.add_row(name, value)
    parts: list = []
    if status.pilot:
        parts.append(
            Text("PILOT / SIMULATED DATA — not a real subject", style="bold black on yellow")
        )
    parts += [head, belief]
    if status.message:
        parts.append(Text(status.message, style="bold"))
    if status.keys:
        parts.append(Text(f"keys: {status.keys}", style="cyan"))
    title = f"quadshake · subject {status.subject} · {status.backend}"
    return Panel(Group(*parts), title=title, title_align="left")


class SessionScreen:
    """Implements the runner's SessionView on a console (stderr: the screen is not data)."""

    def __init__(self, console: Console) -> None:
        self.console = console
        self.live = None
        self._last_line = ""
        if console.is_terminal:
            from rich.live import Live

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
        # Not a terminal (a log, a pipe, a test): one line per change of phase, trial or answer.
        if status.pilot and not self._last_line:
            self.console.print("PILOT / SIMULATED DATA — not a real subject", markup=False)
        line = (
            f"[{status.phase}] {status.trial} {status.index}/{status.total} "
            f"{status.slot} {status.handshake} | last: {status.last_answer}"
        )
        if status.message:
            line += f" | {status.message}"
        if line != self._last_line:
            self._last_line = line
            self.console.print(line, markup=False, highlight=False, soft_wrap=True)
