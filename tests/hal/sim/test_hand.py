"""The virtual hand on its own (no physics): sampling ranges, reach, grasp, own motion, release."""

from __future__ import annotations

import math

import numpy as np

from quadshake_cli.hal.sim.hand import GONE, HOLDING, HandParams, VirtualHand


def test_sample_stays_in_the_plausible_ranges() -> None:
    rng = np.random.default_rng(3)
    people = [HandParams.sample(rng) for _ in range(400)]
    active = [p for p in people if not p.is_passive]
    assert 0.05 < 1 - len(active) / len(people) < 0.3
    assert all(1.2 <= p.preferred_frequency_hz <= 3.0 for p in people)
    assert all(2.0 <= p.amplitude_cm <= 8.0 for p in active)
    assert all(1.0 <= p.mass_kg <= 2.0 and 100 <= p.stiffness_npm <= 600 for p in people)
    assert all(0.05 <= p.damping_nspm / p.stiffness_npm <= 0.1 for p in people)
    assert all(0.1 <= p.delay_s <= 0.15 for p in people)
    assert all(0.2 <= p.entrainment <= 0.8 for p in people)


def _drive(params: HandParams, seconds: float, foot_z=lambda t: 0.0, stop_at: float | None = None):
    hand = VirtualHand(params, (0.3, 0.0, -0.25), 0.001, np.random.default_rng(0))
    hand.cue(0.0)
    own = []
    for i in range(round(seconds * 1000)):
        t = i * 0.001
        if stop_at is not None and abs(t - stop_at) < 5e-4:
            hand.robot_stopped(t)
        hand.step(t, (0.0, 0.0, foot_z(t)), (0.0, 0.0, 0.0))
        own.append(hand.own_z_m)
    return hand, np.array(own)


def test_reaches_after_the_cue_then_holds() -> None:
    p = HandParams(reach_after_s=0.3, reach_s=0.5)
    hand, _ = _drive(p, 1.2)
    assert hand.state == HOLDING
    # reach starts 0.3 s ± 20 % after the cue and lasts 0.5 s
    assert 0.24 + 0.5 - 0.002 <= hand.grasp_s <= 0.36 + 0.5 + 0.002


def test_active_person_moves_at_their_frequency_passive_does_not() -> None:
    active = HandParams(amplitude_cm=5.0, preferred_frequency_hz=2.0, entrainment=0.0)
    hand, own = _drive(active, 4.0)
    tail = own[-2000:]
    assert 0.045 < (tail.max() - tail.min()) / 2 < 0.055
    crossings = np.count_nonzero(np.diff(np.sign(tail)) > 0)
    assert 3 <= crossings <= 5  # 2 Hz ± 5 % over 2 s
    passive = HandParams(amplitude_cm=0.0)
    _, own_p = _drive(passive, 4.0)
    assert np.nanmax(np.abs(own_p[-2000:])) < 1e-12


def test_lets_go_after_noticing_the_stop() -> None:
    p = HandParams(delay_s=0.12, release_after_s=0.2)
    hand, _ = _drive(p, 4.0, stop_at=2.5)
    assert hand.state == GONE
    assert math.isclose(hand.release_s, 2.5 + 0.12 + 0.2 + 0.03, abs_tol=0.005)


def test_entrainment_pulls_the_frequency_towards_the_robot() -> None:
    robot = lambda t: 0.03 * math.sin(2 * math.pi * 2.0 * t)  # noqa: E731
    free = HandParams(preferred_frequency_hz=1.6, entrainment=0.0)
    coupled = HandParams(preferred_frequency_hz=1.6, entrainment=0.8, anticipation=1.0)
    f_free = _drive(free, 5.0, robot)[0].omega / (2 * math.pi)
    f_coupled = _drive(coupled, 5.0, robot)[0].omega / (2 * math.pi)
    assert abs(f_free - 1.6) < 0.1
    assert abs(f_coupled - 2.0) < abs(f_free - 2.0)
