"""A quadshake command on a pseudo-terminal: the test reads the screen and types keys, as a person."""

from __future__ import annotations

import fcntl
import os
import pty
import re
import select
import struct
import subprocess
import sys
import termios
import time

ANSI = re.compile(rb"\x1b\[[0-9;?]*[A-Za-z]|\x1b[()][A-Za-z0-9]|\x1b[=>]")


class PtySession:
    """Runs `python -m quadshake_cli ARGV` with its stdin, stdout and stderr on a pty (cols × rows)."""

    def __init__(self, argv: list[str], cols: int = 110, rows: int = 45) -> None:
        self.master, slave = pty.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
        env = {**os.environ, "TERM": "xterm-256color", "COLUMNS": str(cols), "LINES": str(rows)}
        env.pop("NO_COLOR", None)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "quadshake_cli", *argv],
            stdin=slave,
            stdout=slave,
            stderr=slave,
            env=env,
            close_fds=True,
            start_new_session=True,
        )
        os.close(slave)
        self.raw = b""
        self.seen = 0  # expect() searches the screen text after this offset

    @property
    def text(self) -> str:
        """Everything the program wrote, without the terminal's control sequences."""
        return ANSI.sub(b"", self.raw).decode("utf-8", errors="replace")

    def _pump(self, timeout_s: float) -> None:
        ready, _, _ = select.select([self.master], [], [], timeout_s)
        if ready:
            try:
                self.raw += os.read(self.master, 65536)
            except OSError:  # the program exited and closed the terminal
                time.sleep(timeout_s)

    def expect(self, pattern: str, timeout_s: float = 120.0) -> str:
        """Wait until `pattern` (a regex) appears after what was already seen; return the match."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            match = re.search(pattern, self.text[self.seen :])
            if match:
                self.seen += match.end()
                return match.group(0)
            if self.proc.poll() is not None:
                self._pump(0.05)
                match = re.search(pattern, self.text[self.seen :])
                if match:
                    self.seen += match.end()
                    return match.group(0)
                raise AssertionError(
                    f"exited {self.proc.returncode} before {pattern!r}:\n{self.text}"
                )
            self._pump(0.02)
        raise AssertionError(f"{pattern!r} did not appear in {timeout_s} s:\n{self.text[-3000:]}")

    def type(self, keys: str) -> float:
        """Type keys; returns time.time() right after they were written (s)."""
        os.write(self.master, keys.encode())
        return time.time()

    def wait(self, timeout_s: float = 120.0) -> int:
        deadline = time.monotonic() + timeout_s
        while self.proc.poll() is None and time.monotonic() < deadline:
            self._pump(0.05)
        if self.proc.poll() is None:
            self.proc.kill()
            raise AssertionError(f"still running after {timeout_s} s:\n{self.text[-3000:]}")
        self._pump(0.05)
        return self.proc.returncode

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        os.close(self.master)
