"""`report/index.html`: the whole analysis in one self-contained page that opens from the output
folder in any browser — tables, figures (embedded as data URIs), exclusions, protocols, version.

No external file, script, style sheet or font is referenced: the page can be mailed or archived.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
from collections.abc import Iterable, Mapping
from pathlib import Path

from quadshake_cli.analysis.table import Table

INDEX = "index.html"

#: What each figure shows, in the order the page presents them (files not written are skipped).
FIGURE_CAPTIONS = {
    "optimum.png": "Each subject's learned optimum in parameter space, coloured by group; "
    "passive optima (a = f = 0) on their own panel.",
    "validation.png": "Validation: share of pairs won by the optimum per perturbed parameter and "
    "direction (bars: all subjects, with wins / decided pairs; dots: one subject each).",
    "satisfaction.png": "Satisfaction with the optimized handshake, per group.",
    "metrics.png": "Metrics per handshake category and group, n handshakes under each box.",
    "correlation.png": "Pearson correlations across subjects, with p-values and n.",
    "beliefs/beliefs_all.png": "Belief evolution of every subject over their training answers.",
    **{
        f"sample_{n}.png": f"Sample handshake {n}: foot height and joint torques (its title says "
        "which handshake and why it was picked: lowest DTW, highest DTW or largest |ψ|)."
        for n in (1, 2, 3)
    },
}

STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2rem auto;
       max-width: 70rem; padding: 0 1rem; color: #1b1b1b; line-height: 1.45; }
h1 { font-size: 1.6rem; } h2 { font-size: 1.25rem; margin-top: 2.2rem;
     border-bottom: 1px solid #ccc; padding-bottom: .2rem; }
table { border-collapse: collapse; margin: .6rem 0 .3rem; font-size: .9rem; }
caption { text-align: left; font-weight: 600; padding-bottom: .3rem; }
th, td { border: 1px solid #bbb; padding: .25rem .55rem; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
p.note { font-size: .85rem; color: #444; margin: .15rem 0; }
figure { margin: 1.2rem 0; } figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: .9rem; color: #333; }
.meta td:first-child { font-weight: 600; white-space: nowrap; }
"""


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def table_html(table: Table) -> str:
    """One analysis Table: caption, header, rows, notes below."""
    head = "".join(f"<th>{_e(c)}</th>" for c in table.columns)
    rows = "".join(
        "<tr>" + "".join(f"<td>{_e(cell)}</td>" for cell in row) + "</tr>" for row in table.rows
    )
    notes = "".join(f'<p class="note">{_e(n)}</p>' for n in table.notes)
    return (
        f'<section id="{_e(table.key)}"><table><caption>{_e(table.title)}</caption>'
        f"<thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>{notes}</section>"
    )


def figure_html(path: Path, caption: str) -> str:
    """A PNG embedded as a data URI, with its caption and alt text."""
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return (
        f'<figure><img src="data:image/png;base64,{data}" alt="{_e(caption)}">'
        f"<figcaption>{_e(caption)}</figcaption></figure>"
    )


def _meta_rows(rows: Iterable[tuple[str, str]]) -> str:
    body = "".join(f"<tr><td>{_e(k)}</td><td>{_e(v)}</td></tr>" for k, v in rows)
    return f'<table class="meta"><tbody>{body}</tbody></table>'


def report_html(
    tables: list[Table],
    out_dir: Path,
    *,
    left_out: Mapping[str, str],
    warnings: list[str],
    protocols: list[dict],
    n_subjects: int,
    n_handshakes: int,
    version: str,
    generated: str | None = None,
) -> str:
    """The page as text. out_dir: where the figures were written (they are read and embedded)."""
    out_dir = Path(out_dir)
    generated = generated or _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>quadshake report — {n_subjects} subjects</title>",
        f"<style>{STYLE}</style></head><body>",
        "<h1>Handshake-preference study: report</h1>",
        _meta_rows(
            [
                ("subjects analysed", str(n_subjects)),
                ("handshakes analysed", str(n_handshakes)),
                ("tool", f"quadshake {version}"),
                ("generated", generated),
            ]
        ),
        "<h2>Protocol</h2>",
    ]
    if protocols:
        rows = [
            (p.get("name", "?"), f"{p.get('description', '')} (sha256 {p.get('sha256', '')[:12]}; "
             f"subjects: {', '.join(p.get('subjects', []))})")
            for p in protocols
        ]  # fmt: skip
        parts.append(_meta_rows(rows))
    else:
        parts.append('<p class="note">No protocol snapshot was found in the records.</p>')
    parts.append("<h2>Exclusions and warnings</h2>")
    if left_out or warnings:
        items = [f"<li>left out: {_e(s)} ({_e(why)})</li>" for s, why in left_out.items()]
        items += [f"<li>warning: {_e(w)}</li>" for w in warnings]
        parts.append(f'<ul id="exclusions">{"".join(items)}</ul>')
    else:
        parts.append('<p id="exclusions">No session was left out and no file was malformed.</p>')
    parts.append("<h2>Tables</h2>")
    parts.extend(table_html(t) for t in tables)
    parts.append("<h2>Figures</h2>")
    for name, caption in FIGURE_CAPTIONS.items():
        if (out_dir / name).is_file():
            parts.append(figure_html(out_dir / name, caption))
    beliefs = sorted((out_dir / "beliefs").glob("beliefs_*.png"))
    singles = [p for p in beliefs if p.name != "beliefs_all.png"]
    if singles:
        parts.append("<h2>Belief evolution per subject</h2>")
        for p in singles:
            subject = p.stem.removeprefix("beliefs_")
            parts.append(figure_html(p, f"Belief evolution of subject {subject}."))
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def protocols_of(sessions_dir: Path, subjects: Iterable[str]) -> list[dict]:
    """The protocols the analysed subjects ran (name, description, sha256, subjects), read from
    their session.yaml snapshots."""
    import yaml

    found: dict[str, dict] = {}
    for subject in subjects:
        path = Path(sessions_dir) / str(subject) / "session.yaml"
        try:
            summary = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
        except (OSError, yaml.YAMLError):
            continue
        protocol = summary.get("protocol") or {}
        sha = str(summary.get("protocol_sha256") or "")
        if not protocol and not sha:
            continue  # records without a protocol snapshot (e.g. synthetic studies)
        entry = found.setdefault(
            sha,
            {
                "name": protocol.get("name", "?"),
                "description": " ".join(str(protocol.get("description", "")).split()),
                "sha256": sha,
                "subjects": [],
            },
        )
        entry["subjects"].append(str(subject))
    return list(found.values())


def write_html_report(out_dir: Path, **content) -> Path:
    """Write out_dir/index.html atomically (content: report_html's keyword arguments)."""
    from quadshake_cli.records.atomic import atomic_write_text

    out_dir = Path(out_dir)
    path = out_dir / INDEX
    atomic_write_text(path, report_html(content.pop("tables"), out_dir, **content))
    return path
