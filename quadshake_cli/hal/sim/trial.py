"""One simulated handshake with a virtual person, summarised (what `quadshake robot try` prints)."""

from __future__ import annotations

import math
import time

import numpy as np

from quadshake_cli.hal.recording import Recording
from quadshake_cli.hal.sim.hand import HandParams
from quadshake_cli.hal.sim.robot import SimRobot
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.handshake.settings import ControllerSettings, GraspSettings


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


def summarize(recording: Recording) -> dict[str, float | None]:
    """Grasp time, achieved amplitude (cm) and frequency (Hz) of the foot along the shake axis,
    and the paper's mean absolute torque (sum over the 3 FR joints of mean |τ|, N·m) while shaking."""
    shaking = recording.window("shaking")
    amplitude, frequency = sine_fit(recording.z[shaking], recording.rate_hz)
    torque = float(np.abs(recording.tau[shaking]).mean(axis=0).sum()) if shaking.any() else math.nan
    return {
        "grasp_detected_after_s": recording.grasp_s,
        "amplitude_cm": 100.0 * amplitude,
        "frequency_hz": frequency,
        "mean_abs_torque_nm": torque,
    }


def try_handshake(
    handshake: Handshake,
    subject_seed: int | None = None,
    hand: HandParams | None = None,
    controller: ControllerSettings | None = None,
    grasp: GraspSettings | None = None,
    return_s: float = 1.0,
    grasp_timeout_s: float = 30.0,
    gui: bool = False,
) -> dict:
    """Prepare a SimRobot, perform one handshake with a virtual person, summarise it.

    The person is ``hand`` if given, else drawn with HandParams.sample from ``subject_seed``.
    Returns the keys grasp_detected_after_s (s since the robot started waiting), amplitude_cm,
    frequency_hz, mean_abs_torque_nm, sim_s (simulated s of the handshake), wall_s (its wall-clock
    s), plus detection_latency_s (s from the hand closing to detection), prepare_wall_s, hand (the
    person's parameters) and recording (the Recording — drop it before printing JSON).
    """
    rng = np.random.default_rng(subject_seed)
    person = hand if hand is not None else HandParams.sample(rng)
    with SimRobot(
        controller=controller,
        grasp=grasp,
        return_s=return_s,
        grasp_timeout_s=grasp_timeout_s,
        hand=person,
        rng=rng,
        gui=gui,
    ) as robot:
        t0 = time.perf_counter()
        robot.prepare()
        prepare_wall = time.perf_counter() - t0
        t0 = time.perf_counter()
        recording = robot.perform(handshake)
        wall = time.perf_counter() - t0
    result: dict = summarize(recording)
    hand_grasp = recording.meta.get("hand_grasp_s")
    result.update(
        sim_s=len(recording) / recording.rate_hz,
        wall_s=wall,
        detection_latency_s=(
            None
            if recording.grasp_s is None or hand_grasp is None
            else recording.grasp_s - hand_grasp
        ),
        prepare_wall_s=prepare_wall,
        hand=person.as_dict(),
        recording=recording,
    )
    return result
