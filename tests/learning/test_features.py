import numpy as np
import pytest

from quadshake_cli.handshake.params import Handshake, ParameterRanges, Range
from quadshake_cli.learning.features import (
    features,
    handshake_from_features,
    parameters,
)

R = ParameterRanges()


def test_scaling_over_zero_to_max_and_stiffness_range():
    phi = features(Handshake(5.0, 1.75, 115.0), R)
    assert phi == pytest.approx([0.5, 0.5, 0.5])
    assert features(Handshake(10.0, 3.5, 200.0), R) == pytest.approx([1.0, 1.0, 1.0])
    assert features(Handshake(1.0, 1.0, 30.0), R) == pytest.approx([0.1, 1 / 3.5, 0.0])


def test_passive_handshakes_have_valid_features():
    for k in (30.0, 115.0, 200.0):
        phi = features(Handshake(0.0, 0.0, k), R)
        assert phi[0] == 0.0 and phi[1] == 0.0
        assert 0.0 <= phi[2] <= 1.0


def test_vectorized_matches_scalar_and_inverts():
    rng = np.random.default_rng(3)
    params = np.column_stack(
        [rng.uniform(0, 10, 20), rng.uniform(0, 3.5, 20), rng.uniform(30, 200, 20)]
    )
    phi = features(params, R)
    assert phi.shape == (20, 3)
    for row, p in zip(phi, params, strict=True):
        assert row == pytest.approx(features(Handshake(*p), R))
    assert parameters(phi, R) == pytest.approx(params)
    assert features([Handshake(*p) for p in params[:3]], R) == pytest.approx(phi[:3])


def test_stiffness_follows_the_protocol_range():
    ranges = ParameterRanges(stiffness=Range(50.0, 150.0))
    assert features(Handshake(2.0, 2.0, 100.0), ranges)[2] == pytest.approx(0.5)
    h = handshake_from_features([0.2, 0.5, 1.0], ranges)
    assert (h.amplitude_cm, h.frequency_hz, h.stiffness) == pytest.approx((2.0, 1.75, 150.0))
    assert h.duration_s == ranges.duration_s


def test_bad_shape_is_refused():
    with pytest.raises(ValueError, match="shape"):
        features(np.zeros((4, 2)), R)
