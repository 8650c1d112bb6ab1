"""`quadshake session start | resume | list | show | refit`."""

from __future__ import annotations

import secrets
from pathlib import Path

import typer

from quadshake_cli.cli.environment import Environment, env_of
from quadshake_cli.cli.options import BENCH_CONFIG, ROBOT_IP, ROBOT_PORT, SESSIONS_DIR

app = typer.Typer(
    help="Run a subject's session at the bench and look at records.", no_args_is_help=True
)

GROUPS = {"f": "female", "m": "male", "x": "undisclosed"}

BACKEND = typer.Option("sim", "--backend", help="sim (PyBullet, default) or go1 (UDP).")
VIRTUAL = typer.Option(
    None, "--virtual-subject", help="A virtual subject with this seed answers (pilot data)."
)
NO_INPUT = typer.Option(False, "--no-input", help="Never prompt; fail if an answer is missing.")
GUI = typer.Option(False, "--gui", help="Open the PyBullet viewer (sim backend).")


def _hold(ctx: typer.Context, env: Environment, lock) -> None:
    """Hold a study.lock lock until the command ends (refused: exit 5); say if a stale one was
    taken over."""
    for note in ctx.with_resource(lock).notes:
        env.message(f"note: {note}")


SUBJECT_ARG = typer.Argument(
    None, metavar="SUBJECT", help="Subject ID, e.g. 07 (letters, digits, - _); or --subject."
)
SUBJECT_OPT = typer.Option(None, "--subject", help="Subject ID (the same as the argument).")


def subject_of(positional: str | None, option: str | None) -> str:
    """The subject from `quadshake session CMD 07` or `… CMD --subject 07` (either, not two)."""
    if positional is not None and option is not None and positional != option:
        raise typer.BadParameter(
            f"two subjects given: {positional!r} and --subject {option!r}; give one",
            param_hint="SUBJECT",
        )
    subject = positional if positional is not None else option
    if subject is None:
        raise typer.BadParameter(
            "missing: give it as an argument (e.g. 07) or as --subject 07", param_hint="SUBJECT"
        )
    return subject


def _ask_line(env: Environment, prompt: str) -> str:
    env.message(prompt)
    line = env.input_stream().readline()
    if line == "":
        from quadshake_cli.study.errors import MissingAnswer

        raise MissingAnswer(f"no answer to {prompt!r} (input ended); give it as an option")
    return line.strip()


def _metadata(
    env: Environment,
    group: str | None,
    age: int | None,
    operator: str | None,
    consent: bool | None,
    unattended: bool,
    virtual: bool,
) -> dict:
    from quadshake_cli.study.errors import MissingAnswer, StudyError

    # Consent first: without it nothing else is asked and nothing is recorded.
    if consent is None:
        if virtual:
            consent = True
        elif unattended:
            raise MissingAnswer("consent not confirmed: give --consent (or use --virtual-subject)")
        else:
            consent = _ask_line(env, "consent form signed? [y/n]").lower().startswith("y")
    if not consent:
        raise StudyError("consent not confirmed: a session needs the subject's signed consent")
    if group is None:
        if virtual or unattended:
            group = "undisclosed"
        else:
            while group not in GROUPS.values():
                key = _ask_line(
                    env, "group for the tables: [f] female  [m] male  [x] prefer not to say"
                )
                group = GROUPS.get(key.lower()[:1])
    if age is None and not (virtual or unattended):
        age = _ask_age(env)
    if operator is None and not (virtual or unattended):
        operator = _ask_line(env, "operator initials") or None
    return {
        "group": group,
        "age": age,
        "operator": operator,
        "consent": True,
        "consent_note": "virtual subject" if virtual else "confirmed by the operator",
    }


def _ask_age(env: Environment) -> int | None:
    """Age in whole years, asked until it is a number from 1 to 129 or left empty."""
    while True:
        text = _ask_line(env, "age in years (empty: not given)")
        if text == "":
            return None
        if text.isdigit() and 0 < int(text) < 130:
            return int(text)
        env.message(f"{text!r} is not an age in years: type digits, e.g. 34, or leave it empty")


