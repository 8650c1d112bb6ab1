"""The operator's screen: every line current, in words, blind during validation."""

import io
from pathlib import Path

import pytest
import yaml
from rich.console import Console

from quadshake_cli.cli.session_screen import WEIGHT_NOTE, status_line, status_panel
from quadshake_cli.study.runner import Status

SHORT = str(Path(__file__).resolve().parents[1] / "data" / "short.yaml")
TINY = str(Path(__file__).resolve().parents[1] / "data" / "tiny.yaml")


def render(status: Status, width: int = 100) -> str:
    console = Console(file=io.StringIO(), width=width, no_color=True, force_terminal=False)
    console.print(status_panel(status))
    return console.file.getvalue()


def status(**changes) -> Status:
    base = Status(subject="07", records="/tmp/sessions/07", pilot=False, backend="sim")
    for key, value in changes.items():
        setattr(base, key, value)
    return base


def test_belief_rows_use_words_and_explain_the_weight():
    s = status(
        phase="training",
        trial="T03",
        index=3,
        total=10,
        belief=[("amplitude_cm", "w +0.74  best 9.20 cm"), ("answers", "2")],
    )
    text = render(s)
    assert "amplitude" in text and "weight +0.74" in text and "best 9.20 cm" in text
    assert "amplitude_cm" not in text and "w +0.74" not in text
    assert " ".join(WEIGHT_NOTE.split()[:6]) in " ".join(text.split())
    assert "training — trial T03 (3 of 10)" in text and "simulator (PyBullet)" in text


def test_a_passive_best_candidate_reads_passive_not_zero():
    rows = [("amplitude_cm", "w +0.01  best 0.00 cm"), ("frequency_hz", "w -0.94  best 0.00 Hz"),
            ("stiffness", "w -0.33  best 30.00 N/m")]  # fmt: skip
    text = render(status(phase="training", belief=rows))
    assert text.count("best: passive (a = f = 0)") == 2 and "0.00 cm" not in text
    assert "best 30.00 N/m" in text


def test_a_replay_and_a_pending_answer_are_labelled():
    s = status(slot="B", replay=2, handshake="3.0 cm, 1.50 Hz, k 115 N/m", pending="b (B), …")
    text = render(s)
    assert "B (replay 2): 3.0 cm, 1.50 Hz, k 115 N/m" in text
    assert "pending" in text and "b (B), …" in text
    assert "pending: b (B)" in status_line(s)


def test_blind_validation_hides_the_belief():
    belief = [("amplitude_cm", "w +0.74  best 9.20 cm")]
    blind = render(status(phase="validation", blind=True, belief=belief))
    assert "9.20" not in blind and "hidden during blind validation" in blind
    seen = render(status(phase="validation", blind=False, belief=belief))
    assert "best 9.20 cm" in seen


def _lines(err: str) -> list[str]:
    return [line for line in err.splitlines() if line.startswith("[")]


def test_a_wrong_key_is_refused_on_screen_and_the_message_goes_with_the_next_answer(cli, tmp_path):
    # T01: u (nothing to undo: not offered) then a; T02: a; rating: u (not offered) then h; V01: a.
    r = cli(
        "session", "start", "31", "--protocol", TINY, "--sessions-dir", str(tmp_path),
        "--seed", "3", "--consent", "--group", "male", "--age", "30", "--operator", "AB",
        keys="u a a u h a",
    )  # fmt: skip
    assert r.code == 0, r.err
    lines = _lines(r.err)
    refused = [i for i, line in enumerate(lines) if "'u' is not a key here" in line]
    assert len(refused) == 2
    for i in refused:  # the next line (the answer) no longer carries the refusal
        assert "is not a key here" not in lines[i + 1]
    assert any("last answer: T01: A preferred" in line for line in lines)
    assert not any("robot: done" in line or "robot: waiting |" in line for line in lines)
    answers = {
        t["trial"]: t["answer"]
        for t in yaml.safe_load((tmp_path / "31" / "session.yaml").read_text())["trials"]
    }
    assert answers == {"T01": "A", "T02": "A", "OPT": "happy", "V01": "A"}


def _validation_run(cli, tmp_path: Path, protocol: str, subject: str) -> tuple[list[str], dict]:
    r = cli(
        "session", "start", subject, "--protocol", protocol, "--sessions-dir", str(tmp_path),
        "--seed", "3", "--consent", "--group", "male", "--age", "30", "--operator", "AB",
        keys="a a h a",
    )  # fmt: skip
    assert r.code == 0, r.err
    summary = yaml.safe_load((tmp_path / subject / "session.yaml").read_text())
    return [line for line in _lines(r.err) if line.startswith("[validation")], summary


