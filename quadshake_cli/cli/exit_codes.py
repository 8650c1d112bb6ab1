"""Every exit status quadshake returns, by name, and the one mapping of errors to them."""

from __future__ import annotations

from enum import IntEnum


class ExitCode(IntEnum):
    OK = 0
    ERROR = 1  # an expected failure that fits no other code, or an internal error
    USAGE = 2  # bad command line (a refused parameter, subject ID or resume)
    INVALID_CONFIG = 3  # invalid protocol, cohort, robot or bench configuration
    BACKEND_UNAVAILABLE = 4  # the chosen robot backend cannot be used (no address, no link)
    SESSION_EXISTS = 5  # refusing to overwrite a subject's records, or another process holds them
    INTERRUPTED = 130  # Ctrl-C or the operator's `q`: the robot relaxed, the session was saved
    HANGUP = 129  # SIGHUP (128 + 1), handled exactly like Ctrl-C: robot damped, session saved
    TERMINATED = 143  # SIGTERM (128 + 15), handled exactly like Ctrl-C: robot damped, session saved


def error_exit_codes() -> list[tuple[type[BaseException], ExitCode]]:
    """(error class, exit status) of every expected error, the most specific class first.

    The one place an error gets its status: the layers below raise named errors and know nothing
    of exit codes. Imported on first use (they are needed only once a command has failed)."""
    from quadshake_cli.hal.go1.settings import ConfigError
    from quadshake_cli.hal.robot import BackendUnavailable, GraspTimeout, RobotFault
    from quadshake_cli.handshake.params import ParameterError
    from quadshake_cli.robot_model import RobotModelError
    from quadshake_cli.study import errors
    from quadshake_cli.study.protocol import ProtocolError

    return [
        (ParameterError, ExitCode.USAGE),
        (ProtocolError, ExitCode.INVALID_CONFIG),  # and CohortError, a ProtocolError
        (errors.InvalidSubject, ExitCode.USAGE),
        (errors.ResumeMismatch, ExitCode.USAGE),
        (errors.SessionExists, ExitCode.SESSION_EXISTS),
        (errors.ResourceLocked, ExitCode.SESSION_EXISTS),
        (errors.InterruptedSession, ExitCode.INTERRUPTED),
        (errors.StudyError, ExitCode.ERROR),  # not found, unwritable, corrupt, a missing answer
        (BackendUnavailable, ExitCode.BACKEND_UNAVAILABLE),
        (ConfigError, ExitCode.INVALID_CONFIG),
        (RobotModelError, ExitCode.INVALID_CONFIG),
        (RobotFault, ExitCode.ERROR),
        (GraspTimeout, ExitCode.ERROR),
    ]


def exit_code_of(exc: BaseException) -> ExitCode | None:
    """The exit status of an expected error; None for anything else (an internal error)."""
    for kind, code in error_exit_codes():
        if isinstance(exc, kind):
            return code
    return None
