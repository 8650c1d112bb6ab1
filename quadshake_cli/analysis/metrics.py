"""Per-handshake metrics, exactly as docs/specs/metrics.md defines them.

All signals are 1-D arrays sampled at ``fs`` Hz over the shaking window. Foot heights are metres,
torques N·m, frequencies Hz, phases rad, errors %.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from quadshake_cli.analysis.dtw import dtw, dtw_with_length

__all__ = [
    "Oscillation",
    "ParameterErrors",
    "amplitude",
    "dtw",
    "dtw_with_length",
    "frequency",
    "frequency_zero_crossings",
    "handshake_errors",
    "abs_mean_torque",
    "mean_abs_power",
    "mean_abs_torque",
    "oscillation",
    "plv",
    "relative_error",
]

FFT_POINTS = 2**16
FREQ_BAND_HZ = (0.5, 6.0)
HYSTERESIS = 0.3  # × std of the low-passed signal
FREQ_DISAGREE = 0.10  # FFT vs zero crossings, relative
PEAK_SEPARATION = 0.6  # × period
PLV_TRIM_S = 0.25
FLAT_M = 1e-9  # a signal whose detrended std is below this (m) does not oscillate


@dataclass(frozen=True)
class Oscillation:
    """What the amplitude/frequency estimators see in one signal.

    amplitude_m: â, half the mean peak-to-trough height of the low-passed signal (m);
    frequency_hz: f̂ from the interpolated spectral peak (Hz);
    zero_crossing_hz: the hysteresis zero-crossing cross-check (Hz, NaN if < 2 crossings);
    disagrees: the two frequency estimates differ by more than 10 %.
    """

    amplitude_m: float
    frequency_hz: float
    zero_crossing_hz: float
    disagrees: bool


@dataclass(frozen=True)
class ParameterErrors:
    """Amplitude and frequency errors of the measured vs intended motion, in %.

    Signed: positive when the measured motion is larger / faster than intended. Absolute: |signed|.
    NaN for passive handshakes (no intended oscillation).
    """

    amplitude_signed_pct: float
    amplitude_pct: float
    frequency_signed_pct: float
    frequency_pct: float


def _series(x: np.ndarray, name: str = "x") -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.ndim != 1 or arr.shape[0] < 8:
        raise ValueError(f"{name} must be a 1-D array of at least 8 samples, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or infinite values")
    return arr


def _detrend(x: np.ndarray) -> np.ndarray:
    """x minus its linear least-squares trend."""
    t = np.arange(x.shape[0], dtype=float)
    t -= t.mean()
    slope = float(t @ (x - x.mean())) / float(t @ t)
    return x - x.mean() - slope * t


@functools.lru_cache(maxsize=16)
def _band_transform(n: int, fs: float):
    """(transform, first bin, bin width Hz): the 0.5–6 Hz bins of an n-sample signal zero-padded
    to max(2¹⁶, next power of 2) points, plus one guard bin each side.

    A chirp-z (zoom) transform evaluates exactly those bins of the padded DFT, ~7× faster than the
    full 2¹⁶-point FFT; the two agree to ~1e-14 relative.
    """
    from scipy.signal import ZoomFFT

    n_fft = max(FFT_POINTS, 1 << int(math.ceil(math.log2(n))))
    df = fs / n_fft
    lo = max(1, int(math.ceil(FREQ_BAND_HZ[0] / df))) - 1
    hi = min(n_fft // 2 - 1, int(math.floor(FREQ_BAND_HZ[1] / df))) + 1
    zoom = ZoomFFT(n, [lo * df, hi * df], m=hi - lo + 1, fs=fs, endpoint=True)
    return zoom, lo, df


@functools.lru_cache(maxsize=16)
def _hann(n: int) -> np.ndarray:
    window = np.hanning(n)
    window.setflags(write=False)
    return window


def _spectral_peak(x: np.ndarray, fs: float) -> float:
    """Hann window, zero-pad to 2¹⁶, peak in 0.5–6 Hz, parabolic interpolation of log magnitude."""
    zoom, first, df = _band_transform(x.shape[0], float(fs))
    spectrum = np.abs(zoom(x * _hann(x.shape[0])))
    k = 1 + int(np.argmax(spectrum[1:-1]))  # guard bins excluded from the search
    if spectrum[k] <= 0.0:
        return float("nan")
    a, b, c = np.log(np.maximum(spectrum[k - 1 : k + 2], np.finfo(float).tiny))
    denom = a - 2.0 * b + c
    delta = 0.5 * (a - c) / denom if denom < 0 else 0.0
    return float((first + k + delta) * df)


def _butter2_lowpass(cutoff_hz: float, fs: float) -> np.ndarray:
    """2nd-order Butterworth low-pass as one SOS row (bilinear transform with pre-warping).

    The closed form of ``scipy.signal.butter(2, cutoff_hz, fs=fs, output="sos")``, without its
    0.7 ms of generic design work per call.
    """
    k = math.tan(math.pi * cutoff_hz / fs)
    norm = 1.0 / (1.0 + math.sqrt(2.0) * k + k * k)
    b0 = k * k * norm
    a1 = 2.0 * (k * k - 1.0) * norm
    a2 = (1.0 - math.sqrt(2.0) * k + k * k) * norm
    return np.array([[b0, 2.0 * b0, b0, 1.0, a1, a2]])


def _biquad_zi(sos: np.ndarray) -> np.ndarray:
    """Steady-state filter state for a unit step (what ``scipy.signal.sosfilt_zi`` returns)."""
    zi = np.empty((sos.shape[0], 2))
    scale = 1.0
    for s, (b0, b1, b2, _, a1, a2) in enumerate(sos):
        gain = (b0 + b1 + b2) / (1.0 + a1 + a2)
        zi[s] = scale * (b1 + b2 - (a1 + a2) * gain), scale * (b2 - a2 * gain)
        scale *= gain
    return zi


def _filtfilt(sos: np.ndarray, zi: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Zero-phase forward–backward filtering, as ``scipy.signal.sosfiltfilt`` with its defaults
    (odd extension of 3·(2·sections + 1) samples, steady-state initial conditions)."""
    from scipy.signal import sosfilt

    pad = 3 * (2 * sos.shape[0] + 1)
    if x.shape[0] <= pad:
        raise ValueError(f"signal of {x.shape[0]} samples is too short to filter")
    ext = np.concatenate((2 * x[0] - x[pad:0:-1], x, 2 * x[-1] - x[-2 : -pad - 2 : -1]))
    y, _ = sosfilt(sos, ext, zi=zi * ext[0])
    y, _ = sosfilt(sos, y[::-1], zi=zi * y[-1])
    return y[::-1][pad:-pad]


