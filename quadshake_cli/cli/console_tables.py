"""Rich renderables for the nouns (tables and panels); no I/O here."""

from __future__ import annotations

from rich.table import Table
from rich.text import Text

from quadshake_cli.study.protocol import Protocol


def protocol_table(p: Protocol) -> Table:
    """The protocol's settings, one row each, with units."""
    table = Table(title=f"Protocol {p.name}", caption=p.source, show_lines=False)
    table.add_column("setting")
    table.add_column("value")
    r = p.ranges
    rows = [
        ("amplitude", f"{r.amplitude_cm.low:g}–{r.amplitude_cm.high:g} cm"),
        ("frequency", f"{r.frequency_hz.low:g}–{r.frequency_hz.high:g} Hz"),
        ("stiffness k", f"{r.stiffness.low:g}–{r.stiffness.high:g} N/m"),
        ("handshake duration", f"{r.duration_s:g} s (return {p.return_s:g} s)"),
        ("grasp timeout", f"{p.grasp_timeout_s:g} s"),
        (
            "candidates",
            f"{p.random_candidates} random + {len(p.passive_stiffness)} passive "
            f"(k = {', '.join(f'{k:g}' for k in p.passive_stiffness)} N/m)",
        ),
        ("training", f"{p.training_pairs} pairs, query {p.query}"),
        ("optimized rating", " / ".join(p.ratings)),
        (
            "validation",
            f"{p.validation_pairs} pairs, perturb "
            + ", ".join(f"{k} ±{v:g}" for k, v in p.perturbations.items()),
        ),
        (
            "controller",
            f"{p.controller.rate_hz:g} Hz, Kd = {p.controller.kd_ratio:g}·Kp, "
            f"Kd_joint = {p.controller.kd_joint:g} N·m·s/rad, waiting k {p.controller.waiting_stiffness:g} N/m",
        ),
        (
            "grasp",
            f"{p.grasp.detector}: |τ| > {p.grasp.threshold * 100:g} % of nominal in ≥ "
            f"{p.grasp.min_joints} of 3 FR joints",
        ),
        ("learner", ", ".join(f"{k} {v}" for k, v in p.learner.items())),
        ("sha256", p.sha256[:16]),
    ]
    for name, value in rows:
        table.add_row(name, value)
    return table


#: Below this many columns, tables that would cut values are printed as one block per row.
WIDE_COLUMNS = 100
ANSWER_WORDS = {"A": "A preferred", "B": "B preferred", "equal": "about equal"}
PHASE_ANSWERS = "training pairs / optimized rating / validation pairs"


def handshake_words(h: dict | None) -> str:
    """A recorded handshake as the live screen shows it (passive: a = f = 0)."""
    if h is None:
        return "—"
    from quadshake_cli.study.session import handshake_from

    return handshake_from(h).label()


def _or_not_given(value) -> str:
    return "not given" if value is None or value == "" else str(value)


def _answer(t: dict) -> str:
    if t["answer"] is None:
        return "not answered"
    words = ANSWER_WORDS.get(t["answer"], t["answer"])
    slot = t.get("optimized_slot")
    if slot and t["answer"] in ("A", "B"):
        words += " (the optimum)" if t["answer"] == slot else " (the perturbed one)"
    return words


def _performed(t: dict) -> str:
    recordings = t["recordings"]
    replays = max((r.get("replay", 0) for r in recordings), default=0)
    text = f"{len(recordings)} handshake{'' if len(recordings) == 1 else 's'}"
    return text + (f", replayed {replays}×" if replays else "")


def undone_beliefs(beliefs: list[dict]) -> list[bool]:
    """For each belief update: True if the answer it took in was later undone (u)."""
    marks = []
    for i, b in enumerate(beliefs):
        marks.append(any(later["answers"] < b["answers"] for later in beliefs[i + 1 :]))
    return marks


def _long_format(title: str, rows: list[dict[str, str]]) -> Table:
    """One block per row, `field: value` lines: nothing is cut however narrow the output."""
    table = Table(title=title, show_header=False, show_lines=True, expand=False)
    table.add_column("row", overflow="fold")
    for row in rows:
        table.add_row(Text("\n".join(f"{k}: {v}" for k, v in row.items())))
    return table


