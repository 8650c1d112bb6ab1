"""Whole sessions over UDP: `quadshake session start --backend go1` against the loopback emulator.

The virtual subject's hand lives in the emulator (`robot emulate --subject-seed N` is the hand of
`--virtual-subject N`); it reaches and lets go on the protocol's timing (`--protocol`).

The machine these tests run on is shared by other suites (load 3–4 on 2 cores): scheduling stalls
of 20–250 ms happen, so the whole-session tests give Go1Robot a bench config with a 1 s watchdog
(the 20 ms default is what robots/go1.yaml ships, and what test_emulator.py checks tightly).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from emulator_process import counters, start_emulator, stop_emulator

from quadshake_cli.hal.go1.settings import BENCH_CONFIG_ENV

pytestmark = pytest.mark.udp  # real time against 127.0.0.1: one at a time (tests/conftest.py)

ROOT = Path(__file__).resolve().parents[2]
SHORT = ROOT / "tests" / "data" / "short.yaml"
TINY = ROOT / "tests" / "data" / "tiny.yaml"  # 2 training pairs, OPT, 1 validation pair, 0.6 s


@pytest.fixture
def bench_config(tmp_path, monkeypatch):
    def make(watchdog_s: float) -> Path:
        path = tmp_path / f"bench-{watchdog_s}.yaml"
        path.write_text(f"network:\n  watchdog_s: {watchdog_s}  # s\n")
        monkeypatch.setenv(BENCH_CONFIG_ENV, str(path))
        return path

    return make


def session(cli, sessions: Path, port: int, protocol: Path, subject: str = "g1"):
    return cli(
        "session", "start", "--subject", subject, "--backend", "go1",
        "--robot-ip", "127.0.0.1", "--robot-port", str(port), "--virtual-subject", "1",
        "--no-input", "--protocol", str(protocol), "--sessions-dir", str(sessions),
        "--seed", "1855795074",
    )  # fmt: skip


def records(sessions: Path, subject: str = "g1") -> tuple[dict, list[dict]]:
    folder = sessions / subject
    summary = yaml.safe_load((folder / "session.yaml").read_text())
    events = [json.loads(x) for x in (folder / "events.jsonl").read_text().splitlines()]
    return summary, events


@pytest.mark.slow
def test_whole_session_over_udp_with_loss_and_jitter(cli, tmp_path, bench_config) -> None:
    """The tiny protocol over a link that loses 20 % of the states and delays each by up to
    0.4 ms: the session completes, and every recording is whole."""
    bench_config(
        1.0
    )  # generous: a loaded CI machine stalls processes; the watchdog is tested apart
    proc, port, status = start_emulator(
        "--subject-seed", "1", "--protocol", str(TINY), "--drop-rate", "0.2", "--jitter-ms", "0.4"
    )
    try:
        assert "virtual subject 1 grasps" in status and "expects 0.6 s shakes" in status
        r = session(cli, tmp_path, port, TINY)
    finally:
        code, final = stop_emulator(proc)
    assert r.code == 0, r.err
    summary, events = records(tmp_path)
    assert summary["status"] == "complete" and summary["backend"] == "go1"
    assert summary["pilot"] is True
    performed = [e for e in events if e["type"] == "performed"]
    # 2 training pairs + the optimized one + 1 validation pair
    assert len(performed) == 2 * 2 + 1 + 1 * 2
    assert events[-1]["type"] == "completed"
    # every grasp is detected soon after the person arrives: the nominal torques of the next wait
    # are measured without the previous person's hand on the paw (a 10–40 s wait before the fix)
    assert max(e["grasp_s"] for e in performed) < 6.0
    csvs = sorted(p.name for p in (tmp_path / "g1" / "handshakes").iterdir())
    assert csvs == sorted(Path(e["csv"]).name for e in performed)
    import pandas as pd

    for e in performed:
        frame = pd.read_csv(tmp_path / "g1" / e["csv"], comment="#")
        shaking = int((frame["state"] == "shaking").sum())
        assert shaking == 600  # 0.6 s at 1 kHz, grasp detected from tauEst over UDP
        assert np.all(np.abs(frame[["tau_hip_nm", "tau_thigh_nm"]].to_numpy()) <= 23.7)
        assert np.all(np.abs(frame["tau_calf_nm"].to_numpy()) <= 35.55)
        # measured time: the robot's tick and the host's clock, one row per ms of robot time
        tick, host_s = frame["robot_tick_ms"].to_numpy(), frame["host_s"].to_numpy()
        assert np.all(np.diff(tick) >= 0) and np.all(np.diff(host_s) >= 0)
        assert abs((tick[-1] - tick[0]) - (len(frame) - 1)) <= 0.01 * len(frame) + 2
    # the emulator checked every command: none malformed, none beyond the limits
    assert code == 130 and ", 0 rejected, 0 beyond limits," in final
    counts = counters(final)
    assert counts["dropped"] > 0.15 * (counts["answered"] + counts["dropped"])  # 20 % never came
    # the raw log of the control loop lies beside the recordings, one line of numpy to read
    (raw_file,) = (tmp_path / "g1" / "raw").glob("go1-raw-*.npy")
    raw = np.load(raw_file)
    answered = counts["answered"]
    assert 0.5 * answered <= int(raw["new_state"].sum()) <= answered  # a row per tick with a state
    ticks = raw["tick"][raw["new_state"] == 1].astype(np.int64)
    # the robot's clock in order (it stands still at tick 1 until the first command drives it)
    assert np.all(np.diff(ticks) >= 0) and ticks[-1] - ticks[0] > 0.5 * len(ticks)
    shaking_torque = np.abs(raw["cmd_tau"][:, 0:3]).max(axis=0)  # FR (motors 0-2): torque mode
    assert np.all(shaking_torque > 0.5) and np.all(shaking_torque <= (23.7, 23.7, 35.55))


@pytest.mark.slow
def test_silence_damps_within_the_watchdog_and_saves_interrupted(
    cli, tmp_path, bench_config
) -> None:
    from emulator_process import read_journal

    watchdog_s = 1.0  # as the other session tests: a stall before the silence must not trip it
    bench_config(watchdog_s)
    silence_after = 3000  # answers: 3 s in, while the robot sits down
    journal = tmp_path / "journal.jsonl"
    proc, port, _ = start_emulator(
        "--subject-seed", "1", "--protocol", str(SHORT), "--shake-s", "1.0",
        "--silence-after", str(silence_after), "--journal", str(journal),
    )  # fmt: skip
    try:
        r = session(cli, tmp_path, port, SHORT)
    finally:
        code, final = stop_emulator(proc)
    assert r.code == 1
    assert r.err.strip().splitlines()[-1].startswith("quadshake: no valid LowState for")
    (silence,) = read_journal(journal, "silence")
    assert silence["answered"] == silence_after
    switches = read_journal(journal)
    assert [e["damping"] for e in switches] == [True, False, True]  # one damping, at the end
    # damping after one watchdog window of silence (a generous bound; the bench measures it)
    assert watchdog_s - 0.05 <= switches[-1]["t_mono_s"] - silence["t_mono_s"] <= watchdog_s + 1.0
    summary, events = records(tmp_path)
    assert summary["status"] == "interrupted"
    reason = [e["reason"] for e in events if e["type"] == "interrupted"]
    assert len(reason) == 1 and "no valid LowState" in reason[0] and "damped" in reason[0]


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "status"), [("SIGTERM", 143), ("SIGHUP", 129)])
def test_sigterm_and_sighup_take_the_ctrl_c_path(tmp_path, sig: str, status: int) -> None:
    """A go1 session sent SIGTERM / SIGHUP mid-handshake: damping reaches the robot, the session
    is saved as interrupted (resumable), and the exit status is 128 + the signal's number."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from emulator_process import read_journal

    journal = tmp_path / "journal.jsonl"
    bench = tmp_path / "bench.yaml"
    bench.write_text("network:\n  watchdog_s: 1.0  # s, a loaded machine stalls processes\n")
    proc, port, _ = start_emulator(
        "--subject-seed", "1", "--protocol", str(TINY), "--journal", str(journal)
    )
    sessions = tmp_path / "sessions"
    try:
        run = subprocess.Popen(
            [
                sys.executable, "-m", "quadshake_cli", "session", "start", "--subject", "g1",
                "--backend", "go1", "--robot-ip", "127.0.0.1", "--robot-port", str(port),
                "--virtual-subject", "1", "--no-input", "--protocol", str(TINY),
                "--sessions-dir", str(sessions), "--seed", "1855795074",
            ],
            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
            env={**os.environ, "PYTHONPATH": str(ROOT), BENCH_CONFIG_ENV: str(bench)},
        )  # fmt: skip
        events_file = sessions / "g1" / "events.jsonl"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and run.poll() is None:
            # the first pair planned: the robot sits with its paw up, waiting for the hand
            if events_file.exists() and '"planned"' in events_file.read_text():
                break
            time.sleep(0.05)
        assert run.poll() is None, run.stderr.read()
        sent_s = time.monotonic()
        run.send_signal(getattr(signal, sig))
        _, err = run.communicate(timeout=60)
    finally:
        stop_emulator(proc)
    assert run.returncode == status, err
    assert err.strip().splitlines()[-1].endswith(f"({sig})")
    summary, events = records(sessions)
    assert summary["status"] == "interrupted"
    assert [e["type"] for e in events].count("interrupted") == 1
    switches = read_journal(journal)
    assert switches[-1]["damping"] is True and switches[-1]["t_mono_s"] >= sent_s
    assert any(not e["damping"] for e in switches if e["t_mono_s"] < sent_s)  # was active


def test_the_cli_refuses_a_bad_bench_config_with_exit_3(cli, tmp_path, monkeypatch) -> None:
    path = tmp_path / "bench.yaml"
    path.write_text("network:\n  watchdog_s: fast\n")
    monkeypatch.setenv(BENCH_CONFIG_ENV, str(path))
    r = cli("robot", "check", "--robot-ip", "127.0.0.1", "--robot-port", "9", "--seconds", "0.1")
    assert r.code == 3, r.err
    assert r.err.strip().count("\n") == 0 and "network.watchdog_s" in r.err


@pytest.mark.parametrize("seconds", ["1e9", "0", "-1", "nan"])
def test_robot_check_listens_a_bounded_time(cli, seconds: str) -> None:
    r = cli("robot", "check", "--robot-ip", "127.0.0.1", "--robot-port", "9", "--seconds", seconds)
    assert r.code == 2 and "--seconds" in r.err and "at most 600" in r.err
