"""Per-metric exclusions: which subjects are left out of which metric's tables, and why.

The paper left 5 of its 25 subjects out of the torque row of Table III "as their mean torque
drastically increased during the optimized handshakes" (they had drifted away from the nominal paw
position). Such a rule is an analysis choice, so it is written down, applied to one metric, and
every subject it removes is listed in the report with the reason. Rules come from a YAML file,
``exclusions.yaml`` in the sessions folder (the study's decisions live with its records)::

    mean_abs_torque_nm:
      - optimized_increase_pct: 50     # optimized mean > learning mean by more than 50 %
      - subjects: ["07", "12"]         # named by hand, with the reason
        reason: moved away from the robot during the optimized handshakes (operator note)

The CSVs keep every value; only the tables, tests and models use the excluded frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from quadshake_cli.analysis import schema as s
from quadshake_cli.analysis.table import Table, fmt

EXCLUSIONS_FILE = "exclusions.yaml"


class ExclusionError(ValueError):
    """An exclusions file that cannot be used; str() is one line naming the file and the key."""


@dataclass(frozen=True)
class ExclusionRule:
    """metric: a metric column; subjects + reason: named by hand; optimized_increase_pct: the
    paper's kind of rule — a subject whose mean over optimized handshakes exceeds their mean over
    learning handshakes by more than this share (%) is left out of that metric."""

    metric: str
    subjects: tuple[str, ...] = ()
    reason: str = ""
    optimized_increase_pct: float | None = None

    def describe(self) -> str:
        if self.optimized_increase_pct is not None:
            return f"optimized mean > learning mean by more than {self.optimized_increase_pct:g} %"
        return self.reason or "named by hand"


@dataclass(frozen=True)
class Exclusion:
    """One subject left out of one metric, and why (with the numbers that decided it)."""

    metric: str
    subject: str
    reason: str


def find_exclusions(handshakes, rules: list[ExclusionRule]) -> list[Exclusion]:
    """Every (metric, subject) the rules remove, in rule order, each subject once per metric."""
    out: list[Exclusion] = []
    seen: set[tuple[str, str]] = set()
    for rule in rules:
        s.check_handshakes(handshakes, (rule.metric,))
        found: list[tuple[str, str]] = []
        if rule.optimized_increase_pct is not None:
            means = handshakes.pivot_table(
                index="subject", columns="category", values=rule.metric, aggfunc="mean"
            )
            for sid, row in means.iterrows():
                learn, opt = row.get("learning", np.nan), row.get("optimized", np.nan)
                if not (np.isfinite(learn) and np.isfinite(opt)) or learn <= 0:
                    continue
                increase = 100.0 * (opt - learn) / learn
                if increase > rule.optimized_increase_pct:
                    found.append(
                        (
                            str(sid),
                            f"{rule.describe()}: {fmt(learn, 2)} → {fmt(opt, 2)} "
                            f"(+{increase:.0f} %)",
                        )
                    )
        known = set(handshakes["subject"].astype(str))
        for sid in rule.subjects:
            if sid in known:
                found.append((sid, rule.reason or "named by hand"))
        for sid, reason in found:
            if (rule.metric, sid) not in seen:
                seen.add((rule.metric, sid))
                out.append(Exclusion(rule.metric, sid, reason))
    return out


def apply_exclusions(handshakes, exclusions: list[Exclusion]):
    """A copy of handshakes with each excluded subject's value of that metric set to NaN."""
    frame = handshakes.copy()
    for e in exclusions:
        mask = frame["subject"].astype(str) == e.subject
        frame.loc[mask, e.metric] = np.nan
    return frame


def load_exclusion_rules(path: Path) -> list[ExclusionRule]:
    """The rules of an exclusions YAML file ({metric: [rule, ...]}); [] if the file is absent."""
    import yaml

    path = Path(path)
    if not path.exists():
        return []
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ExclusionError(f"{path}: cannot read it ({type(exc).__name__})") from None
    if data is None:
        return []
    if not isinstance(data, dict):
        raise ExclusionError(f"{path}: expected a mapping of metric → list of rules")
    known = {*s.METRICS, *s.EXTRA_METRICS}
    rules = []
    for metric, entries in data.items():
        if metric not in known:
            raise ExclusionError(
                f"{path}: {metric}: not a metric; expected one of {', '.join(sorted(known))}"
            )
        if not isinstance(entries, list):
            raise ExclusionError(f"{path}: {metric}: expected a list of rules")
        for i, entry in enumerate(entries):
            rules.append(_rule(path, f"{metric}[{i}]", metric, entry))
    return rules


def _rule(path: Path, where: str, metric: str, entry) -> ExclusionRule:
    if not isinstance(entry, dict) or not entry:
        raise ExclusionError(f"{path}: {where}: expected a mapping")
    unknown = set(entry) - {"subjects", "reason", "optimized_increase_pct"}
    if unknown:
        raise ExclusionError(
            f"{path}: {where}: unknown key {sorted(unknown)[0]!r}; expected subjects, "
            "reason or optimized_increase_pct"
        )
    if "optimized_increase_pct" in entry:
        value = entry["optimized_increase_pct"]
        if isinstance(value, bool) or not isinstance(value, int | float) or value < 0:
            raise ExclusionError(
                f"{path}: {where}.optimized_increase_pct: found {value!r}, expected a number ≥ 0"
            )
        return ExclusionRule(metric, optimized_increase_pct=float(value))
    subjects = entry.get("subjects")
    reason = entry.get("reason")
    if not isinstance(subjects, list) or not subjects:
        raise ExclusionError(f"{path}: {where}.subjects: expected a list of subject IDs")
    if not isinstance(reason, str) or not reason.strip():
        raise ExclusionError(f"{path}: {where}.reason: say why these subjects are left out")
    return ExclusionRule(metric, tuple(str(x) for x in subjects), reason.strip())


def exclusions_table(exclusions: list[Exclusion], rules: list[ExclusionRule]) -> Table:
    labels = {**s.METRICS, **s.EXTRA_METRICS}
    rows = tuple((labels.get(e.metric, e.metric), e.subject, e.reason) for e in exclusions)
    if rules:
        listed = "; ".join(f"{labels.get(r.metric, r.metric)}: {r.describe()}" for r in rules)
        notes = (f"Rules: {listed}.", f"{len(exclusions)} (metric, subject) exclusion(s).")
    else:
        notes = (
            f"No exclusion rule ({EXCLUSIONS_FILE} in the sessions folder): every subject "
            "counts in every metric.",
        )
    return Table(
        key="exclusions",
        title="Exclusions applied to the metric tables",
        columns=("Metric", "Subject", "Why"),
        rows=rows,
        notes=notes,
    )
