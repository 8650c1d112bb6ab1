import re
from pathlib import Path

import pytest
import yaml

from quadshake_cli.paths import protocols_dir
from quadshake_cli.study.protocol import ProtocolError, load_protocol, protocol_from_mapping

PAPER = protocols_dir() / "chappuis2024.yaml"


def paper() -> dict:
    return yaml.safe_load(PAPER.read_text())


def test_the_papers_protocol_loads_with_its_values():
    p = load_protocol("chappuis2024")
    assert (p.ranges.amplitude_cm.low, p.ranges.amplitude_cm.high) == (1.0, 10.0)
    assert (p.ranges.frequency_hz.low, p.ranges.frequency_hz.high) == (1.0, 3.5)
    assert (p.ranges.stiffness.low, p.ranges.stiffness.high) == (30.0, 200.0)
    assert p.n_candidates == 15 and p.passive_stiffness == (30.0, 115.0, 200.0)
    assert p.training_pairs == 10 and p.validation_pairs == 6
    assert p.perturbations == {"amplitude_cm": 2.0, "frequency_hz": 0.5, "stiffness": 40.0}
    assert p.ranges.duration_s == 3.0
    assert p.controller.kd_ratio == 0.02 and p.controller.kd_joint == 0.8
    assert p.controller.rate_hz == 1000
    assert p.grasp.threshold == 1.5 and p.grasp.min_joints == 2
    assert p.ratings == ("happy", "neutral", "displeased")
    assert len(p.sha256) == 64


def test_every_numeric_value_carries_a_unit_comment():
    numeric = [
        line
        for line in PAPER.read_text().splitlines()
        if re.match(r"^\s*\w+:\s*[-\[{0-9]", line.split("#")[0])
        and any(ch.isdigit() for ch in line.split("#")[0])
    ]
    assert len(numeric) >= 20
    assert [line for line in numeric if "#" not in line] == []


def broken(path: tuple, value):
    data = paper()
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


CASES = [
    (("parameters", "amplitude_cm", "min"), 12.0, "parameters.amplitude_cm.min", "min < max"),
    (("parameters", "stiffness", "max"), "high", "parameters.stiffness.max", "a number in N/m"),
    (("parameters", "frequency_hz", "max"), 9.0, "parameters.frequency_hz.max", "at most 3.5 Hz"),
    (("parameters", "amplitude_cm", "min"), -1.0, "parameters.amplitude_cm.min", "at least 0"),
    (("parameters", "stiffness"), KeyError, "parameters.stiffness", "this key to be set"),
    (("parameters", "torque"), {"min": 0, "max": 1}, "parameters.torque", "an unknown key"),
    (("handshake", "duration_s"), 0, "handshake.duration_s", "greater than 0"),
    (("handshake", "duration_s"), -3.0, "handshake.duration_s", "greater than 0"),
    (("handshake", "return_s"), True, "handshake.return_s", "a number in s"),
    (("candidates", "random"), 2.5, "candidates.random", "an integer"),
    (("candidates", "passive_stiffness"), [30, 500], "candidates.passive_stiffness[1]", "within"),
    (("training", "pairs"), 200, "training.pairs", "at most 105"),
    (("training", "pairs"), 0, "training.pairs", "at least 1"),
    (("training", "query"), "psychic", "training.query", "one of random, information_gain"),
    (
        ("validation", "perturbations", "stiffness"),
        100.0,
        "validation.perturbations.stiffness",
        "half the range",
    ),
    (
        ("validation", "perturbations", "frequency_hz"),
        -0.5,
        "validation.perturbations.frequency_hz",
        "greater than 0",
    ),
    (("validation", "pairs"), 8, "validation.pairs", "at most 6"),
    (("controller", "rate_hz"), 5000, "controller.rate_hz", "at most 1000"),
    (("grasp", "threshold"), 1.0, "grasp.threshold", "at least 1.01"),
    (("grasp", "min_joints"), 4, "grasp.min_joints", "at most 3"),
    (("grasp", "detector"), "magic", "grasp.detector", "one of ratio, deviation"),
    (("learner", "beta"), 0, "learner.beta", "greater than 0"),
    (("learner", "optimum"), "continuous", "learner.optimum", "model: ideal_point"),
    (("learner", "samples"), "many", "learner.samples", "an integer"),
    (("optimized", "rating"), ["happy", "happy"], "optimized.rating", "distinct labels"),
    (("controller",), [1, 2], "controller", "a mapping"),
]


@pytest.mark.parametrize(("path", "value", "key", "expected"), CASES)
def test_broken_protocols_give_one_clear_line(tmp_path: Path, path, value, key, expected):
    file = tmp_path / "broken.yaml"
    file.write_text(yaml.safe_dump(broken(path, value)))
    with pytest.raises(ProtocolError) as info:
        load_protocol(file)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{file}: {key}: found ")
    assert expected in message


def test_invalid_yaml_and_missing_files_are_reported(tmp_path: Path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(ProtocolError, match="invalid YAML at line"):
        load_protocol(bad)
    with pytest.raises(ProtocolError, match="no such file"):
        load_protocol(tmp_path / "absent.yaml")
    scalar = tmp_path / "scalar.yaml"
    scalar.write_text("42\n")
    with pytest.raises(ProtocolError, match="a mapping of sections"):
        load_protocol(scalar)


def test_a_variant_can_start_from_a_base_protocol(tmp_path: Path):
    variant = tmp_path / "six.yaml"
    variant.write_text(
        "base: chappuis2024\nname: six\ntraining: {pairs: 6, query: information_gain}\n"
    )
    p = load_protocol(variant)
    assert (p.name, p.training_pairs, p.query) == ("six", 6, "information_gain")
    assert p.validation_pairs == 6 and p.n_candidates == 15  # inherited


def test_a_base_cycle_is_refused(tmp_path: Path):
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    a.write_text(f"base: {b}\nname: a\n")
    b.write_text(f"base: {a}\nname: b\n")
    with pytest.raises(ProtocolError, match="no cycle"):
        load_protocol(a)


def test_the_mapping_round_trips_through_a_snapshot():
    p = load_protocol("chappuis2024")
    again = protocol_from_mapping(yaml.safe_load(yaml.safe_dump(p.mapping)), source="snapshot")
    assert again == p.with_overrides(source="snapshot", sha256="")


@pytest.mark.parametrize(
    ("path", "value", "key"),
    [
        (("learner", "beta"), 5000, "learner.beta"),
        (("learner", "thin"), 2.5, "learner.thin"),
        (("learner", "model"), "gp", "learner.model"),
        (("training", "query"), "volume", "training.query"),
    ],
)
def test_learner_errors_are_the_settings_own_rule_at_the_files_key(tmp_path, path, value, key):
    # one rule: the protocol says at its key exactly what LearnerSettings expects
    from quadshake_cli.learning.settings import LearnerSettingError, LearnerSettings

    with pytest.raises(LearnerSettingError) as rule:
        LearnerSettings(**{path[1]: value})
    file = tmp_path / "broken.yaml"
    file.write_text(yaml.safe_dump(broken(path, value)))
    with pytest.raises(ProtocolError) as info:
        load_protocol(file)
    assert (info.value.key, info.value.expected) == (key, rule.value.expected)
