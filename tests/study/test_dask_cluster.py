"""`--scheduler tcp://HOST:PORT`: a real Dask cluster (a `dask scheduler` and two `dask worker`
processes, all on 127.0.0.1) runs a study with either physics and gives the local answers."""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from quadshake_cli.study.compact import read_study_file
from quadshake_cli.study.insilico import make_tasks, run_study
from quadshake_cli.study.protocol import load_protocol
from quadshake_cli.study.virtual_cohort import load_cohort

TINY = Path(__file__).resolve().parents[1] / "data" / "tiny.yaml"
LOOPBACK = "127.0.0.1"


def _dask_command() -> str:
    pytest.importorskip(
        "dask.distributed", reason="the cluster extra is not installed: pip install -e '.[cluster]'"
    )
    found = Path(sys.executable).with_name("dask")
    if not found.exists():
        found = Path(shutil.which("dask") or "")
    if not found.is_file():
        pytest.skip("the `dask` command of the cluster extra is not on this machine")
    return str(found)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind((LOOPBACK, 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """tcp://127.0.0.1:PORT of a scheduler with two single-threaded workers (own processes)."""
    dask = _dask_command()
    folder = tmp_path_factory.mktemp("dask")
    address = f"tcp://{LOOPBACK}:{_free_port()}"
    common = {
        "cwd": folder,
        "env": dict(os.environ),
        "stdout": subprocess.DEVNULL,
        "stderr": subprocess.STDOUT,
    }
    port = address.rsplit(":", 1)[1]
    procs = [
        subprocess.Popen(
            [
                dask,
                "scheduler",
                "--host",
                LOOPBACK,
                "--port",
                port,
                "--no-dashboard",
                "--scheduler-file",
                str(folder / "scheduler.json"),
            ],
            **common,
        )  # fmt: skip
    ]
    try:
        deadline = time.monotonic() + 60
        while not (folder / "scheduler.json").is_file():
            if time.monotonic() > deadline or procs[0].poll() is not None:
                pytest.fail("the dask scheduler did not start")
            time.sleep(0.2)
        assert json.loads((folder / "scheduler.json").read_text())["address"] == address
        for n in (1, 2):
            procs.append(
                subprocess.Popen(
                    [
                        dask,
                        "worker",
                        address,
                        "--host",
                        LOOPBACK,
                        "--nthreads",
                        "1",
                        "--nworkers",
                        "1",
                        "--no-dashboard",
                        "--name",
                        f"w{n}",
                        "--local-directory",
                        str(folder / f"w{n}"),
                    ],
                    **common,
                )  # fmt: skip
            )
        from dask.distributed import Client

        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=120)
            hosts = {
                w.split("://")[1].rsplit(":", 1)[0] for w in client.scheduler_info()["workers"]
            }
        assert hosts == {LOOPBACK}  # nothing listens or talks beyond loopback
        yield address
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in reversed(procs):
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()


def _choices(summary: dict) -> list:
    return [(t["trial"], t["answer"], t["handshakes"]) for t in summary["trials"]] + [
        summary["optimum"]["handshake"],
        summary["rating"],
    ]


def test_a_physics_free_study_on_the_cluster_gives_the_local_answers(cluster, tmp_path):
    protocol, cohort = load_protocol(TINY), load_cohort("default")
    remote = make_tasks(protocol, cohort, 6, 2, tmp_path / "remote" / "sessions", physics="none")
    local = make_tasks(protocol, cohort, 6, 2, tmp_path / "local" / "sessions", physics="none")
    on_cluster = run_study(remote, workers=2, scheduler=cluster)
    here = run_study(local, workers=1)
    assert [o.ok for o in on_cluster] == [True] * 6
    assert [o.subject for o in on_cluster] == [f"sim00{i}" for i in range(1, 7)]
    stored = read_study_file(tmp_path / "remote" / "sessions")  # written by this process alone
    assert sorted(stored) == [o.subject for o in on_cluster]
    for a, b in zip(on_cluster, here, strict=True):
        assert _choices(a.summary) == _choices(b.summary) == _choices(stored[a.subject])


@pytest.mark.slow
def test_a_pybullet_study_on_the_cluster_gives_the_local_answers(cluster, tmp_path):
    protocol, cohort = load_protocol(TINY), load_cohort("default")
    remote = make_tasks(protocol, cohort, 2, 2, tmp_path / "remote", physics="pybullet")
    free = make_tasks(protocol, cohort, 2, 2, tmp_path / "free", physics="none")
    on_cluster = run_study(remote, workers=2, scheduler=cluster)
    assert [o.ok for o in on_cluster] == [True, True]
    without = run_study(free, workers=1)
    for a, b in zip(on_cluster, without, strict=True):
        on_disk = yaml.safe_load((tmp_path / "remote" / a.subject / "session.yaml").read_text())
        assert on_disk["status"] == "complete" and on_disk["backend"] == "sim"
        assert _choices(on_disk) == _choices(b.summary)
        assert len(list((tmp_path / "remote" / a.subject / "handshakes").glob("*.csv"))) == 7


def test_the_simulate_command_runs_on_the_cluster(cluster, tmp_path):
    import io

    from quadshake_cli.cli.environment import Environment
    from quadshake_cli.cli.main import run

    err = io.StringIO()
    env = Environment(
        stdout=io.StringIO(), stderr=err, stdin=io.StringIO(), width=100, no_color=True
    )
    out = tmp_path / "study"
    code = run(["simulate", "--physics", "none", "--subjects", "3", "--protocol", str(TINY),
                "--out", str(out), "--scheduler", cluster, "--seed", "8"], env)  # fmt: skip
    assert code == 0, err.getvalue()
    assert "3 of 3 subjects complete" in err.getvalue()
    assert sorted(read_study_file(out / "sessions")) == ["sim001", "sim002", "sim003"]
    assert (out / "report" / "satisfaction.md").is_file()
