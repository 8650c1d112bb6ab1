"""`quadshake robot emulate` and `robot check` against emulators on 127.0.0.1 (free ports)."""

from __future__ import annotations

import socket
import time
from pathlib import Path

import numpy as np
import pytest
from emulator_process import start_emulator, stop_emulator

from quadshake_cli.hal.emulator.server import Faults, Go1Emulator
from quadshake_cli.hal.go1.link import RobotAddress, UdpLink
from quadshake_cli.hal.go1.safety import damping_cmd
from quadshake_cli.hal.go1.wire import BmsState, LowCmd, LowState, MotorState

pytestmark = pytest.mark.udp  # real time against 127.0.0.1: one at a time (tests/conftest.py)

ROOT = Path(__file__).resolve().parents[2]


class FixedPlant:
    """Answers every command with the same state (battery %, motor °C, joint angles rad)."""

    def __init__(self, soc: int = 80, temperature: int = 40, q: float = 0.5) -> None:
        qs = [0.0, 0.8, -1.6] * 4
        motors = tuple(
            MotorState(0x0A, qs[i] * q / 0.5, 0.0, 0.0, 0.0, temperature) for i in range(12)
        )
        self.state = LowState(motors=motors + (MotorState(),) * 8, bms=BmsState(soc=soc, status=1))

    def apply(self, cmd: LowCmd) -> LowState:
        return self.state

    def close(self) -> None:
        pass


def test_check_needs_an_address(cli) -> None:
    r = cli("robot", "check")
    assert r.code == 4 and "--robot-ip" in r.err and r.err.count("\n") == 1
    r = cli("robot", "check", "--robot-ip", "127.0.0.1", "--robot-port", "0")
    assert r.code == 4 and "1–65535" in r.err


def test_check_nothing_answers(cli) -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as nobody:
        nobody.bind(("127.0.0.1", 0))
        port = str(nobody.getsockname()[1])
        r = cli(
            "robot", "check", "--robot-ip", "127.0.0.1", "--robot-port", port, "--seconds", "0.2"
        )
    assert r.code == 4 and "no valid LowState" in r.err


def test_check_passes_on_the_emulator_and_only_damps(cli, tmp_path) -> None:
    from emulator_process import counters, read_journal, start_emulator, stop_emulator

    journal = tmp_path / "journal.jsonl"  # the emulator in its own process (load-proof)
    proc, port, _ = start_emulator("--lockstep", "--journal", str(journal))
    try:
        r = cli(
            "robot", "check", "--robot-ip", "127.0.0.1", "--robot-port", str(port),
            "--seconds", "1.5",  # the heavier legs (rotor inertia) take ~1 s to collapse
        )  # fmt: skip
    finally:
        _, final = stop_emulator(proc)
    assert r.code == 0, r.err
    assert "passed" in r.out and "90 % (discharging)" in r.out and "FR_2" in r.out
    assert counters(final)["commands"] > 100
    # never anything but damping: one switch into damping (the first command), none out of it
    assert [e["damping"] for e in read_journal(journal)] == [True]
    # the emulated robot collapses in damping: calves at the mechanical stop, past the SDK limit
    assert "warning: joint positions" in r.err and "FR_2" in r.err


@pytest.mark.parametrize(
    ("plant", "faults", "needles"),
    [
        (FixedPlant(soc=12), None, ["battery: 12 % < 20 %"]),
        (FixedPlant(temperature=95), None, ["motor temperatures", "overheating"]),
        (FixedPlant(q=0.5 * 1.9), None, ["beyond their limits: FR_2"]),  # calves −3.04 rad
        (FixedPlant(), Faults(drop_rate=0.3), ["packet rate", "lossy link"]),
        (FixedPlant(), Faults(corrupt_rate=0.1), ["dropped packets", "CRC"]),
    ],
)
def test_check_fails_with_the_reason(cli, plant, faults, needles) -> None:
    with Go1Emulator(plant, "127.0.0.1", 0, faults, np.random.default_rng(1)).start() as emu:
        port = str(emu.address[1])
        r = cli(
            "robot", "check", "--robot-ip", "127.0.0.1", "--robot-port", port, "--seconds", "0.4"
        )
    assert r.code == 1
    line = [x for x in r.err.splitlines() if x.startswith("quadshake:")]
    assert len(line) == 1 and "pre-flight check failed" in line[0]
    for needle in needles:
        assert needle in line[0]
    assert "FAILED" in r.out


