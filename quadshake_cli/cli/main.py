"""The console script: run the Typer app and map every outcome to a named exit status.

Expected errors become one line on stderr (no traceback unless --debug); Ctrl-C exits 130.
SIGTERM and SIGHUP take the Ctrl-C path (the robot is damped, the session saved as interrupted)
and exit 143 / 129. The commands below handle none of this themselves.
"""

from __future__ import annotations

import signal
import sys

from quadshake_cli.cli.environment import Environment
from quadshake_cli.cli.exit_codes import ExitCode


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP arrived: raised where the program is, handled exactly like Ctrl-C."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _on_termination(signum: int, _frame) -> None:
    # once: a second signal must not interrupt the damping and saving the first one started
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_IGN)
    raise Terminated(signum)


def install_signal_handlers() -> None:
    """SIGTERM and SIGHUP raise Terminated (a KeyboardInterrupt) in the main thread."""
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _on_termination)


def classify(exc: BaseException) -> tuple[ExitCode, str]:
    """The exit status and the one-line message for an exception raised by a command."""
    from quadshake_cli.handshake.params import ParameterError
    from quadshake_cli.study.errors import (
        InterruptedSession,
        SessionExists,
        StudyError,
    )
    from quadshake_cli.study.protocol import ProtocolError

    if isinstance(exc, ParameterError):
        return ExitCode.USAGE, f"refused: {exc}"
    if isinstance(exc, ProtocolError):
        return ExitCode.INVALID_CONFIG, str(exc)
    if isinstance(exc, SessionExists):
        return ExitCode.SESSION_EXISTS, str(exc)
    if isinstance(exc, InterruptedSession):
        return ExitCode.INTERRUPTED, str(exc)
    if isinstance(exc, StudyError):
        return exc.exit_code, str(exc)
    from quadshake_cli.hal.go1.settings import ConfigError
    from quadshake_cli.hal.robot import BackendUnavailable, GraspTimeout, RobotFault

    if isinstance(exc, BackendUnavailable):
        return ExitCode.BACKEND_UNAVAILABLE, str(exc)
    if isinstance(exc, ConfigError):
        return ExitCode.INVALID_CONFIG, str(exc)
    if isinstance(exc, RobotFault | GraspTimeout):
        return ExitCode.ERROR, str(exc)
    return (
        ExitCode.ERROR,
        f"internal error: {type(exc).__name__}: {exc} (run with --debug for details)",
    )


def _click_exceptions():
    """Click's exception module: vendored inside newer Typer releases, a dependency of older ones."""
    try:
        from typer._click import exceptions
    except ImportError:  # typer < 0.29 depends on click
        from click import exceptions
    return exceptions


def run(argv: list[str], env: Environment) -> int:
    """Run the CLI with arguments argv in env; return the exit status."""
    import typer

    from quadshake_cli.cli.app import app

    click_exc = _click_exceptions()
    exits = (typer.Exit, getattr(click_exc, "Exit", typer.Exit))
    aborts = (typer.Abort, getattr(click_exc, "Abort", typer.Abort), KeyboardInterrupt)
    no_args_help = getattr(click_exc, "NoArgsIsHelpError", ())
    err = env.stderr or sys.stderr
    try:
        result = app(args=argv, prog_name="quadshake", obj=env, standalone_mode=False)
    except exits as exc:
        return int(exc.exit_code)
    except aborts as exc:
        terminated = _termination(exc)
        if terminated is not None:
            print(f"quadshake: interrupted ({terminated.args[0]})", file=err)
            return ExitCode.TERMINATED if terminated.signum == signal.SIGTERM else ExitCode.HANGUP
        print("quadshake: interrupted", file=err)
        return ExitCode.INTERRUPTED
    except no_args_help as exc:  # a bare `quadshake` or `quadshake session`: the help, exit 0
        print(exc.format_message(), file=env.stdout or sys.stdout)
        return ExitCode.OK
    except click_exc.UsageError as exc:  # one line, like every other expected error
        command = exc.ctx.command_path if exc.ctx is not None else "quadshake"
        print(f"quadshake: {exc.format_message()} (see '{command} --help')", file=err)
        return ExitCode.USAGE
    except click_exc.ClickException as exc:
        exc.show(file=err)
        return ExitCode.ERROR
    except Exception as exc:
        if env.debug:
            raise
        code, message = classify(exc)
        terminated = _termination(exc)
        if terminated is not None:  # SIGTERM/SIGHUP: the Ctrl-C path, the signal's own status
            message = f"{message} ({terminated.args[0]})"
            code = ExitCode.TERMINATED if terminated.signum == signal.SIGTERM else ExitCode.HANGUP
        print(f"quadshake: {message}", file=err)
        return code
    return int(result) if isinstance(result, int) else ExitCode.OK


def _termination(exc: BaseException) -> Terminated | None:
    """The Terminated behind exc (the session runner re-raises Ctrl-C as InterruptedSession)."""
    while exc is not None:
        if isinstance(exc, Terminated):
            return exc
        exc = exc.__context__ or exc.__cause__
    return None


def main() -> None:
    install_signal_handlers()
    argv = sys.argv[1:]
    env = Environment(debug="--debug" in argv)
    sys.exit(run(argv, env))
