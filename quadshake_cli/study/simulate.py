"""In-silico studies: many virtual subjects through the same session runner on the simulator.

`run_subject` is the task: a plain function of a picklable `SubjectTask`, so it runs the same in a
local process pool and on a Dask cluster. A subject that fails is retried once (its partial
records are kept aside as <id>.failed-N, never deleted) and reported; the others finish.
"""

from __future__ import annotations

import time
import traceback
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

SEED_SUBJECT = 0x5C0


@dataclass(frozen=True)
class SubjectTask:
    """One virtual subject: index (0-based), subject ID, seed, the protocol as a mapping (validated
    again in the worker), its sha256, the subject's description drawn from the cohort, and where
    the records go."""

    index: int
    subject: str
    seed: int
    protocol: dict
    protocol_sha256: str
    description: dict
    sessions_dir: str


@dataclass
class SubjectOutcome:
    subject: str
    ok: bool
    attempts: int
    wall_s: float
    error: str = ""
    summary: dict = field(default_factory=dict)


def make_tasks(protocol, cohort, subjects: int, seed: int, sessions_dir: Path) -> list[SubjectTask]:
    """The same seed gives the same subjects (descriptions and session seeds)."""
    tasks = []
    for i in range(subjects):
        rng = np.random.default_rng([seed, SEED_SUBJECT, i])
        tasks.append(
            SubjectTask(
                index=i,
                subject=f"sim{i + 1:03d}",
                seed=int(rng.integers(2**31)),
                protocol=protocol.mapping,
                protocol_sha256=protocol.sha256,
                description=cohort.draw(rng, protocol.ranges),
                sessions_dir=str(sessions_dir),
            )
        )
    return tasks


def run_subject(task: SubjectTask) -> dict:
    """Run one virtual subject's whole session on the simulator; return its summary."""
    from quadshake_cli.study.backends import BackendOptions, robot_factory
    from quadshake_cli.study.protocol import protocol_from_mapping
    from quadshake_cli.study.records import SessionRecords
    from quadshake_cli.study.responders import VirtualSubject
    from quadshake_cli.study.runner import SessionRunner

    protocol = protocol_from_mapping(
        task.protocol, source=f"simulate:{task.subject}", sha256=task.protocol_sha256
    )
    subject = VirtualSubject.from_description(task.seed, task.description, protocol.ranges)

    make_robot = robot_factory(protocol, BackendOptions("sim", hand=subject.hand, seed=task.seed))
    records = SessionRecords(Path(task.sessions_dir), task.subject)
    runner = SessionRunner(records, make_robot, subject)
    metadata = {
        "group": task.description["group"],
        "age": None,
        "operator": "simulate",
        "consent": True,
        "consent_note": "virtual subject",
        "virtual_subject": subject.describe(),
        "cohort_index": task.index,
    }
    runner.start(
        protocol, seed=task.seed, backend="sim", metadata=metadata, simulated=True, pilot=True
    )
    return runner.run().summary()


def _set_aside(task: SubjectTask, attempt: int) -> None:
    folder = Path(task.sessions_dir) / task.subject
    if folder.exists():
        folder.rename(folder.with_name(f"{task.subject}.failed-{attempt}"))


def run_with_retry(
    task: SubjectTask, run: Callable[[SubjectTask], dict] = run_subject
) -> SubjectOutcome:
    """run(task); on failure set its records aside and try once more."""
    start = time.perf_counter()
    error = ""
    for attempt in (1, 2):
        try:
            summary = run(task)
            return SubjectOutcome(
                task.subject, True, attempt, time.perf_counter() - start, summary=summary
            )
        except Exception as exc:  # a failing subject must not stop the others
            error = f"{type(exc).__name__}: {exc}"
            last = traceback.format_exc(limit=3)
            _set_aside(task, attempt)
    return SubjectOutcome(
        task.subject,
        False,
        2,
        time.perf_counter() - start,
        error=f"{error} | {last.splitlines()[-1] if last else ''}",
    )


def run_tasks(
    tasks: list[SubjectTask],
    workers: int,
    scheduler: str | None = None,
    on_done: Callable[[SubjectOutcome], None] | None = None,
    run: Callable[[SubjectTask], dict] = run_subject,
) -> list[SubjectOutcome]:
    """Every task in `workers` local processes, or on the Dask cluster at `scheduler`."""
    outcomes: list[SubjectOutcome] = []

    def done(outcome: SubjectOutcome) -> None:
        outcomes.append(outcome)
        if on_done:
            on_done(outcome)

    if scheduler:
        for outcome in _dask(tasks, scheduler, run):
            done(outcome)
    elif workers <= 1:
        for task in tasks:
            done(run_with_retry(task, run))
    else:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        ctx = multiprocessing.get_context("spawn")  # no inherited simulator or file state
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futures = [pool.submit(run_with_retry, task, run) for task in tasks]
            for future in as_completed(futures):
                done(future.result())
    order = {t.subject: t.index for t in tasks}
    return sorted(outcomes, key=lambda o: order[o.subject])


def _dask(tasks: list[SubjectTask], scheduler: str, run) -> Iterable[SubjectOutcome]:
    from quadshake_cli.hal.robot import BackendUnavailable

    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise BackendUnavailable(
            "--scheduler needs dask.distributed: pip install 'quadshake[cluster]'"
        ) from None
    with Client(scheduler) as client:
        futures = client.map(run_with_retry, tasks, run=run, pure=False)
        for future in as_completed(futures):
            yield future.result()


def study_figures(outcomes: list[SubjectOutcome]) -> dict[str, Any]:
    """Per-protocol figures of merit from the outcomes' summaries and the subjects' hidden truth:
    regret (utility of the true ideal minus that of the chosen optimum, ≥ 0), distance of the
    optimum to the true ideal point in normalized units, validation win rate, satisfaction shares."""
    from quadshake_cli.handshake.params import ParameterRanges, Range
    from quadshake_cli.learning import SimulatedUser, features

    rows = []
    for o in outcomes:
        if not o.ok:
            continue
        s = o.summary
        truth = s["metadata"]["virtual_subject"]
        p = s["protocol"]["parameters"]
        ranges = ParameterRanges(
            Range(p["amplitude_cm"]["min"], p["amplitude_cm"]["max"]),
            Range(p["frequency_hz"]["min"], p["frequency_hz"]["max"]),
            Range(p["stiffness"]["min"], p["stiffness"]["max"]),
        )
        user = SimulatedUser(
            np.asarray(truth["ideal_point"]),
            np.asarray(truth["weights"]),
            beta=truth["beta"],
            lapse_rate=truth["lapse_rate"],
            ranges=ranges,
            leads=bool(truth.get("leads", False)),
        )
        h = s["optimum"]["handshake"]
        chosen = np.array([h["amplitude_cm"], h["frequency_hz"], h["stiffness"]])
        regret = float(user.utility(np.asarray(truth["ideal_point"])) - user.utility(chosen))
        distance = float(
            np.linalg.norm(
                features(chosen, ranges) - features(np.asarray(truth["ideal_point"]), ranges)
            )
        )
        val = s["validation"]
        rows.append(
            {
                "subject": s["subject"],
                "regret": regret,
                "distance": distance,
                "validation_wins": val["optimized_wins"],
                "validation_pairs": val["pairs"],
                "rating": s["rating"],
            }
        )
    return {"subjects": rows}
