import subprocess
import sys
import time
from pathlib import Path

import yaml

from quadshake_cli.paths import protocols_dir


def test_show_prints_the_papers_values(cli):
    r = cli("protocol", "show", "chappuis2024")
    assert r.code == 0, r.err
    assert "1–10 cm" in r.out and "1–3.5 Hz" in r.out and "30–200 N/m" in r.out
    assert "12 random + 3 passive (k = 30, 115, 200 N/m)" in r.out
    assert max(len(line) for line in r.out.splitlines()) <= 100


def test_validate_good_and_broken_files(cli, tmp_path: Path):
    data = yaml.safe_load((protocols_dir() / "chappuis2024.yaml").read_text())
    data["training"]["pairs"] = 500
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(data))
    good = cli("protocol", "validate", str(protocols_dir() / "chappuis2024.yaml"))
    assert good.code == 0 and good.out.startswith("ok: ")
    r = cli("protocol", "validate", str(protocols_dir() / "chappuis2024.yaml"), str(bad))
    assert r.code == 3
    lines = r.err.strip().splitlines()
    assert lines == [
        f"invalid: {bad}: training.pairs: found 500, expected at most 105, the number of "
        "distinct pairs of 15 candidates"
    ]


def test_show_of_a_missing_protocol_is_one_line_exit_3_without_traceback(cli):
    r = cli("protocol", "show", "does-not-exist")
    assert r.code == 3
    assert len(r.err.strip().splitlines()) == 1 and "Traceback" not in r.err
    assert "does-not-exist.yaml: found no such file" in r.err


def test_list_shows_the_shipped_protocols(cli):
    r = cli("protocol", "list")
    assert r.code == 0 and "chappuis2024" in r.out


def test_usage_errors_exit_2(cli):
    assert cli("protocol", "frobnicate").code == 2
    assert cli("--no-such-flag").code == 2
    # one line each, naming what is wrong and where the help is
    for argv, what in (
        (("analyze", "--workers", "0"), "'--workers': Input should be greater than or equal to 1"),
        (
            ("session", "start"),
            "SUBJECT: missing: give it as an argument (e.g. 07) or as --subject",
        ),
        (("protocol", "frobnicate"), "No such command 'frobnicate'"),
    ):
        r = cli(*argv)
        assert r.code == 2 and r.err.count("\n") == 1, r.err
        assert r.err.startswith("quadshake: ") and what in r.err
        assert (
            f"(see 'quadshake {' '.join(argv[:1])}" in r.err or "(see 'quadshake --help')" in r.err
        )


def test_version_and_fast_help():
    exe = [sys.executable, "-m", "quadshake_cli"]
    version = subprocess.run([*exe, "--version"], capture_output=True, text=True, check=True)
    assert version.stdout.startswith("quadshake 0.")
    # --help must not import numpy, scipy, pandas, pybullet or matplotlib (that is what keeps it fast).
    probe = (
        "import sys, quadshake_cli.cli.app as a; "
        "print(sorted(m for m in ('numpy','scipy','pandas','pybullet','matplotlib') if m in sys.modules))"
    )
    loaded = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, check=True
    )
    assert loaded.stdout.strip() == "[]"
    start = time.perf_counter()
    subprocess.run([*exe, "--help"], capture_output=True, check=True)
    assert (
        time.perf_counter() - start < 5.0
    )  # a sanity bound only; the 0.3 s target is in make bench


def test_validation_blind_is_true_by_default_and_must_be_a_boolean(cli, tmp_path: Path):
    from quadshake_cli.study.protocol import load_protocol

    assert load_protocol("chappuis2024").blind_validation is True
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: chappuis2024\nname: bad\nvalidation:\n  blind: maybe\n")
    r = cli("protocol", "validate", str(bad))
    assert r.code == 3 and "validation.blind: found 'maybe', expected true or false" in r.err
