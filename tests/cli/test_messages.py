"""Messages a person can paste: hints, one subject convention, prompts asked again, exit codes."""

from pathlib import Path

import pytest
import yaml

TINY = str(Path(__file__).resolve().parents[1] / "data" / "tiny.yaml")


def test_bare_quadshake_and_a_bare_group_print_help_and_exit_0(cli):
    for argv in ((), ("session",), ("robot",)):
        r = cli(*argv)
        assert r.code == 0, (argv, r.err)
        assert r.out.startswith("Usage: quadshake") and "Commands" in r.out
        assert r.err == ""


def test_consent_is_asked_first_and_a_no_leaves_nothing(cli, tmp_path: Path):
    r = cli("session", "start", "07", "--sessions-dir", str(tmp_path), keys="n\n")
    assert r.code == 1 and "consent not confirmed" in r.err
    assert r.err.splitlines()[0] == "consent form signed? [y/n]"  # before group, age, operator
    assert not (tmp_path / "07").exists()


def test_an_age_that_is_not_a_number_is_asked_again(cli, tmp_path: Path):
    keys = "y\nf\ntwenty\n200\n20\nAB\n" + "q"
    r = cli(
        "session", "start", "07", "--protocol", TINY, "--sessions-dir", str(tmp_path), keys=keys
    )
    assert r.code == 130, r.err
    assert "'twenty' is not an age in years" in r.err and "'200' is not an age" in r.err
    assert r.err.count("age in years (empty: not given)") == 3
    metadata = yaml.safe_load((tmp_path / "07" / "session.yaml").read_text())["metadata"]
    assert metadata["age"] == 20 and metadata["group"] == "female" and metadata["operator"] == "AB"


def test_the_resume_hint_names_the_sessions_folder_and_can_be_pasted(cli, tmp_path: Path):
    r = cli(
        "session", "start", "--subject", "07", "--protocol", TINY, "--sessions-dir", str(tmp_path),
        "--consent", "--group", "male", "--age", "30", "--operator", "AB", keys="q",
    )  # fmt: skip
    assert r.code == 130
    hint = f"quadshake session resume 07 --sessions-dir {tmp_path}"
    assert hint in r.err
    argv = hint.split()[1:]  # pasted as it is: positional subject, the same folder
    resumed = cli(*argv, keys="a b h a")
    assert resumed.code == 0, resumed.err
    assert yaml.safe_load((tmp_path / "07" / "session.yaml").read_text())["status"] == "complete"


@pytest.mark.parametrize("command", ["resume", "show", "refit"])
def test_every_session_command_takes_the_subject_both_ways(cli, tmp_path: Path, command):
    start = ["session", "start", "21", "--protocol", TINY, "--sessions-dir", str(tmp_path)]
    assert cli(*start, "--virtual-subject", "4", "--no-input", "--seed", "9").code == 0
    extra = ["--virtual-subject", "4", "--no-input"] if command == "resume" else []
    for subject in (["21"], ["--subject", "21"]):
        r = cli("session", command, *subject, "--sessions-dir", str(tmp_path), *extra)
        if command == "resume":  # complete: refused the same way both times, naming the subject
            assert r.code == 1 and "subject 21 is already complete" in r.err, r.err
        else:
            assert r.code == 0, r.err
    both = cli("session", command, "21", "--subject", "22", "--sessions-dir", str(tmp_path))
    assert both.code == 2 and "two subjects given" in both.err
    neither = cli("session", command, "--sessions-dir", str(tmp_path))
    assert neither.code == 2 and "SUBJECT: missing" in neither.err


def test_bad_group_and_bad_model_are_usage_errors(cli, tmp_path: Path):
    r = cli("session", "start", "07", "--group", "F", "--sessions-dir", str(tmp_path))
    assert r.code == 2 and "'F': use female, male or undisclosed" in r.err
    assert len(r.err.strip().splitlines()) == 1 and not (tmp_path / "07").exists()
    r = cli("session", "refit", "07", "--model", "bogus", "--sessions-dir", str(tmp_path))
    assert r.code == 2 and "choose linear, ideal-point or ideal-point-lead" in r.err
