"""The handshake recording: its CSV columns, units and state labels, the one writer, the one reader.

`Recording` is the 1 kHz time series of one performed handshake. Frames and units: positions are
metres in the FR leg frame (origin at the hip-roll joint, axes parallel to the trunk), velocities
m/s, joint angles rad, joint rates rad/s, torques N·m, time s. The shake axis is the world
vertical seen in the leg frame, (−sin θ, 0, cos θ) for the body pitch θ; ``z_d_m`` / ``z_m`` /
``hand_z_m`` are the commanded foot, measured foot and the hand's own motion projected on it,
relative to the nominal paw position. Hand columns are NaN where the hand is not known (a real
robot). The CSV: a header of COLUMNS, then one row per sample, floats to 7 significant digits,
NaN as ``nan``; ``pandas.read_csv(path)`` reads it back. A recording of a real-time backend (go1)
ends each row with CLOCK_COLUMNS: the robot's ``LowState.tick`` (ms, an integer) of the state the
row was computed from, and the host's monotonic clock then (s since the control loop started, to
the µs, the clock of the raw log's ``host_s``); ``t_s`` itself counts control periods of robot time.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from quadshake_cli.records.atomic import atomic_write_bytes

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
#: Recording attribute → its column, for the per-sample scalars
SCALAR_COLUMNS = {"z_d": "z_d_m", "z": "z_m", "hand_z": "hand_z_m", "pitch": "pitch_rad"}
COLUMNS = (
    "t_s",
    "state",
    *(c for cols in VECTOR_COLUMNS.values() for c in cols),
    *SCALAR_COLUMNS.values(),
)
HAND_COLUMNS = VECTOR_COLUMNS["hand"]
#: optional, last: the measured clocks of a real-time backend (see the module)
CLOCK_COLUMNS = ("robot_tick_ms", "host_s")


@dataclass
class Recording:
    """One handshake sampled at ``rate_hz``: every array has one row per control step.

    t: s since the robot started waiting for the grasp; state: index into STATES per step;
    p_d, p, v, q, dq, tau, hand: (n, 3) arrays; z_d, z, hand_z, pitch: (n,) arrays;
    grasp_s: time of grasp detection (s, on the same clock as t), None if none was detected;
    clock: None, or (n, 2) per step: the robot's tick (ms) and the host's clock (s), CLOCK_COLUMNS.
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
    clock: np.ndarray | None = None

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
        data.update({col: getattr(self, name) for name, col in SCALAR_COLUMNS.items()})
        columns = list(COLUMNS)
        if self.clock is not None:
            data.update({col: self.clock[:, i] for i, col in enumerate(CLOCK_COLUMNS)})
            columns += CLOCK_COLUMNS
        return pd.DataFrame(data, columns=columns)

    def csv_text(self) -> str:
        """The CSV (see the module): a header of COLUMNS, then one row per sample."""
        columns = [self.t]
        for name in VECTOR_COLUMNS:
            values = getattr(self, name)
            columns += [values[:, 0], values[:, 1], values[:, 2]]
        columns += [getattr(self, name) for name in SCALAR_COLUMNS]
        header, row = list(COLUMNS), "%.7g,%s," + ",".join(["%.7g"] * (len(COLUMNS) - 2))
        if self.clock is not None:  # the tick exactly (u32 ms), the host clock to the µs
            columns += [self.clock[:, 0], self.clock[:, 1]]
            header, row = header + list(CLOCK_COLUMNS), row + ",%d,%.6f"
        table = np.column_stack(columns).tolist()
        states = np.asarray(STATES)[self.state].tolist()
        lines = [",".join(header)]
        lines += [row % (r[0], state, *r[1:]) for r, state in zip(table, states, strict=True)]
        return "\n".join(lines) + "\n"

    def save_csv(self, path: Path) -> None:
        """`write_recording` to ``path``."""
        write_recording(path, self)

    @classmethod
    def from_frame(cls, frame, rate_hz: float = 1000.0, grasp_s: float | None = None) -> Recording:
        """A Recording from a DataFrame with every column of COLUMNS (ValueError names the
        missing ones); grasp_s None: the time of the first shaking sample, if any."""
        missing = [c for c in COLUMNS if c not in frame.columns]
        if missing:
            raise ValueError(f"missing columns {', '.join(missing)}")
        state = np.array([STATES.index(s) for s in frame["state"]], dtype=np.int8)
        if grasp_s is None and np.any(state == 1):
            grasp_s = float(frame["t_s"].to_numpy()[np.argmax(state == 1)])
        vectors = {n: frame[list(c)].to_numpy(dtype=float) for n, c in VECTOR_COLUMNS.items()}
        scalars = {n: frame[c].to_numpy(dtype=float) for n, c in SCALAR_COLUMNS.items()}
        has_clock = all(c in frame.columns for c in CLOCK_COLUMNS)
        return cls(
            clock=frame[list(CLOCK_COLUMNS)].to_numpy(dtype=float) if has_clock else None,
            t=frame["t_s"].to_numpy(dtype=float),
            state=state,
            grasp_s=grasp_s,
            rate_hz=rate_hz,
            **vectors,
            **scalars,
        )

    @classmethod
    def load_csv(cls, path: Path, rate_hz: float = 1000.0) -> Recording:
        import pandas as pd

        return cls.from_frame(pd.read_csv(path), rate_hz=rate_hz)


