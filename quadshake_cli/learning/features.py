"""Handshake parameters → normalized features Φ and back.

Amplitude is scaled over [0, a_max] cm and frequency over [0, f_max] Hz (the protocol's upper bounds,
10 cm and 3.5 Hz in the paper) so that passive handshakes (a = f = 0) map to valid features 0;
stiffness is scaled over the protocol's range [k_min, k_max] N/m. Active handshakes therefore have
features in [a_min/a_max, 1] × [f_min/f_max, 1] × [0, 1].
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from quadshake_cli.handshake.params import Handshake, ParameterRanges

PARAMETER_NAMES = ("amplitude_cm", "frequency_hz", "stiffness")
PARAMETER_UNITS = ("cm", "Hz", "N/m")


def feature_scale(ranges: ParameterRanges) -> tuple[np.ndarray, np.ndarray]:
    """Offsets and spans (physical units) with Φ = (x − offset) / span, each of shape (3,)."""
    offset = np.array([0.0, 0.0, ranges.stiffness.low])
    span = np.array([ranges.amplitude_cm.high, ranges.frequency_hz.high, ranges.stiffness.span])
    if np.any(span <= 0):
        raise ValueError(f"parameter ranges give a zero feature span: {span}")
    return offset, span


def as_parameters(x: Handshake | Sequence[Handshake] | np.ndarray | Sequence[float]) -> np.ndarray:
    """A Handshake, a sequence of them, or an array (..., 3) of (amplitude_cm, frequency_hz,
    stiffness) → a float array (..., 3) in physical units."""
    if isinstance(x, Handshake):
        return np.array([x.amplitude_cm, x.frequency_hz, x.stiffness], dtype=float)
    if isinstance(x, Sequence) and len(x) > 0 and isinstance(x[0], Handshake):
        return np.array([[h.amplitude_cm, h.frequency_hz, h.stiffness] for h in x], dtype=float)
    arr = np.asarray(x, dtype=float)
    if arr.shape[-1:] != (3,):
        raise ValueError(f"expected parameters of shape (..., 3), got {arr.shape}")
    return arr


def features(
    x: Handshake | Sequence[Handshake] | np.ndarray | Sequence[float], ranges: ParameterRanges
) -> np.ndarray:
    """Normalized features Φ (dimensionless) of a handshake (→ (3,)) or of an (n, 3) parameter array
    with columns amplitude_cm, frequency_hz, stiffness (→ (n, 3))."""
    offset, span = feature_scale(ranges)
    return (as_parameters(x) - offset) / span


def parameters(phi: np.ndarray | Sequence[float], ranges: ParameterRanges) -> np.ndarray:
    """The inverse of `features`: Φ (..., 3) → (amplitude_cm, frequency_hz, stiffness) (..., 3)."""
    offset, span = feature_scale(ranges)
    return np.asarray(phi, dtype=float) * span + offset


def handshake_from_features(
    phi: np.ndarray | Sequence[float], ranges: ParameterRanges, duration_s: float | None = None
) -> Handshake:
    """The Handshake whose features are Φ (3,); duration in s defaults to the protocol's."""
    a, f, k = (float(v) for v in parameters(phi, ranges))
    return Handshake(a, f, k, ranges.duration_s if duration_s is None else duration_s)
