"""The raw log: every LowCmd sent and LowState seen by the control loop, one row per tick.

A bug report needs what the robot was told and what it said at the loop's rate; ``analyze`` does
not read it. The file is a NumPy ``.npy`` of one structured dtype (:data:`RAW_DTYPE`), so one line
reads it back: ``numpy.load(path)`` (fields ``rows["q"]`` → (n, 12) rad, ...). Its header is
rewritten after every chunk of rows, so a file cut short by a crash still loads, up to the last
chunk written.

Writing never blocks the loop: rows fill a preallocated chunk in place; a full chunk is handed to a
writer thread and the loop goes on in a fresh one.
"""

from __future__ import annotations

import queue
import struct
import threading
from pathlib import Path

import numpy as np

from quadshake_cli.hal.go1.wire import N_JOINTS, LowCmd, LowState

RAW_DTYPE = np.dtype(
    [
        ("host_s", "<f8"),  # s since the control loop started (perf_counter), when the tick began
        ("tick", "<u4"),  # the robot's LowState.tick (ms counter)
        ("period_s", "<f4"),  # s since the previous tick of the loop
        ("new_state", "u1"),  # 1: a LowState arrived during this tick
        ("fault", "u1"),  # 1: the safety layer had latched a fault (the command was damping)
        ("q", "<f4", (N_JOINTS,)),  # rad, measured
        ("dq", "<f4", (N_JOINTS,)),  # rad/s, measured
        ("tau_est", "<f4", (N_JOINTS,)),  # N·m, the motors' estimate
        ("temperature", "i1", (N_JOINTS,)),  # °C
        ("cmd_mode", "u1", (N_JOINTS,)),  # 0x0A servo, 0x00 damping
        ("cmd_q", "<f4", (N_JOINTS,)),  # rad (PosStopF: no position term)
        ("cmd_dq", "<f4", (N_JOINTS,)),  # rad/s (VelStopF: no velocity term)
        ("cmd_tau", "<f4", (N_JOINTS,)),  # N·m
        ("cmd_kp", "<f4", (N_JOINTS,)),  # N·m/rad
        ("cmd_kd", "<f4", (N_JOINTS,)),  # N·m·s/rad
        ("quaternion", "<f4", (4,)),  # w, x, y, z
        ("gyroscope", "<f4", (3,)),  # rad/s
        ("accelerometer", "<f4", (3,)),  # m/s²
        ("rpy", "<f4", (3,)),  # rad
        ("battery_soc", "u1"),  # %
        ("foot_force", "<i2", (4,)),  # raw sensor units
    ]
)
CHUNK_ROWS = 1000  # rows per write: one second at 1 kHz
_HEADER_BYTES = 1024  # fixed, so the row count can be rewritten in place


def _header(rows: int) -> bytes:
    """A version 1.0 .npy header for ``rows`` rows of RAW_DTYPE, padded to _HEADER_BYTES."""
    descr = np.lib.format.dtype_to_descr(RAW_DTYPE)
    text = f"{{'descr': {descr!r}, 'fortran_order': False, 'shape': ({rows},), }}"
    room = _HEADER_BYTES - 10
    if len(text) + 1 > room:
        raise ValueError("raw log header does not fit")
    body = text.ljust(room - 1) + "\n"
    return b"\x93NUMPY\x01\x00" + struct.pack("<H", room) + body.encode("latin1")


class RawLog:
    """Append rows to ``path`` (.npy). ``add`` from the loop; ``close`` writes the rest."""

    def __init__(self, path: Path | str) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "xb")  # noqa: SIM115 - kept open; never overwrites
        self._file.write(_header(0))
        self._file.flush()
        self.rows = 0  # written to the file
        self._chunk = np.zeros(CHUNK_ROWS, RAW_DTYPE)
        self._n = 0
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._writer = threading.Thread(target=self._write, name="go1-rawlog", daemon=True)
        self._writer.start()

    def add(
        self, host_s: float, period_s: float, new_state: bool, fault: bool, state: LowState | None,
        cmd: LowCmd,
    ) -> None:  # fmt: skip
        """One tick: what was measured (the newest state) and what was sent."""
        row = self._chunk[self._n]
        row["host_s"] = host_s
        row["period_s"] = period_s
        row["new_state"] = new_state
        row["fault"] = fault
        if state is not None:
            motors = state.motors[:N_JOINTS]
            row["tick"] = state.tick
            row["q"] = [m.q for m in motors]
            row["dq"] = [m.dq for m in motors]
            row["tau_est"] = [m.tau_est for m in motors]
            row["temperature"] = [max(-128, min(127, m.temperature)) for m in motors]
            imu = state.imu
            row["quaternion"] = imu.quaternion
            row["gyroscope"] = imu.gyroscope
            row["accelerometer"] = imu.accelerometer
            row["rpy"] = imu.rpy
            row["battery_soc"] = max(0, min(255, state.bms.soc))
            row["foot_force"] = state.foot_force
        sent = cmd.motors[:N_JOINTS]
        row["cmd_mode"] = [m.mode for m in sent]
        row["cmd_q"] = [m.q for m in sent]
        row["cmd_dq"] = [m.dq for m in sent]
        row["cmd_tau"] = [m.tau for m in sent]
        row["cmd_kp"] = [m.kp for m in sent]
        row["cmd_kd"] = [m.kd for m in sent]
        self._n += 1
        if self._n == CHUNK_ROWS:
            self._queue.put(self._chunk)
            self._chunk = np.zeros(CHUNK_ROWS, RAW_DTYPE)
            self._n = 0

    def _write(self) -> None:
        f = self._file
        while True:
            chunk = self._queue.get()
            if chunk is None:
                return
            f.seek(0, 2)
            f.write(chunk.tobytes())
            self.rows += len(chunk)
            f.seek(0)
            f.write(_header(self.rows))
            f.flush()

    def close(self) -> None:
        """Write the rows still in the chunk, finish the file."""
        if self._file.closed:
            return
        if self._n:
            self._queue.put(self._chunk[: self._n].copy())
            self._n = 0
        self._queue.put(None)
        self._writer.join(10.0)
        self._file.close()
