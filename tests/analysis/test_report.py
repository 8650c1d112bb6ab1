from __future__ import annotations

from quadshake_cli.analysis.report import study_tables, write_tables


def test_every_table_is_written_as_markdown_and_latex(study, tmp_path):
    handshakes, subjects = study
    tables = study_tables(handshakes, subjects)
    keys = [t.key for t in tables]
    assert keys == [
        "table2",
        "table3",
        "exclusions",
        "within_subject",
        "mixed",
        "torque",
        "satisfaction",
        "validation",
        "per_subject",
        "passive",
        "correlation",
    ]
    paths = write_tables(tables, tmp_path / "out")
    assert len(paths) == 2 * (len(tables) + 1)
    md = (tmp_path / "out" / "tables.md").read_text()
    assert md.count("### ") == len(tables)
    tex = (tmp_path / "out" / "table2.tex").read_text()
    assert tex.startswith(r"\begin{table}") and r"\pm" in tex