@functools.lru_cache(maxsize=8)
def _bandpass_design(fs: float) -> tuple[np.ndarray, np.ndarray]:
    """Order-2 Butterworth band-pass 0.5–6 Hz (SOS) and its zi, designed once per sampling rate."""
    from scipy.signal import butter

    sos = butter(2, FREQ_BAND_HZ, btype="bandpass", fs=fs, output="sos")
    return sos, _biquad_zi(sos)


def _bandpass(x: np.ndarray, fs: float) -> np.ndarray:
    sos, zi = _bandpass_design(float(fs))
    return _filtfilt(sos.copy(), zi, x)  # scipy's sosfilt wants a writable sos


def _lowpass(x: np.ndarray, fs: float, f0: float) -> np.ndarray:
    """Zero-phase 2nd-order Butterworth low-pass at clip(3·f₀, 8, 40) Hz."""
    f0 = f0 if np.isfinite(f0) else FREQ_BAND_HZ[1]
    cutoff = min(float(np.clip(3.0 * f0, 8.0, 40.0)), 0.45 * fs)
    sos = _butter2_lowpass(cutoff, fs)
    return _filtfilt(sos, _biquad_zi(sos), x)


def _zero_crossing_hz(x_lp: np.ndarray, fs: float) -> float:
    """Frequency from hysteresis zero crossings (threshold 0.3·std) of a zero-mean signal."""
    threshold = HYSTERESIS * float(np.std(x_lp))
    if threshold <= 0:
        return float("nan")
    level = np.zeros(x_lp.shape[0], dtype=np.int8)
    level[x_lp > threshold] = 1
    level[x_lp < -threshold] = -1
    idx = np.flatnonzero(level)
    if idx.shape[0] < 2:
        return float("nan")
    states = level[idx]
    change = np.flatnonzero(states[1:] != states[:-1]) + 1  # first sample of each new state
    times = idx[change] / fs
    rising = times[states[change] > 0]
    falling = times[states[change] < 0]
    periods, span = 0, 0.0
    for edges in (rising, falling):  # same-direction crossings are whole periods apart
        if edges.shape[0] >= 2:
            periods += edges.shape[0] - 1
            span += float(edges[-1] - edges[0])
    return periods / span if span > 0 else float("nan")


