from dataclasses import replace
from pathlib import Path

import pytest
import yaml

from quadshake_cli.learning.settings import LearnerSettings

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
