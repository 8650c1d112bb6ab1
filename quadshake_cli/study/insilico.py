"""In-silico studies: many virtual subjects through the same session runner, with or without physics.

`run_subject` is the task: a plain function of a picklable `SubjectTask`, so it runs the same in a
local process pool and on a Dask cluster. Every subject goes through `SessionRunner` with its
protocol, learner and `VirtualSubject`; only the Robot differs:

- ``physics="pybullet"``: `SimRobot` (backend "sim"), one folder of records per subject with a CSV
  per handshake, for the physical metrics;
- ``physics="none"``: `hal.instant.InstantRobot` (backend "instant"), which performs a handshake
  without simulating it, on `compact.MemoryRecords`; complete subjects go to one file per study
  (`compact.StudyFile`). The answers, plans, optimum and rating are those of the physics path for
  the same seed: a virtual subject's answers depend only on the handshake parameters.

A subject that fails is retried once (its partial records are kept aside as <id>.failed-N, never
deleted) and reported; the others finish. `run_study` continues a killed study: the subjects that
are complete are kept, an interrupted pybullet subject is resumed from its events, the others run.
"""

from __future__ import annotations

import hashlib
import json
import time
import traceback
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from quadshake_cli.seeds import Purpose, generator

#: --physics → the session backend recorded with the subject
PHYSICS_BACKENDS = {"none": "instant", "pybullet": "sim"}
MANIFEST_FILE = "study.json"
CONNECT_TIMEOUT_S = 20.0  # how long to try to reach a Dask scheduler


@dataclass(frozen=True)
class SubjectTask:
    """One virtual subject: index (0-based), subject ID, seed, the protocol as a mapping (validated
    again in the worker), its sha256, the subject's description drawn from the cohort, where
    the records go, and the physics ("none" or "pybullet")."""

    index: int
    subject: str
    seed: int
    protocol: dict
    protocol_sha256: str
    description: dict
    sessions_dir: str
    physics: str = "pybullet"


@dataclass
class SubjectOutcome:
    """ok: the subject is complete; attempts: runs it took here (0: kept from an earlier run)."""

    subject: str
    ok: bool
    attempts: int
    wall_s: float
    error: str = ""
    summary: dict = field(default_factory=dict)

    @property
    def kept(self) -> bool:
        return self.ok and self.attempts == 0


def check_physics(physics: str) -> str:
    if physics not in PHYSICS_BACKENDS:
        from quadshake_cli.study.errors import StudyError

        raise StudyError(f"unknown --physics {physics!r}; choose none or pybullet")
    return physics


def make_tasks(
    protocol, cohort, subjects: int, seed: int, sessions_dir: Path, physics: str = "pybullet"
) -> list[SubjectTask]:
    """The same seed gives the same subjects (descriptions and session seeds), whatever the
    physics and however many subjects are asked for (subject i depends only on seed and i)."""
    check_physics(physics)
    tasks = []
    for i in range(subjects):
        rng = generator(seed, Purpose.STUDY_SUBJECT, i)
        tasks.append(
            SubjectTask(
                index=i,
                subject=f"sim{i + 1:03d}",
                seed=int(rng.integers(2**31)),
                protocol=protocol.mapping,
                protocol_sha256=protocol.sha256,
                description=cohort.draw(rng, protocol.ranges),
                sessions_dir=str(Path(sessions_dir).absolute()),  # workers may run elsewhere
                physics=physics,
            )
        )
    return tasks


def run_subject(task: SubjectTask) -> dict:
    """Run (or continue) one virtual subject's whole session; return its summary."""
    from quadshake_cli.study.protocol import protocol_from_mapping
    from quadshake_cli.study.responders import VirtualSubject

    protocol = protocol_from_mapping(
        task.protocol, source=f"simulate:{task.subject}", sha256=task.protocol_sha256
    )
    subject = VirtualSubject.from_description(task.seed, task.description, protocol.ranges)
    metadata = {
        "group": task.description["group"],
        "cohort_index": task.index,
    }
    if check_physics(task.physics) == "none":
        return run_virtual_subject(protocol, subject, task.seed, task.subject, metadata)
    return _run_pybullet(task, protocol, subject, metadata)


