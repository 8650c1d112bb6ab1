"""Grasp detection from the FR joint torques, one sample at a time.

The paper's rule: a grasp is detected when at least 2 of the 3 FR joint torques exceed 150 % of their
nominal (waiting) values. Nominal torques are the mean over ``nominal_window_s`` after ``settle_s`` of
waiting. The condition must hold for ``debounce_s``.

The ratio rule may require a least absolute rise, ``ratio_floor_nm``: |τ| > max(threshold·|τ_nom|,
|τ_nom| + floor), so that small waiting torques do not make torque noise a grasp.

The "ratio" rule is blind to pushes that unload gravity (they lower |τ|); the "deviation" rule,
|τ − τ_nom| > (threshold − 1)·|τ_nom| + floor, trips on both.
"""

from __future__ import annotations

from quadshake_cli.handshake.kinematics import Vec3
from quadshake_cli.handshake.settings import GraspSettings

DETECTORS = ("ratio", "deviation")


class GraspDetector:
    """Feed it torques (N·m) every control step of dt_s seconds; it says when a grasp happened."""

    def __init__(self, settings: GraspSettings, dt_s: float) -> None:
        if settings.detector not in DETECTORS:
            raise ValueError(f"grasp detector {settings.detector!r}, expected one of {DETECTORS}")
        self.settings = settings
        self.dt_s = dt_s
        self._settle_steps = round(settings.settle_s / dt_s)
        self._window_steps = max(1, round(settings.nominal_window_s / dt_s))
        self._debounce_steps = max(1, round(settings.debounce_s / dt_s))
        self.reset()

    def reset(self) -> None:
        """Start a new wait: forget the nominal torques."""
        self._steps = 0
        self._sum = [0.0, 0.0, 0.0]
        self._held = 0
        self.nominal: Vec3 | None = None
        self.tripped = False

    @property
    def ready(self) -> bool:
        """True once the nominal torques are known and grasps can be detected."""
        return self.nominal is not None

    def over(self, tau: Vec3) -> int:
        """How many joints are over the threshold for torques tau (0 before nominal is known)."""
        nominal = self.nominal
        if nominal is None:
            return 0
        s = self.settings
        count = 0
        if s.detector == "ratio":
            floor = s.ratio_floor_nm
            for value, nom in zip(tau, nominal, strict=True):
                if abs(value) > max(s.threshold * abs(nom), abs(nom) + floor):
                    count += 1
        else:
            margin = s.threshold - 1.0
            for value, nom in zip(tau, nominal, strict=True):
                if abs(value - nom) > margin * abs(nom) + s.floor_nm:
                    count += 1
        return count

    def feed(self, tau: Vec3) -> bool:
        """Take one torque sample; True from the step the grasp is detected on."""
        if self.tripped:
            return True
        self._steps += 1
        if self.nominal is None:
            if self._steps > self._settle_steps:
                for i in range(3):
                    self._sum[i] += tau[i]
                if self._steps >= self._settle_steps + self._window_steps:
                    n = self._window_steps
                    self.nominal = (self._sum[0] / n, self._sum[1] / n, self._sum[2] / n)
            return False
        if self.over(tau) >= self.settings.min_joints:
            self._held += 1
            if self._held >= self._debounce_steps:
                self.tripped = True
        else:
            self._held = 0
        return self.tripped
