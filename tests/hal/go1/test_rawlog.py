"""The raw log: one numpy line reads it back, and a file cut short by a crash still loads."""

from __future__ import annotations

import numpy as np

from quadshake_cli.hal.go1.rawlog import CHUNK_ROWS, RAW_DTYPE, RawLog
from quadshake_cli.hal.go1.safety import damping_cmd
from quadshake_cli.hal.go1.wire import Imu, LowCmd, LowState, MotorCmd, MotorState


def state(tick: int) -> LowState:
    motors = tuple(
        MotorState(0x0A, 0.01 * i + tick * 1e-3, 0.1, 0.0, 0.5 * i, 40) for i in range(12)
    )
    return LowState(motors=motors + (MotorState(),) * 8, imu=Imu(rpy=(0.0, -0.4, 0.0)), tick=tick)


def test_rows_come_back_with_numpy_load(tmp_path) -> None:
    path = tmp_path / "raw.npy"
    log = RawLog(path)
    cmd = LowCmd([MotorCmd(0x0A, 0.8, 0.0, 1.5, 100.0, 2.0)] * 12 + [MotorCmd()] * 8)
    n = 2 * CHUNK_ROWS + 345
    for k in range(n):
        log.add(k * 1e-3, 1e-3, k % 3 != 0, False, state(k), cmd if k < n - 1 else damping_cmd())
    log.close()
    rows = np.load(path)
    assert rows.dtype == RAW_DTYPE and rows.shape == (n,)
    assert np.array_equal(rows["tick"], np.arange(n))
    assert rows["q"].shape == (n, 12)
    assert rows["tau_est"][10, 4] == np.float32(2.0)
    assert np.all(rows["cmd_kp"][:-1] == 100.0) and np.all(rows["cmd_mode"][-1] == 0)
    assert rows["new_state"].sum() == sum(1 for k in range(n) if k % 3)
    assert np.allclose(rows["rpy"][:, 1], -0.4)


def test_a_log_cut_short_loads_up_to_its_last_chunk(tmp_path) -> None:
    path = tmp_path / "raw.npy"
    log = RawLog(path)
    for k in range(CHUNK_ROWS + 10):
        log.add(k * 1e-3, 1e-3, True, False, state(k), LowCmd())
    log._queue.put(None)  # what a kill -9 leaves: the full chunk written, the rest not
    log._writer.join(5)
    log._file.close()
    rows = np.load(path)
    assert rows.shape == (CHUNK_ROWS,) and rows["tick"][-1] == CHUNK_ROWS - 1
