from pathlib import Path

import numpy as np

from quadshake_cli.analysis.synthetic_study import write_synthetic_study


def test_analyze_turns_sessions_into_csvs_tables_and_figures(cli, tmp_path: Path):
    sessions = tmp_path / "sessions"
    write_synthetic_study(
        sessions, 3, np.random.default_rng(0), training_pairs=3, validation_pairs=2
    )
    (sessions / "bad").mkdir()
    (sessions / "bad" / "session.yaml").write_text("subject: [\n")
    out = tmp_path / "report"
    r = cli("analyze", "--sessions-dir", str(sessions), "--out", str(out), "--include-pilot")
    assert r.code == 0, r.err
    assert "analysed 3 subject(s), 33 handshakes" in r.err
    assert any(
        line.startswith("warning: ") and "bad/session.yaml" in line for line in r.err.splitlines()
    )
    for name in (
        "handshakes.csv",
        "subjects.csv",
        "tables.md",
        "tables.tex",
        "correlation.png",
        "satisfaction.png",
        "beliefs/beliefs_all.png",
        "sample_1.png",
        "metrics.png",
    ):
        assert (out / name).is_file(), name
    import pandas as pd

    assert len(pd.read_csv(out / "handshakes.csv")) == 33
    page = (out / "index.html").read_text(encoding="utf-8")  # the self-contained HTML report
    assert "bad/session.yaml" in page and page.count("data:image/png;base64,") >= 6
    assert "optimum.png" not in page and (out / "optimum.png").is_file()  # embedded, not linked
    assert "Table II" in r.out or "Optimized" in r.out or "optimized" in r.out


def test_analyze_without_sessions_is_one_clear_line(cli, tmp_path: Path):
    r = cli("analyze", "--sessions-dir", str(tmp_path / "none"), "--out", str(tmp_path / "o"))
    assert r.code == 1 and "no sessions folder" in r.err
    (tmp_path / "empty").mkdir()
    r = cli("analyze", "--sessions-dir", str(tmp_path / "empty"), "--out", str(tmp_path / "o"))
    assert r.code == 1 and "no session to analyse" in r.err and len(r.err.strip().splitlines()) == 1


def test_analyze_workers_option(cli, tmp_path: Path):
    sessions = tmp_path / "sessions"
    write_synthetic_study(
        sessions, 1, np.random.default_rng(2), training_pairs=2, validation_pairs=1
    )
    r = cli("analyze", "--sessions-dir", str(sessions), "--out", str(tmp_path / "o"),
            "--include-pilot", "--workers", "1")  # fmt: skip
    assert r.code == 0, r.err
    assert "analysed 1 subject(s), 7 handshakes" in r.err
    r = cli("analyze", "--sessions-dir", str(sessions), "--workers", "0")
    assert r.code == 2 and "--workers" in r.err and "Traceback" not in r.err


def test_analyze_again_says_what_came_from_the_cache(cli, tmp_path: Path):
    sessions = tmp_path / "sessions"
    write_synthetic_study(
        sessions, 1, np.random.default_rng(3), training_pairs=2, validation_pairs=1
    )
    args = ("analyze", "--sessions-dir", str(sessions), "--out", str(tmp_path / "o"),
            "--include-pilot", "--workers", "1")  # fmt: skip
    r = cli(*args)
    assert "computing the metrics of 7 handshake(s) …" in r.err and "cache" not in r.err
    r = cli(*args)
    assert r.code == 0 and "7 handshakes (7 from earlier runs' cache)" in r.err
    r = cli(*args, "--no-cache")
    assert r.code == 0 and "7 handshakes;" in r.err


def test_tables_in_80_columns_keep_every_value_and_table_ii_its_units(tmp_path: Path):
    import io

    from quadshake_cli.cli.environment import Environment
    from quadshake_cli.cli.main import run

    sessions = tmp_path / "sessions"
    write_synthetic_study(
        sessions, 3, np.random.default_rng(0), training_pairs=3, validation_pairs=2
    )
    out, err = io.StringIO(), io.StringIO()
    env = Environment(stdout=out, stderr=err, width=80, no_color=True)
    argv = ["analyze", "--sessions-dir", str(sessions), "--out", str(tmp_path / "r")]
    assert run([*argv, "--include-pilot", "--workers", "1"], env) == 0, err.getvalue()
    text = out.getvalue()
    assert "…" not in text and max(len(line) for line in text.splitlines()) <= 80
    assert "[cm]" in text and "[Hz]" in text and "[N/m]" in text  # Table II's units
    # Every wide table prints one block per row: `column: value` for every cell.
    blocks = [b for b in (tmp_path / "r" / "tables.md").read_text().split("### ") if b.strip()]
    wide = 0
    for block in blocks:
        lines = [line for line in block.splitlines() if line.startswith("|")]
        header = [c.strip() for c in lines[0].strip("|").split(" | ")]
        if len(header) <= 5:
            continue
        wide += 1
        for line in lines[2:]:
            cells = [c.strip().replace("\\|", "|") for c in line.strip("|").split(" | ")]
            for column, cell in zip(header, cells, strict=True):
                if len(column) + len(cell) < 70:
                    assert f"{column}: {cell}" in text, (column, cell)
    assert wide >= 1