def fitted_table(
    title: str,
    rows: list[dict[str, str]],
    width: int | None,
    caption: str = "",
    narrow_columns: int = 0,
) -> Table:
    """A table that never cuts a value: cells fold inside their column, and below WIDE_COLUMNS
    a table of more than narrow_columns columns becomes one block per row. Cells are plain
    text (a unit like "[cm]" is not taken for Rich markup)."""
    columns = list(rows[0]) if rows else []
    if width is not None and width < WIDE_COLUMNS and len(columns) > narrow_columns:
        table = _long_format(title, rows)
        table.caption = caption or None
        return table
    table = Table(title=title, caption=caption or None)
    for column in columns:
        table.add_column(Text(column), overflow="fold")
    for row in rows:
        table.add_row(*(Text(str(v)) for v in row.values()))
    return table


_table = fitted_table


def uncut(table: Table) -> Table:
    """The same Rich table with every column folding its long words instead of cutting them
    with "…" (a pipe or an 80-column log keeps every value)."""
    for column in table.columns:
        column.overflow = "fold"
    return table


def session_tables(summary: dict, width: int | None = None) -> list:
    """`session show`: the session's facts, its trials with answers, what happened (interruptions,
    resumes, replays), its beliefs (undone ones marked) and optimum. width: the console's columns
    (narrow: one block per row instead of cut cells)."""
    facts = Table(title=f"Subject {summary['subject']}", show_header=False)
    facts.add_column("key", no_wrap=True)
    facts.add_column("value", overflow="fold")
    meta = summary["metadata"]
    kind = "pilot" if summary["pilot"] else "a real subject"
    where = "simulator" if summary["simulated"] else "robot"
    answers = summary["answers"]
    for key, value in (
        ("status", summary["status"]),
        ("data", f"{kind}, on the {where} (backend {summary['backend']})"),
        ("seed", str(summary["seed"])),
        ("started", summary["started_at"]),
        ("group", _or_not_given(meta.get("group"))),
        ("age", _or_not_given(meta.get("age"))),
        ("operator", _or_not_given(meta.get("operator"))),
        (
            "protocol",
            f"{summary['protocol'].get('name')} (sha256 {summary['protocol_sha256'][:12]})",
        ),
        (
            "answers",
            f"{answers.get('training', 0)} / {answers.get('optimized', 0)} / "
            f"{answers.get('validation', 0)} ({PHASE_ANSWERS})",
        ),
        ("rating", _or_not_given(summary["rating"])),
        (
            "validation",
            f"{summary['validation']['optimized_wins']} of {summary['validation']['pairs']} "
            "pairs won by the optimum",
        ),
    ):
        facts.add_row(key, value)
    trial_rows = [
        {
            "trial": t["trial"],
            "phase": t["phase"],
            "handshake A (O: optimized)": handshake_words(
                t["handshakes"].get("A") or t["handshakes"].get("O")
            ),
            "handshake B": handshake_words(t["handshakes"].get("B")),
            "answer": _answer(t),
            "performed": _performed(t),
        }
        for t in summary["trials"]
    ]
    out = [facts, _table("Trials", trial_rows, width)]
    history = [
        {"when": e.get("t", "")[:19].replace("T", " "), "what": f"interrupted: {e.get('reason')}"}
        for e in summary.get("interruptions", [])
    ]
    history += [
        {"when": e.get("t", "")[:19].replace("T", " "), "what": f"resumed on {e.get('backend')}"}
        for e in summary.get("resumes", [])
    ]
    history.sort(key=lambda row: row["when"])
    history += [
        {"when": "", "what": f"{t['trial']} replayed {_performed(t).split(', replayed ')[1]}"}
        for t in summary["trials"]
        if ", replayed " in _performed(t)
    ]
    if history:
        out.append(_table("What happened (interruptions, resumes, replays)", history, width))
    if summary["beliefs"]:
        marks = undone_beliefs(summary["beliefs"])
        rows = []
        for b, undone in zip(summary["beliefs"], marks, strict=True):
            best = b["best"]
            row = {
                "answers": str(b["answers"]) + (" (undone)" if undone else ""),
            }
            if "mean" in b:
                row["weights a / f / k"] = " ".join(f"{x:+.2f}" for x in b["mean"])
            row["best candidate"] = handshake_words(best)
            rows.append(row)
        caption = (
            "weights: the belief's mean weight of amplitude, frequency and stiffness, from −1 to +1 "
            "(+: more is preferred); (undone): that answer was taken back with u"
        )
        out.append(_table("Belief after each answer", rows, width, caption=caption))
    if summary["optimum"]:
        o = summary["optimum"]
        out.append(
            f"optimum: {handshake_words(o['handshake'])} (model {o.get('model')}, "
            f"chosen from the {'candidates' if o.get('mode') == 'candidates' else 'whole ranges'})"
        )
    return out
