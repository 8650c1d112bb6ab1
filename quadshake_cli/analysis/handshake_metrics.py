"""Every metric of one performed handshake, from its Recording CSV (one row per 1 kHz step).

Columns used (see quadshake_cli.records.recording, docs/records.md): ``state`` (waiting / shaking / returning), ``z_d_m``
(commanded foot height on the shake axis, m), ``z_m`` (measured, m), ``hand_z_m`` (the hand's own
motion, m, NaN where unknown), ``tau_*_nm`` (joint torques, N·m), ``dq_*_radps`` (joint rates, rad/s).
Metrics are computed over the ``shaking`` window only.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from quadshake_cli.analysis import metrics as m
from quadshake_cli.records import recording as recording_format
from quadshake_cli.records.recording import VECTOR_COLUMNS

TORQUE_COLUMNS = VECTOR_COLUMNS["tau"]
RATE_COLUMNS = VECTOR_COLUMNS["dq"]
USED_COLUMNS = ("t_s", "state", "z_d_m", "z_m", "hand_z_m", *TORQUE_COLUMNS, *RATE_COLUMNS)
PASSIVE_PEAK_TO_PEAK_M = 1e-4  # a commanded trajectory that moves less than this is passive

METRIC_KEYS = (
    "shaking_s",
    "is_passive_measured",
    "amplitude_intended_m",
    "amplitude_measured_m",
    "frequency_intended_hz",
    "frequency_measured_hz",
    "frequency_zc_intended_hz",
    "frequency_zc_measured_hz",
    "frequency_flag",
    "amplitude_error_pct",
    "amplitude_error_signed_pct",
    "frequency_error_pct",
    "frequency_error_signed_pct",
    "dtw_m",
    "dtw_path_length",
    "dtw_mean_m",
    "plv",
    "plv_phase_rad",
    "plv_source",
    "plv_hand",
    "plv_hand_phase_rad",
    "hand_amplitude_m",
    "hand_frequency_hz",
    "mean_abs_torque_nm",
    "abs_mean_torque_nm",
    "mean_abs_power_w",
)


class RecordingError(ValueError):
    """A recording cannot be analysed (missing columns, no shaking window, bad values)."""


def preload() -> None:
    """Import what the metrics import lazily (pandas, scipy.signal: ~1.5 s), so that workers
    forked afterwards inherit them instead of each importing them again."""
    import pandas  # noqa: F401
    import scipy.signal  # noqa: F401


def read_recording(path: Path, window: str | None = "shaking"):
    """The columns of a Recording CSV that the metrics need, as a DataFrame (the records' one
    reader, `records.recording.read_recording`): window keeps only the rows from the first to the
    last one in this state (the metrics use no others); None keeps every row. RecordingError
    names a file that cannot be read."""
    import pandas as pd

    try:
        return recording_format.read_recording(path, USED_COLUMNS, window)
    except (OSError, ValueError, pd.errors.ParserError) as exc:
        raise RecordingError(f"{path}: cannot read recording CSV ({exc})") from exc


def sampling_rate(frame) -> float:
    """The sampling rate in Hz from the median step of ``t_s``."""
    if "t_s" not in frame.columns or len(frame) < 2:
        raise RecordingError("cannot infer the sampling rate: no t_s column or too few samples")
    step = float(np.median(np.diff(frame["t_s"].to_numpy(dtype=float))))
    if not step > 0:
        raise RecordingError("t_s does not increase: cannot infer the sampling rate")
    return 1.0 / step


def handshake_metrics(frame, fs: float = 1000.0, is_passive: bool | None = None) -> dict:
    """Every metric of one handshake from a Recording DataFrame sampled at ``fs`` Hz.

    is_passive: whether the handshake was passive (a = f = 0); None infers it from the commanded
    trajectory (peak-to-peak below 0.1 mm). Passive handshakes get NaN amplitude/frequency errors.
    Keys are METRIC_KEYS: amplitudes m, frequencies Hz, errors %, DTW m (and its path length in
    cells and D/|P| in m), PLV with ψ in rad of the commanded vs the measured foot (plv_source
    "foot", on every backend) and plv_hand / plv_hand_phase_rad of the commanded foot vs the hand's
    own motion (NaN where it is unknown, e.g. on a real Go1), torque N·m (mean_abs_torque_nm = Σ_j mean|τ_j|, abs_mean_torque_nm = Σ_j |mean τ_j|),
    power W. Raises RecordingError when the frame cannot be analysed.
    """
    optional = ("t_s", *RATE_COLUMNS)
    missing = [c for c in USED_COLUMNS if c not in frame.columns and c not in optional]
    if missing:
        raise RecordingError(f"missing columns: {', '.join(missing)}")
    shaking = (frame["state"] == "shaking").to_numpy()
    n = int(np.count_nonzero(shaking))
    if n < int(0.5 * fs) + 2:
        raise RecordingError(f"shaking window has {n} samples, need at least {int(0.5 * fs) + 2}")

    def window(*columns: str) -> np.ndarray:
        cols = [frame[c].to_numpy(dtype=float)[shaking] for c in columns]
        return cols[0] if len(cols) == 1 else np.column_stack(cols)

    z_d, z, hand = window("z_d_m"), window("z_m"), window("hand_z_m")
    tau = window(*TORQUE_COLUMNS)
    for name, arr in (("z_d_m", z_d), ("z_m", z), ("tau", tau)):
        if not np.all(np.isfinite(arr)):
            raise RecordingError(f"{name} has NaN or infinite values in the shaking window")
    inferred = float(np.ptp(z_d)) < PASSIVE_PEAK_TO_PEAK_M
    passive = inferred if is_passive is None else bool(is_passive)

    intended = m.oscillation(z_d, fs)
    measured = m.oscillation(z, fs)
    errors = m.handshake_errors(intended, measured, passive)
    cost, length = m.dtw_with_length(z_d, z)
    hand_known = bool(np.all(np.isfinite(hand)))
    # PLV from what a real robot measures too: the commanded vs the measured foot. The hand's own
    # motion (known in simulation only) gives plv_hand, a separate column.
    plv_value, psi = m.plv(z_d, z, fs)
    nan = float("nan")
    plv_hand, psi_hand = m.plv(z_d, hand, fs) if hand_known else (nan, nan)
    hand_osc = m.oscillation(hand, fs) if hand_known else None
    power = float("nan")
    if all(c in frame.columns for c in RATE_COLUMNS):
        dq = window(*RATE_COLUMNS)
        if np.all(np.isfinite(dq)):
            power = m.mean_abs_power(tau, dq)
    return {
        "shaking_s": n / fs,
        "is_passive_measured": inferred,
        "amplitude_intended_m": intended.amplitude_m,
        "amplitude_measured_m": measured.amplitude_m,
        "frequency_intended_hz": intended.frequency_hz,
        "frequency_measured_hz": measured.frequency_hz,
        "frequency_zc_intended_hz": intended.zero_crossing_hz,
        "frequency_zc_measured_hz": measured.zero_crossing_hz,
        "frequency_flag": (not passive) and (intended.disagrees or measured.disagrees),
        "amplitude_error_pct": errors.amplitude_pct,
        "amplitude_error_signed_pct": errors.amplitude_signed_pct,
        "frequency_error_pct": errors.frequency_pct,
        "frequency_error_signed_pct": errors.frequency_signed_pct,
        "dtw_m": cost,
        "dtw_path_length": length,
        "dtw_mean_m": cost / length,
        "plv": plv_value,
        "plv_phase_rad": psi,
        "plv_source": "foot",
        "plv_hand": plv_hand,
        "plv_hand_phase_rad": psi_hand,
        "hand_amplitude_m": hand_osc.amplitude_m if hand_osc else nan,
        "hand_frequency_hz": hand_osc.frequency_hz if hand_osc else nan,
        "mean_abs_torque_nm": m.mean_abs_torque(tau),
        "abs_mean_torque_nm": m.abs_mean_torque(tau),
        "mean_abs_power_w": power,
    }


def recording_metrics(path: Path, fs: float | None = None, is_passive: bool | None = None) -> dict:
    """handshake_metrics of the Recording CSV at ``path``; RecordingError names the file.

    fs: sampling rate in Hz; None infers it from the t_s column (rounded to 0.1 Hz).
    """
    frame = read_recording(path)
    try:
        rate = round(sampling_rate(frame), 1) if fs is None else fs
        return handshake_metrics(frame, rate, is_passive)
    except RecordingError as exc:
        raise RecordingError(f"{path}: {exc}") from exc
