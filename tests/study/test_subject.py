import pytest

from quadshake_cli.study.errors import InvalidSubject
from quadshake_cli.study.subject import validate_subject_id


@pytest.mark.parametrize("good", ["07", "S12", "pilot-3", "a_b", "x" * 32])
def test_plain_ids_pass(good):
    assert validate_subject_id(good) == good


@pytest.mark.parametrize(
    ("hostile", "message"),
    [
        ("../x", "may only hold"),
        ("a/b", "may only hold"),
        ("", "empty"),
        ("x" * 200, "200 characters"),
        ("07\x1b[2J", "may only hold"),
        ("07\n", "may only hold"),
        (".", "may only hold"),
        ("..", "may only hold"),
        ("-rf", "may only hold"),
        ("a\\b", "may only hold"),
        ("07\x00", "may only hold"),
    ],
)
def test_hostile_ids_are_refused_with_one_line(hostile, message):
    with pytest.raises(InvalidSubject, match=message) as info:
        validate_subject_id(hostile)
    assert "\n" not in str(info.value) and "\x1b" not in str(info.value)
