from dataclasses import replace
from pathlib import Path

import pytest
import yaml

from quadshake_cli.learning.settings import LearnerSettingError, LearnerSettings

PROTOCOL = Path(__file__).resolve().parents[2] / "protocols" / "chappuis2024.yaml"


def test_defaults_are_the_paper_protocol():
    doc = yaml.safe_load(PROTOCOL.read_text())
    built = LearnerSettings(**doc["learner"], query=doc["training"]["query"])
    assert built == LearnerSettings()
    assert (built.beta, built.samples, built.burnin, built.thin) == (1.0, 100, 200, 20)
    assert built.proposal_std == 0.05


def test_hyphenated_model_name_is_accepted():
    s = LearnerSettings(model="ideal-point", optimum="continuous")
    assert s.model == "ideal_point"
    assert replace(s, beta=10).beta == 10.0


@pytest.mark.parametrize(
    "kwargs, word",
    [
        ({"model": "gp"}, "model"),
        ({"beta": 0}, "beta"),
        ({"beta": "high"}, "beta"),
        ({"samples": 0}, "samples"),
        ({"thin": 2.5}, "thin"),
        ({"burnin": -1}, "burnin"),
        ({"proposal_std": -0.1}, "proposal_std"),
        ({"equal_answers": "half"}, "equal_answers"),
        ({"query": "volume"}, "query"),
        ({"optimum": "continuous"}, "ideal_point"),
    ],
)
def test_invalid_settings_name_the_key(kwargs, word):
    with pytest.raises(ValueError, match=word):
        LearnerSettings(**kwargs)


def test_unknown_key_is_refused():
    with pytest.raises(TypeError):
        LearnerSettings(delta=1.0)


@pytest.mark.parametrize(
    "kwargs, expected",
    [
        ({"beta": 5000}, "a number of at most 1000"),
        ({"samples": 200_000}, "an integer of at most 100000"),
        ({"thin": 0}, "an integer of at least 1"),
        ({"proposal_std": float("inf")}, "a finite number"),
        ({"sampler": "gibbs"}, "one of resample_move, single_chain"),
    ],
)
def test_the_settings_hold_every_rule_the_protocol_had(kwargs, expected):
    # beta 5000 and samples 200000 were refused by a protocol file but accepted here
    with pytest.raises(LearnerSettingError) as info:
        LearnerSettings(**kwargs)
    (key,) = kwargs
    assert (info.value.key, info.value.expected) == (key, expected)


def test_counts_given_as_whole_floats_become_integers():
    s = LearnerSettings(samples=50.0, burnin=0.0, thin=5.0, beta=2)
    assert (s.samples, s.burnin, s.thin, s.beta) == (50, 0, 5, 2.0)
    assert [type(v) for v in (s.samples, s.burnin, s.thin, s.beta)] == [int, int, int, float]
