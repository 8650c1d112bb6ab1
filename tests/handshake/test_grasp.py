import pytest

from quadshake_cli.handshake.grasp import GraspDetector
from quadshake_cli.handshake.settings import GraspSettings

NOMINAL = (-0.73, -0.42, -0.22)  # N·m, what the FR leg holds while waiting


def stream(detector, tau, steps):
    """Feed `steps` samples; the step index (1-based) at which it tripped, or None."""
    for i in range(1, steps + 1):
        if detector.feed(tau):
            return i
    return None


def calibrated(settings=GraspSettings(), dt=0.001):
    det = GraspDetector(settings, dt)
    assert stream(det, NOMINAL, 2000) is None  # settle 1 s + nominal window 1 s
    assert det.ready
    assert det.nominal == pytest.approx(NOMINAL)
    return det


def scaled(factors):
    return tuple(n * f for n, f in zip(NOMINAL, factors, strict=True))


def test_trips_with_two_of_three_joints_above_150_percent_after_the_debounce():
    det = calibrated()
    assert stream(det, scaled((1.6, 1.6, 1.0)), 100) == 20  # debounce 20 ms at 1 kHz


def test_does_not_trip_with_one_of_three():
    det = calibrated()
    assert stream(det, scaled((3.0, 1.0, 1.0)), 5000) is None


def test_does_not_trip_at_140_percent():
    det = calibrated()
    assert stream(det, scaled((1.4, 1.4, 1.4)), 5000) is None


def test_a_blip_shorter_than_the_debounce_is_ignored():
    det = calibrated()
    assert stream(det, scaled((2, 2, 2)), 15) is None
    assert stream(det, NOMINAL, 10) is None
    assert stream(det, scaled((2, 2, 2)), 15) is None


def test_nothing_trips_before_the_nominal_torques_are_known():
    det = GraspDetector(GraspSettings(), 0.001)
    assert stream(det, scaled((5, 5, 5)), 1999) is None
    assert not det.ready


def test_ratio_rule_is_blind_to_an_unloading_push_and_deviation_rule_sees_it():
    push = scaled((0.2, 0.3, 1.0))  # gravity torque unloaded on hip and thigh
    ratio = calibrated(GraspSettings(detector="ratio"))
    deviation = calibrated(GraspSettings(detector="deviation"))
    assert stream(ratio, push, 2000) is None
    assert stream(deviation, push, 2000) == 20


def test_unknown_detector_is_refused():
    with pytest.raises(ValueError, match="detector"):
        GraspDetector(GraspSettings(detector="psychic"), 0.001)


def test_a_ratio_floor_requires_a_least_absolute_rise():
    nominal = (0.7, 0.4, 0.2)  # N·m, like the simulated paw's waiting torques
    rise = (0.7, 0.4 * 1.6, 0.2 * 1.6)  # thigh and calf at 160 %: +0.24 and +0.12 N·m
    plain = GraspDetector(GraspSettings(settle_s=0.0, nominal_window_s=0.01), 0.001)
    floored = GraspDetector(
        GraspSettings(settle_s=0.0, nominal_window_s=0.01, ratio_floor_nm=0.3), 0.001
    )
    for det in (plain, floored):
        for _ in range(10):
            det.feed(nominal)
        assert det.ready
    assert plain.over(rise) == 2 and floored.over(rise) == 0
    big = (0.7 + 0.5, 0.4 + 0.35, 0.2 + 0.31)  # each joint more than 0.3 N·m up
    assert floored.over(big) == 3
    # on the hip 150 % (1.05 N·m) is the higher bar than 0.7 + 0.3: the floor changes nothing
    for hip, expected in ((1.02, 0), (1.06, 1)):
        assert floored.over((hip, 0.4, 0.2)) == plain.over((hip, 0.4, 0.2)) == expected
