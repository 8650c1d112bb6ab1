from __future__ import annotations

from quadshake_cli.analysis.table import Table
from quadshake_cli.analysis.table_format import latex_escape, to_latex, to_markdown

TABLE = Table(
    "table9",
    "Errors [%]",
    ("Metric", "Value"),
    (("a_b", "1.0 ± 0.5"), ("x|y", "–")),
    ("Note with 50 %.",),
)


def test_markdown_layout():
    text = to_markdown(TABLE)
    lines = text.splitlines()
    assert lines[0] == "### Errors [%]"
    assert lines[2] == "| Metric | Value |"
    assert lines[3] == "|---|---|"
    assert lines[5] == r"| x\|y | – |"
    assert lines[-1] == "*Note with 50 %.*"


def test_latex_escapes_and_structure():
    text = to_latex(TABLE)
    assert r"\caption{Errors [\%]}" in text
    assert r"\label{tab:table9}" in text
    assert r"a\_b & 1.0 $\pm$ 0.5 \\" in text
    assert r"\begin{tabular}{lc}" in text
    assert text.count(r"\hline") == 3
    assert latex_escape("χ² < 5 & 10 %") == r"$\chi$$^2$ $<$ 5 \& 10 \%"