def _check_group(group: str | None) -> str | None:
    """--group as given: female, male or undisclosed (a usage error, exit 2, otherwise)."""
    if group is not None and group not in GROUPS.values():
        raise typer.BadParameter(
            f"{group!r}: use female, male or undisclosed", param_hint="'--group'"
        )
    return group


def _responder(env: Environment, virtual_subject: int | None, no_input: bool, protocol):
    from quadshake_cli.study.responders import KeyboardResponder, VirtualSubject

    if virtual_subject is not None:
        return VirtualSubject(virtual_subject, protocol.ranges)
    return KeyboardResponder(env.input_stream(), no_input=no_input)


def _run(env: Environment, runner, records) -> None:
    import contextlib

    from quadshake_cli.cli.session_screen import SessionScreen

    close_keys = getattr(runner.responder, "close", None)
    with SessionScreen(env.err()) as screen, contextlib.ExitStack() as stack:
        if close_keys is not None:
            stack.callback(close_keys)  # the terminal gets its echo back, even after a fault
        runner.view = screen
        session = runner.run()
    from quadshake_cli.study.session import handshake_from

    s = session.summary()
    optimum = handshake_from(s["optimum"]["handshake"]).label() if s["optimum"] else "—"
    v = s["validation"]
    env.data(
        f"subject {s['subject']}: {s['status']}; optimum {optimum}; rating {s['rating']}; "
        f"validation {v['optimized_wins']}/{v['pairs']} won by the optimum; records in {records.path}"
    )


def _backend_options(
    backend, gui, robot_ip, robot_port, hand, seed, bench_config=None, subject_dir=None
):
    """subject_dir: the subject's records folder; a go1 session writes its raw log of every
    LowCmd/LowState there (raw/, docs/records.md)."""
    from quadshake_cli.records.layout import RAW_DIR
    from quadshake_cli.study.backends import BackendOptions

    raw = backend == "go1" and subject_dir is not None
    return BackendOptions(
        backend=backend,
        gui=gui,
        robot_ip=robot_ip,
        robot_port=robot_port,
        hand=hand,
        seed=seed,
        bench_config=bench_config,
        raw_log_dir=Path(subject_dir) / RAW_DIR if raw else None,
    )


def _robot_for(
    ctx, env, protocol, responder, seed, backend, gui, robot_ip, robot_port, bench_config, folder
):
    """(BackendOptions, the robot factory) of a session, the backend held for this process.

    On the simulator the responder's hand grasps the paw, else the virtual person of the seed's;
    the factory validates the backend before any record is written (study/backends.py)."""
    from quadshake_cli.study.backends import robot_factory
    from quadshake_cli.study.lock import backend_lock

    hand = getattr(responder, "hand", None) if backend == "sim" else None
    if backend == "sim" and hand is None:
        from quadshake_cli.hal.sim.hand import HandParams

        hand = HandParams.of_virtual_subject(seed)
    options = _backend_options(backend, gui, robot_ip, robot_port, hand, seed, bench_config, folder)
    make_robot = robot_factory(protocol, options)
    _hold(ctx, env, backend_lock(options))  # one process per robot
    return options, make_robot


