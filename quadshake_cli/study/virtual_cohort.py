"""`Cohort`: distributions of virtual subjects for in-silico studies, from YAML, validated.

A cohort draws, per subject: a group, a hidden preference (ideal point, importance weights, β, lapse
rate) and a hand (impedance, delay, entrainment, own motion at the preferred amplitude/frequency).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from quadshake_cli.handshake.params import ParameterRanges
from quadshake_cli.paths import cohorts_dir
from quadshake_cli.records.schema import GROUPS
from quadshake_cli.study.protocol import ProtocolError

DISTRIBUTIONS = ("uniform", "normal", "constant")


class CohortError(ProtocolError):
    """An invalid cohort file (same one-line form and exit status 3 as a protocol error)."""


@dataclass(frozen=True)
class Distribution:
    """uniform(low, high), normal(mean, std) clipped to [low, high], or constant(value)."""

    dist: str
    low: float = -math.inf
    high: float = math.inf
    mean: float = 0.0
    std: float = 0.0
    value: float = 0.0

    def draw(self, rng: np.random.Generator) -> float:
        if self.dist == "constant":
            return self.value
        if self.dist == "uniform":
            return float(rng.uniform(self.low, self.high))
        return float(np.clip(rng.normal(self.mean, self.std), self.low, self.high))


def _distribution(spec: Any, source: str, key: str) -> Distribution:
    if not isinstance(spec, dict) or spec.get("dist") not in DISTRIBUTIONS:
        raise CohortError(source, key, repr(spec), "{dist: uniform|normal|constant, ...}")
    allowed = {
        "uniform": {"low", "high"},
        "normal": {"mean", "std", "low", "high"},
        "constant": {"value"},
    }[spec["dist"]]
    extra = set(spec) - allowed - {"dist"}
    if extra:
        raise CohortError(
            source,
            f"{key}.{sorted(extra)[0]}",
            "an unknown key",
            f"one of {', '.join(sorted(allowed))}",
        )
    values = {}
    for name in allowed:
        v = spec.get(name, None)
        if v is None and not (spec["dist"] == "normal" and name in ("low", "high")):
            raise CohortError(source, f"{key}.{name}", "no value", "a number")
        if v is not None and (isinstance(v, bool) or not isinstance(v, int | float)):
            raise CohortError(source, f"{key}.{name}", repr(v), "a number")
        if v is not None:
            values[name] = float(v)
    d = Distribution(spec["dist"], **values)
    if d.dist == "uniform" and not d.low <= d.high:
        raise CohortError(source, f"{key}.low", f"low {d.low:g} > high {d.high:g}", "low ≤ high")
    if d.dist == "normal" and (d.std < 0 or d.low > d.high):
        raise CohortError(
            source, key, f"std {d.std:g}, low {d.low:g}, high {d.high:g}", "std ≥ 0 and low ≤ high"
        )
    return d


@dataclass(frozen=True)
class Cohort:
    name: str
    groups: dict[str, float]
    preference: dict[str, Distribution]
    weight_concentration: float
    hand: dict[str, Distribution]
    passive_share: float
    source: str = "<memory>"
    mapping: dict | None = None
    lead_share: float = 0.0

    def draw(self, rng: np.random.Generator, ranges: ParameterRanges) -> dict[str, Any]:
        """One virtual subject's description (plain values, recorded in the session metadata)."""
        names = list(self.groups)
        shares = np.array([self.groups[g] for g in names])
        group = names[int(rng.choice(len(names), p=shares / shares.sum()))]
        ideal = [
            self.preference[k].draw(rng) for k in ("amplitude_cm", "frequency_hz", "stiffness")
        ]
        ideal[2] = float(np.clip(ideal[2], ranges.stiffness.low, ranges.stiffness.high))
        weights = rng.dirichlet(np.full(3, self.weight_concentration))
        weights = weights / np.linalg.norm(weights)
        stiffness = self.hand["stiffness_npm"].draw(rng)
        passive = bool(rng.random() < self.passive_share)
        hand = {
            "mass_kg": self.hand["mass_kg"].draw(rng),
            "stiffness_npm": stiffness,
            "damping_nspm": self.hand["damping_s"].draw(rng) * stiffness,
            "delay_s": self.hand["delay_s"].draw(rng),
            "entrainment": self.hand["entrainment"].draw(rng),
            "amplitude_cm": 0.0 if passive else float(max(ideal[0], 0.5)),
            "preferred_frequency_hz": float(max(ideal[1], 1.0)),
        }
        subject = {
            "group": group,
            "ideal_point": ideal,
            "weights": [float(w) for w in weights],
            "beta": self.preference["beta"].draw(rng),
            "lapse_rate": self.preference["lapse_rate"].draw(rng),
            "hand": hand,
        }
        # drawn last and only when some people lead: cohorts without leaders draw as before
        subject["leads"] = self.lead_share > 0 and bool(rng.random() < self.lead_share)
        return subject


