"""Loopback Go1 emulator: the motor law, validation of every LowCmd, fault injection, and the
client's watchdog damping the legs when the robot falls silent."""

from __future__ import annotations

import socket
import struct
import time

import numpy as np
import pytest

from quadshake_cli.hal.emulator.motor import motor_torques
from quadshake_cli.hal.emulator.server import Faults, Go1Emulator
from quadshake_cli.hal.go1.link import RobotAddress, UdpLink
from quadshake_cli.hal.go1.loop import ControlLoop
from quadshake_cli.hal.go1.safety import GuardSettings, Safety, SafetyLimits, damping_cmd
from quadshake_cli.hal.go1.wire import (
    POS_STOP_F,
    VEL_STOP_F,
    LowCmd,
    LowState,
    MotorCmd,
    crc32_words,
    encode_low_cmd,
)

pytestmark = pytest.mark.udp  # real time against 127.0.0.1: one at a time (tests/conftest.py)


class NetworkTestPlant:
    """Placeholder plant for networking tests only: no physics, it just counts and records."""

    def __init__(self) -> None:
        self.applied: list[tuple[float, LowCmd]] = []

    def apply(self, cmd: LowCmd) -> LowState:
        self.applied.append((time.perf_counter(), cmd))
        return LowState(tick=len(self.applied))

    def close(self) -> None:
        pass


def test_motor_law() -> None:
    cmd = LowCmd()
    cmd.motors[0] = MotorCmd(0x0A, 0.5, 1.0, 0.25, 10.0, 2.0)  # full PD + feed-forward
    cmd.motors[1] = MotorCmd(0x0A, POS_STOP_F, VEL_STOP_F, 3.0, 0.0, 0.0)  # torque only
    cmd.motors[2] = MotorCmd(0x0A, POS_STOP_F, 0.5, 0.0, 0.0, 4.0)  # velocity control
    cmd.motors[3] = MotorCmd(0x00, 0.0, 0.0, 9.0, 50.0, 5.0)  # damping ignores the rest
    cmd.motors[4] = MotorCmd(0x0A, 2.0, 0.0, 0.0, 200.0, 0.0)  # saturates
    q = [0.1] * 12
    dq = [0.2] * 12
    tau = motor_torques(cmd, q, dq, damping_kd=1.5)
    assert tau[0] == pytest.approx(0.25 + 10.0 * 0.4 + 2.0 * 0.8)
    assert tau[1] == pytest.approx(3.0)
    assert tau[2] == pytest.approx(4.0 * 0.3)
    assert tau[3] == pytest.approx(-1.5 * 0.2)
    assert tau[4] == pytest.approx(23.7)
    assert tau[5] == 0.0  # init defaults: sentinels and zero gains, no torque


@pytest.fixture
def emulator():
    plant = NetworkTestPlant()
    emu = Go1Emulator(plant, "127.0.0.1", 0, rng=np.random.default_rng(3))
    yield emu
    emu.close()


def client(port: int) -> socket.socket:
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.connect(("127.0.0.1", port))  # like Unitree's SDK: only the robot's port may answer
    sock.settimeout(1.0)
    return sock


def test_answers_each_valid_command_and_rejects_bad_ones(emulator: Go1Emulator) -> None:
    emulator.start()
    sock = client(emulator.address[1])
    good = encode_low_cmd(LowCmd())
    sock.send(good)
    assert len(sock.recv(2048)) == 807  # from the listening port, or the connected socket drops it
    sock.send(encode_low_cmd(LowCmd(), encrypt_crc=True))  # both CRC forms are accepted
    assert len(sock.recv(2048)) == 807
    bad_crc = bytearray(good)
    bad_crc[40] ^= 1
    battery_off = bytearray(good)
    battery_off[562] = 0xA5
    struct.pack_into("<I", battery_off, 610, crc32_words(battery_off, 152))
    for packet in (bytes(bad_crc), good[:100], bytes(battery_off), good + b"\0"):
        sock.send(packet)
    risky = LowCmd()
    risky.motors[0] = MotorCmd(0x0A, 0.0, 0.0, 60.0, 0.0, 0.0)  # valid wire, beyond 23.7 N·m
    sock.send(encode_low_cmd(risky))
    assert len(sock.recv(2048)) == 807
    sock.close()
    emulator.stop()  # joins the serving thread: its counters are final
    stats = emulator.stats
    assert (stats.received, stats.rejected, stats.applied, stats.answered) == (7, 4, 3, 3)
    assert stats.limit_violations == 1 and len(emulator.plant.applied) == 3


