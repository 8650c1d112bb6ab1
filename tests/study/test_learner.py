"""The study's learner adapter: what a belief event records and what the operator sees of it."""

import numpy as np

from quadshake_cli.handshake.params import Handshake
from quadshake_cli.study.candidates import make_candidates
from quadshake_cli.study.learner import StudyLearner
from quadshake_cli.study.protocol import load_protocol


def test_the_lead_aware_model_records_and_shows_lambda():
    protocol = load_protocol("ideal-point-lead")
    candidates = make_candidates(protocol, np.random.default_rng(2))
    learner = StudyLearner(protocol.learner_settings(), protocol.ranges, candidates, seed=5)
    passive = next(c for c in candidates if c.amplitude_cm == 0.0)
    active = Handshake(4.0, 2.0, 90.0)
    belief = learner.belief([(passive, active, "A"), (active, passive, "B")])
    event = {**learner.summary(belief), "answers": 2}
    assert 0.0 <= event["lead"] <= 1.0 and set(event["ideal_point"]) == {
        "amplitude_cm", "frequency_hz", "stiffness",
    }  # fmt: skip
    rows = dict(learner.display(event))
    assert rows["lead"] == f"λ {event['lead']:.2f}" and rows["answers"] == "2"
    plain = load_protocol("ideal-point")
    other = StudyLearner(plain.learner_settings(), plain.ranges, candidates, seed=5)
    assert "lead" not in other.summary(other.belief([(passive, active, "A")]))
