import ast
from pathlib import Path

import numpy as np

from quadshake_cli.seeds import EmulatorPurpose, Purpose, generator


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


#: the values sessions and studies were made with before the registry (never change one)
HISTORICAL = {
    "CANDIDATES": 1,
    "TRAINING_ORDER": 2,
    "VALIDATION": 3,
    "BELIEF": 7,
    "QUERY": 11,
    "VIRTUAL_HAND": 0x4A1D,
    "VIRTUAL_PREFERENCES": 0x5EED,
    "RATING_REFERENCE": 0xA7E,
    "SIM_TRIAL_VARIATION": 0x51A,
    "STUDY_SUBJECT": 0x5C0,
    "PROTOCOL_BOOTSTRAP": 0xB007,
    "PAIRED_BOOTSTRAP": 0xD1FF,
}


def test_every_purpose_keeps_its_historical_value() -> None:
    assert {p.name: p.value for p in Purpose} == HISTORICAL
    assert EmulatorPurpose.PLANT == 1  # robot emulate --seed s: the plant was default_rng([s, 1])
    assert generator(4, EmulatorPurpose.PLANT).random() == np.random.default_rng([4, 1]).random()


def test_a_virtual_subjects_hand_is_the_historical_draw() -> None:
    from quadshake_cli.hal.sim.hand import HandParams

    for seed in (0, 7, 123456):
        old = HandParams.sample(np.random.default_rng([seed, 0x4A1D]))
        assert HandParams.of_virtual_subject(seed) == old
    assert HandParams.of_virtual_subject(1) != HandParams.of_virtual_subject(2)


def _literal_seed_lists(path: Path, only: set[int] | None = None) -> list[int]:
    """Lines calling default_rng([...]) with an int literal in the list (a purpose written inline)
    or an upper-case module constant standing for one; only: flag just these literal values."""
    lines = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if not (isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "default_rng"):
            continue
        if not (node.args and isinstance(node.args[0], ast.List)):
            continue
        for e in node.args[0].elts:
            literal = isinstance(e, ast.Constant) and (only is None or e.value in only)
            if literal or (only is None and isinstance(e, ast.Name) and e.id.isupper()):
                lines.append(node.lineno)
                break
    return lines


def test_no_seed_purpose_is_written_outside_the_registry() -> None:
    # The package names every purpose; bench scripts keep their own small indexes (a cohort, a
    # hand number) but never write one of the registry's purposes inline.
    root = Path(__file__).resolve().parents[1]
    named = {p.value for p in Purpose if p.value >= 0x100}
    found = {
        str(p.relative_to(root)): _literal_seed_lists(
            p, None if folder == "quadshake_cli" else named
        )
        for folder in ("quadshake_cli", "bench")
        for p in sorted((root / folder).rglob("*.py"))
        if p.name != "seeds.py"
    }
    assert {k: v for k, v in found.items() if v} == {}


def test_the_checker_sees_an_inline_purpose(tmp_path: Path) -> None:
    bad = tmp_path / "m.py"
    bad.write_text("import numpy as np\nr = np.random.default_rng([5, 0x4A1D])\n")
    assert _literal_seed_lists(bad) == [2]
    assert _literal_seed_lists(bad, only={0x4A1D}) == [2]
    assert _literal_seed_lists(bad, only={0x5EED}) == []
    const = tmp_path / "c.py"
    const.write_text("import numpy as np\nr = np.random.default_rng([seed, SEED_ORDER, n])\n")
    assert _literal_seed_lists(const) == [2]
    good = tmp_path / "ok.py"
    good.write_text("import numpy as np\nr = np.random.default_rng([seed, *trial])\n")
    assert _literal_seed_lists(good) == []
