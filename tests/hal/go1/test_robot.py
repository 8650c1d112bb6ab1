"""Go1Robot against the PyBullet emulator over UDP on 127.0.0.1: whole handshakes, with loss and
jitter, silence, and the refusals when there is no robot address or no robot."""

from __future__ import annotations

import dataclasses
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from emulator_process import counters, read_journal, start_emulator, stop_emulator

from quadshake_cli.hal.go1.robot import Go1Robot
from quadshake_cli.hal.go1.safety import GuardSettings
from quadshake_cli.hal.robot import BackendUnavailable, Robot, RobotFault
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.robot_model import go1_model
from quadshake_cli.study.protocol import load_protocol

pytestmark = pytest.mark.udp  # real time against 127.0.0.1: one at a time (tests/conftest.py)

# shorter transitions than robots/go1.yaml so the tests stay fast (same poses)
FAST = dataclasses.replace(
    go1_model().poses, stand_settle_s=0.2, sit_s=1.2, paw_s=0.6, paw_hold_s=0.5
)
SHAKE = Handshake(amplitude_cm=5.0, frequency_hz=2.0, stiffness=115.0, duration_s=1.0)
TINY = Path(__file__).resolve().parents[2] / "data" / "tiny.yaml"
PROTOCOL = load_protocol(TINY)


@contextmanager
def emulator(*faults: str, hand: bool = True, journal: Path | None = None):
    """`robot emulate` in its own process; yields (port, final): final is filled with the
    emulator's counters once it stopped.

    Lock-step (one physics step per command): these tests judge the handshake's motion, which
    must not depend on whether a loaded machine lets the emulator keep its own 1 kHz clock
    (test_control_process.py runs it on its clock, where a dead client must be visible)."""
    args = ["--protocol", str(TINY), "--shake-s", "1.0", *faults]
    if hand:
        args += ["--subject-seed", "1"]
    if journal is not None:
        args += ["--journal", str(journal)]
    proc, port, status = start_emulator(*args)
    final: dict[str, int] = {}
    try:
        assert "go1 emulator on 127.0.0.1" in status, status
        yield port, final
    finally:
        _, rest = stop_emulator(proc)
        final.update(counters(rest))


# The emulator and the control process run apart from this test; the 1 s watchdog only keeps a
# loaded machine's scheduling stalls of the *control process* from tripping it (the watchdog's
# window is tested in test_emulator.py and on a fake clock in test_safety.py).
GUARDS = GuardSettings(watchdog_s=1.0)


def robot(port: int, raw_log_dir: Path | None = None) -> Go1Robot:
    return Go1Robot(
        "127.0.0.1", port, local_host="127.0.0.1", poses=FAST, stand_s=1.5, guards=GUARDS,
        grasp=PROTOCOL.grasp, return_s=PROTOCOL.return_s, connect_timeout_s=5.0,
        raw_log_dir=raw_log_dir,
    )  # fmt: skip


@pytest.mark.slow
def test_whole_handshake_over_udp(tmp_path) -> None:
    with emulator() as (port, final), robot(port, raw_log_dir=tmp_path) as go1:
        assert isinstance(go1, Robot)
        go1.prepare()
        states: list[str] = []
        rec = go1.perform(SHAKE, on_state=states.append)
        timing = go1.timing()
    assert states == ["waiting", "shaking", "returning", "done"]
    assert rec.grasp_s is not None and rec.grasp_s > 0.3  # after the detector's settling
    assert rec.shaking_s == pytest.approx(1.0, abs=0.002)
    shaking = rec.window("shaking")
    amplitude = (rec.z[shaking].max() - rec.z[shaking].min()) / 2
    # 5 cm commanded; subject 1's hand (arm stiffness up to 600 N/m) and the motors' rotor
    # inertia hold the paw back against a 115 N/m Cartesian stiffness
    assert 0.01 < amplitude < 0.065
    assert np.all(np.abs(rec.tau) <= np.array([23.7, 23.7, 35.55]))
    assert final["rejected"] == 0 and final["beyond"] == 0
    assert rec.meta["backend"] == "go1" and rec.meta["link"]["dropped"] == 0
    assert rec.meta["realtime"].startswith("control process: ")
    assert timing["ticks"] > 3000 and timing["round_trip_p50_us"] > 0
    # the raw log: every tick of the loop, one numpy line
    raw = np.load(go1.raw_log_path)
    assert len(raw) >= timing["ticks"] and raw["cmd_mode"].shape == (len(raw), 12)
    assert np.all(raw["cmd_mode"][-1] == 0)  # ended with damping (close)
    shaking_rows = raw["cmd_kp"][:, 0] == 0  # FR in torque mode: the paw under the Cartesian PD
    assert shaking_rows.sum() > 1000 and np.all(np.abs(raw["cmd_tau"][:, 2]) <= 35.55)


