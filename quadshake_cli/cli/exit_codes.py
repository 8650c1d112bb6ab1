"""Every exit status quadshake returns, by name."""

from __future__ import annotations

from enum import IntEnum


class ExitCode(IntEnum):
    OK = 0
    ERROR = 1  # an expected failure that fits no other code, or an internal error
    USAGE = 2  # bad command line
    INVALID_CONFIG = 3  # invalid protocol, cohort, robot or bench configuration
    BACKEND_UNAVAILABLE = 4  # the chosen robot backend cannot be used (no address, no link)
    SESSION_EXISTS = 5  # refusing to overwrite a subject's records
    INTERRUPTED = 130  # Ctrl-C or the operator's `q`: the robot relaxed, the session was saved
    HANGUP = 129  # SIGHUP (128 + 1), handled exactly like Ctrl-C: robot damped, session saved
    TERMINATED = 143  # SIGTERM (128 + 15), handled exactly like Ctrl-C: robot damped, session saved