def test_validation_is_blind_by_default_and_the_records_keep_the_truth(cli, tmp_path: Path):
    lines, summary = _validation_run(cli, tmp_path, TINY, "B1")
    optimum = next(t for t in summary["trials"] if t["trial"] == "OPT")["handshakes"]["O"]
    shown = f"{optimum['amplitude_cm']:.1f} cm"
    assert lines and all(shown not in line for line in lines)
    assert all("optimum" not in line and "perturbed" not in line for line in lines)
    assert any("values hidden (blind validation)" in line for line in lines)
    v01 = next(t for t in summary["trials"] if t["trial"] == "V01")
    assert v01["optimized_slot"] in ("A", "B") and v01["alternative"]  # the truth is recorded
    # validation.blind: false shows the values and which side was the optimum
    open_protocol = tmp_path / "open.yaml"
    open_protocol.write_text(f"base: {TINY}\nname: open\nvalidation:\n  blind: false\n")
    lines, summary = _validation_run(cli, tmp_path, str(open_protocol), "B2")
    assert any("the optimum" in line or "the perturbed one" in line for line in lines)


# --- session show / refit ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def interrupted_and_resumed(tmp_path_factory) -> Path:
    """T01 a, T02 replayed then q; resumed: u (T01 undone), T01 b, T02 a, rating h, V01 a."""
    from quadshake_cli.cli.environment import Environment
    from quadshake_cli.cli.main import run

    folder = tmp_path_factory.mktemp("shown")

    def invoke(argv, keys):
        env = Environment(
            stdout=io.StringIO(), stderr=io.StringIO(), stdin=io.StringIO(keys), width=100,
            no_color=True,
        )  # fmt: skip
        return run(argv, env)

    start = ["session", "start", "21", "--protocol", TINY, "--sessions-dir", str(folder)]
    meta = ["--seed", "3", "--consent", "--group", "male", "--operator", "AB", "--age", "30"]
    assert invoke(start + meta, "a r q") == 130
    assert invoke(["session", "resume", "21", "--sessions-dir", str(folder)], "u b a h a") == 0
    return folder


def test_show_lists_history_marks_undone_beliefs_and_prints_passive_words(
    cli, interrupted_and_resumed
):
    r = cli("session", "show", "21", "--sessions-dir", str(interrupted_and_resumed))
    assert r.code == 0, r.err
    text = r.out
    assert "interrupted: operator stop" in text and "resumed on sim" in text
    assert "T02 replayed 1×" in text
    assert "1 (undone)" in text and text.count("(undone)") == 2  # the row and the caption
    assert "passive, k " in text and "0 cm 0 Hz" not in text
    assert "None" not in text
    assert "2 / 1 / 1 (training pairs / optimized rating / validation pairs)" in text
    assert "A / O" not in text


def test_show_in_80_columns_cuts_no_value(cli, interrupted_and_resumed):
    from quadshake_cli.cli.environment import Environment
    from quadshake_cli.cli.main import run

    out = io.StringIO()
    env = Environment(stdout=out, stderr=io.StringIO(), width=80, no_color=True)
    assert run(["session", "show", "21", "--sessions-dir", str(interrupted_and_resumed)], env) == 0
    text = out.getvalue()
    assert "…" not in text and max(len(line) for line in text.splitlines()) <= 80
    assert "handshake A (O: optimized): " in text  # the long format: field: value
    summary = yaml.safe_load((interrupted_and_resumed / "21" / "session.yaml").read_text())
    for t in summary["trials"]:
        assert f"trial: {t['trial']}" in text


def test_refit_json_intervals_inside_the_ranges_and_save_beside_the_session(
    cli, interrupted_and_resumed
):
    import json

    folder = interrupted_and_resumed / "21"
    before = (folder / "session.yaml").read_text()
    r = cli(
        "session", "refit", "21", "--json", "--save", "--sessions-dir", str(interrupted_and_resumed)
    )
    assert r.code == 0, r.err
    result = json.loads(r.out)
    assert result["model"] == "ideal_point" and result["training_answers"] == 2
    limits = {"amplitude_cm": (1.0, 10.0), "frequency_hz": (1.0, 3.5), "stiffness": (30.0, 200.0)}
    for name, entry in result["interval90"].items():
        low, high = limits[name]
        assert low <= entry["low"] <= entry["high"] <= high, (name, entry)
        assert entry["range"] == [low, high]
    saved = yaml.safe_load((folder / "refit-ideal_point.yaml").read_text())
    assert saved == result
    assert (folder / "session.yaml").read_text() == before  # never over the original
    text = cli("session", "refit", "21", "--sessions-dir", str(interrupted_and_resumed)).out
    assert "amplitude_cm" not in text and "90 % credible interval of amplitude: " in text
    # Two answers preferring the passive side: the posterior reaches below the active range.
    assert result["interval90"]["amplitude_cm"]["below_range"] is True
    assert "1.00–" in text and "(and below the range: towards passive, a = f = 0)" in text


def test_list_explains_its_answers_column(cli, interrupted_and_resumed):
    r = cli("session", "list", "--sessions-dir", str(interrupted_and_resumed))
    assert r.code == 0, r.err
    assert "2 / 1 / 1" in r.out
    caption = " ".join(r.out.split())
    assert "answers: training pairs / optimized rating / validation pairs answered" in caption
