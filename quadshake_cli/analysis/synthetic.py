"""Synthetic Recording frames with known answers, for tests, benchmarks and pipeline dry runs.

A kinematic toy, not a simulation: the intended trajectory is the handshake's sinusoid, the hand moves
as its own sinusoid, and the measured foot is the stiffness-weighted mix of both plus sensor noise.
Data made here is synthetic and must never be mistaken for a subject's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadshake_cli.records.recording import COLUMNS, HAND_COLUMNS, STATES

HAND_STIFFNESS = 150.0  # N/m, the toy hand's pull on the foot
JOINT_GAINS = (0.05, 0.35, 0.25)  # m: torque per N of foot force, hip / thigh / calf
GRAVITY_NM = (0.3, 1.2, -0.8)  # N·m held while waiting


@dataclass(frozen=True)
class ToyHand:
    """The person's own motion: amplitude (m), frequency (Hz) and lag behind the robot (rad)."""

    amplitude_m: float
    frequency_hz: float
    lag_rad: float = 0.0


def synthetic_frame(
    amplitude_cm: float,
    frequency_hz: float,
    stiffness: float,
    hand: ToyHand | None,
    rng: np.random.Generator,
    *,
    fs: float = 1000.0,
    shake_s: float = 3.0,
    wait_s: float = 0.4,
    return_s: float = 0.4,
    noise_m: float = 2e-4,
    hand_known: bool = True,
):
    """A DataFrame with the Recording CSV columns for one toy handshake.

    amplitude_cm, frequency_hz, stiffness (N/m): the robot's parameters (0, 0, k for passive);
    hand: the person's motion (None: the hand holds still); noise_m: sensor noise std (m);
    hand_known: False leaves the hand columns NaN, as on a real robot.
    """
    import pandas as pd

    n_wait, n_shake, n_ret = (int(round(s * fs)) for s in (wait_s, shake_s, return_s))
    n = n_wait + n_shake + n_ret
    t = np.arange(n) / fs
    ts = np.arange(n_shake) / fs
    state = np.repeat([0, 1, 2], [n_wait, n_shake, n_ret])
    z_d = np.zeros(n)
    z_d[n_wait : n_wait + n_shake] = amplitude_cm / 100.0 * np.sin(2 * np.pi * frequency_hz * ts)
    hand_z = np.zeros(n)
    if hand is not None:
        phase = 2 * np.pi * hand.frequency_hz * ts - hand.lag_rad
        hand_z[n_wait : n_wait + n_shake] = hand.amplitude_m * np.sin(phase)
    weight = stiffness / (stiffness + HAND_STIFFNESS)
    z = weight * z_d + (1.0 - weight) * hand_z + noise_m * rng.standard_normal(n)
    force = stiffness * (z_d - z)  # N along the shake axis
    tau = np.outer(force, JOINT_GAINS) + np.asarray(GRAVITY_NM) + 0.02 * rng.standard_normal((n, 3))
    dz = np.gradient(z, 1.0 / fs)
    dq = np.outer(dz, (0.5, 4.0, -6.0))
    pitch = np.full(n, 0.9)
    data = {c: np.zeros(n) for c in COLUMNS}
    data.update(
        t_s=t,
        state=np.asarray(STATES)[state],
        pd_z_m=z_d,
        p_z_m=z,
        v_z_mps=dz,
        tau_hip_nm=tau[:, 0],
        tau_thigh_nm=tau[:, 1],
        tau_calf_nm=tau[:, 2],
        dq_hip_radps=dq[:, 0],
        dq_thigh_radps=dq[:, 1],
        dq_calf_radps=dq[:, 2],
        z_d_m=z_d,
        z_m=z,
        hand_z_m=hand_z if hand_known else np.full(n, np.nan),
        pitch_rad=pitch,
    )
    if not hand_known:
        for col in HAND_COLUMNS:
            data[col] = np.full(n, np.nan)
    return pd.DataFrame(data, columns=list(COLUMNS))