def write_recording(path: Path, recording: Recording) -> None:
    """The one writer of a recording CSV: atomically and durably (records.atomic)."""
    atomic_write_bytes(Path(path), recording.csv_text().encode("ascii"))


def state_window(raw: bytes, state: str) -> tuple[int, int] | None:
    """Byte offsets [start, stop) in a recording CSV's bytes of the rows from the first to the
    last one whose ``state`` field is ``state``; None if none is (or there is no state column).

    The state column is found by name in the header, and a match of the label counts only where
    it is that field of its row (the commas before it on its line are counted), so this depends
    on no column order; the searches run in C (bytes.find), a small part of parsing the rows."""
    header_end = raw.find(b"\n") + 1
    if header_end == 0:
        return None
    header = raw[: header_end - 1].decode("utf-8", "replace").strip().split(",")
    if "state" not in header:
        return None
    k = header.index("state")
    label = state.encode("ascii")
    first = _state_field(raw, label, k, header_end, forward=True)
    if first is None:
        return None
    last = _state_field(raw, label, k, header_end, forward=False)
    stop = raw.find(b"\n", last)
    return first, len(raw) if stop < 0 else stop + 1


def _state_field(raw: bytes, label: bytes, k: int, body: int, forward: bool) -> int | None:
    """The start of the first (forward) or last row after offset ``body`` whose field ``k`` is
    exactly ``label``; None if there is none."""
    lo, hi = body, len(raw)
    while True:
        at = raw.find(label, lo, hi) if forward else raw.rfind(label, lo, hi)
        if at < 0:
            return None
        row = raw.rfind(b"\n", 0, at) + 1
        end = at + len(label)
        whole = (at == row or raw[at - 1] == 44) and (end == len(raw) or raw[end] in b",\r\n")
        if whole and row >= body and raw.count(b",", row, at) == k:
            return row
        if forward:
            lo = at + 1
        else:
            hi = end - 1


def read_recording(
    path: Path, columns: tuple[str, ...] | None = None, window: str | None = "shaking"
):
    """The one reader: the CSV at ``path`` as a DataFrame of ``columns`` (None: all of them).

    window: keep only the rows from the first to the last one in this state (`state_window`);
    None keeps every row. Parsing is what costs (~1 µs per row even for one column), and a
    simulated handshake spends over half its rows waiting for the grasp, so the window halves it.
    Raises OSError, ValueError or pandas' ParserError for a file that cannot be read."""
    import io

    import pandas as pd

    raw = Path(path).read_bytes()
    header_end = raw.find(b"\n") + 1
    header = raw[:header_end].decode("utf-8", "replace").strip().split(",")
    wanted = header if columns is None else [c for c in header if c in columns]
    body = raw[header_end:] if header_end else b""
    if window is not None:
        span = state_window(raw, window)
        if span is not None:
            body = raw[span[0] : span[1]]
    return pd.read_csv(io.BytesIO(raw[:header_end] + body), usecols=wanted, engine="c")