def _distributions(
    data: dict, name: str, keys: tuple[str, ...], also: tuple[str, ...], source: str
) -> tuple[dict, dict[str, Distribution]]:
    """The section `name`: a mapping of exactly `keys` (plus the optional `also`), each a
    Distribution. Returns the raw section and the distributions."""
    section = data.get(name)
    if not isinstance(section, dict):
        raise CohortError(source, name, repr(section), "a mapping")
    extra = set(section) - set(keys) - set(also)
    if extra:
        raise CohortError(source, f"{name}.{sorted(extra)[0]}", "an unknown key", ", ".join(keys))
    return section, {k: _distribution(section.get(k), source, f"{name}.{k}") for k in keys}


def _share_or_number(value: Any, source: str, key: str, expected: str, ok) -> float:
    """value as a float if it is a number (not a bool) that satisfies ok; else CohortError."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not ok(value):
        raise CohortError(source, key, repr(value), expected)
    return float(value)


def load_cohort(name_or_path: str | Path) -> Cohort:
    """A cohort by name (cohorts/NAME.yaml) or path; CohortError names the key that is wrong."""
    import yaml

    path = Path(name_or_path)
    if not (path.suffix in (".yaml", ".yml") or path.exists()):
        path = cohorts_dir() / f"{name_or_path}.yaml"
    source = str(path)
    try:
        data = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise CohortError(source, "", "no such file", "a cohort YAML file") from None
    except yaml.YAMLError:
        raise CohortError(source, "", "invalid YAML", "well-formed YAML") from None
    if not isinstance(data, dict):
        raise CohortError(source, "(top level)", type(data).__name__, "a mapping")
    unknown = set(data) - {"name", "groups", "preference", "hand"}
    if unknown:
        raise CohortError(
            source, sorted(unknown)[0], "an unknown key", "name, groups, preference, hand"
        )
    groups = data.get("groups", {"undisclosed": 1.0})
    if not isinstance(groups, dict) or not groups or set(groups) - set(GROUPS):
        raise CohortError(source, "groups", repr(groups), f"shares of {', '.join(GROUPS)}")
    for g, share in groups.items():
        _share_or_number(share, source, f"groups.{g}", "a share ≥ 0", lambda v: v >= 0)
    if not math.isclose(sum(groups.values()), 1.0, abs_tol=1e-6):
        raise CohortError(
            source, "groups", f"shares summing to {sum(groups.values()):g}", "a sum of 1"
        )
    needed = ("amplitude_cm", "frequency_hz", "stiffness", "beta", "lapse_rate")
    optional = ("weight_concentration", "lead_share")
    pref, preference = _distributions(data, "preference", needed, optional, source)
    concentration = _share_or_number(
        pref.get("weight_concentration", 1.0), source, "preference.weight_concentration",
        "a number > 0", lambda v: v > 0,
    )  # fmt: skip
    lead_share = _share_or_number(
        pref.get("lead_share", 0.0), source, "preference.lead_share", "a share in [0, 1]",
        lambda v: 0 <= v <= 1,
    )  # fmt: skip
    hand_keys = ("mass_kg", "stiffness_npm", "damping_s", "delay_s", "entrainment")
    hand_spec, hand = _distributions(data, "hand", hand_keys, ("passive_share",), source)
    passive_share = _share_or_number(
        hand_spec.get("passive_share", 0.0), source, "hand.passive_share", "a share in [0, 1]",
        lambda v: 0 <= v <= 1,
    )  # fmt: skip
    return Cohort(
        str(data.get("name", path.stem)),
        {k: float(v) for k, v in groups.items()},
        preference,
        float(concentration),
        hand,
        float(passive_share),
        source,
        data,
        float(lead_share),
    )
