import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

TINY = Path(__file__).resolve().parents[1] / "data" / "tiny.yaml"


@pytest.fixture(scope="module")
def pybullet_study(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    """One simulated 2-subject PyBullet study of the tiny protocol (seed 4, two workers), for the
    tests that only read it (copied where a test writes): the simulation is the slow part."""
    out = tmp_path_factory.mktemp("pybullet") / "study"
    return out, simulate_process(out, subjects=2, workers=2)


@pytest.mark.slow
def test_simulate_leaves_sessions_and_their_report(cli, tmp_path: Path, pybullet_study):
    made, r = pybullet_study
    assert r.returncode == 0, r.stderr
    assert "2 of 2 subjects complete" in r.stderr
    for sid in ("sim001", "sim002"):
        s = yaml.safe_load((made / "sessions" / sid / "session.yaml").read_text())
        assert s["status"] == "complete" and s["simulated"] and s["pilot"]
    assert (made / "report" / "handshakes.csv").is_file() and (
        made / "report" / "tables.md"
    ).is_file()
    out = tmp_path / "study"
    shutil.copytree(made, out)
    other = cli("simulate", "--subjects", "1", "--protocol", str(TINY), "--out", str(out))
    assert other.code == 5 and "choose a new --out" in other.err  # another study: refused
    assert "seed 4, not 0" in other.err
    same = cli("simulate", "--subjects", "2", "--protocol", str(TINY), "--out", str(out),
               "--workers", "2", "--seed", "4")  # fmt: skip
    assert same.code == 0, same.err
    assert "2 of 2 subjects already complete" in same.err  # the same study: kept as it was


def test_compare_pairs_the_same_subjects_and_writes_tables_figure_and_reports(cli, tmp_path):
    variant = tmp_path / "tiny-infogain.yaml"
    variant.write_text(
        f"base: {TINY}\nname: tiny-infogain\ntraining: {{query: information_gain}}\n"
    )
    out = tmp_path / "cmp"
    r = cli(
        "simulate",
        "compare",
        str(TINY),
        str(variant),
        "--subjects",
        "4",
        "--out",
        str(out),
        "--workers",
        "1",
        "--seed",
        "5",
    )  # fmt: skip  (physics none: the default)
    assert r.code == 0, r.err
    markdown = (out / "comparison.md").read_text()
    assert "### Paired differences between protocols on the same virtual subjects" in markdown
    paired = [line for line in markdown.splitlines() if line.startswith("| tiny-infogain − ")]
    assert len(paired) == 4  # regret, distance, validation wins, satisfaction
    assert all(" | 4 | " in line and "[" in line for line in paired)
    assert "regret = U(x*) − U(optimum)" in markdown and "rank" not in markdown
    assert r"\label{tab:paired}" in (out / "comparison.tex").read_text()
    assert (out / "comparison.png").stat().st_size > 10_000
    for folder in ("1-tiny-test", "2-tiny-infogain"):
        report = out / folder / "report"
        assert "validation wins" in (report / "protocol.md").read_text()
        assert (report / "satisfaction.md").is_file() and not (report / "table3.md").exists()
    # the same virtual people under both protocols
    from quadshake_cli.study.compact import read_study_file

    a = read_study_file(out / "1-tiny-test" / "sessions")
    b = read_study_file(out / "2-tiny-infogain" / "sessions")
    assert sorted(a) == sorted(b) == ["sim001", "sim002", "sim003", "sim004"]
    for sid in a:
        truth = a[sid]["metadata"]["virtual_subject"]
        assert truth == b[sid]["metadata"]["virtual_subject"] and a[sid]["seed"] == b[sid]["seed"]


def test_compare_needs_two_protocols(cli):
    r = cli("simulate", "compare", str(TINY))
    assert r.code == 2 and "at least two protocols" in r.err


def simulate_process(
    out: Path, *args: str, crash: str | None = None, subjects: int = 6, workers: int = 1
):
    """`quadshake simulate` in a process of its own (a crash point kills it with SIGKILL)."""
    env = {k: v for k, v in os.environ.items() if k != "QUADSHAKE_CRASH_AT"}
    if crash:
        env["QUADSHAKE_CRASH_AT"] = crash
    argv = [sys.executable, "-m", "quadshake_cli", "simulate", "--subjects", str(subjects),
            "--protocol", str(TINY), "--out", str(out), "--workers", str(workers), "--seed", "4",
            *args]  # fmt: skip
    return subprocess.run(argv, env=env, capture_output=True, text=True, timeout=600)


def choices(summary: dict) -> list:
    return [(t["trial"], t["answer"], t["handshakes"]) for t in summary["trials"]] + [
        summary["optimum"]["handshake"],
        summary["rating"],
    ]


def study_lines(out: Path) -> dict[str, dict]:
    """The complete subjects of a physics-free study (a torn last line is no subject)."""
    from quadshake_cli.study.compact import read_study_file

    return read_study_file(out / "sessions")


@pytest.fixture(scope="module")
def physics_free_study(tmp_path_factory) -> Path:
    """The uninterrupted 6-subject physics-free study (seed 4) both crash points compare with."""
    out = tmp_path_factory.mktemp("physics-free") / "whole"
    whole = simulate_process(out, "--physics", "none")
    assert whole.returncode == 0, whole.stderr
    return out


@pytest.mark.parametrize("crash", ["subject:3", "study-line:2"])
def test_a_killed_physics_free_study_continues_when_rerun(
    tmp_path: Path, crash: str, physics_free_study: Path
):
    killed = simulate_process(tmp_path / "killed", "--physics", "none", crash=crash)
    assert killed.returncode == -9  # SIGKILL mid-study
    kept = int(crash.split(":")[1]) - (1 if crash.startswith("study-line") else 0)
    assert len(study_lines(tmp_path / "killed")) == kept
    again = simulate_process(tmp_path / "killed", "--physics", "none")
    assert again.returncode == 0, again.stderr
    assert f"continuing the study in {tmp_path / 'killed' / 'sessions'}: {kept} of 6" in (
        again.stderr
    )
    expected, got = study_lines(physics_free_study), study_lines(tmp_path / "killed")
    assert sorted(got) == [f"sim00{i}" for i in range(1, 7)]
    assert {s: choices(v) for s, v in got.items()} == {s: choices(v) for s, v in expected.items()}
    torn = list((tmp_path / "killed" / "sessions").glob("insilico.jsonl.torn-*"))
    assert len(torn) == (1 if crash.startswith("study-line") else 0)  # set aside, not lost
    assert "analysed 6 subject(s)" in again.stderr


@pytest.mark.slow
def test_a_killed_pybullet_study_resumes_the_interrupted_subject(tmp_path: Path, pybullet_study):
    """The uninterrupted study is the shared one (two subjects, two workers): the first subject
    of a one-subject study with the same seed, killed mid-subject and resumed, must make the same
    choices, whatever the number of workers and subjects."""
    whole_out, whole = pybullet_study
    assert whole.returncode == 0, whole.stderr
    # event:12 of sim001 (its optimum): the process dies mid-subject
    killed = simulate_process(tmp_path / "killed", crash="event:12", subjects=1)
    assert killed.returncode == -9
    sessions = tmp_path / "killed" / "sessions"
    first = yaml.safe_load((sessions / "sim001" / "session.yaml").read_text())
    assert first["status"] == "running" and first["answers"]["training"] == 2
    again = simulate_process(tmp_path / "killed", subjects=1)
    assert again.returncode == 0, again.stderr
    assert "0 of 1 subjects already complete" in again.stderr
    got = yaml.safe_load((sessions / "sim001" / "session.yaml").read_text())
    want = yaml.safe_load((whole_out / "sessions" / "sim001" / "session.yaml").read_text())
    assert got["status"] == "complete" and choices(got) == choices(want)
    recorded = [r["csv"] for t in got["trials"] for r in t["recordings"]]
    assert len(recorded) == len(set(recorded)) == 7  # no handshake missing or twice
    assert len(got["resumes"]) == 1 and got["resumes"][0]["backend"] == "sim"
    third = simulate_process(tmp_path / "killed", subjects=1)  # nothing left to do: kept as is
    assert third.returncode == 0 and "1 of 1 subjects already complete" in third.stderr


def test_an_unknown_physics_is_a_usage_error_in_one_line(cli, tmp_path: Path):
    r = cli("simulate", "--physics", "bullet", "--out", str(tmp_path / "x"))
    assert r.code == 2 and "'bullet' is not one of none, pybullet" in r.err
    assert len(r.err.strip().splitlines()) == 1 and "Traceback" not in r.err
    assert not (tmp_path / "x").exists()  # nothing written


def test_an_unreachable_scheduler_is_refused_in_one_line(cli, tmp_path: Path, monkeypatch):
    pytest.importorskip("dask.distributed", reason="the cluster extra is not installed")
    import socket

    from quadshake_cli.study import insilico

    monkeypatch.setattr(insilico, "CONNECT_TIMEOUT_S", 2.0)
    with socket.socket() as s:  # a port on 127.0.0.1 nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    r = cli("simulate", "--physics", "none", "--subjects", "2", "--protocol", str(TINY),
            "--out", str(tmp_path / "x"), "--scheduler", f"tcp://127.0.0.1:{port}")  # fmt: skip
    assert r.code == 4, r.err
    assert f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}" in r.err
    assert "Traceback" not in r.err
