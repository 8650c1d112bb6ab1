"""Go1Robot against the PyBullet emulator over UDP on 127.0.0.1: whole handshakes, with loss and
jitter, silence, and the refusals when there is no robot address or no robot."""

from __future__ import annotations

import time

import numpy as np
import pytest

from quadshake_cli.hal.go1.emulator import Faults, Go1Emulator, PyBulletPlant
from quadshake_cli.hal.go1.robot import Go1Robot
from quadshake_cli.hal.go1.safety import GuardSettings, damping_cmd
from quadshake_cli.hal.robot import BackendUnavailable, Robot, RobotFault
from quadshake_cli.hal.sim.hand import HandParams
from quadshake_cli.hal.sim.posture import PoseSettings
from quadshake_cli.handshake.params import Handshake

# shorter transitions than robots/go1.yaml so the tests stay fast (same poses)
FAST = PoseSettings(stand_settle_s=0.2, sit_s=1.2, paw_s=0.6, paw_hold_s=0.5)
SHAKE = Handshake(amplitude_cm=5.0, frequency_hz=2.0, stiffness=115.0, duration_s=1.0)


def emulator(faults: Faults | None = None, hand: bool = True) -> Go1Emulator:
    plant = PyBulletPlant(
        hand=HandParams() if hand else None,
        rng=np.random.default_rng(7),
        cue_quiet_s=3.0,  # > paw hold + the detector's 2 s of settling and nominal window
        hand_hold_s=1.2,
    )
    return Go1Emulator(plant, "127.0.0.1", 0, faults, np.random.default_rng(8)).start()


# The emulator runs in this process (sharing its GIL) on a 2-core machine that other test suites
# load too: a 20 ms watchdog trips on scheduling stalls here, and CI saw stalls over 100 ms. Its
# window is tested in test_emulator.py and on a fake clock in test_safety.py; these tests are about
# whole handshakes.
GUARDS = GuardSettings(watchdog_s=1.0)


def robot(port: int) -> Go1Robot:
    return Go1Robot(
        "127.0.0.1", port, local_host="127.0.0.1", poses=FAST, stand_s=0.3, guards=GUARDS
    )


@pytest.mark.slow
def test_whole_handshake_over_udp() -> None:
    with emulator() as emu, robot(emu.address[1]) as go1:
        assert isinstance(go1, Robot)
        go1.prepare()
        states: list[str] = []
        rec = go1.perform(SHAKE, on_state=states.append)
        timing = go1.timing()
    assert states == ["waiting", "shaking", "returning", "done"]
    assert rec.grasp_s is not None and rec.grasp_s > 2.0  # after the detector's settling
    assert rec.shaking_s == pytest.approx(1.0, abs=0.002)
    shaking = rec.window("shaking")
    amplitude = (rec.z[shaking].max() - rec.z[shaking].min()) / 2
    assert 0.025 < amplitude < 0.065  # 5 cm commanded, a hand on the paw
    assert np.all(np.abs(rec.tau) <= np.array([23.7, 23.7, 35.55]))
    assert emu.stats.rejected == 0 and emu.stats.limit_violations == 0
    assert rec.meta["backend"] == "go1" and rec.meta["link"]["dropped"] == 0
    assert timing["ticks"] > 5000 and timing["round_trip_p50_us"] > 0


@pytest.mark.slow
def test_handshake_completes_with_loss_and_jitter() -> None:
    faults = Faults(drop_rate=0.2, jitter_s=0.0004, corrupt_rate=0.01)
    with emulator(faults) as emu, robot(emu.address[1]) as go1:
        go1.prepare()
        rec = go1.perform(SHAKE)
        link = go1.link_stats
    assert rec.grasp_s is not None and rec.shaking_s == pytest.approx(1.0, abs=0.002)
    assert emu.stats.dropped > 0.1 * emu.stats.applied
    assert link.bad_crc > 0 and emu.stats.limit_violations == 0


@pytest.mark.slow
def test_silence_during_the_wait_damps_and_raises() -> None:
    with emulator(hand=False) as emu, robot(emu.address[1]) as go1:
        go1.prepare()
        emu.faults = Faults(silence_after=emu.stats.answered + 200)
        with pytest.raises(RobotFault, match="no valid LowState"):
            go1.perform(SHAKE)
        for _ in range(100):  # the loop's next tick (a few ms at most) sends damping
            if emu.last_cmd == damping_cmd():
                break
            time.sleep(0.005)
        assert emu.last_cmd == damping_cmd()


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
