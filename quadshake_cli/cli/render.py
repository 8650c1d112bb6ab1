"""Rich renderables for the nouns (tables and panels); no I/O here."""

from __future__ import annotations

from rich.table import Table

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


def session_tables(summary: dict) -> list:
    """`session show`: the session's facts, its trials with answers, its beliefs and optimum."""
    facts = Table(title=f"Subject {summary['subject']}", show_header=False)
    facts.add_column("key")
    facts.add_column("value")
    meta = summary["metadata"]
    for key, value in (
        ("status", summary["status"]),
        ("pilot / simulated", f"{summary['pilot']} / {summary['simulated']}"),
        ("backend", summary["backend"]),
        ("seed", str(summary["seed"])),
        ("started", summary["started_at"]),
        ("group, age, operator", f"{meta.get('group')}, {meta.get('age')}, {meta.get('operator')}"),
        (
            "protocol",
            f"{summary['protocol'].get('name')} (sha256 {summary['protocol_sha256'][:12]})",
        ),
        ("rating", str(summary["rating"])),
        (
            "validation",
            f"{summary['validation']['optimized_wins']}/{summary['validation']['pairs']} won by the optimum",
        ),
    ):
        facts.add_row(key, value)
    trials = Table(title="Trials")
    for column in ("trial", "phase", "A / O", "B", "answer", "recordings"):
        trials.add_column(column)
    for t in summary["trials"]:
        hs = t["handshakes"]
        first = hs.get("A") or hs.get("O")

        def label(h):
            return (
                "—"
                if h is None
                else f"{h['amplitude_cm']:g} cm {h['frequency_hz']:g} Hz k {h['stiffness']:g}"
            )

        trials.add_row(
            t["trial"],
            t["phase"],
            label(first),
            label(hs.get("B")),
            str(t["answer"]),
            str(len(t["recordings"])),
        )
    out = [facts, trials]
    if summary["beliefs"]:
        beliefs = Table(title="Belief after each answer (best candidate)")
        for column in ("answers", "mean", "amplitude cm", "frequency Hz", "stiffness N/m"):
            beliefs.add_column(column)
        for b in summary["beliefs"]:
            best = b["best"]
            beliefs.add_row(
                str(b["answers"]),
                " ".join(f"{x:+.2f}" for x in b["mean"]),
                f"{best['amplitude_cm']:.1f}",
                f"{best['frequency_hz']:.2f}",
                f"{best['stiffness']:.0f}",
            )
        out.append(beliefs)
    if summary["optimum"]:
        h = summary["optimum"]["handshake"]
        out.append(
            f"optimum: {h['amplitude_cm']:g} cm, {h['frequency_hz']:g} Hz, k {h['stiffness']:g} N/m "
            f"({summary['optimum'].get('model')}, {summary['optimum'].get('mode')})"
        )
    return out
