"""The console script: run the Typer app and map every outcome to a named exit status.

Expected errors become one line on stderr (no traceback unless --debug); Ctrl-C exits 130.
SIGTERM and SIGHUP take the Ctrl-C path (the robot is damped, the session saved as interrupted)
and exit 143 / 129. The commands below handle none of this themselves.
"""

from __future__ import annotations

import signal
import sys

from quadshake_cli.cli.environment import Environment
from quadshake_cli.cli.exit_codes import ExitCode, exit_code_of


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
    """The exit status (cli/exit_codes.py's mapping) and the one-line message for an exception
    raised by a command."""
    from quadshake_cli.handshake.params import ParameterError

    code = exit_code_of(exc)
    if code is None:
        return (
            ExitCode.ERROR,
            f"internal error: {type(exc).__name__}: {exc} (run with --debug for details)",
        )
    return code, f"refused: {exc}" if isinstance(exc, ParameterError) else str(exc)


def _command_line_error(exc, env: Environment, err) -> int:
    """A refused command line (Typer's UsageError, BadParameter, …), a bare command's help, or
    another Typer error; exc: a typer.TyperException (Typer's public base of all of them)."""
    ctx = getattr(exc, "ctx", None)
    if ctx is not None and exc.format_message() == ctx.get_help():
        # a bare `quadshake` or `quadshake session` (NoArgsIsHelpError): the help, exit 0
        print(exc.format_message(), file=env.stdout or sys.stdout)
        return ExitCode.OK
    if exc.exit_code == ExitCode.USAGE:  # one line, like every other expected error
        command = ctx.command_path if ctx is not None else "quadshake"
        print(f"quadshake: {exc.format_message()} (see '{command} --help')", file=err)
        return ExitCode.USAGE
    exc.show(file=err)
    return ExitCode.ERROR


def run(argv: list[str], env: Environment) -> int:
    """Run the CLI with arguments argv in env; return the exit status."""
    import typer

    from quadshake_cli.cli.app import app

    err = env.stderr or sys.stderr
    try:
        result = app(args=argv, prog_name="quadshake", obj=env, standalone_mode=False)
    except typer.Exit as exc:
        return int(exc.exit_code)
    except (typer.Abort, KeyboardInterrupt) as exc:
        terminated = _termination(exc)
        if terminated is not None:
            print(f"quadshake: interrupted ({terminated.args[0]})", file=err)
            return ExitCode.TERMINATED if terminated.signum == signal.SIGTERM else ExitCode.HANGUP
        print("quadshake: interrupted", file=err)
        return ExitCode.INTERRUPTED
    except typer.TyperException as exc:
        return _command_line_error(exc, env, err)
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
