import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from quadshake_cli.handshake.validation_rule import validation_steps

LOWS, HIGHS = (1.0, 1.0, 30.0), (10.0, 3.5, 200.0)
DELTAS = {"amplitude_cm": 2.0, "frequency_hz": 0.5, "stiffness": 40.0}


def values(optimum, at_edge="inward"):
    return [s.values for s in validation_steps(optimum, LOWS, HIGHS, DELTAS, at_edge)]


def check_six_distinct(optimum, at_edge):
    steps = validation_steps(optimum, LOWS, HIGHS, DELTAS, at_edge)
    got = [s.values for s in steps]
    assert len(got) == 6 and len(set(got)) == 6 and tuple(optimum) not in got
    passive = optimum[0] == 0 and optimum[1] == 0
    for step in steps:
        a, f, k = step.values
        assert LOWS[2] <= k <= HIGHS[2]
        if not (passive and a == 0 and f == 0):
            assert LOWS[0] <= a <= HIGHS[0] and LOWS[1] <= f <= HIGHS[1]
        # one parameter at a time: the others stay at the optimum (passive: at the gentlest)
        changed = [i for i in range(3) if step.values[i] != optimum[i]]
        assert changed == [["amplitude_cm", "frequency_hz", "stiffness"].index(step.parameter)] or (
            passive and step.parameter != "stiffness"
        )
    return steps


def test_an_inner_optimum_gets_the_six_requested_changes_unaltered():
    steps = check_six_distinct((5.0, 2.0, 100.0), "inward")
    assert [s.requested for s in steps] == [2.0, -2.0, 0.5, -0.5, 40.0, -40.0]
    assert [s.applied for s in steps] == [2.0, -2.0, 0.5, -0.5, 40.0, -40.0]
    assert all(s.note == "" for s in steps)


def test_the_issues_edge_optimum_gets_six_pairs_not_three():
    # (9.3 cm, 3.2 Hz, 185 N/m) met 3 pairs under the old reflect-and-drop rule
    inward = values((9.3, 3.2, 185.0), "inward")
    assert inward == [
        (5.3, 3.2, 185.0),
        (7.3, 3.2, 185.0),
        (9.3, 2.2, 185.0),
        (9.3, 2.7, 185.0),
        (9.3, 3.2, 105.0),
        (9.3, 3.2, 145.0),
    ]
    clip = values((9.3, 3.2, 185.0), "clip")
    assert clip == [
        (10.0, 3.2, 185.0),
        (7.3, 3.2, 185.0),
        (9.3, 3.5, 185.0),
        (9.3, 2.7, 185.0),
        (9.3, 3.2, 200.0),
        (9.3, 3.2, 145.0),
    ]


def test_applied_change_is_recorded_beside_the_requested_one_at_an_edge():
    steps = validation_steps((9.3, 2.0, 100.0), LOWS, HIGHS, DELTAS, "clip")
    plus = steps[0]
    assert plus.requested == 2.0 and plus.applied == pytest.approx(0.7) and "clipped" in plus.note
    steps = validation_steps((9.3, 2.0, 100.0), LOWS, HIGHS, DELTAS, "inward")
    assert steps[0].requested == 2.0 and steps[0].applied == -4.0 and "inward" in steps[0].note


@pytest.mark.parametrize("at_edge", ["inward", "clip"])
def test_every_edge_and_every_corner_gets_six_distinct_pairs(at_edge):
    levels = [(1.0, 1.5, 9.0, 10.0), (1.0, 1.2, 3.3, 3.5), (30.0, 50.0, 180.0, 200.0)]
    for optimum in itertools.product(*levels):
        check_six_distinct(optimum, at_edge)


def test_at_the_edge_itself_clip_falls_back_to_two_inward_steps():
    assert values((10.0, 3.5, 200.0), "clip") == values((10.0, 3.5, 200.0), "inward")
    assert values((10.0, 3.5, 200.0), "clip")[:2] == [(6.0, 3.5, 200.0), (8.0, 3.5, 200.0)]
    assert values((1.0, 1.0, 30.0), "inward")[4:] == [(1.0, 1.0, 70.0), (1.0, 1.0, 110.0)]


@pytest.mark.parametrize("k", [30.0, 115.0, 200.0])
@pytest.mark.parametrize("at_edge", ["inward", "clip"])
def test_a_passive_optimum_meets_the_gentlest_active_handshake_and_two_passive_ones(k, at_edge):
    steps = check_six_distinct((0.0, 0.0, k), at_edge)
    got = [s.values for s in steps]
    assert got[:4] == [(3.0, 1.0, k), (1.0, 1.0, k), (1.0, 1.5, k), (1.0, 2.0, k)]
    passive = [v for v in got if v[0] == 0.0 and v[1] == 0.0]
    assert len(passive) == 2 and all(v[2] != k for v in passive)
    assert steps[1].applied == 1.0 and steps[1].requested == -2.0 and "gentlest" in steps[1].note


@settings(max_examples=300, deadline=None)
@given(
    a=st.floats(1.0, 10.0),
    f=st.floats(1.0, 3.5),
    k=st.floats(30.0, 200.0),
    at_edge=st.sampled_from(["inward", "clip"]),
)
def test_any_optimum_in_range_gets_six_distinct_alternatives(a, f, k, at_edge):
    check_six_distinct((round(a, 6), round(f, 6), round(k, 6)), at_edge)


@pytest.mark.parametrize("span_deltas", [(2.0, 0.5, 40.0), (4.5, 1.25, 85.0), (3.1, 0.9, 60.0)])
def test_tight_perturbations_still_fit_when_two_steps_do_not(span_deltas):
    # 2δ ≤ span but 3δ > span: the inward 2δ step may not fit, the edge then serves
    deltas = dict(zip(DELTAS, span_deltas, strict=True))
    rng = np.random.default_rng(3)
    for _ in range(200):
        opt = tuple(round(float(x), 3) for x in rng.uniform(LOWS, HIGHS))
        for at_edge in ("inward", "clip"):
            got = [s.values for s in validation_steps(opt, LOWS, HIGHS, deltas, at_edge)]
            assert len(set(got)) == 6 and opt not in got


def test_an_unknown_rule_and_a_perturbation_wider_than_half_the_range_are_refused():
    with pytest.raises(ValueError, match="at_edge"):
        validation_steps((5.0, 2.0, 100.0), LOWS, HIGHS, DELTAS, "mirror")
    with pytest.raises(ValueError, match="half the range"):
        validation_steps((5.0, 1.0, 100.0), LOWS, HIGHS, {"frequency_hz": 3.0}, "inward")