@pytest.mark.parametrize(
    ("faults", "counter"),
    [
        (Faults(drop_rate=1.0), "dropped"),
        (Faults(corrupt_rate=1.0), "bad_crc"),
        (Faults(truncate_rate=1.0), "bad_length"),
    ],
)
def test_faults_reach_the_client_as_drops(faults: Faults, counter: str) -> None:
    with Go1Emulator(NetworkTestPlant(), "127.0.0.1", 0, faults, np.random.default_rng(1)) as emu:
        emu.start()
        link = UdpLink(RobotAddress("127.0.0.1", emu.address[1]), local_host="127.0.0.1")
        for _ in range(20):
            link.send(LowCmd())
            assert link.wait(0.02) is None
        link.close()
        if counter == "dropped":
            assert emu.stats.dropped == 20 and link.stats.received == 0
        else:
            assert getattr(link.stats, counter) == 20 and link.stats.accepted == 0
        assert link.last_state is None


def test_delay_and_silence() -> None:
    faults = Faults(delay_s=0.004, jitter_s=0.002, silence_after=5)
    with Go1Emulator(NetworkTestPlant(), "127.0.0.1", 0, faults, np.random.default_rng(2)) as emu:
        emu.start()
        link = UdpLink(RobotAddress("127.0.0.1", emu.address[1]), local_host="127.0.0.1")
        delays = []
        for _ in range(8):
            t = time.perf_counter()
            link.send(LowCmd())
            got = link.wait(0.3)  # generous: a loaded machine may deliver late, never early
            delays.append(None if got is None else time.perf_counter() - t)
        link.close()
    assert all(d is not None and d >= 0.004 for d in delays[:5])
    assert delays[5:] == [None, None, None]
    assert emu.stats.answered == 5 and emu.stats.silenced == 3
    with pytest.raises(ValueError):
        Faults(drop_rate=1.5)


def test_silence_puts_every_motor_in_damping_within_the_watchdog() -> None:
    plant = NetworkTestPlant()
    faults = Faults(silence_after=100)
    with Go1Emulator(plant, "127.0.0.1", 0, faults) as emu:
        emu.start()
        link = UdpLink(RobotAddress("127.0.0.1", emu.address[1]), local_host="127.0.0.1")
        # 250 ms rather than the shipped 20 ms: a loaded CI machine stalls a thread for 50–250 ms
        # now and then, and a stall before the silence would (rightly) trip the watchdog first
        guards = GuardSettings(watchdog_s=0.25, position_margin_rad=None)
        # no soft start: the hold is sent as asked from the first tick (test_safety.py tests it)
        safety = Safety(SafetyLimits.go1(soft_start_s=0.0), guards, time.perf_counter)
        loop = ControlLoop(link, safety, rate_hz=500)
        hold = LowCmd()
        hold.motors[7] = MotorCmd(0x0A, 1.25, 0.0, 0.0, 50.0, 2.0)
        loop.set_behaviour(lambda state, t: hold)
        loop.start()
        for _ in range(300):
            if len(plant.applied) > 260:
                break
            time.sleep(0.01)
        loop.stop(damping_ticks=1)
        link.close()
    cmds = [c for _, c in plant.applied]
    assert cmds[50] == clamp_ok(hold)  # active while the robot answers
    last_answered = 99  # the 100th command got the last answer
    first_damped = next(i for i in range(last_answered, len(cmds)) if cmds[i] == damping_cmd())
    # 250 ms at 500 Hz = 125 periods; allow the tick in flight and one of slack (the schedule
    # skips overrun deadlines rather than bursting, so a stall only makes the count smaller)
    assert first_damped - last_answered <= 127
    assert all(c == damping_cmd() for c in cmds[first_damped:])
    assert "no valid LowState" in safety.fault


def clamp_ok(cmd: LowCmd) -> LowCmd:
    from quadshake_cli.hal.go1.safety import clamp_low_cmd

    return clamp_low_cmd(cmd, SafetyLimits.go1())