@app.command()
def start(
    ctx: typer.Context,
    subject_arg: str = SUBJECT_ARG,
    subject_opt: str = SUBJECT_OPT,
    protocol: str = typer.Option("chappuis2024", "--protocol", help="Protocol name or YAML file."),
    backend: str = BACKEND,
    sessions_dir: Path = SESSIONS_DIR,
    operator: str = typer.Option(None, "--operator", help="Operator initials."),
    seed: int = typer.Option(None, "--seed", help="Seed of the subject's candidates and orders."),
    group: str = typer.Option(
        None,
        "--group",
        help="female, male or undisclosed (for the tables).",
        callback=_check_group,
    ),
    age: int = typer.Option(None, "--age", help="Age in years."),
    consent: bool = typer.Option(
        None, "--consent/--no-consent", help="The consent form is signed."
    ),
    virtual_subject: int = VIRTUAL,
    no_input: bool = NO_INPUT,
    pilot: bool = typer.Option(False, "--pilot", help="Mark the data as a pilot (not the study)."),
    gui: bool = GUI,
    robot_ip: str = ROBOT_IP,
    robot_port: int = ROBOT_PORT,
    bench_config: Path = BENCH_CONFIG,
) -> None:
    """Run a new subject's session: training pairs, the optimized handshake, validation pairs."""
    from quadshake_cli.study.backends import robot_name
    from quadshake_cli.study.lock import subject_lock
    from quadshake_cli.study.protocol import load_protocol
    from quadshake_cli.study.records import SessionRecords
    from quadshake_cli.study.runner import SessionRunner

    env = env_of(ctx)
    subject = subject_of(subject_arg, subject_opt)
    p = load_protocol(protocol)
    records = SessionRecords(sessions_dir, subject)
    _hold(ctx, env, subject_lock(sessions_dir, subject))  # one process per subject
    records.ensure_new()  # before any question is asked
    seed = secrets.randbelow(2**31) if seed is None else seed
    responder = _responder(env, virtual_subject, no_input, p)
    options, make_robot = _robot_for(
        ctx, env, p, responder, seed, backend, gui, robot_ip, robot_port, bench_config, records.path
    )
    metadata = _metadata(env, group, age, operator, consent, no_input, virtual_subject is not None)
    if virtual_subject is not None:
        metadata["virtual_subject"] = responder.describe()
    runner = SessionRunner(records, make_robot, responder)
    runner.start(
        p,
        seed=seed,
        backend=backend,
        metadata=metadata,
        simulated=backend == "sim",
        pilot=pilot,
        robot=robot_name(options),
    )
    for note in runner.notices:
        env.message(f"note: {note}")
    env.message(f"subject {subject}: seed {seed}, records in {records.path}")
    _run(env, runner, records)


@app.command()
def resume(
    ctx: typer.Context,
    subject_arg: str = SUBJECT_ARG,
    subject_opt: str = SUBJECT_OPT,
    backend: str = BACKEND,
    sessions_dir: Path = SESSIONS_DIR,
    virtual_subject: int = VIRTUAL,
    no_input: bool = NO_INPUT,
    gui: bool = GUI,
    robot_ip: str = ROBOT_IP,
    robot_port: int = ROBOT_PORT,
    bench_config: Path = BENCH_CONFIG,
    allow_setup_change: bool = typer.Option(
        False,
        "--allow-setup-change",
        help="Resume with another backend, robot or responder (recorded, flagged in analyze).",
    ),
) -> None:
    """Continue an interrupted session at its first unanswered trial (the robot is prepared again)."""
    from quadshake_cli.study.backends import robot_name
    from quadshake_cli.study.lock import subject_lock
    from quadshake_cli.study.records import SessionRecords
    from quadshake_cli.study.runner import SessionRunner

    env = env_of(ctx)
    subject = subject_of(subject_arg, subject_opt)
    records = SessionRecords(sessions_dir, subject).require()
    _hold(ctx, env, subject_lock(sessions_dir, subject))  # one process per subject
    runner = SessionRunner(records)
    runner.open()  # read only: the protocol snapshot the responder and robot are built from
    p = runner.protocol
    responder = _responder(env, virtual_subject, no_input, p)
    runner.responder = responder
    options, runner.make_robot = _robot_for(
        ctx,
        env,
        p,
        responder,
        runner.session.seed,
        backend,
        gui,
        robot_ip,
        robot_port,
        bench_config,
        records.path,
    )
    runner.resume(backend, robot=robot_name(options), allow_change=allow_setup_change)
    for note in runner.notices:
        env.message(f"note: {note}")
    answered = sum(runner.session.summary()["answers"].values())
    env.message(f"subject {subject}: resuming after {answered} answers, records in {records.path}")
    _run(env, runner, records)


