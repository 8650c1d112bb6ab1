"""`Protocol`: everything a study needs, loaded from YAML and validated with one clear message.

A protocol file may start from another with ``base: NAME`` and override some keys (deep merge).
Errors name the file, the key path, what was found and what was expected.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from quadshake_cli.handshake.params import ParameterRanges, Range
from quadshake_cli.handshake.settings import ControllerSettings, GraspSettings
from quadshake_cli.handshake.validation_rule import AT_EDGE_RULES
from quadshake_cli.paths import protocols_dir

DEFAULT_PROTOCOL = "chappuis2024"
PERTURBABLE = ("amplitude_cm", "frequency_hz", "stiffness")
UNITS = {"amplitude_cm": "cm", "frequency_hz": "Hz", "stiffness": "N/m"}
_MISSING = object()


class ProtocolError(ValueError):
    """A protocol file is missing, unreadable or invalid. str() is one line for the operator."""

    def __init__(self, source: str, key: str, found: str, expected: str) -> None:
        self.source, self.key, self.found, self.expected = source, key, found, expected
        where = f"{source}: {key}" if key else source
        super().__init__(f"{where}: found {found}, expected {expected}")


def _describe(value: Any) -> str:
    if isinstance(value, str):  # a long text (or another file's contents) is never echoed
        return (
            repr(value)
            if len(value) <= 60 and "\n" not in value
            else f"a text of {len(value)} characters"
        )
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if value is None:
        return "nothing (null)"
    return f"{value!r}"


class _Section:
    """Reads one mapping of the YAML, tracking its key path and the keys it has consumed."""

    def __init__(self, data: Any, path: str, source: str) -> None:
        if not isinstance(data, dict):
            raise ProtocolError(source, path or "(top level)", _describe(data), "a mapping")
        self.data, self.path, self.source = data, path, source
        self.used: set[str] = set()

    def key(self, name: str) -> str:
        return f"{self.path}.{name}" if self.path else name

    def fail(self, name: str, found: Any, expected: str) -> ProtocolError:
        return ProtocolError(self.source, self.key(name), _describe(found), expected)

    def raw(self, name: str, default: Any = _MISSING) -> Any:
        self.used.add(name)
        if name in self.data:
            return self.data[name]
        if default is _MISSING:
            raise ProtocolError(self.source, self.key(name), "no value", "this key to be set")
        return default

    def section(self, name: str, optional: bool = False) -> _Section:
        value = self.raw(name, {} if optional else _MISSING)
        return _Section(value, self.key(name), self.source)

    def number(
        self,
        name: str,
        default: Any = _MISSING,
        *,
        unit: str = "",
        low: float | None = None,
        high: float | None = None,
        positive: bool = False,
        integer: bool = False,
    ) -> float:
        value = self.raw(name, default)
        kind = "an integer" if integer else "a number"
        what = f"{kind}{f' in {unit}' if unit else ''}"
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(name, value, what)
        if integer and not float(value).is_integer():
            raise self.fail(name, value, what)
        if not math.isfinite(value):
            raise self.fail(name, value, f"a finite {kind[2:] if integer else 'number'}")
        if positive and value <= 0:
            raise self.fail(name, value, f"{what} greater than 0")
        if low is not None and value < low:
            raise self.fail(name, value, f"{what} of at least {low:g}")
        if high is not None and value > high:
            raise self.fail(name, value, f"{what} of at most {high:g}")
        return int(value) if integer else float(value)

    def choice(self, name: str, choices: tuple[str, ...], default: Any = _MISSING) -> str:
        value = self.raw(name, default)
        if value not in choices:
            raise self.fail(name, value, "one of " + ", ".join(choices))
        return value

    def boolean(self, name: str, default: Any = _MISSING) -> bool:
        value = self.raw(name, default)
        if not isinstance(value, bool):
            raise self.fail(name, value, "true or false")
        return value

    def text(self, name: str, default: Any = _MISSING) -> str:
        value = self.raw(name, default)
        if not isinstance(value, str) or not value.strip():
            raise self.fail(name, value, "a non-empty text")
        return value

    def finish(self) -> None:
        unknown = sorted(set(self.data) - self.used, key=str)
        if unknown:
            name = str(unknown[0])
            known = ", ".join(sorted(self.used))
            raise ProtocolError(self.source, self.key(name), "an unknown key", f"one of {known}")


@dataclass(frozen=True)
class Protocol:
    """A validated study protocol. Units: cm, Hz, N/m, s (see protocols/chappuis2024.yaml)."""

    name: str
    description: str
    ranges: ParameterRanges
    return_s: float
    grasp_timeout_s: float
    random_candidates: int
    passive_stiffness: tuple[float, ...]
    training_pairs: int
    query: str
    counterbalance: bool
    ratings: tuple[str, ...]
    validation_pairs: int
    perturbations: dict[str, float]
    controller: ControllerSettings
    grasp: GraspSettings
    learner: dict[str, Any]
    #: validation.blind: the operator's screen does not show which side of a pair is the optimum
    blind_validation: bool = True
    source: str = "<memory>"
    sha256: str = ""
    mapping: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)
    validation_at_edge: str = "inward"

    @property
    def n_candidates(self) -> int:
        return self.random_candidates + len(self.passive_stiffness)

    def learner_settings(self):
        """The learner section as ``quadshake_cli.learning.LearnerSettings``."""
        from quadshake_cli.learning import LearnerSettings

        return LearnerSettings(**self.learner, query=self.query)

    def with_overrides(self, **changes: Any) -> Protocol:
        """A copy with dataclass fields replaced (e.g. a short test protocol)."""
        return replace(self, **changes)


SAFE_RANGES_KEY = "safe_ranges"


@dataclass(frozen=True)
class SafeRanges:
    """robots/go1.yaml's ``safe_ranges:``: Cartesian stiffness k (N/m), damping ratio kd_ratio (s),
    control rates (Hz). A protocol outside them is refused."""

    stiffness: Range
    damping_ratio: Range
    rates_hz: tuple[float, ...]


def load_safe_ranges(robot_yaml: Path | None = None) -> SafeRanges:
    """The safe ranges of the robot model (default: the shipped robots/go1.yaml)."""
    import yaml

    from quadshake_cli.paths import robots_dir

    path = Path(robot_yaml) if robot_yaml is not None else Path(robots_dir()) / "go1.yaml"
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    data = (yaml.load(path.read_text(encoding="utf-8"), Loader=loader) or {}).get(SAFE_RANGES_KEY)
    section = _Section(data, SAFE_RANGES_KEY, str(path))
    stiffness = _range(section, "cartesian_stiffness_n_per_m", "N/m", 0.0)
    damping = section.section("damping_ratio_s")
    damping_range = Range(damping.number("min", unit="s", low=0), damping.number("max", unit="s"))
    damping.finish()
    rates = section.raw("control_rate_hz")
    if not isinstance(rates, list) or not rates or not all(isinstance(r, int) for r in rates):
        raise section.fail("control_rate_hz", rates, "a list of rates in Hz")
    section.finish()
    return SafeRanges(stiffness, damping_range, tuple(float(r) for r in rates))


def _within_safe(source: str, key: str, value: float, allowed: Range, what: str) -> None:
    if not allowed.low <= value <= allowed.high:
        raise ProtocolError(
            source,
            key,
            f"{value:g}",
            f"{allowed.low:g}–{allowed.high:g} {what} (robots/go1.yaml {SAFE_RANGES_KEY})",
        )


def _range(section: _Section, name: str, unit: str, low_bound: float) -> Range:
    sub = section.section(name)
    low = sub.number("min", unit=unit, low=low_bound)
    high = sub.number("max", unit=unit, low=low_bound)
    sub.finish()
    if low >= high:
        raise ProtocolError(
            section.source, sub.key("min"), f"min {low:g} ≥ max {high:g}", "min < max"
        )
    return Range(low, high)


def _learner(section: _Section, query: Any) -> tuple[dict[str, Any], str]:
    """The ``learner:`` section and ``training.query``, checked by learning.LearnerSettings (the
    one place their rules live; its error becomes the protocol's one line at the key's place in
    the file): (the learner section's settings, the query)."""
    from dataclasses import asdict, fields

    from quadshake_cli.learning.settings import LearnerSettingError, LearnerSettings

    given = {
        f.name: section.raw(f.name, f.default) for f in fields(LearnerSettings) if f.name != "query"
    }
    try:
        settings = LearnerSettings(**given, query=query)
    except LearnerSettingError as exc:
        key = "training.query" if exc.key == "query" else section.key(exc.key)
        raise ProtocolError(section.source, key, _describe(exc.value), exc.expected) from None
    learner = {name: value for name, value in asdict(settings).items() if name in given}
    return learner, settings.query


def protocol_from_mapping(data: Any, source: str = "<memory>", sha256: str = "") -> Protocol:
    """Validate a parsed YAML mapping (after any ``base:`` merge) and build the Protocol."""
    top = _Section(data, "", source)
    name = top.text("name")
    description = top.raw("description", "")
    if not isinstance(description, str):
        raise top.fail("description", description, "a text")
    top.raw("base", None)

    params = top.section("parameters")
    amplitude = _range(params, "amplitude_cm", "cm", 0.0)
    frequency = _range(params, "frequency_hz", "Hz", 0.0)
    stiffness = _range(params, "stiffness", "N/m", 0.0)
    params.finish()
    safe = load_safe_ranges()
    _within_safe(source, "parameters.stiffness.min", stiffness.low, safe.stiffness, "N/m")
    _within_safe(source, "parameters.stiffness.max", stiffness.high, safe.stiffness, "N/m")
    if amplitude.high > 10.0:
        raise ProtocolError(
            source, "parameters.amplitude_cm.max", f"{amplitude.high:g}", "at most 10 cm (features)"
        )
    if frequency.high > 3.5:
        raise ProtocolError(
            source,
            "parameters.frequency_hz.max",
            f"{frequency.high:g}",
            "at most 3.5 Hz (features)",
        )

    hs = top.section("handshake")
    duration = hs.number("duration_s", unit="s", positive=True, high=60)
    return_s = hs.number("return_s", 1.0, unit="s", positive=True, high=10)
    timeout = hs.number("grasp_timeout_s", 60.0, unit="s", positive=True)
    hs.finish()

    cand = top.section("candidates")
    n_random = cand.number("random", integer=True, low=0, high=1000)
    passive = cand.raw("passive_stiffness", [])
    if not isinstance(passive, list):
        raise cand.fail("passive_stiffness", passive, "a list of stiffness values in N/m")
    for i, k in enumerate(passive):
        if isinstance(k, bool) or not isinstance(k, int | float):
            raise ProtocolError(source, f"candidates.passive_stiffness[{i}]", _describe(k), "N/m")
        if not stiffness.contains(float(k)):
            raise ProtocolError(
                source,
                f"candidates.passive_stiffness[{i}]",
                f"{k:g} N/m",
                f"a stiffness within parameters.stiffness ({stiffness.low:g}–{stiffness.high:g} N/m)",
            )
    cand.finish()
    n_candidates = n_random + len(passive)
    if n_candidates < 2:
        raise ProtocolError(
            source, "candidates", f"{n_candidates} candidate(s)", "at least 2 to form a pair"
        )

    train = top.section("training")
    max_pairs = n_candidates * (n_candidates - 1) // 2
    pairs = train.number("pairs", integer=True, low=1)
    if pairs > max_pairs:
        raise train.fail(
            "pairs",
            pairs,
            f"at most {max_pairs}, the number of distinct pairs of {n_candidates} candidates",
        )
    query = train.raw("query", "random")  # checked with the learner's settings
    counterbalance = train.boolean("counterbalance", True)
    train.finish()

    opt = top.section("optimized")
    ratings = opt.raw("rating", ["happy", "neutral", "displeased"])
    if (
        not isinstance(ratings, list)
        or len(ratings) < 2
        or not all(isinstance(r, str) and r for r in ratings)
        or len(set(ratings)) != len(ratings)
    ):
        raise opt.fail("rating", ratings, "a list of at least 2 distinct labels")
    opt.finish()

    val = top.section("validation")
    perturb_section = val.section("perturbations")
    ranges_by_name = {"amplitude_cm": amplitude, "frequency_hz": frequency, "stiffness": stiffness}
    perturbations: dict[str, float] = {}
    for key in list(perturb_section.data):
        if key not in PERTURBABLE:
            continue
        delta = perturb_section.number(key, unit=UNITS[key], positive=True)
        span = ranges_by_name[key].span
        if 2 * delta > span:
            raise perturb_section.fail(
                key,
                delta,
                f"at most {span / 2:g} {UNITS[key]} (half the range) so that one direction always fits",
            )
        perturbations[key] = delta
    perturb_section.finish()
    vpairs = val.number("pairs", integer=True, low=0)
    if vpairs > 2 * len(perturbations):
        raise val.fail(
            "pairs", vpairs, f"at most {2 * len(perturbations)} (± for each perturbed parameter)"
        )
    at_edge = val.choice("at_edge", AT_EDGE_RULES, "inward")
    blind = val.boolean("blind", True)
    val.finish()

    ctl = top.section("controller")
    controller = ControllerSettings(
        rate_hz=ctl.number("rate_hz", 1000, unit="Hz", low=100, high=1000),
        kd_ratio=ctl.number("kd_ratio", 0.02, unit="s", low=0, high=1),
        kd_joint=ctl.number("kd_joint", 0.8, unit="N·m·s/rad", low=0, high=10),
        waiting_stiffness=ctl.number(
            "waiting_stiffness", stiffness.high, unit="N/m", low=stiffness.low, high=stiffness.high
        ),
    )
    ctl.finish()
    if controller.rate_hz not in safe.rates_hz:
        raise ProtocolError(
            source,
            "controller.rate_hz",
            f"{controller.rate_hz:g} Hz",
            " or ".join(f"{r:g}" for r in safe.rates_hz)
            + f" Hz (robots/go1.yaml {SAFE_RANGES_KEY})",
        )
    _within_safe(source, "controller.kd_ratio", controller.kd_ratio, safe.damping_ratio, "s")
    controller = replace(controller, max_stiffness=safe.stiffness.high)

    gr = top.section("grasp")
    grasp = GraspSettings(
        detector=gr.choice("detector", ("ratio", "deviation"), "ratio"),
        threshold=gr.number("threshold", 1.5, low=1.01, high=100),
        min_joints=gr.number("min_joints", 2, integer=True, low=1, high=3),
        nominal_window_s=gr.number("nominal_window_s", 1.0, unit="s", positive=True, high=10),
        settle_s=gr.number("settle_s", 1.0, unit="s", low=0, high=10),
        debounce_s=gr.number("debounce_s", 0.02, unit="s", low=0, high=1),
        floor_nm=gr.number("floor_nm", 0.05, unit="N·m", low=0, high=5),
        ratio_floor_nm=gr.number("ratio_floor_nm", 0.0, unit="N·m", low=0, high=5),
    )
    gr.finish()

    le = top.section("learner")
    learner, query = _learner(le, query)
    le.finish()
    top.finish()

    return Protocol(
        name=name,
        description=description.strip(),
        ranges=ParameterRanges(amplitude, frequency, stiffness, duration),
        return_s=return_s,
        grasp_timeout_s=timeout,
        random_candidates=n_random,
        passive_stiffness=tuple(float(k) for k in passive),
        training_pairs=pairs,
        query=query,
        counterbalance=counterbalance,
        ratings=tuple(ratings),
        validation_pairs=vpairs,
        validation_at_edge=at_edge,
        perturbations=perturbations,
        controller=controller,
        grasp=grasp,
        learner=learner,
        blind_validation=blind,
        source=source,
        sha256=sha256,
        mapping=data,
    )


def _deep_merge(base: dict, override: dict) -> dict:
    merged = dict(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _deep_merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def resolve_protocol_path(name_or_path: str | Path) -> Path:
    """A file path as given, or the name of a protocol shipped in protocols/."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path
    return protocols_dir() / f"{name_or_path}.yaml"


#: The largest protocol file read (a protocol is ~2 KiB; /dev/zero would never end).
MAX_PROTOCOL_BYTES = 256 * 1024
#: Deepest nesting of mappings / lists accepted (a protocol has 3 levels).
MAX_DEPTH = 20
#: Longest integer accepted, in digits (Python refuses to parse more than 4300).
MAX_DIGITS = 30


class _Refused(Exception):
    """Raised by the loader for what YAML allows but a protocol never holds."""

    def __init__(self, found: str, line: int) -> None:
        super().__init__(found)
        self.found, self.line = found, line


def _protocol_loader():
    """A yaml.SafeLoader that refuses duplicate keys, deep nesting and huge integers."""
    import yaml

    class ProtocolLoader(yaml.SafeLoader):
        depth = 0

        def compose_node(self, parent, index):  # type: ignore[override]
            self.depth += 1
            try:
                if self.depth > MAX_DEPTH:
                    raise _Refused(
                        f"nesting deeper than {MAX_DEPTH} levels (nested too deeply)",
                        self.peek_event().start_mark.line + 1,
                    )
                return super().compose_node(parent, index)
            finally:
                self.depth -= 1

        def construct_mapping(self, node, deep=False):  # type: ignore[override]
            seen: set = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=True)
                try:
                    duplicate = key in seen
                except TypeError:  # an unhashable key: let PyYAML report it
                    break
                if duplicate:
                    raise _Refused(
                        f"duplicate key {_describe(key)} at line {key_node.start_mark.line + 1}",
                        key_node.start_mark.line + 1,
                    )
                seen.add(key)
            return super().construct_mapping(node, deep=deep)

        def construct_yaml_int(self, node):  # type: ignore[override]
            digits = sum(ch.isdigit() for ch in str(node.value))
            if digits > MAX_DIGITS:
                raise _Refused(
                    f"an integer too long ({digits} digits) at line {node.start_mark.line + 1}",
                    node.start_mark.line + 1,
                )
            return super().construct_yaml_int(node)

    ProtocolLoader.add_constructor("tag:yaml.org,2002:int", ProtocolLoader.construct_yaml_int)
    return ProtocolLoader


def _read_bytes(path: Path) -> bytes:
    """The file's bytes, refusing what is not a regular file of at most MAX_PROTOCOL_BYTES."""
    import stat

    source = str(path)
    try:
        if not stat.S_ISREG(path.stat().st_mode):
            raise ProtocolError(source, "", "not a regular file", "a protocol YAML file")
        with open(path, "rb") as fh:
            raw = fh.read(MAX_PROTOCOL_BYTES + 1)
    except FileNotFoundError:
        raise ProtocolError(source, "", "no such file", "a protocol YAML file") from None
    except OSError as exc:
        raise ProtocolError(
            source, "", f"an unreadable file ({exc.strerror})", "a readable file"
        ) from None
    if len(raw) > MAX_PROTOCOL_BYTES:
        raise ProtocolError(
            source,
            "",
            f"a file larger than {MAX_PROTOCOL_BYTES // 1024} KiB",
            "a protocol YAML file (a few KiB)",
        )
    return raw


def _read_mapping(path: Path, chain: tuple[Path, ...] = ()) -> tuple[dict, bytes]:
    import yaml

    source = str(path)
    raw = _read_bytes(path)
    try:
        data = yaml.load(raw, Loader=_protocol_loader())  # noqa: S506  a SafeLoader subclass
    except _Refused as exc:
        raise ProtocolError(source, "", exc.found, "a protocol YAML file") from None
    except RecursionError:
        raise ProtocolError(source, "", "nesting nested too deeply", "a protocol") from None
    except (yaml.YAMLError, ValueError) as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark else "somewhere"
        raise ProtocolError(source, "", f"invalid YAML at {where}", "well-formed YAML") from None
    if not isinstance(data, dict):
        raise ProtocolError(source, "(top level)", _describe(data), "a mapping of sections")
    base = data.get("base")
    if base is not None:
        if not isinstance(base, str) or not base.strip():
            raise ProtocolError(source, "base", _describe(base), "the name of another protocol")
        if ("/" in base or "." in base) and Path(base).suffix not in (".yaml", ".yml"):
            raise ProtocolError(
                source, "base", _describe(base), "a protocol's name or a .yaml / .yml file"
            )
        base_path = resolve_protocol_path(base)
        if base_path.resolve() in chain or base_path.resolve() == path.resolve():
            raise ProtocolError(source, "base", repr(base), "no cycle of base protocols")
        parent, _ = _read_mapping(base_path, (*chain, path.resolve()))
        parent.pop("base", None)
        data = _deep_merge(parent, data)
    return data, raw


def load_protocol(name_or_path: str | Path) -> Protocol:
    """Load and validate a protocol by name (protocols/NAME.yaml) or path. Raises ProtocolError."""
    path = resolve_protocol_path(name_or_path)
    data, raw = _read_mapping(path)
    return protocol_from_mapping(data, source=str(path), sha256=hashlib.sha256(raw).hexdigest())


def list_protocols() -> list[Path]:
    """The protocol files shipped with quadshake, by name."""
    return sorted(protocols_dir().glob("*.yaml"))
