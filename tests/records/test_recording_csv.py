"""The recording CSV: the one writer, and the one reader that does not depend on column order."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from quadshake_cli.analysis.handshake_metrics import read_recording as metrics_reader
from quadshake_cli.records.recording import (
    COLUMNS,
    STATES,
    Recording,
    read_recording,
    state_window,
    write_recording,
)


def toy_recording(n_wait: int = 5, n_shake: int = 4, n_return: int = 3) -> Recording:
    n = n_wait + n_shake + n_return
    rng = np.random.default_rng(7)
    vec = lambda: rng.standard_normal((n, 3))  # noqa: E731
    return Recording(
        t=np.arange(n) / 1000.0,
        state=np.repeat(np.arange(3, dtype=np.int8), [n_wait, n_shake, n_return]),
        p_d=vec(), p=vec(), v=vec(), q=vec(), dq=vec(), tau=vec(),
        hand=np.full((n, 3), np.nan),
        z_d=rng.standard_normal(n), z=rng.standard_normal(n),
        hand_z=np.full(n, np.nan), pitch=np.full(n, 0.9),
    )  # fmt: skip


def test_the_writer_writes_the_header_and_one_row_per_sample(tmp_path):
    rec = toy_recording()
    path = tmp_path / "h.csv"
    write_recording(path, rec)
    lines = path.read_text().splitlines()
    assert lines[0] == ",".join(COLUMNS) and len(COLUMNS) == 27
    assert len(lines) == 1 + 12
    assert lines[6].split(",")[1] == "shaking" and lines[1].split(",")[1] == "waiting"
    assert lines[1].split(",")[0] == "0" and lines[2].split(",")[0] == "0.001"
    assert not list(tmp_path.glob(".*.tmp"))  # the temp file was renamed into place
    back = Recording.from_frame(pd.read_csv(path))
    np.testing.assert_allclose(back.tau, rec.tau, rtol=1e-6)
    assert back.grasp_s == 0.005  # the first shaking sample


def test_the_reader_keeps_the_shaking_rows_whatever_the_column_order(tmp_path):
    """The old reader searched the raw bytes for ',shaking,' and windowed only when ``state`` was
    an inner column: with ``state`` first the window was lost. The state column is found by name."""
    frame = toy_recording().to_frame()
    columns = ["state", *[c for c in COLUMNS if c != "state"]]
    permuted = tmp_path / "permuted.csv"
    frame[columns].to_csv(permuted, index=False, float_format="%.7g")
    last = tmp_path / "last.csv"
    frame[[*columns[1:], "state"]].to_csv(last, index=False, float_format="%.7g")
    for path in (permuted, last):
        got = read_recording(path, ("t_s", "state", "z_m"))
        assert list(got["state"]) == ["shaking"] * 4
        np.testing.assert_allclose(got["t_s"], [0.005, 0.006, 0.007, 0.008])
        assert list(metrics_reader(path)["state"]) == ["shaking"] * 4


def test_the_window_spans_first_to_last_row_in_the_state(tmp_path):
    rec = toy_recording()
    rec.state[2] = STATES.index("shaking")  # an isolated sample before the shake
    path = tmp_path / "h.csv"
    write_recording(path, rec)
    raw = path.read_bytes()
    start, stop = state_window(raw, "shaking")
    rows = raw[start:stop].decode().splitlines()
    assert len(rows) == 7  # rows 2..8: the isolated one, two waiting in between, the shake
    assert [r.split(",")[1] for r in rows].count("shaking") == 5
    assert state_window(raw, "absent") is None
    assert len(read_recording(path, window=None)) == 12


def test_a_file_without_the_state_is_read_whole(tmp_path):
    path = tmp_path / "h.csv"
    path.write_text("t_s,z_m\n0,1\n0.001,2\n")
    assert state_window(path.read_bytes(), "shaking") is None
    assert list(read_recording(path)["z_m"]) == [1, 2]


def test_a_real_time_recording_keeps_the_robot_tick_and_the_host_clock(tmp_path):
    """A go1 recording's rows end with the measured clocks: the robot's u32 tick exactly (a 7-digit
    float would round 4 000 123 456 ms to 4 000 123 000) and the host's clock to the µs."""
    rec = toy_recording()
    n = len(rec)
    ticks = 4_000_123_456 + np.arange(n)
    rec.clock = np.column_stack([ticks, 3600.0 + 0.0011 * np.arange(n)])
    path = tmp_path / "go1.csv"
    write_recording(path, rec)
    header = path.read_text().splitlines()[0].split(",")
    assert header == [*COLUMNS, "robot_tick_ms", "host_s"]
    frame = read_recording(path, window=None)
    assert frame["robot_tick_ms"].tolist() == ticks.tolist()
    assert frame["host_s"].tolist() == pytest.approx(
        (3600.0 + 0.0011 * np.arange(n)).tolist(), abs=5e-7
    )
    back = Recording.from_frame(pd.read_csv(path))
    assert back.clock is not None and back.clock[-1, 0] == ticks[-1]
    # a recording without clocks (the simulator's) is written as before: COLUMNS only
    write_recording(tmp_path / "sim.csv", toy_recording())
    assert (tmp_path / "sim.csv").read_text().splitlines()[0] == ",".join(COLUMNS)
    assert Recording.from_frame(pd.read_csv(tmp_path / "sim.csv")).clock is None