def subject_metadata(subject, physics: str, extra: dict | None = None) -> dict:
    """The session metadata of a virtual subject: marked as such, with its hidden truth."""
    return {
        "group": "undisclosed",
        "age": None,
        "operator": "simulate",
        "consent": True,
        "consent_note": "virtual subject",
        **(extra or {}),
        "virtual_subject": subject.describe(),
        "physics": physics,
    }


def run_virtual_subject(
    protocol, subject, seed: int, subject_id: str = "sim001", metadata: dict | None = None
) -> dict:
    """One virtual subject's whole session without physics, in this process: the session runner
    on `InstantRobot` with `MemoryRecords`; returns the summary (nothing is written).

    protocol: a study Protocol; subject: a `VirtualSubject`; seed: the session's seed."""
    from quadshake_cli.hal.instant import InstantRobot
    from quadshake_cli.study.compact import MemoryRecords
    from quadshake_cli.study.runner import SessionRunner

    # InstantRobot is no backend of `session start` (a real subject must feel the handshake)
    backend = PHYSICS_BACKENDS["none"]
    runner = SessionRunner(MemoryRecords(Path("."), subject_id), InstantRobot, subject)
    runner.start(
        protocol,
        seed=seed,
        backend=backend,
        metadata=subject_metadata(subject, "none", metadata),
        simulated=True,
        pilot=True,
    )
    return runner.run().summary()


def _run_pybullet(task: SubjectTask, protocol, subject, metadata: dict) -> dict:
    """The subject on SimRobot, records in its folder; continued from its events if it has some."""
    from quadshake_cli.study.backends import BackendOptions, robot_factory
    from quadshake_cli.study.records import SessionRecords
    from quadshake_cli.study.runner import SessionRunner
    from quadshake_cli.study.session import Session

    backend = PHYSICS_BACKENDS["pybullet"]
    options = BackendOptions(backend, hand=subject.hand, seed=task.seed)
    records = SessionRecords(Path(task.sessions_dir), task.subject)
    runner = SessionRunner(records, robot_factory(protocol, options), subject)
    if _has_events(records):
        session = Session.from_events(records.events())
        if session.status == "complete":  # killed after its last event: the summary may lag
            records.write_summary(session.summary())
            return session.summary()
        runner.resume(backend)
        return runner.run().summary()
    if records.path.exists():
        _set_aside(task, "partial")  # a kill before the first event: nothing to continue
    runner.start(
        protocol,
        seed=task.seed,
        backend=backend,
        metadata=subject_metadata(subject, "pybullet", metadata),
        simulated=True,
        pilot=True,
    )
    return runner.run().summary()


def _has_events(records) -> bool:
    from quadshake_cli.study.records import EVENTS_FILE

    path = records.path / EVENTS_FILE
    return path.is_file() and bool(records.events())


def _set_aside(task: SubjectTask, label: str) -> None:
    """Rename the subject's folder to <id>.<label>-N (the first free N): kept, never deleted."""
    folder = Path(task.sessions_dir) / task.subject
    if not folder.exists():
        return
    n = 1
    while (target := folder.with_name(f"{task.subject}.{label}-{n}")).exists():
        n += 1
    folder.rename(target)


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
            _set_aside(task, "failed")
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
        from concurrent.futures import as_completed

        from quadshake_cli.process_pool import worker_pool

        with worker_pool(workers) as pool:  # workers inherit no simulator or file state
            futures = [pool.submit(run_with_retry, task, run) for task in tasks]
            for future in as_completed(futures):
                done(future.result())
    order = {t.subject: t.index for t in tasks}
    return sorted(outcomes, key=lambda o: order[o.subject])


def study_manifest(protocol, cohort, seed: int, physics: str) -> dict[str, Any]:
    """What makes a study the same study: protocol and cohort (by content), seed and physics."""
    cohort_text = json.dumps(cohort.mapping or {}, sort_keys=True, default=str)
    return {
        "protocol": protocol.name,
        "protocol_sha256": protocol.sha256,
        "cohort": cohort.name,
        "cohort_sha256": hashlib.sha256(cohort_text.encode()).hexdigest(),
        "seed": int(seed),
        "physics": physics,
    }