def test_emulate_refuses_bad_options(cli) -> None:
    assert cli("robot", "emulate", "--drop-rate", "1.5").code == 2
    assert cli("robot", "emulate", "--silence-after", "-1").code == 2
    r = cli("robot", "emulate", "--protocol", "no-such-protocol")
    assert r.code == 3


def test_emulate_answers_and_ctrl_c_exits_130() -> None:
    proc, port, status = start_emulator("--drop-rate", "0.5", "--subject-seed", "3")
    try:
        assert status.startswith(f"go1 emulator on 127.0.0.1:{port}:")
        assert "virtual subject 3 grasps" in status and "drop 50 %" in status
        with UdpLink(RobotAddress("127.0.0.1", port), local_host="127.0.0.1") as link:
            answers = 0
            for _ in range(40):
                link.send(damping_cmd())
                answers += link.wait(0.2) is not None
            time.sleep(0.1)
    finally:
        code, rest = stop_emulator(proc)
    assert 5 <= answers <= 35  # half of them dropped
    assert code == 130
    assert "go1 emulator stopped: 40 commands, 0 rejected" in rest


def test_try_json_is_one_object_with_the_documented_keys(cli):
    import json

    r = cli("robot", "try", "--backend", "sim", "--subject-seed", "2", "--json")
    assert r.code == 0, r.err
    lines = r.out.strip().splitlines()
    assert len(lines) == 1
    result = json.loads(lines[0])
    assert set(result) == {
        "grasp_detected_after_s",
        "amplitude_cm",
        "frequency_hz",
        "mean_abs_torque_nm",
        "sim_s",
        "wall_s",
    }
    assert result["grasp_detected_after_s"] > 1.0  # after the detector's nominal window
    assert result["sim_s"] > 3.0 + result["grasp_detected_after_s"]  # 3 s shake + return
    assert 0.2 < result["amplitude_cm"] < 10 and 0.5 < result["frequency_hz"] < 4
    assert 0.1 < result["mean_abs_torque_nm"] < 20


def test_try_refuses_out_of_range_parameters(cli):
    r = cli("robot", "try", "--amplitude", "12")
    assert r.code == 2 and "amplitude_cm = 12 cm, expected 1–10 cm" in r.err


def _bench_config(tmp_path: Path, port: int) -> str:
    path = tmp_path / "bench.yaml"
    path.write_text(f"network:\n  robot_ip: 127.0.0.1\n  robot_port: {port}\n")
    return str(path)


def test_check_takes_the_robot_address_from_a_bench_config(cli, tmp_path: Path) -> None:
    from emulator_process import counters, read_journal, start_emulator, stop_emulator

    journal = tmp_path / "journal.jsonl"  # the emulator in its own process (load-proof)
    proc, port, _ = start_emulator("--lockstep", "--journal", str(journal))
    try:
        config = _bench_config(tmp_path, port)
        r = cli("robot", "check", "--bench-config", config, "--seconds", "0.4")
    finally:
        _, final = stop_emulator(proc)
    assert r.code == 0, r.err
    assert f"127.0.0.1:{port}" in r.out and "passed" in r.out
    assert counters(final)["commands"] > 50
    assert [e["damping"] for e in read_journal(journal)] == [True]  # damping only, never out of it


def test_try_takes_the_robot_address_from_a_bench_config(cli, tmp_path: Path) -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as nobody:
        nobody.bind(("127.0.0.1", 0))
        port = nobody.getsockname()[1]
        r = cli("robot", "try", "--backend", "go1", "--bench-config", _bench_config(tmp_path, port))
    assert r.code == 4 and f"127.0.0.1:{port}" in r.err  # it went to the configured robot only
    bare = cli("robot", "try", "--backend", "go1")
    assert bare.code == 4 and "--bench-config" in bare.err  # no address, no default
