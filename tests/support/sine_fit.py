"""A least-squares sine fit: the amplitude and frequency a tracking test reads off a trajectory.

The study's own estimators (quadshake_cli.analysis.metrics) are the reference for reports; this one
is the probe's method (docs/specs/pybullet-notes.md), used by the simulator's tests.
"""

from __future__ import annotations

import math

import numpy as np


def sine_fit(x: np.ndarray, fs_hz: float, f_min_hz: float = 0.5, f_max_hz: float = 6.0):
    """Least-squares fit of a sine plus a linear trend to x: (amplitude, frequency Hz).

    The frequency is the peak of a zero-padded Hann spectrum in [f_min, f_max], refined by a
    golden-section search on the least-squares residual; the amplitude is that of the best sine.
    Returns (0, nan) for a signal without motion.
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[0]
    if n < 8 or not np.all(np.isfinite(x)):
        return 0.0, math.nan
    t = np.arange(n) / fs_hz
    x = x - x.mean()
    detrended = x - np.polyval(np.polyfit(t, x, 1), t)
    if float(np.ptp(detrended)) < 1e-6:
        return 0.0, math.nan
    spectrum = np.abs(np.fft.rfft(detrended * np.hanning(n), 1 << 16))
    freqs = np.fft.rfftfreq(1 << 16, 1.0 / fs_hz)
    band = (freqs >= f_min_hz) & (freqs <= f_max_hz)
    f0 = float(freqs[band][np.argmax(spectrum[band])])

    def fit(f: float) -> tuple[float, float]:
        w = 2 * np.pi * f * t
        basis = np.column_stack([np.sin(w), np.cos(w), np.ones(n), t])
        coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
        resid = float(np.sum((x - basis @ coef) ** 2))
        return resid, float(math.hypot(coef[0], coef[1]))

    lo, hi = max(f_min_hz, f0 - 0.1), min(f_max_hz, f0 + 0.1)
    g = (math.sqrt(5) - 1) / 2
    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    fa, fb = fit(a)[0], fit(b)[0]
    for _ in range(30):
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - g * (hi - lo)
            fa = fit(a)[0]
        else:
            lo, a, fa = a, b, fb
            b = lo + g * (hi - lo)
            fb = fit(b)[0]
    f = (lo + hi) / 2
    return fit(f)[1], f
