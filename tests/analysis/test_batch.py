"""Metrics over many CSVs: same answers in a worker pool as in-process, errors named per file."""

from __future__ import annotations

import numpy as np
import pytest

from quadshake_cli.analysis.batch import Job, analyse_files
from quadshake_cli.analysis.synthetic import ToyHand, synthetic_frame


@pytest.fixture
def files(tmp_path):
    rng = np.random.default_rng(0)
    paths = []
    for i, (a, f) in enumerate(((3.0, 1.5), (5.0, 2.0), (0.0, 0.0))):
        path = tmp_path / f"T0{i}A.csv"
        synthetic_frame(a, f, 100.0, ToyHand(0.04, 1.8), rng).to_csv(path, index=False)
        paths.append(path)
    broken = tmp_path / "T09B.csv"
    broken.write_text("t_s,state\n0,waiting\n")
    return [*paths, broken]


def test_pool_and_in_process_agree_and_keep_order(files):
    jobs = [Job(p, is_passive=(i == 2) if i < 3 else None) for i, p in enumerate(files)]
    serial = analyse_files(jobs, workers=1)
    pooled = analyse_files(jobs, workers=2)
    assert [o.path for o in pooled] == files
    for a, b in zip(serial[:3], pooled[:3], strict=True):
        assert a.error is None and b.error is None
        assert a.metrics["dtw_m"] == b.metrics["dtw_m"]
    assert np.isnan(serial[2].metrics["amplitude_error_pct"])
    assert serial[3].metrics is None and "T09B.csv" in serial[3].error
    assert pooled[3].metrics is None and "T09B.csv" in pooled[3].error


@pytest.mark.parametrize("workers", [1, 2])
def test_while_waiting_runs_once_in_this_process_and_results_still_come(files, workers):
    import os

    calls = []
    out = analyse_files(
        [Job(p) for p in files[:3]],
        workers=workers,
        while_waiting=lambda: calls.append(os.getpid()),
    )
    assert calls == [os.getpid()]
    assert [o.error for o in out] == [None, None, None]
    assert out[0].metrics["dtw_m"] > 0


@pytest.mark.parametrize("workers", [1, 2])
def test_run_parallel_keeps_order_and_overlaps_the_callers_work(workers):
    import functools
    import os

    from quadshake_cli.process_pool import run_parallel

    calls = []
    tasks = [functools.partial(pow, 3, k) for k in range(5)] + [os.getpid]
    out = run_parallel(tasks, workers, while_waiting=lambda: calls.append(os.getpid()))
    assert out[:5] == [1, 3, 9, 27, 81]
    assert calls == [os.getpid()]
    # with a pool the tasks ran in other processes, without one in this process
    assert (out[5] != os.getpid()) == (workers > 1)
