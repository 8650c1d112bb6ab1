"""`quadshake simulate`: in-silico studies with virtual subjects, and protocol comparisons."""

from __future__ import annotations

import os
from pathlib import Path

import typer

from quadshake_cli.cli.environment import Environment, env_of

app = typer.Typer(
    help="Whole simulated studies with virtual subjects (`simulate --subjects N`), and "
    "`simulate compare P1.yaml P2.yaml ...`.",
    invoke_without_command=True,
)

COHORT = typer.Option("default", "--cohort", help="Cohort name (cohorts/) or YAML file.")
WORKERS = typer.Option(
    None, "--workers", min=1, help="Local worker processes (default: CPU count)."
)
SEED = typer.Option(0, "--seed", help="Seed of the cohort draw (same seed, same subjects).")
SCHEDULER = typer.Option(
    None, "--scheduler", help="Run on a Dask cluster at tcp://HOST:PORT (quadshake[cluster])."
)


def _workers(workers: int | None) -> int:
    return max(1, workers if workers is not None else (os.cpu_count() or 1))


def physics_option(default: str):
    return typer.Option(
        default,
        "--physics",
        help="none: the choice model only, through the same session runner on a robot that "
        "performs each handshake without simulating it (seconds per study; no physical metrics); "
        "pybullet: every handshake simulated and recorded (metrics; ~25 s per subject).",
    )


def run_study(
    env: Environment,
    protocol,
    cohort,
    subjects: int,
    out: Path,
    workers: int,
    seed: int,
    scheduler: str | None,
    physics: str,
    label: str = "",
):
    """Run `subjects` virtual subjects into out/sessions with a progress bar; return outcomes.
    A rerun with the same arguments continues the study (complete subjects are kept)."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeRemainingColumn,
    )

    from quadshake_cli.study import insilico as study

    if physics not in study.PHYSICS_BACKENDS:
        raise typer.BadParameter(
            f"{physics!r} is not one of none, pybullet", param_hint="'--physics'"
        )
    sessions = out / "sessions"
    manifest = study.study_manifest(protocol, cohort, seed, physics)
    continuing = study.claim_folder(sessions, manifest)
    tasks = study.make_tasks(protocol, cohort, subjects, seed, sessions, physics)
    if continuing:
        kept = len(study.finished_subjects(tasks))
        env.message(
            f"continuing the study in {sessions}: {kept} of {len(tasks)} subjects already complete"
        )
    columns = (
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
    )
    with Progress(*columns, console=env.err(), transient=False) as progress:
        bar = progress.add_task(label or f"{protocol.name}: subjects", total=len(tasks))

        def done(outcome) -> None:
            progress.advance(bar)
            if not outcome.ok:
                env.message(f"subject {outcome.subject} failed twice: {outcome.error}")

        outcomes = study.run_study(tasks, workers, scheduler, on_done=done)
    return outcomes


@app.callback()
def simulate(
    ctx: typer.Context,
    subjects: int = typer.Option(5, "--subjects", min=1, help="How many virtual subjects."),
    cohort: str = COHORT,
    protocol: str = typer.Option("chappuis2024", "--protocol", help="Protocol name or YAML file."),
    out: Path = typer.Option(
        Path("simulated"), "--out", help="Sessions go to OUT/sessions, the report to OUT/report."
    ),
    workers: int = WORKERS,
    seed: int = SEED,
    scheduler: str = SCHEDULER,
    physics: str = physics_option("pybullet"),
) -> None:
    """Run a whole simulated study through the session runner, then analyse it. Rerun the same
    command after a kill to continue it."""
    if ctx.invoked_subcommand is not None:
        return
    from quadshake_cli.cli.analyze_cmd import analyze_folder
    from quadshake_cli.study.protocol import load_protocol
    from quadshake_cli.study.virtual_cohort import load_cohort

    env = env_of(ctx)
    p, c = load_protocol(protocol), load_cohort(cohort)
    outcomes = run_study(env, p, c, subjects, out, _workers(workers), seed, scheduler, physics)
    ok = sum(o.ok for o in outcomes)
    env.message(f"{ok} of {len(outcomes)} subjects complete; records in {out / 'sessions'}")
    analyze_folder(
        env, out / "sessions", out / "report", include_pilot=True, workers=_workers(workers)
    )
    failed = [o.subject for o in outcomes if not o.ok]
    if failed:
        from quadshake_cli.study.errors import StudyError

        raise StudyError(f"{len(failed)} subject(s) failed after a retry: {', '.join(failed)}")


@app.command()
def compare(
    ctx: typer.Context,
    protocols: list[str] = typer.Argument(..., help="Two or more protocols (names or YAML files)."),
    subjects: int = typer.Option(200, "--subjects", min=2, help="Virtual subjects per protocol."),
    cohort: str = COHORT,
    out: Path = typer.Option(Path("comparison"), "--out", help="Where each protocol's study goes."),
    workers: int = WORKERS,
    seed: int = SEED,
    scheduler: str = SCHEDULER,
    physics: str = physics_option("none"),
) -> None:
    """Run the same virtual subjects under each protocol and compare the protocols subject by
    subject: paired differences with 95 % intervals, who did better, and whether it is resolved."""
    from quadshake_cli.cli.analyze_cmd import rich_table
    from quadshake_cli.study import compare as cmp
    from quadshake_cli.study.insilico import study_figures
    from quadshake_cli.study.protocol import load_protocol
    from quadshake_cli.study.virtual_cohort import load_cohort

    if len(protocols) < 2:
        raise typer.BadParameter("give at least two protocols to compare", param_hint="PROTOCOLS")
    env = env_of(ctx)
    loaded = [load_protocol(p) for p in protocols]  # all validated before anything runs
    c = load_cohort(cohort)
    names = [p.name for p in loaded]
    results, rows_by = [], {}
    for n, p in enumerate(loaded):
        name = p.name if names.count(p.name) == 1 else f"{n + 1}-{p.name}"
        folder = out / f"{n + 1}-{p.name}"
        outcomes = run_study(
            env, p, c, subjects, folder, _workers(workers), seed, scheduler, physics, p.name
        )
        rows_by[name] = study_figures(outcomes)["subjects"]
        result = cmp.summarize(name, rows_by[name], seed)
        results.append(result)
        _write_tables(folder / "report", "protocol", [cmp.protocol_table(result)])
        _protocol_report(folder)
    differences = cmp.paired_differences(rows_by, seed)
    tables = [cmp.marginal_table(results), cmp.paired_table(differences)]
    console = env.out()
    for table in tables:
        console.print(rich_table(table))
    for note in tables[-1].notes:
        console.print(f"  {note}", markup=False, highlight=False, soft_wrap=True)
    written = _write_tables(out, "comparison", tables)
    figure = cmp.paired_figure(
        differences, cmp.differences_per_subject(rows_by), out / "comparison.png"
    )
    env.message(
        f"comparison written to {', '.join(str(p) for p in [*written, figure])}; "
        f"per-protocol reports in {out}/N-PROTOCOL/report"
    )


def _write_tables(folder: Path, stem: str, tables: list) -> list[Path]:
    """stem.md and stem.tex in folder: the tables with their notes."""
    from quadshake_cli.analysis.report import write_table_files

    return write_table_files(folder, [(stem, tables)])


def _protocol_report(folder: Path) -> None:
    """The protocol's own study report (analyze's choice tables; physical ones where recorded)."""
    from quadshake_cli.analysis.pipeline import analyze

    analyze(folder / "sessions", folder / "report", include_pilot=True, workers=1, figures=False)
