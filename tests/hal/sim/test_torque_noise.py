"""The simulator's tauEst noise: its statistics, and what it does to the grasp rule."""

from __future__ import annotations

import numpy as np
import pytest

from quadshake_cli.hal.robot import GraspTimeout
from quadshake_cli.hal.sim.robot import SimRobot, TorqueEstimate
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.handshake.settings import GraspSettings


def test_white_noise_has_its_std_no_memory_and_the_go1_quantum():
    est = TorqueEstimate(0.2, np.random.default_rng(1), corr_s=0.0)
    tau = np.tile([0.7, -0.4, 0.2], (20000, 1))
    out = est.estimates(tau)
    noise = out - tau
    assert noise.std(axis=0) == pytest.approx([0.2, 0.2, 0.2], rel=0.03)
    assert abs(np.corrcoef(noise[:-1, 0], noise[1:, 0])[0, 1]) < 0.03
    assert np.allclose(out * 256, np.round(out * 256))  # multiples of 1/256 N·m


def test_correlated_noise_keeps_its_std_and_its_correlation_time():
    est = TorqueEstimate(0.2, np.random.default_rng(2), corr_s=0.02, dt_s=1e-3)
    noise = np.vstack([est.noise(5000) for _ in range(8)])  # blocks continue one process
    assert noise.std(axis=0) == pytest.approx([0.2, 0.2, 0.2], rel=0.15)
    lag20 = np.corrcoef(noise[:-20, 1], noise[20:, 1])[0, 1]
    assert lag20 == pytest.approx(np.exp(-1.0), abs=0.08)


def test_step_by_step_and_whole_trace_estimates_draw_the_same_noise():
    a = TorqueEstimate(0.1, np.random.default_rng(3), corr_s=0.01)
    b = TorqueEstimate(0.1, np.random.default_rng(3), corr_s=0.01)
    tau = np.tile([0.5, 0.3, 0.2], (10, 1))
    stepwise = np.array([a.estimate(tuple(row)) for row in tau])
    assert np.allclose(stepwise, b.estimates(tau))


def test_bad_noise_settings_are_refused():
    with pytest.raises(ValueError, match="tau_noise_nm"):
        SimRobot(tau_noise_nm=-0.1)
    with pytest.raises(ValueError, match="tau_noise_corr_s"):
        SimRobot(tau_noise_nm=0.1, tau_noise_corr_s=float("nan"))


@pytest.mark.parametrize(("sigma_nm", "floor_nm", "trips"), [(0.3, 0.0, True), (0.2, 0.4, False)])
def test_correlated_noise_makes_the_paper_rule_trip_without_a_hand_and_a_floor_stops_it(
    sigma_nm, floor_nm, trips
):
    # bench/bench_grasp.py, 20 ms correlated noise, 10 s waits without a hand: the 150 % rule
    # trips in 10 of 10 at 0.2 and 0.3 N·m; with a 0.4 N·m floor in none of 10 at 0.2 N·m
    grasp = GraspSettings(ratio_floor_nm=floor_nm)
    with SimRobot(grasp=grasp, seed=5, tau_noise_nm=sigma_nm, tau_noise_corr_s=0.02) as robot:
        robot.prepare()
        robot.grasp_timeout_s = 10.0
        try:
            rec = robot.perform(Handshake(1.0, 1.0, 200.0, 0.2))
            tripped = True
        except GraspTimeout as exc:
            rec, tripped = exc.recording, False
    assert tripped == trips
    waiting = rec.window("waiting")
    tau = rec.tau[waiting][1500:]  # the estimate is what is recorded
    assert float(np.std(tau[:, 0])) == pytest.approx(sigma_nm, rel=0.35)
    assert robot.ready_snapshot is False
