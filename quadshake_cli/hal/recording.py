"""`RecordingBuffer`: the preallocated storage a control loop fills into a `Recording`.

The Recording itself, its CSV columns, units and state labels live with the records format
(`quadshake_cli.records.recording`, docs/records.md); they are re-exported here for the backends.
"""

from __future__ import annotations

import numpy as np

from quadshake_cli.records.recording import (
    COLUMNS,
    SCALAR_COLUMNS,
    STATES,
    VECTOR_COLUMNS,
    Recording,
)

__all__ = ["COLUMNS", "SCALAR_COLUMNS", "STATES", "VECTOR_COLUMNS", "Recording", "RecordingBuffer"]


class RecordingBuffer:
    """Preallocated storage a control loop fills one step at a time (no per-step allocation)."""

    def __init__(self, capacity: int, rate_hz: float = 1000.0) -> None:
        self.rate_hz = rate_hz
        self.n = 0
        self.t = np.zeros(capacity)
        self.state = np.zeros(capacity, dtype=np.int8)
        self.vectors = {name: np.full((capacity, 3), np.nan) for name in VECTOR_COLUMNS}
        self.scalars = {name: np.full(capacity, np.nan) for name in SCALAR_COLUMNS}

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
        hand_z: float = float("nan"),
    ) -> None:
        i = self.n
        if i >= self.t.shape[0]:
            self._grow()
        self.t[i] = t
        self.state[i] = state
        vec = self.vectors
        vec["p_d"][i] = p_d
        vec["p"][i] = p
        vec["v"][i] = v
        vec["q"][i] = q
        vec["dq"][i] = dq
        vec["tau"][i] = tau
        if hand is not None:
            vec["hand"][i] = hand
        sc = self.scalars
        sc["z_d"][i] = z_d
        sc["z"][i] = z
        sc["hand_z"][i] = hand_z
        sc["pitch"][i] = pitch
        self.n = i + 1

    def _grow(self) -> None:
        size = max(1, self.t.shape[0]) * 2
        self.t = np.resize(self.t, size)
        self.state = np.resize(self.state, size)
        for name, arr in self.vectors.items():
            grown = np.full((size, 3), np.nan)
            grown[: arr.shape[0]] = arr
            self.vectors[name] = grown
        for name, arr in self.scalars.items():
            grown = np.full(size, np.nan)
            grown[: arr.shape[0]] = arr
            self.scalars[name] = grown

    def recording(self, grasp_s: float | None, meta: dict | None = None) -> Recording:
        n = self.n
        return Recording(
            t=self.t[:n].copy(),
            state=self.state[:n].copy(),
            **{k: v[:n].copy() for k, v in self.vectors.items()},
            **{k: v[:n].copy() for k, v in self.scalars.items()},
            grasp_s=grasp_s,
            rate_hz=self.rate_hz,
            meta=dict(meta or {}),
        )