def oscillation(x: np.ndarray, fs: float) -> Oscillation:
    """Amplitude (m), frequency (Hz) and the zero-crossing cross-check of one signal."""
    x = _series(x)
    xd = _detrend(x)
    if float(np.std(xd)) < FLAT_M:
        return Oscillation(0.0, float("nan"), float("nan"), False)
    f_hat = _spectral_peak(xd, fs)
    x_lp = _lowpass(xd, fs, f_hat)
    f_zc = _zero_crossing_hz(x_lp, fs)
    disagrees = bool(
        np.isfinite(f_zc) and np.isfinite(f_hat) and abs(f_zc - f_hat) > FREQ_DISAGREE * f_hat
    ) or not np.isfinite(f_zc)
    return Oscillation(_peak_amplitude(x_lp, fs, f_hat), f_hat, f_zc, disagrees)


def _peak_amplitude(x_lp: np.ndarray, fs: float, f_hat: float) -> float:
    from scipy.signal import find_peaks

    if not np.isfinite(f_hat) or f_hat <= 0:
        return float("nan")
    distance = max(1, int(PEAK_SEPARATION * fs / f_hat))
    peaks, _ = find_peaks(x_lp, distance=distance)
    troughs, _ = find_peaks(-x_lp, distance=distance)
    if peaks.shape[0] == 0 or troughs.shape[0] == 0:
        return float("nan")
    return float(0.5 * (x_lp[peaks].mean() - x_lp[troughs].mean()))


def amplitude(x: np.ndarray, fs: float) -> float:
    """Average amplitude â in the unit of x (m): ½(mean of peaks − mean of troughs) after low-pass."""
    return oscillation(x, fs).amplitude_m


def frequency(x: np.ndarray, fs: float) -> float:
    """Dominant frequency f̂ in Hz (0.5–6 Hz), from the interpolated spectral peak."""
    return oscillation(x, fs).frequency_hz


def frequency_zero_crossings(x: np.ndarray, fs: float) -> float:
    """Cross-check frequency in Hz from hysteresis zero crossings of the low-passed signal."""
    return oscillation(x, fs).zero_crossing_hz


def relative_error(measured: float, intended: float) -> tuple[float, float]:
    """(signed, absolute) error of measured vs intended in %: 100·(measured − intended)/intended."""
    if not (np.isfinite(measured) and np.isfinite(intended)) or intended <= 0:
        return float("nan"), float("nan")
    signed = 100.0 * (measured - intended) / intended
    return signed, abs(signed)


