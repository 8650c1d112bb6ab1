import numpy as np

from quadshake_cli.seeds import Purpose, generator


def test_a_purpose_seeds_the_same_stream_as_the_historical_literal() -> None:
    # sessions made before the registry resume alike: (seed, 7, n) was the belief's seed
    assert generator(5, Purpose.BELIEF, 3).random() == np.random.default_rng([5, 7, 3]).random()
    assert (
        generator(9, Purpose.VIRTUAL_HAND).random() == np.random.default_rng([9, 0x4A1D]).random()
    )


def test_no_two_purposes_share_a_value() -> None:
    values = [p.value for p in Purpose]
    assert len(values) == len(set(values)) == len(Purpose.__members__)


def test_purposes_give_independent_streams() -> None:
    a = generator(1, Purpose.CANDIDATES).random(4)
    b = generator(1, Purpose.TRAINING_ORDER).random(4)
    assert not np.allclose(a, b)
