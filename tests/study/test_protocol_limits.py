"""Protocols that could hurt (a stiffness no person should hold) or crash the reader (hostile
files): each is refused with one line naming the file and what is wrong — never a traceback,
never the contents of a file that is not a protocol."""

from pathlib import Path

import pytest

from quadshake_cli.paths import protocols_dir
from quadshake_cli.study.protocol import MAX_PROTOCOL_BYTES, ProtocolError, load_protocol

PAPER = protocols_dir() / "chappuis2024.yaml"


def _with(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "p.yaml"
    path.write_text(f"base: {PAPER}\nname: limits\n{text}")
    return path


def _refusal(path) -> str:
    with pytest.raises(ProtocolError) as info:
        load_protocol(path)
    message = str(info.value)
    assert "\n" not in message and len(message) < 400, message
    return message


# --- item 11: safe ranges from robots/go1.yaml -------------------------------------------------


@pytest.mark.parametrize(
    "text, key, expected",
    [
        (
            "parameters:\n  stiffness: {min: 30, max: 1000000}\n",
            "parameters.stiffness.max",
            "found 1e+06, expected 1–500 N/m (robots/go1.yaml safe_ranges)",
        ),
        (
            "controller:\n  rate_hz: 750\n",
            "controller.rate_hz",
            "found 750 Hz, expected 500 or 1000",
        ),
        ("controller:\n  kd_ratio: 0.5\n", "controller.kd_ratio", "expected 0–0.1 s"),
    ],
)
def test_values_outside_the_robots_safe_ranges_are_refused(tmp_path, text, key, expected):
    path = _with(tmp_path, text)
    message = _refusal(path)
    assert message.startswith(f"{path}: {key}: ") and expected in message


def test_the_bounds_themselves_are_accepted(tmp_path):
    path = _with(
        tmp_path, "parameters:\n  stiffness: {min: 30, max: 500}\ncontroller:\n  rate_hz: 500\n"
    )
    p = load_protocol(path)
    assert p.ranges.stiffness.high == 500 and p.controller.rate_hz == 500


def test_the_cli_refuses_an_unsafe_protocol_with_exit_3(tmp_path):
    import io

    from quadshake_cli.cli.environment import Environment
    from quadshake_cli.cli.main import run

    path = _with(tmp_path, "parameters:\n  stiffness: {min: 30, max: 1000000}\n")
    err = io.StringIO()
    env = Environment(stdout=io.StringIO(), stderr=err, stdin=io.StringIO(), no_color=True)
    assert run(["protocol", "validate", str(path)], env) == 3
    assert "robots/go1.yaml safe_ranges" in err.getvalue()


# --- item 14: hostile protocol files ------------------------------------------------------------


def test_deep_nesting_is_one_line(tmp_path):
    path = tmp_path / "deep.yaml"
    path.write_text("name: " + "[" * 100_000 + "]" * 100_000 + "\n")
    assert "nested too deeply" in _refusal(path)


def test_a_5000_digit_integer_is_one_line(tmp_path):
    path = _with(tmp_path, "training:\n  pairs: " + "9" * 5000 + "\n")
    message = _refusal(path)
    assert "an integer too long" in message and "9" * 50 not in message


def test_dev_zero_hits_the_size_limit(tmp_path):
    message = _refusal(Path("/dev/zero"))
    assert (
        f"larger than {MAX_PROTOCOL_BYTES // 1024} KiB" in message
        or "not a regular file" in message
    )


def test_an_oversized_file_is_refused(tmp_path):
    path = tmp_path / "big.yaml"
    path.write_text("name: big\n" + "# padding\n" * (MAX_PROTOCOL_BYTES // 10 + 1))
    assert f"larger than {MAX_PROTOCOL_BYTES // 1024} KiB" in _refusal(path)


def test_duplicate_keys_are_refused_naming_the_line(tmp_path):
    path = tmp_path / "dup.yaml"
    path.write_text(f"base: {PAPER}\nname: a\ntraining:\n  pairs: 3\n  pairs: 30\n")
    message = _refusal(path)
    assert "duplicate key 'pairs' at line 5" in message


def test_a_base_that_is_not_a_protocol_is_not_echoed(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("base: /etc/passwd\nname: x\n")
    message = _refusal(path)
    assert "x:0:0" not in message and "bash" not in message
    assert "base: found '/etc/passwd', expected a protocol's name or a .yaml" in message


def test_a_yaml_base_that_is_not_a_protocol_is_not_echoed(tmp_path):
    other = tmp_path / "notes.yaml"
    other.write_text("root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1:daemon:/usr/sbin\n")
    path = tmp_path / "p.yaml"
    path.write_text(f"base: {other}\nname: x\n")
    message = _refusal(path)
    assert "x:0:0" not in message and "bash" not in message
    assert (
        message
        == f"{other}: (top level): found a text of 61 characters, expected a mapping of sections"
    )


def test_a_long_text_value_is_shortened_in_the_message(tmp_path):
    path = _with(tmp_path, "training:\n  query: '" + "x" * 5000 + "'\n")
    message = _refusal(path)
    assert "x" * 100 not in message and "5000 characters" in message
