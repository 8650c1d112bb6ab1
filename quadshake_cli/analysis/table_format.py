"""Markdown and LaTeX renderings of a Table (Rich rendering lives in cli/)."""

from __future__ import annotations

from quadshake_cli.analysis.table import Table

_LATEX_SPECIAL = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
    "±": r"$\pm$",
    "–": "--",
    "—": "---",
    "−": "$-$",
    "·": r"$\cdot$",
    "≤": r"$\leq$",
    "≥": r"$\geq$",
    "<": r"$<$",
    ">": r"$>$",
    "χ": r"$\chi$",
    "²": r"$^2$",
    "ψ": r"$\psi$",
    "τ": r"$\tau$",
    "Δ": r"$\Delta$",
}


def latex_escape(text: str) -> str:
    """Text safe inside a LaTeX tabular cell (special characters and the few symbols we use)."""
    return "".join(_LATEX_SPECIAL.get(ch, ch) for ch in text)


def _md_cell(text: str) -> str:
    return text.replace("|", r"\|")


def to_markdown(table: Table) -> str:
    """A GitHub-flavoured Markdown table with the title as a heading and notes below."""
    lines = [f"### {table.title}", ""]
    lines.append("| " + " | ".join(_md_cell(c) for c in table.columns) + " |")
    lines.append("|" + "|".join("---" for _ in table.columns) + "|")
    lines.extend("| " + " | ".join(_md_cell(c) for c in row) + " |" for row in table.rows)
    if table.notes:
        lines.append("")
        lines.extend(f"*{note}*" for note in table.notes)
    return "\n".join(lines) + "\n"


def to_latex(table: Table) -> str:
    """A booktabs-free LaTeX table (tabular with \\hline) with caption, label and notes."""
    spec = "l" + "c" * (len(table.columns) - 1)
    lines = [
        r"\begin{table}[t]",
        r"\centering",
        rf"\caption{{{latex_escape(table.title)}}}",
        rf"\label{{tab:{table.key}}}",
        rf"\begin{{tabular}}{{{spec}}}",
        r"\hline",
        " & ".join(latex_escape(c) for c in table.columns) + r" \\",
        r"\hline",
    ]
    lines.extend(" & ".join(latex_escape(c) for c in row) + r" \\" for row in table.rows)
    lines.append(r"\hline")
    lines.append(r"\end{tabular}")
    for note in table.notes:
        lines.append(rf"\par\footnotesize {latex_escape(note)}")
    lines.append(r"\end{table}")
    return "\n".join(lines) + "\n"
