"""Amplitude, frequency, PLV, torque and errors on synthetic signals with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from quadshake_cli.analysis import metrics as M

FS = 1000.0
T = np.arange(3000) / FS


def sine(a: float, f: float, phase: float = 0.0) -> np.ndarray:
    return a * np.sin(2 * np.pi * f * T + phase)


def test_noisy_sinusoid_amplitude_and_frequency_within_a_few_percent():
    rng = np.random.default_rng(0)
    amp_err, freq_err = [], []
    for _ in range(60):
        a, f = rng.uniform(0.01, 0.1), rng.uniform(1.0, 3.5)
        x = sine(a, f, rng.uniform(0, 2 * np.pi)) + 0.002 * rng.standard_normal(T.size)
        x += 0.01 + 0.02 * T  # offset and drift are removed by the detrend
        amp_err.append(abs(M.amplitude(x, FS) - a) / a)
        freq_err.append(abs(M.frequency(x, FS) - f) / f)
    assert np.median(amp_err) < 0.03
    assert np.median(freq_err) < 0.002
    assert max(freq_err) < 0.01  # a raw FFT bin (0.33 Hz) would be off by up to 16 % at 1 Hz


def test_same_estimator_on_both_signals_cancels_its_bias():
    # a 20 % larger measured motion reads as a +20 % amplitude error, whatever the estimator bias
    z_d, z = sine(0.03, 1.2), sine(0.036, 1.2)
    errors = M.handshake_errors(M.oscillation(z_d, FS), M.oscillation(z, FS), is_passive=False)
    assert errors.amplitude_signed_pct == pytest.approx(20.0, abs=0.5)
    assert errors.amplitude_pct == pytest.approx(20.0, abs=0.5)
    assert errors.frequency_pct == pytest.approx(0.0, abs=0.1)


def test_signed_errors_say_damped_or_slower():
    z_d, z = sine(0.05, 2.0), sine(0.04, 1.8)
    e = M.handshake_errors(M.oscillation(z_d, FS), M.oscillation(z, FS), is_passive=False)
    assert e.amplitude_signed_pct == pytest.approx(-20.0, abs=1.5)
    assert e.frequency_signed_pct == pytest.approx(-10.0, abs=0.3)
    assert e.frequency_pct == pytest.approx(10.0, abs=0.3)


def test_passive_errors_are_nan():
    e = M.handshake_errors(
        M.oscillation(sine(0.02, 2.0), FS), M.oscillation(sine(0.02, 2.0), FS), is_passive=True
    )
    assert all(
        math.isnan(v)
        for v in (e.amplitude_pct, e.amplitude_signed_pct, e.frequency_pct, e.frequency_signed_pct)
    )


def test_zero_crossings_agree_with_fft_on_a_clean_sinusoid_and_flag_a_two_tone_one():
    rng = np.random.default_rng(1)
    clean = M.oscillation(sine(0.04, 2.3) + 0.001 * rng.standard_normal(T.size), FS)
    assert clean.zero_crossing_hz == pytest.approx(2.3, rel=0.02)
    assert not clean.disagrees
    # a strong 1 Hz tone plus a weaker but faster 4.6 Hz one: many extra crossings, FFT says 1 Hz
    mixed = M.oscillation(sine(0.02, 1.0) + sine(0.017, 4.6), FS)
    assert mixed.frequency_hz == pytest.approx(1.0, rel=0.02)
    assert mixed.disagrees


def test_flat_signal_has_zero_amplitude_and_no_frequency():
    o = M.oscillation(np.full(3000, 0.2), FS)
    assert o.amplitude_m == 0.0 and math.isnan(o.frequency_hz)


def test_known_phase_lag_gives_plv_near_one_and_psi_equal_to_the_lag():
    rng = np.random.default_rng(2)
    for lag in (0.0, 0.5, 1.2, -0.8):
        robot = sine(0.035, 1.53)
        human = sine(0.04, 1.53, -lag) + 0.001 * rng.standard_normal(T.size) + 0.02  # offset
        value, psi = M.plv(robot, human, FS)
        assert value > 0.99
        assert psi == pytest.approx(lag, abs=0.03)


def test_anti_phase_plv_is_near_one_with_psi_near_pi():
    value, psi = M.plv(sine(0.035, 2.05), -sine(0.035, 2.05), FS)
    assert value > 0.99
    assert abs(abs(psi) - np.pi) < 0.03


def test_independent_signals_give_low_plv():
    rng = np.random.default_rng(3)
    values = [M.plv(sine(0.035, 2.0), rng.standard_normal(T.size), FS)[0] for _ in range(10)]
    assert np.mean(values) < 0.3
    different = M.plv(sine(0.035, 1.0), sine(0.035, 3.3), FS)[0]
    assert different < 0.3


def test_plv_of_a_still_signal_is_nan():
    value, psi = M.plv(np.zeros(3000), sine(0.03, 2.0), FS)
    assert math.isnan(value) and math.isnan(psi)


def test_plv_rejects_unequal_lengths():
    with pytest.raises(ValueError, match="lengths"):
        M.plv(sine(0.03, 2.0), sine(0.03, 2.0)[:-1], FS)


def test_mean_abs_torque_sums_per_joint_means():
    tau = np.column_stack(
        [np.full(100, -1.0), np.r_[np.full(50, 2.0), np.full(50, -4.0)], np.zeros(100)]
    )
    assert M.mean_abs_torque(tau) == pytest.approx(1.0 + 3.0)
    assert M.mean_abs_torque(np.array([1.0, -3.0])) == pytest.approx(2.0)


def test_the_two_torque_definitions_differ_on_an_oscillating_torque():
    t = np.arange(3000) / FS
    hold = np.array([0.5, -1.5, 2.0])  # N·m, the static load per joint
    swing = np.array([1.0, 2.0, 0.5])  # N·m, the oscillation about it
    tau = hold + swing * np.sin(2 * np.pi * 2.0 * t)[:, None]
    # Σ |mean τ_j| keeps only the load; Σ mean |τ_j| also counts the swing
    assert M.abs_mean_torque(tau) == pytest.approx(0.5 + 1.5 + 2.0, abs=1e-9)
    expected = sum(
        np.mean(np.abs(hold[j] + swing[j] * np.sin(2 * np.pi * 2.0 * t))) for j in range(3)
    )
    assert M.mean_abs_torque(tau) == pytest.approx(expected)
    assert M.mean_abs_torque(tau) > 1.05 * M.abs_mean_torque(tau)
    steady = np.tile(hold, (100, 1))  # no oscillation: both agree
    assert M.mean_abs_torque(steady) == pytest.approx(M.abs_mean_torque(steady))


def test_mean_abs_power_is_torque_times_rate():
    tau, dq = np.full((10, 3), 2.0), np.full((10, 3), -0.5)
    assert M.mean_abs_power(tau, dq) == pytest.approx(3.0)


def test_relative_error_is_nan_without_an_intended_value():
    assert all(math.isnan(v) for v in M.relative_error(1.0, 0.0))
    assert M.relative_error(1.1, 1.0) == pytest.approx((10.0, 10.0))


def test_spectral_peak_matches_a_full_zero_padded_fft():
    rng = np.random.default_rng(4)
    x = sine(0.03, 2.71) + 0.003 * rng.standard_normal(T.size)
    spectrum = np.abs(np.fft.rfft(x * np.hanning(T.size), n=2**16))
    df = FS / 2**16
    band = slice(int(np.ceil(0.5 / df)), int(6.0 / df) + 1)
    k = band.start + int(np.argmax(spectrum[band]))
    a, b, c = np.log(spectrum[k - 1 : k + 2])
    expected = (k + 0.5 * (a - c) / (a - 2 * b + c)) * df
    assert M._spectral_peak(x, FS) == pytest.approx(expected, abs=1e-9)


def test_filter_matches_scipy_sosfiltfilt():
    from scipy.signal import butter, sosfiltfilt

    rng = np.random.default_rng(5)
    x = rng.standard_normal(3000).cumsum()
    sos = butter(2, 12.0, fs=FS, output="sos")
    ours = M._filtfilt(M._butter2_lowpass(12.0, FS), M._biquad_zi(sos), x)
    assert np.max(np.abs(ours - sosfiltfilt(sos, x))) < 1e-9 * np.max(np.abs(x))