def claim_folder(sessions_dir: Path, manifest: dict[str, Any]) -> bool:
    """Make sessions_dir this study's, or check that it already is (a rerun continues it).

    Returns True when the folder held this study already. Raises SessionExists when it holds
    records of another study (other protocol, cohort, seed or physics) or records without a
    manifest: they are never mixed with new ones.
    """
    from quadshake_cli.study.errors import SessionExists
    from quadshake_cli.study.records import atomic_write_text

    folder = Path(sessions_dir)
    path = folder / MANIFEST_FILE
    if path.is_file():
        try:
            before = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            raise SessionExists(f"{path} cannot be read; choose a new --out") from None
        changed = [k for k in manifest if before.get(k) != manifest[k]]
        if changed:
            k = changed[0]
            raise SessionExists(
                f"{folder} holds a study with {k} {before.get(k)!r}, not {manifest[k]!r}; "
                "rerun with the same arguments to continue it, or choose a new --out"
            )
        return True
    folder.mkdir(parents=True, exist_ok=True)
    existing = sorted(p.name for p in folder.iterdir())
    if existing:
        raise SessionExists(
            f"{folder} already holds records ({existing[0]}, …) of no known study; "
            "choose a new --out"
        )
    atomic_write_text(path, json.dumps(manifest, indent=2) + "\n")
    return False


def finished_subjects(tasks: list[SubjectTask]) -> dict[str, dict]:
    """subject → summary of the tasks' subjects that are already complete on disk."""
    if not tasks:
        return {}
    folder = Path(tasks[0].sessions_dir)
    if tasks[0].physics == "none":
        from quadshake_cli.study.compact import read_study_file

        done = read_study_file(folder)
        return {t.subject: done[t.subject] for t in tasks if t.subject in done}
    from quadshake_cli.study.records import SESSION_FILE, SessionRecords

    out = {}
    for t in tasks:
        if not (folder / t.subject / SESSION_FILE).is_file():
            continue
        try:
            summary = SessionRecords(folder, t.subject).read_summary()
        except Exception:  # an unreadable summary: run_subject rebuilds it from the events
            continue
        if summary.get("status") == "complete":
            out[t.subject] = summary
    return out


def run_study(
    tasks: list[SubjectTask],
    workers: int,
    scheduler: str | None = None,
    on_done: Callable[[SubjectOutcome], None] | None = None,
    run: Callable[[SubjectTask], dict] = run_subject,
) -> list[SubjectOutcome]:
    """run_tasks for the subjects not yet complete; the complete ones are kept (attempts 0).

    With physics "none" each complete subject is appended to the study file as it arrives (this
    process is its only writer, under a lock); with "pybullet" the workers write the subject
    folders and an interrupted subject is resumed from its events.
    """
    if not tasks:
        return []
    import contextlib

    from quadshake_cli.study.compact import StudyFile

    compact = tasks[0].physics == "none"
    with StudyFile(Path(tasks[0].sessions_dir)) if compact else contextlib.nullcontext() as study:
        done = finished_subjects(tasks)  # read under the study file's lock
        kept = [
            SubjectOutcome(t.subject, True, 0, 0.0, summary=done[t.subject])
            for t in tasks
            if t.subject in done
        ]
        for outcome in kept:
            if on_done:
                on_done(outcome)

        def store(outcome: SubjectOutcome) -> None:
            if compact and outcome.ok:
                study.add(outcome.summary)
            if on_done:
                on_done(outcome)

        todo = [t for t in tasks if t.subject not in done]
        outcomes = run_tasks(todo, workers, scheduler, on_done=store, run=run)
    order = {t.subject: t.index for t in tasks}
    return sorted(kept + outcomes, key=lambda o: order[o.subject])


def _dask(tasks: list[SubjectTask], scheduler: str, run) -> Iterable[SubjectOutcome]:
    from quadshake_cli.hal.robot import BackendUnavailable

    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise BackendUnavailable(
            "--scheduler needs dask.distributed: pip install 'quadshake[cluster]'"
        ) from None
    try:
        client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise BackendUnavailable(
            f"cannot reach the Dask scheduler at {scheduler} ({type(exc).__name__}); start one "
            "(`dask scheduler`, then `dask worker ADDRESS`) or leave out --scheduler"
        ) from None
    with client:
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
