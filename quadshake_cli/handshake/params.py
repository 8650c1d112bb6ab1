"""The handshake's parameters and the ranges a protocol allows for them."""

from __future__ import annotations

from dataclasses import dataclass


class ParameterError(ValueError):
    """A handshake parameter lies outside the range the protocol allows."""


@dataclass(frozen=True)
class Range:
    """A closed interval [low, high] in the unit of the parameter it bounds."""

    low: float
    high: float

    def contains(self, value: float) -> bool:
        return self.low <= value <= self.high

    @property
    def span(self) -> float:
        return self.high - self.low


@dataclass(frozen=True)
class ParameterRanges:
    """What a protocol allows: amplitude in cm, frequency in Hz, stiffness in N/m.

    Passive handshakes (amplitude = frequency = 0) are allowed besides the active ranges.
    """

    amplitude_cm: Range = Range(1.0, 10.0)
    frequency_hz: Range = Range(1.0, 3.5)
    stiffness: Range = Range(30.0, 200.0)
    duration_s: float = 3.0


@dataclass(frozen=True)
class Handshake:
    """One handshake: z(t) = z_nom + a·sin(2πft), tracked with Cartesian stiffness k.

    amplitude_cm: a in centimetres; frequency_hz: f in hertz; stiffness: Kp = k·I₃ in N/m;
    duration_s: how long the robot shakes, in seconds.
    """

    amplitude_cm: float
    frequency_hz: float
    stiffness: float
    duration_s: float = 3.0

    @property
    def is_passive(self) -> bool:
        """A passive handshake holds the paw still (a = f = 0) and only complies."""
        return self.amplitude_cm == 0.0 and self.frequency_hz == 0.0

    @property
    def amplitude_m(self) -> float:
        return self.amplitude_cm / 100.0

    def validated(self, ranges: ParameterRanges) -> Handshake:
        """Return self, or raise ParameterError naming the first value out of range."""
        if not self.duration_s > 0 or self.duration_s > 60:
            raise ParameterError(f"duration_s = {self.duration_s} s, expected 0 < duration ≤ 60 s")
        if not ranges.stiffness.contains(self.stiffness):
            raise ParameterError(
                f"stiffness = {self.stiffness:g} N/m, expected {ranges.stiffness.low:g}"
                f"–{ranges.stiffness.high:g} N/m"
            )
        if self.is_passive:
            return self
        for name, unit, value, allowed in (
            ("amplitude_cm", "cm", self.amplitude_cm, ranges.amplitude_cm),
            ("frequency_hz", "Hz", self.frequency_hz, ranges.frequency_hz),
        ):
            if not allowed.contains(value):
                raise ParameterError(
                    f"{name} = {value:g} {unit}, expected {allowed.low:g}–{allowed.high:g} {unit} "
                    "(or a passive handshake with amplitude = frequency = 0)"
                )
        return self

    def as_dict(self) -> dict[str, float]:
        # the fields by hand: dataclasses.asdict deep-copies, and the runner calls this per event
        return {
            "amplitude_cm": self.amplitude_cm,
            "frequency_hz": self.frequency_hz,
            "stiffness": self.stiffness,
            "duration_s": self.duration_s,
        }

    def label(self) -> str:
        if self.is_passive:
            return f"passive, k {self.stiffness:.0f} N/m"
        return f"{self.amplitude_cm:.1f} cm, {self.frequency_hz:.2f} Hz, k {self.stiffness:.0f} N/m"
