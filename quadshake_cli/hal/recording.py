"""`RecordingBuffer`: the preallocated storage a control loop fills into a `Recording`.

The Recording itself, its CSV columns, units and state labels live with the records format
(`quadshake_cli.records.recording`, docs/records.md); they are re-exported here for the backends.
One row per control step, in the order of COLUMNS (t, state, p_d, p, v, q, dq, tau, hand, z_d, z,
hand_z, pitch), in one float array grown by doubling: a step writes one row and allocates nothing
that outlives it.
"""

from __future__ import annotations

import math

import numpy as np

from quadshake_cli.records.recording import (
    CLOCK_COLUMNS,
    COLUMNS,
    SCALAR_COLUMNS,
    STATES,
    VECTOR_COLUMNS,
    Recording,
)

__all__ = [
    "CLOCK_COLUMNS",
    "COLUMNS",
    "SCALAR_COLUMNS",
    "STATES",
    "VECTOR_COLUMNS",
    "Recording",
    "RecordingBuffer",
]

_NAN = math.nan
#: first column of each vector and the column of each scalar in a row (the order of COLUMNS)
_VECTOR_AT = {name: 2 + 3 * i for i, name in enumerate(VECTOR_COLUMNS)}
_SCALAR_AT = {name: 2 + 3 * len(VECTOR_COLUMNS) + i for i, name in enumerate(SCALAR_COLUMNS)}


class RecordingBuffer:
    """Preallocated storage a control loop fills one step at a time.

    capacity: rows before the first growth (it doubles when full); rate_hz: the control rate;
    realtime: for a real-time loop, which must allocate nothing once it runs: the measured clocks'
    columns are allocated too, and every page is touched now (not by the first rows).
    """

    def __init__(self, capacity: int, rate_hz: float = 1000.0, realtime: bool = False) -> None:
        self.rate_hz = rate_hz
        self.n = 0
        self._rows = np.empty((max(1, int(capacity)), len(COLUMNS)))
        self._clock: np.ndarray | None = None  # (rows, 2): CLOCK_COLUMNS, once stamped
        if realtime:
            self._rows.fill(0.0)
            self._clock = np.full((self._rows.shape[0], len(CLOCK_COLUMNS)), np.nan)
        self._stamped = False

    @property
    def capacity(self) -> int:
        """Rows it holds before it must grow."""
        return int(self._rows.shape[0])

    def clear(self) -> None:
        """Empty, keeping the memory (the next rows overwrite the old ones)."""
        self.n = 0
        self._stamped = False

    def append(
        self,
        t: float,
        state: int,
        p_d,
        p,
        v,
        q,
        dq,
        tau,
        z_d: float,
        z: float,
        pitch: float,
        hand=None,
        hand_z: float = _NAN,
    ) -> None:
        """One step: t (s), state index into STATES, the vectors (see Recording), hand None = NaN.

        The row is written in the order of COLUMNS (p_d, p, v, q, dq, tau, hand; z_d, z, hand_z,
        pitch), which is the order of VECTOR_COLUMNS and SCALAR_COLUMNS."""
        i = self.n
        if i >= self._rows.shape[0]:
            self._grow()
        if hand is None:
            h0 = h1 = h2 = _NAN
        else:
            h0, h1, h2 = hand
        self._rows[i] = (
            t, state, p_d[0], p_d[1], p_d[2], p[0], p[1], p[2], v[0], v[1], v[2],
            q[0], q[1], q[2], dq[0], dq[1], dq[2], tau[0], tau[1], tau[2], h0, h1, h2,
            z_d, z, hand_z, pitch,
        )  # fmt: skip
        self.n = i + 1

    def stamp(self, robot_tick_ms: int, host_s: float) -> None:
        """The measured clocks of the last row appended: the robot's tick (ms) of the state it
        was computed from and the host's clock then (s); a buffer never stamped has no clock."""
        if self._clock is None:
            self._clock = np.full((self._rows.shape[0], len(CLOCK_COLUMNS)), np.nan)
        self._clock[self.n - 1] = (robot_tick_ms, host_s)
        self._stamped = True

    def _grow(self) -> None:
        rows = np.empty((2 * self._rows.shape[0], self._rows.shape[1]))
        rows[: self.n] = self._rows[: self.n]
        self._rows = rows
        if self._clock is not None:
            clock = np.full((rows.shape[0], len(CLOCK_COLUMNS)), np.nan)
            clock[: self.n] = self._clock[: self.n]
            self._clock = clock

    def copy(self) -> RecordingBuffer:
        """A new buffer holding the same rows (and as much room)."""
        other = RecordingBuffer(self._rows.shape[0], self.rate_hz)
        other._rows[: self.n] = self._rows[: self.n]
        if self._clock is not None:
            other._clock = self._clock.copy()
        other._stamped = self._stamped
        other.n = self.n
        return other

    def recording(self, grasp_s: float | None, meta: dict | None = None) -> Recording:
        """The rows so far as a Recording (copies: the buffer may go on)."""
        a = self._rows[: self.n]
        return Recording(
            t=a[:, 0].copy(),
            state=a[:, 1].astype(np.int8),
            **{name: a[:, i : i + 3].copy() for name, i in _VECTOR_AT.items()},
            **{name: a[:, i].copy() for name, i in _SCALAR_AT.items()},
            grasp_s=grasp_s,
            rate_hz=self.rate_hz,
            meta=dict(meta or {}),
            clock=self._clock[: self.n].copy() if self._stamped else None,
        )
