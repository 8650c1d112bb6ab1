"""`Recording`: the 1 kHz time series of one performed handshake, and its CSV form.

Frames and units: positions are metres in the FR leg frame (origin at the hip-roll joint, axes parallel
to the trunk), velocities m/s, joint angles rad, joint rates rad/s, torques N·m, time s. The shake axis is
the world vertical seen in the leg frame, (−sin θ, 0, cos θ) for the body pitch θ; ``z_d_m`` / ``z_m`` /
``hand_z_m`` are the commanded foot, measured foot and the hand's own motion projected on it, relative to
the nominal paw position. Hand columns are NaN where the hand is not known (a real robot).

A CSV is read back in one line: ``pandas.read_csv(path)``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

STATES = ("waiting", "shaking", "returning")

VECTOR_COLUMNS: dict[str, tuple[str, ...]] = {
    "p_d": ("pd_x_m", "pd_y_m", "pd_z_m"),
    "p": ("p_x_m", "p_y_m", "p_z_m"),
    "v": ("v_x_mps", "v_y_mps", "v_z_mps"),
    "q": ("q_hip_rad", "q_thigh_rad", "q_calf_rad"),
    "dq": ("dq_hip_radps", "dq_thigh_radps", "dq_calf_radps"),
    "tau": ("tau_hip_nm", "tau_thigh_nm", "tau_calf_nm"),
    "hand": ("hand_x_m", "hand_y_m", "hand_z_m_leg"),
}
SCALAR_COLUMNS = ("t_s", "z_d_m", "z_m", "hand_z_m", "pitch_rad")
COLUMNS = (
    "t_s",
    "state",
    *(c for cols in VECTOR_COLUMNS.values() for c in cols),
    "z_d_m",
    "z_m",
    "hand_z_m",
    "pitch_rad",
)


@dataclass
class Recording:
    """One handshake sampled at ``rate_hz``: every array has one row per control step.

    t: s since the robot started waiting for the grasp; state: index into STATES per step;
    p_d, p, v, q, dq, tau, hand: (n, 3) arrays; z_d, z, hand_z, pitch: (n,) arrays;
    grasp_s: time of grasp detection (s, on the same clock as t), None if none was detected.
    """

    t: np.ndarray
    state: np.ndarray
    p_d: np.ndarray
    p: np.ndarray
    v: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    tau: np.ndarray
    hand: np.ndarray
    z_d: np.ndarray
    z: np.ndarray
    hand_z: np.ndarray
    pitch: np.ndarray
    grasp_s: float | None = None
    rate_hz: float = 1000.0
    meta: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def window(self, state: str = "shaking") -> np.ndarray:
        """Boolean mask of the samples taken in ``state``."""
        return self.state == STATES.index(state)

    @property
    def shaking_s(self) -> float:
        return float(np.count_nonzero(self.window("shaking")) / self.rate_hz)

    def to_frame(self):
        """The recording as a pandas DataFrame with the CSV's columns."""
        import pandas as pd

        data: dict[str, np.ndarray] = {"t_s": self.t, "state": np.asarray(STATES)[self.state]}
        for name, cols in VECTOR_COLUMNS.items():
            values = getattr(self, name)
            for i, col in enumerate(cols):
                data[col] = values[:, i]
        data.update(z_d_m=self.z_d, z_m=self.z, hand_z_m=self.hand_z, pitch_rad=self.pitch)
        return pd.DataFrame(data, columns=list(COLUMNS))

    def csv_text(self) -> str:
        """The CSV: a header of COLUMNS, then one row per sample (floats to 7 significant digits)."""
        columns = [self.t]
        for name in VECTOR_COLUMNS:
            values = getattr(self, name)
            columns += [values[:, 0], values[:, 1], values[:, 2]]
        columns += [self.z_d, self.z, self.hand_z, self.pitch]
        table = np.column_stack(columns).tolist()
        states = np.asarray(STATES)[self.state].tolist()
        row = "%.7g,%s," + ",".join(["%.7g"] * (len(COLUMNS) - 2))
        lines = [",".join(COLUMNS)]
        lines += [row % (r[0], state, *r[1:]) for r, state in zip(table, states, strict=True)]
        return "\n".join(lines) + "\n"

    def save_csv(self, path: Path) -> None:
        """Write atomically: temp file, fsync, rename; a crash leaves the old file or the new one."""
        path = Path(path)
        tmp = path.with_name(f".{path.name}.tmp")
        with open(tmp, "w", newline="") as fh:
            fh.write(self.csv_text())
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)

    @classmethod
    def from_frame(cls, frame, rate_hz: float = 1000.0, grasp_s: float | None = None) -> Recording:
        missing = [c for c in COLUMNS if c not in frame.columns]
        if missing:
            raise ValueError(f"missing columns {', '.join(missing)}")
        state = np.array([STATES.index(s) for s in frame["state"]], dtype=np.int8)
        if grasp_s is None and np.any(state == 1):
            grasp_s = float(frame["t_s"].to_numpy()[np.argmax(state == 1)])
        vectors = {n: frame[list(c)].to_numpy(dtype=float) for n, c in VECTOR_COLUMNS.items()}
        return cls(
            t=frame["t_s"].to_numpy(dtype=float),
            state=state,
            z_d=frame["z_d_m"].to_numpy(dtype=float),
            z=frame["z_m"].to_numpy(dtype=float),
            hand_z=frame["hand_z_m"].to_numpy(dtype=float),
            pitch=frame["pitch_rad"].to_numpy(dtype=float),
            grasp_s=grasp_s,
            rate_hz=rate_hz,
            **vectors,
        )

    @classmethod
    def load_csv(cls, path: Path, rate_hz: float = 1000.0) -> Recording:
        import pandas as pd

        return cls.from_frame(pd.read_csv(path), rate_hz=rate_hz)


class RecordingBuffer:
    """Preallocated storage a control loop fills one step at a time (no per-step allocation)."""

    def __init__(self, capacity: int, rate_hz: float = 1000.0) -> None:
        self.rate_hz = rate_hz
        self.n = 0
        self.t = np.zeros(capacity)
        self.state = np.zeros(capacity, dtype=np.int8)
        self.vectors = {name: np.full((capacity, 3), np.nan) for name in VECTOR_COLUMNS}
        self.scalars = {name: np.full(capacity, np.nan) for name in ("z_d", "z", "hand_z", "pitch")}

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