@app.command("list")
def list_cmd(ctx: typer.Context, sessions_dir: Path = SESSIONS_DIR) -> None:
    """Every subject in the sessions folder: status, date, backend, pilot flag, answers."""
    from rich.table import Table

    from quadshake_cli.study.errors import StudyError
    from quadshake_cli.study.records import SessionRecords
    from quadshake_cli.study.session import Session

    env = env_of(ctx)
    table = Table(
        title=f"Sessions in {sessions_dir}",
        caption="answers: training pairs / optimized rating / validation pairs answered",
    )
    for column in ("subject", "status", "date", "backend", "pilot", "answers"):
        table.add_column(column, overflow="fold")
    folders = (
        sorted(p for p in Path(sessions_dir).iterdir() if p.is_dir() and p.name[:1] != ".")
        if Path(sessions_dir).is_dir()
        else []
    )
    for folder in folders:
        try:
            records = SessionRecords(sessions_dir, folder.name).require()
            s = Session.from_events(records.events()).summary()
        except (StudyError, ValueError, KeyError) as exc:
            table.add_row(folder.name, "unreadable", "", "", "", str(exc))
            continue
        answers = " / ".join(str(v) for v in s["answers"].values())
        table.add_row(
            s["subject"],
            s["status"],
            s["started_at"][:16].replace("T", " "),
            s["backend"],
            "yes" if s["pilot"] else "no",
            answers,
        )
    from quadshake_cli.cli.console_tables import uncut

    env.out().print(uncut(table))


@app.command()
def show(
    ctx: typer.Context,
    subject_arg: str = SUBJECT_ARG,
    subject_opt: str = SUBJECT_OPT,
    sessions_dir: Path = SESSIONS_DIR,
) -> None:
    """One session: trials, answers, belief, optimum, rating."""
    from quadshake_cli.cli.console_tables import session_tables
    from quadshake_cli.study.records import SessionRecords
    from quadshake_cli.study.truth import session_truth

    subject = subject_of(subject_arg, subject_opt)
    records = SessionRecords(sessions_dir, subject).require()
    records.check_summary()  # a corrupted summary is reported, never rewritten
    summary, notes = session_truth(records.path)  # what the events say, whatever session.yaml says
    for note in notes:
        env_of(ctx).message(f"warning: {note}")
    console = env_of(ctx).out()
    for renderable in session_tables(summary, width=console.width):
        console.print(renderable)


def _check_model(model: str) -> str:
    from quadshake_cli.study.refit import MODELS

    if model not in MODELS:
        raise typer.BadParameter(
            f"{model!r}: choose linear, ideal-point or ideal-point-lead", param_hint="'--model'"
        )
    return model


@app.command()
def refit(
    ctx: typer.Context,
    subject_arg: str = SUBJECT_ARG,
    subject_opt: str = SUBJECT_OPT,
    model: str = typer.Option(
        "ideal-point",
        "--model",
        help="linear, ideal-point or ideal-point-lead.",
        callback=_check_model,
    ),
    sessions_dir: Path = SESSIONS_DIR,
    as_json: bool = typer.Option(False, "--json", help="Print exactly one JSON object."),
    save: bool = typer.Option(
        False,
        "--save",
        help="Also write refit-MODEL.yaml in the subject's folder (session.yaml is never touched).",
    ),
) -> None:
    """Refit a session's training answers under another model and print that model's optimum."""
    import json

    from quadshake_cli.study.records import SessionRecords, atomic_write_text
    from quadshake_cli.study.refit import refit_session

    env = env_of(ctx)
    subject = subject_of(subject_arg, subject_opt)
    records = SessionRecords(sessions_dir, subject).require()
    result = refit_session(records, model)
    if save:
        import yaml

        path = records.path / f"refit-{result.model}.yaml"
        atomic_write_text(path, yaml.safe_dump(result.as_dict(), sort_keys=False))
        env.message(f"refit saved in {path} (the session's own records are unchanged)")
    env.data(json.dumps(result.as_dict()) if as_json else result.describe())
