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