@pytest.mark.slow
def test_handshake_completes_with_loss_and_jitter() -> None:
    faults = ("--drop-rate", "0.2", "--jitter-ms", "0.4", "--corrupt-crc-rate", "0.01")
    with emulator(*faults) as (port, final), robot(port) as go1:
        go1.prepare()
        rec = go1.perform(SHAKE)
        link = go1.link_stats
    assert rec.grasp_s is not None and rec.shaking_s == pytest.approx(1.0, abs=0.002)
    assert final["dropped"] > 0.1 * (final["answered"] + final["dropped"])  # 20 % of answers
    assert link.bad_crc > 0 and final["beyond"] == 0


@pytest.mark.slow
def test_silence_during_the_wait_damps_and_raises(tmp_path) -> None:
    journal = tmp_path / "journal.jsonl"
    # prepare() takes ~3.3 s of 1 kHz commands (fewer if ticks are skipped): silence comes later,
    # while the paw waits for a hand that never comes
    silent = emulator("--silence-after", "5000", hand=False, journal=journal)
    with silent as (port, _), robot(port) as go1:
        go1.prepare()
        with pytest.raises(RobotFault, match="no valid LowState"):
            go1.perform(SHAKE)
    switches = read_journal(journal)
    (silence,) = read_journal(journal, "silence")
    # active after the start, then damping once the watchdog saw the silence (before close)
    assert [e["damping"] for e in switches] == [True, False, True]
    assert silence["answered"] == 5000
    latency_s = switches[-1]["t_mono_s"] - silence["t_mono_s"]
    # one watchdog window, plus generous slack for a loaded machine (the bench measures it)
    assert GUARDS.watchdog_s - 0.05 <= latency_s <= GUARDS.watchdog_s + 1.0


def test_no_address_no_robot() -> None:
    with pytest.raises(BackendUnavailable, match="--robot-ip"):
        Go1Robot(None, None)
    with pytest.raises(BackendUnavailable):
        Go1Robot("127.0.0.1", 0)
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as nobody:
        nobody.bind(("127.0.0.1", 0))  # a port where nothing answers
        go1 = Go1Robot("127.0.0.1", nobody.getsockname()[1], connect_timeout_s=0.1)
        with pytest.raises(BackendUnavailable, match="no LowState"):
            go1.prepare()
        go1.close()


def test_the_network_rate_sets_the_loop_and_the_handshake_clock(tmp_path, monkeypatch) -> None:
    """network.rate_hz reaches the control loop of a session (not only the bench)."""
    from quadshake_cli.hal.go1.settings import BENCH_CONFIG_ENV
    from quadshake_cli.study.backends import BackendOptions, robot_factory

    bench = tmp_path / "bench.yaml"
    bench.write_text("network:\n  rate_hz: 500  # Hz\n")
    monkeypatch.setenv(BENCH_CONFIG_ENV, str(bench))
    make = robot_factory(PROTOCOL, BackendOptions("go1", robot_ip="127.0.0.1", robot_port=9))
    go1 = make()
    assert go1.controller.rate_hz == 500.0 and go1.controller.dt_s == 0.002
    with pytest.raises(BackendUnavailable, match="500 or 1000 Hz"):
        Go1Robot("127.0.0.1", 9, rate_hz=750)