def handshake_errors(
    intended: Oscillation, measured: Oscillation, is_passive: bool
) -> ParameterErrors:
    """Amplitude and frequency errors (%) of the measured foot vs the intended trajectory.

    Passive handshakes (a = f = 0) have no intended oscillation: every error is NaN.
    """
    if is_passive:
        nan = float("nan")
        return ParameterErrors(nan, nan, nan, nan)
    a_s, a_abs = relative_error(measured.amplitude_m, intended.amplitude_m)
    f_s, f_abs = relative_error(measured.frequency_hz, intended.frequency_hz)
    return ParameterErrors(a_s, a_abs, f_s, f_abs)


def plv(robot: np.ndarray, human: np.ndarray, fs: float) -> tuple[float, float]:
    """(PLV, ψ): phase locking value in [0, 1] and the mean relative phase ψ = arg⟨e^{i(φr−φh)}⟩ (rad).

    ψ > 0 means the human lags the robot. Detrend, zero-phase band-pass (order 2, 0.5–6 Hz),
    Hilbert phase, 0.25 s trimmed from each end. (NaN, NaN) if either signal does not move.
    """
    from scipy.signal import hilbert

    robot, human = _series(robot, "robot"), _series(human, "human")
    if robot.shape != human.shape:
        raise ValueError(f"robot and human lengths differ: {robot.shape[0]} vs {human.shape[0]}")
    trim = int(round(PLV_TRIM_S * fs))
    if robot.shape[0] <= 2 * trim + 1:
        raise ValueError(f"signals of {robot.shape[0]} samples are too short for PLV at {fs:g} Hz")
    r, h = _detrend(robot), _detrend(human)
    if float(np.std(r)) < FLAT_M or float(np.std(h)) < FLAT_M:
        return float("nan"), float("nan")
    sl = slice(trim, robot.shape[0] - trim)
    za = hilbert(_bandpass(r, fs))[sl]
    zb = hilbert(_bandpass(h, fs))[sl]
    # e^{i(φr − φh)} as the unit phasor of za·conj(zb): no angle() and exp() per sample
    product = za * np.conj(zb)
    magnitude = np.abs(product)
    if not np.all(magnitude > 0):  # a sample with no analytic amplitude has no phase
        return float("nan"), float("nan")
    mean = np.mean(product / magnitude)
    return float(np.abs(mean)), float(np.angle(mean))


def _torque_matrix(tau: np.ndarray) -> np.ndarray:
    tau = np.asarray(tau, dtype=float)
    if tau.ndim == 1:
        tau = tau[:, None]
    if tau.ndim != 2 or tau.shape[0] == 0:
        raise ValueError(f"tau must be (n_samples, n_joints), got shape {tau.shape}")
    return tau


def mean_abs_torque(tau: np.ndarray) -> float:
    """τ̄ = Σ over joints of mean_t |τ_j(t)|, in N·m (docs/specs/metrics.md; Table III's "Mean
    torque"): the effort, an oscillating torque counts. tau is (n_samples, n_joints) or (n,)."""
    return float(np.sum(np.mean(np.abs(_torque_matrix(tau)), axis=0)))


def abs_mean_torque(tau: np.ndarray) -> float:
    """Σ over joints of |mean_t τ_j(t)|, in N·m: the paper's literal words ("summing the absolute
    mean torque of each of the three motors"). An oscillation about the holding torque cancels in
    the mean, so this is ≤ mean_abs_torque and mostly measures the static load (docs/paper.md)."""
    return float(np.sum(np.abs(np.mean(_torque_matrix(tau), axis=0))))


def mean_abs_power(tau: np.ndarray, dq: np.ndarray) -> float:
    """Σ over joints of mean_t |τ_j·q̇_j| in W (mechanical power; the paper's Fig. 8 "power").

    Not defined in docs/specs/metrics.md; an addition, reported beside the torque.
    """
    tau, dq = np.asarray(tau, dtype=float), np.asarray(dq, dtype=float)
    if tau.shape != dq.shape:
        raise ValueError(f"tau {tau.shape} and dq {dq.shape} differ in shape")
    return mean_abs_torque(tau * dq)
