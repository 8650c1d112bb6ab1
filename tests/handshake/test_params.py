import pytest

from quadshake_cli.handshake.params import Handshake, ParameterError, ParameterRanges


@pytest.mark.parametrize(
    ("hs", "message"),
    [
        (Handshake(11.0, 2.0, 100.0), "amplitude_cm = 11 cm, expected 1–10 cm"),
        (Handshake(5.0, 0.5, 100.0), "frequency_hz = 0.5 Hz, expected 1–3.5 Hz"),
        (Handshake(5.0, 2.0, 250.0), "stiffness = 250 N/m, expected 30–200 N/m"),
        (Handshake(0.0, 0.0, 10.0), "stiffness = 10 N/m"),
        (Handshake(5.0, 2.0, 100.0, duration_s=0.0), "duration_s = 0.0 s"),
        (Handshake(0.0, 2.0, 100.0), "amplitude_cm = 0 cm"),
    ],
)
def test_out_of_range_handshakes_are_refused_with_a_clear_message(hs, message):
    with pytest.raises(ParameterError, match=message):
        hs.validated(ParameterRanges())


def test_valid_and_passive_handshakes_pass():
    ranges = ParameterRanges()
    assert Handshake(3.5, 1.53, 115.0).validated(ranges).amplitude_m == pytest.approx(0.035)
    passive = Handshake(0.0, 0.0, 30.0).validated(ranges)
    assert passive.is_passive
    assert passive.label() == "passive, k 30 N/m"
