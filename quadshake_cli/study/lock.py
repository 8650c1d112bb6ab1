"""Exclusive locks: one process per subject's records and one per robot address.

A lock is an ``fcntl.flock`` on a small file that also names its holder (PID and the process's start
time, so a recycled PID is not mistaken for the holder). The kernel drops a flock when the last
descriptor of it closes, so a killed holder normally leaves a file that the next process simply
locks again. A process forked by the holder (e.g. a control process) shares the descriptor and may
keep the flock after the holder died: if the named holder is gone, the lock is stale — its file is
replaced and taken, and the operator is told.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import fcntl
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

from quadshake_cli.study.errors import RecordsUnwritable, ResourceLocked

#: Where the robot-address locks live (one machine, any sessions folder); override for tests.
LOCK_DIR_ENV = "QUADSHAKE_LOCK_DIR"


@dataclass(frozen=True)
class Holder:
    """Who holds a lock: pid and its start time (ISO 8601, UTC) read from /proc."""

    pid: int
    started: str

    def line(self) -> str:
        return f"{self.pid} {self.started}\n"

    @classmethod
    def parse(cls, text: str) -> Holder | None:
        parts = text.split()
        if len(parts) != 2 or not parts[0].isdigit():
            return None
        return cls(int(parts[0]), parts[1])


def process_start(pid: int) -> str | None:
    """When process pid started (ISO 8601, UTC, to the second), or None if there is no such process."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        uptime_s = float(Path("/proc/uptime").read_text().split()[0])
    except (OSError, ValueError):
        return None
    ticks = int(stat.rsplit(")", 1)[1].split()[19])  # field 22: starttime, clock ticks after boot
    boot = _dt.datetime.now(_dt.UTC).timestamp() - uptime_s
    when = boot + ticks / os.sysconf("SC_CLK_TCK")
    return _dt.datetime.fromtimestamp(round(when), _dt.UTC).isoformat().replace("+00:00", "Z")


def is_alive(holder: Holder) -> bool:
    """True if holder's PID runs and started when the lock says (±2 s of clock rounding)."""
    started = process_start(holder.pid)
    if started is None:
        return False
    try:
        a = _dt.datetime.fromisoformat(started.replace("Z", "+00:00"))
        b = _dt.datetime.fromisoformat(holder.started.replace("Z", "+00:00"))
    except ValueError:
        return True  # unreadable record: assume the worst, the holder lives
    return abs((a - b).total_seconds()) <= 2


def me() -> Holder:
    pid = os.getpid()
    return Holder(pid, process_start(pid) or "unknown")


class ExclusiveLock:
    """An exclusive, non-blocking flock on path for as long as the object is held.

    what: a few words naming the resource for the refusal ("subject 07", "robot 127.0.0.1:8007").
    notes: after acquire(), a one-line note if a stale lock was taken over (else empty).
    """

    def __init__(self, path: Path, what: str, hint: str = "") -> None:
        self.path, self.what, self.hint = Path(path), what, hint
        self.fd: int | None = None
        self.notes: list[str] = []

    def acquire(self) -> ExclusiveLock:
        for _ in range(3):
            fd = self._open()
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = Holder.parse(_read(fd))
                os.close(fd)
                if holder is not None and not is_alive(holder):
                    # A dead holder's flock kept by an inheriting process: replace the file.
                    self.notes.append(
                        f"{self.what}: a stale lock of process {holder.pid} (started "
                        f"{holder.started}, no longer running) was taken over"
                    )
                    with contextlib.suppress(FileNotFoundError):
                        self.path.unlink()
                    continue
                raise self._refusal(holder) from None
            if os.fstat(fd).st_ino != _inode(self.path):
                os.close(fd)  # replaced by another process between open and flock: retry
                continue
            previous = Holder.parse(_read(fd))
            if previous is not None and previous.pid != os.getpid() and not is_alive(previous):
                self.notes.append(
                    f"{self.what}: the lock left by process {previous.pid} (started "
                    f"{previous.started}, no longer running) was taken over"
                )
            os.ftruncate(fd, 0)
            os.pwrite(fd, me().line().encode(), 0)
            self.fd = fd
            return self
        raise self._refusal(None)

    def _open(self) -> int:
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            return os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        except OSError as exc:
            raise RecordsUnwritable(
                f"cannot create the lock {self.path} ({exc.strerror}); "
                "choose a writable --sessions-dir"
            ) from None

    def _refusal(self, holder: Holder | None) -> ResourceLocked:
        who = (
            f"process {holder.pid} (started {holder.started})"
            if holder is not None
            else "another process"
        )
        hint = f"; {self.hint}" if self.hint else ""
        return ResourceLocked(f"{self.what} is in use by {who}{hint}")

    def release(self) -> None:
        if self.fd is not None:
            with contextlib.suppress(OSError):
                os.ftruncate(self.fd, 0)
            os.close(self.fd)  # closing drops the flock
            self.fd = None

    def __enter__(self) -> ExclusiveLock:
        return self.acquire() if self.fd is None else self

    def __exit__(self, *exc: object) -> None:
        self.release()


def _read(fd: int) -> str:
    try:
        return os.pread(fd, 200, 0).decode("ascii", "replace")
    except OSError:
        return ""


def _inode(path: Path) -> int | None:
    try:
        return path.stat().st_ino
    except FileNotFoundError:
        return None


def subject_lock(sessions_dir: Path, subject: str) -> ExclusiveLock:
    """The lock of sessions_dir/<subject>/ (a file beside it: it exists before the folder does)."""
    return ExclusiveLock(
        Path(sessions_dir) / f".{subject}.lock",
        f"subject {subject}",
        "wait for that session to end (or stop it) before starting or resuming this subject",
    )


def robot_lock(ip: str, port: int) -> ExclusiveLock:
    """The lock of one robot address, shared by every sessions folder on this machine."""
    folder = Path(os.environ.get(LOCK_DIR_ENV) or Path(tempfile.gettempdir()) / "quadshake-locks")
    return ExclusiveLock(
        folder / f"robot-{ip}-{port}.lock",
        f"robot {ip}:{port}",
        "one process drives a robot at a time: end the other session first",
    )


class NoLock(ExclusiveLock):
    """Nothing to lock (the simulator: every process has its own)."""

    def __init__(self) -> None:
        super().__init__(Path(os.devnull), "nothing")

    def acquire(self) -> NoLock:
        return self

    def release(self) -> None:
        pass


def backend_lock(options) -> ExclusiveLock:
    """The lock of the robot that study.backends.BackendOptions names (NoLock for the simulator).
    Call after robot_factory(), which validates the address."""
    from quadshake_cli.study.backends import robot_address

    if options.backend != "go1":
        return NoLock()
    ip, port = robot_address(options)
    return robot_lock(str(ip), int(port))
