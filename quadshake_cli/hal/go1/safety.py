"""The Go1 backend's last line of defence: every command clamped, and guards that damp the legs.

Facts from ``docs/specs/go1-model.md`` §4 (joint limits: the SDK Safety ones; torques; speeds) and
``docs/specs/go1-lowlevel-udp.md`` §6–§7 (damping = mode 0x00; PositionLimit, PowerProtect, PositionProtect).

A command is *within limits* (``violations`` returns nothing) when, for motors 0–11:
mode is 0x0A or 0x00; |tau| ≤ the joint's torque limit; 0 ≤ kp ≤ kp_max; 0 ≤ kd ≤ kd_max;
q lies inside the joint limits, or q is the PosStopF sentinel with kp = 0; dq lies within ±speed,
or dq is the VelStopF sentinel with kd = 0. Motors 12–19 carry exactly the InitCmdData defaults.
``clamp_low_cmd`` makes any command (NaN, ±inf, any mode) within limits; the bounds are taken
strictly inside their float32 neighbours, so the value decoded from the wire is within limits too.

Everything here is a pure function or a small class; time comes from an injected clock.
"""

from __future__ import annotations

import math
import threading
from array import array
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import cached_property

from quadshake_cli.hal.go1.wire import (
    MODE_DAMPING,
    MODE_OVERHEAT,
    MODE_SERVO,
    N_JOINTS,
    N_MOTORS,
    POS_STOP_F,
    VEL_STOP_F,
    LowCmd,
    LowState,
    MotorCmd,
)

JOINT_NAMES = tuple(f"{leg}_{j}" for leg in ("FR", "FL", "RR", "RL") for j in (0, 1, 2))
_RESERVED = MotorCmd()


def _f32_inside(x: float, toward: float) -> float:
    """The float32 value nearest ``x`` that does not lie beyond ``x`` (seen from ``toward``)."""
    f = array("f", (x,))[0]
    if (f > x and toward < x) or (f < x and toward > x):
        bits = array("i", array("f", (f,)).tobytes())[0]
        step = -1 if (f > x) == (f > 0) else 1  # one ULP toward ``toward`` in IEEE bit order
        f = array("f", array("i", (bits + step,)).tobytes())[0]
    return f


@dataclass(frozen=True)
class SafetyLimits:
    """Physical limits, per joint (hip, thigh, calf), identical for the four legs.

    joint_min_rad / joint_max_rad: SDK Safety limits, rad; torque_nm: N·m; speed_radps: rad/s;
    kp_max: N·m/rad; kd_max: N·m·s/rad (the largest gains this backend ever sends);
    first_torque_nm: N·m, the largest torque a joint may get in the first command after it was
    enabled (from damping); soft_start_s: s over which that bound rises to torque_nm.
    No defaults here: :meth:`go1` gives robots/go1.yaml's ``limits:`` (quadshake_cli/robot_model.py).
    """

    joint_min_rad: tuple[float, float, float]
    joint_max_rad: tuple[float, float, float]
    torque_nm: tuple[float, float, float]
    speed_radps: tuple[float, float, float]
    kp_max: float
    kd_max: float
    first_torque_nm: float
    soft_start_s: float

    def __post_init__(self) -> None:
        for lo, hi in zip(self.joint_min_rad, self.joint_max_rad, strict=True):
            if not lo < hi:
                raise ValueError(f"joint limits [{lo}, {hi}] rad are empty")
        values = (*self.torque_nm, *self.speed_radps, self.kp_max, self.kd_max,
                  self.first_torque_nm, self.soft_start_s)  # fmt: skip
        if not all(math.isfinite(v) and v >= 0 for v in values):
            raise ValueError("torque, speed and gain limits must be finite and ≥ 0")

    @classmethod
    def go1(cls, **changes: object) -> SafetyLimits:
        """The Go1's limits (robots/go1.yaml ``limits:``), with the given fields replaced."""
        from dataclasses import asdict

        from quadshake_cli.robot_model import go1_model

        return cls(**{**asdict(go1_model().limits), **changes})

    @classmethod
    def from_mapping(cls, limits: Mapping) -> SafetyLimits:
        """From a ``limits:`` section (keys as in robots/go1.yaml); a key it lacks keeps the Go1's."""
        kw: dict = {}
        for key in ("joint_min_rad", "joint_max_rad", "torque_nm", "speed_radps"):
            if key in limits:
                kw[key] = tuple(float(v) for v in limits[key])
        for key in ("kp_max", "kd_max", "first_torque_nm", "soft_start_s"):
            if key in limits:
                kw[key] = float(limits[key])
        return cls.go1(**kw)

    @cached_property
    def per_motor(self) -> tuple[tuple[float, ...], ...]:
        """Rows (q_lo, q_hi, tau, dq, kp, kd) for motors 0–11, float32-safe (see module doc)."""
        rows = []
        for i in range(N_JOINTS):
            j = i % 3
            lo, hi = self.joint_min_rad[j], self.joint_max_rad[j]
            if j == 0 and i // 3 in (0, 2):  # right legs mirror the hip interval (Go1: ±1.047)
                lo, hi = -hi, -lo
            mid = 0.5 * (lo + hi)
            rows.append(
                (
                    _f32_inside(lo, mid),
                    _f32_inside(hi, mid),
                    _f32_inside(self.torque_nm[j], 0.0),
                    _f32_inside(self.speed_radps[j], 0.0),
                    _f32_inside(self.kp_max, 0.0),
                    _f32_inside(self.kd_max, 0.0),
                )
            )
        return tuple(rows)


def _clip(x: float, lo: float, hi: float) -> float:
    """x clamped to [lo, hi]; NaN → 0 (assumes lo ≤ 0 ≤ hi)."""
    if x != x:
        return 0.0
    return lo if x < lo else hi if x > hi else float(x)


def clamp_motor(m: MotorCmd, row: tuple[float, ...]) -> MotorCmd:
    """One motor's command within limits ``row`` (see SafetyLimits.per_motor)."""
    q_lo, q_hi, tau_max, dq_max, kp_max, kd_max = row
    mode = m.mode if m.mode in (MODE_SERVO, MODE_DAMPING) else MODE_DAMPING
    tau = _clip(m.tau, -tau_max, tau_max)
    kp = _clip(m.kp, 0.0, kp_max)
    kd = _clip(m.kd, 0.0, kd_max)
    q = m.q
    if q == POS_STOP_F or q != q or q in (math.inf, -math.inf):
        q, kp = POS_STOP_F, 0.0  # no (usable) position target: no position term
    else:
        q = q_lo if q < q_lo else q_hi if q > q_hi else float(q)
    dq = m.dq
    if dq == VEL_STOP_F and kd == 0.0:
        pass
    elif dq != dq or dq == VEL_STOP_F or dq in (math.inf, -math.inf):
        dq = 0.0  # damp toward rest rather than toward an unknown velocity
    else:
        dq = -dq_max if dq < -dq_max else dq_max if dq > dq_max else float(dq)
    return MotorCmd(mode, q, dq, tau, kp, kd)


def clamp_low_cmd(cmd: LowCmd, limits: SafetyLimits) -> LowCmd:
    """A new LowCmd within limits (module doc): motors 0–11 clamped, 12–19 reset to defaults,
    header restored to FE EF / 0xFF. Never raises for any numbers a controller may produce."""
    rows = limits.per_motor
    motors = list(cmd.motors[:N_JOINTS])
    motors += [_RESERVED] * (N_JOINTS - len(motors))
    out = [clamp_motor(m, row) for m, row in zip(motors, rows, strict=True)]
    return LowCmd(out + [_RESERVED] * (N_MOTORS - N_JOINTS))


def violations(cmd: LowCmd, limits: SafetyLimits) -> list[str]:
    """Every way ``cmd`` breaks the limits (module doc), as readable strings; [] if none."""
    found: list[str] = []
    rows = limits.per_motor
    if len(cmd.motors) != N_MOTORS:
        return [f"{len(cmd.motors)} motors instead of {N_MOTORS}"]
    for i, (m, row) in enumerate(zip(cmd.motors, rows, strict=False)):
        name = JOINT_NAMES[i]
        q_lo, q_hi, tau_max, dq_max, kp_max, kd_max = row
        if m.mode not in (MODE_SERVO, MODE_DAMPING):
            found.append(f"{name}: mode 0x{m.mode:02x}")
        if not abs(m.tau) <= tau_max:
            found.append(f"{name}: tau {m.tau} N·m beyond ±{tau_max}")
        if not 0.0 <= m.kp <= kp_max:
            found.append(f"{name}: kp {m.kp} outside [0, {kp_max}]")
        if not 0.0 <= m.kd <= kd_max:
            found.append(f"{name}: kd {m.kd} outside [0, {kd_max}]")
        if not (q_lo <= m.q <= q_hi or (m.q == POS_STOP_F and m.kp == 0.0)):
            found.append(f"{name}: q {m.q} rad outside [{q_lo}, {q_hi}] (kp {m.kp})")
        if not (abs(m.dq) <= dq_max or (m.dq == VEL_STOP_F and m.kd == 0.0)):
            found.append(f"{name}: dq {m.dq} rad/s beyond ±{dq_max} (kd {m.kd})")
    for i in range(N_JOINTS, N_MOTORS):
        if cmd.motors[i] != _RESERVED:
            found.append(f"reserved slot {i} is not at its default")
    return found


def damping_cmd() -> LowCmd:
    """Damping on every leg motor: what the SDK's safety functions send on a trip.

    Motors 0–11 mode 0x00 with zero torque and gains and the stop sentinels; slots 12–19 at
    their defaults. Byte for byte the ``all_damping`` vector.
    """
    damp = MotorCmd(mode=MODE_DAMPING)
    return LowCmd([damp] * N_JOINTS + [_RESERVED] * (N_MOTORS - N_JOINTS))


# ----------------------------------------------------------------------------------------- guards


def measured_power_w(state: LowState) -> float:
    """Σ over motors 0–11 of |tau_est·dq|, W (the SDK PowerProtect's measure)."""
    return sum(abs(m.tau_est * m.dq) for m in state.motors[:N_JOINTS])


class PowerProtect:
    """The SDK's PowerProtect counter. factor is clamped to 1…10; the limit is factor × 100 W.

    Each ``check`` adds 1 to a counter (at most 10) when the measured power exceeds the limit and
    takes 1 away (at least 0) otherwise; it trips (returns False) while the counter exceeds 5, so
    six consecutive over-limit cycles trip it.
    """

    def __init__(self, factor: float = 1.0) -> None:
        self.factor = min(10.0, max(1.0, float(factor)))
        self.limit_w = self.factor * 100.0
        self.counter = 0

    def check(self, state: LowState) -> bool:
        """True while the power is acceptable; False when the guard trips."""
        if measured_power_w(state) > self.limit_w:
            self.counter = min(10, self.counter + 1)
        else:
            self.counter = max(0, self.counter - 1)
        return self.counter <= 5


def position_protect(
    state: LowState, limits: SafetyLimits, margin_rad: float = 0.087
) -> str | None:
    """The SDK's PositionProtect: the first measured joint within ``margin_rad`` of (or beyond)
    its limit, as a message; None when every joint is clear."""
    for i, (m, row) in enumerate(zip(state.motors[:N_JOINTS], limits.per_motor, strict=True)):
        q_lo, q_hi = row[0], row[1]
        if not q_lo + margin_rad < m.q < q_hi - margin_rad:
            return (
                f"{JOINT_NAMES[i]} at {m.q:.3f} rad, within {margin_rad:.3f} rad of its limits "
                f"[{q_lo:.3f}, {q_hi:.3f}]"
            )
    return None


class TiltGuard:
    """Trips when roll or pitch (IMU rpy) leaves the reference attitude by more than limit_rad.

    Without a reference (during stand → sit) only the absolute envelope is checked: |roll| ≤
    envelope_roll_rad and |pitch| ≤ envelope_pitch_rad. Non-finite angles always trip.
    """

    def __init__(
        self,
        limit_rad: float,
        envelope_roll_rad: float = math.radians(30.0),
        envelope_pitch_rad: float = math.radians(50.0),
    ) -> None:
        self.limit_rad = limit_rad
        self.envelope_roll_rad = envelope_roll_rad
        self.envelope_pitch_rad = envelope_pitch_rad
        self.reference: tuple[float, float] | None = None

    def set_reference(self, roll_rad: float, pitch_rad: float) -> None:
        self.reference = (roll_rad, pitch_rad)

    def clear_reference(self) -> None:
        self.reference = None

    def check(self, state: LowState) -> str | None:
        """A message when the body is tipping, else None."""
        roll, pitch = state.imu.rpy[0], state.imu.rpy[1]
        if not (math.isfinite(roll) and math.isfinite(pitch)):
            return f"IMU attitude not finite (roll {roll}, pitch {pitch})"
        if abs(roll) > self.envelope_roll_rad or abs(pitch) > self.envelope_pitch_rad:
            return (
                f"body tipping: roll {math.degrees(roll):.1f}°, pitch {math.degrees(pitch):.1f}° "
                f"outside ±{math.degrees(self.envelope_roll_rad):.0f}° / "
                f"±{math.degrees(self.envelope_pitch_rad):.0f}°"
            )
        if self.reference is not None:
            d_roll, d_pitch = roll - self.reference[0], pitch - self.reference[1]
            if abs(d_roll) > self.limit_rad or abs(d_pitch) > self.limit_rad:
                return (
                    f"body tipping: roll {math.degrees(d_roll):+.1f}°, pitch "
                    f"{math.degrees(d_pitch):+.1f}° from the sitting attitude (limit "
                    f"{math.degrees(self.limit_rad):.1f}°)"
                )
        return None


class Watchdog:
    """Expired when no valid LowState was fed for more than timeout_s (s, on ``clock``).

    Before the first feed it is ``expired`` but not ``fed``: nothing is known about the robot yet.
    """

    def __init__(self, timeout_s: float, clock: Callable[[], float]) -> None:
        if not timeout_s > 0:
            raise ValueError(f"watchdog timeout {timeout_s} s must be > 0")
        self.timeout_s = timeout_s
        self.clock = clock
        self.last_s: float | None = None

    @property
    def fed(self) -> bool:
        return self.last_s is not None

    def feed(self) -> None:
        self.last_s = self.clock()

    def silence_s(self) -> float:
        """Seconds since the last valid state (inf before the first)."""
        return math.inf if self.last_s is None else self.clock() - self.last_s

    def expired(self) -> bool:
        return self.silence_s() > self.timeout_s


# ------------------------------------------------------------------------------------ supervisor


# the remote's buttons: bit i of the u16 at bytes 2–3 of LowState.wirelessRemote (little-endian;
# Unitree's xKeySwitchUnion in unitree_legged_sdk's joystick.h)
REMOTE_BUTTONS = (
    "R1", "L1", "start", "select", "R2", "L2", "F1", "F2",
    "A", "B", "X", "Y", "up", "right", "down", "left",
)  # fmt: skip


def remote_buttons(state: LowState) -> int:
    """The remote's button bits in a LowState (0 when nothing is pressed or no remote)."""
    raw = state.wireless_remote
    return raw[2] | (raw[3] << 8) if len(raw) >= 4 else 0


def button_mask(names) -> int:
    """The bit mask of the named remote buttons (REMOTE_BUTTONS); ValueError for an unknown one."""
    mask = 0
    for name in names:
        if name not in REMOTE_BUTTONS:
            raise ValueError(f"unknown remote button {name!r}: one of {', '.join(REMOTE_BUTTONS)}")
        mask |= 1 << REMOTE_BUTTONS.index(name)
    return mask


@dataclass(frozen=True)
class GuardSettings:
    """watchdog_s: s without a valid LowState; tilt_limit_deg: deg from the reference attitude;
    power_factor: PowerProtect factor (limit factor × 100 W), None disables it;
    position_margin_rad: PositionProtect margin, None disables it; overheat_c: °C;
    battery_min_pct: %, a lower state of charge damps the legs (a state reporting 0 % is taken
    as "not reported"); estop_buttons: the remote's buttons (REMOTE_BUTTONS) that, held together,
    damp the legs (empty: no remote e-stop)."""

    watchdog_s: float = 0.02
    tilt_limit_deg: float = 15.0
    power_factor: float | None = 2.0  # robots/go1.yaml explains the choice
    position_margin_rad: float | None = 0.087
    overheat_c: int = 90
    battery_min_pct: int = 15
    estop_buttons: tuple[str, ...] = ("L2", "B")

    @classmethod
    def from_mapping(cls, network: Mapping) -> GuardSettings:
        """From the ``network:`` section of robots/go1.yaml (watchdog_s, tilt_limit_deg, ...)."""
        kw = {k: network[k] for k in cls.__dataclass_fields__ if k in network}
        if "estop_buttons" in kw:
            kw["estop_buttons"] = tuple(kw["estop_buttons"] or ())
        return cls(**kw)


class Safety:
    """All guards together. Feed each valid state to ``on_state``; pass each command the
    controller wants through ``command``, which returns the one to send.

    Once a guard trips the fault latches: every later command is ``damping_cmd()`` until
    ``reset()``. ``trip(reason)`` may be called from any thread (Ctrl-C, operator, session).
    Until the first valid state arrives commands are damping too, without a fault.

    PositionProtect is *disarmed* at first: a Go1 lying on the floor has its calves folded to
    within a few hundredths of a radian of their limit (−2.721 rad), so the guard would trip
    before the robot could stand. The owner arms it (``arm_position_protect``) once the robot
    stands; PositionLimit (the clamp of every joint target) is active from the first command.
    """

    def __init__(
        self,
        limits: SafetyLimits,
        guards: GuardSettings,
        clock: Callable[[], float],
    ) -> None:
        self.limits = limits
        self.guards = guards
        self.watchdog = Watchdog(guards.watchdog_s, clock)
        self.tilt = TiltGuard(math.radians(guards.tilt_limit_deg))
        self.power = PowerProtect(guards.power_factor) if guards.power_factor else None
        self._lock = threading.Lock()
        self.fault: str | None = None
        self.position_armed = False
        self._damping = damping_cmd()
        self._estop_mask = button_mask(guards.estop_buttons)
        self.last_state: LowState | None = None
        self.clock = clock
        self._enabled_s: list[float | None] = [None] * N_JOINTS  # when each joint was enabled
        ramp_s = max(1e-3, limits.soft_start_s)
        self._soft_slope = tuple(
            (limits.torque_nm[i % 3] - limits.first_torque_nm) / ramp_s for i in range(N_JOINTS)
        )

    def arm_position_protect(self, armed: bool = True) -> None:
        """Check measured joints against their limits from the next state on (or stop)."""
        self.position_armed = armed

    def trip(self, reason: str) -> None:
        """Latch a fault (the first reason is kept). Thread-safe, idempotent."""
        with self._lock:
            if self.fault is None:
                self.fault = reason

    def reset(self) -> None:
        """Clear the latched fault and the PowerProtect counter (the operator's decision)."""
        with self._lock:
            self.fault = None
            if self.power is not None:
                self.power.counter = 0

    def on_state(self, state: LowState) -> str | None:
        """Account for one valid LowState; returns the fault reason if one (now) holds."""
        self.watchdog.feed()
        previous, self.last_state = self.last_state, state
        if previous is not None and state.tick != previous.tick:
            gap_ms = (state.tick - previous.tick) & 0xFFFFFFFF
            if self.guards.watchdog_s * 1000.0 < gap_ms < 0x80000000:  # (a reset is not a gap)
                self.trip(
                    f"robot tick jumped {gap_ms} ms between the states seen (> the "
                    f"{1000 * self.guards.watchdog_s:g} ms watchdog): states were lost or this "
                    "computer stalled"
                )
        reason = self.tilt.check(state)
        if reason is None and self.position_armed and self.guards.position_margin_rad is not None:
            reason = position_protect(state, self.limits, self.guards.position_margin_rad)
        if reason is None and self.power is not None and not self.power.check(state):
            reason = f"power protection: {measured_power_w(state):.0f} W > {self.power.limit_w:g} W"
        mask = self._estop_mask
        if reason is None and mask and remote_buttons(state) & mask == mask:
            reason = f"remote e-stop ({'+'.join(self.guards.estop_buttons)} held)"
        soc = state.bms.soc
        if reason is None and 0 < soc < self.guards.battery_min_pct:
            reason = f"battery at {soc} % (below {self.guards.battery_min_pct} %): charge it"
        if reason is None:
            for name, m in zip(JOINT_NAMES, state.motors, strict=False):
                if m.mode == MODE_OVERHEAT or m.temperature >= self.guards.overheat_c:
                    reason = f"{name} overheating ({m.temperature} °C, mode 0x{m.mode:02x})"
                    break
        if reason is not None:
            self.trip(reason)
        return self.fault

    def check_sent(self, last_sent_s: float | None, now_s: float) -> str | None:
        """Trip when no command went out for longer than the watchdog (the loop itself stalled);
        last_sent_s / now_s on this layer's clock. The fault or None."""
        if last_sent_s is not None and now_s - last_sent_s > self.guards.watchdog_s:
            self.trip(
                f"no command sent for {1000 * (now_s - last_sent_s):.0f} ms (the control loop "
                "stalled)"
            )
        return self.fault

    def check_link(self) -> str | None:
        """Trip when the watchdog expired after states had been flowing; the fault or None."""
        if self.watchdog.fed and self.watchdog.expired():
            self.trip(f"no valid LowState for {1000 * self.watchdog.silence_s():.0f} ms")
        return self.fault

    def command(self, wanted: LowCmd) -> LowCmd:
        """The command to send for the controller's ``wanted`` one: clamped, soft-started, or
        damping."""
        if self.check_link() is not None or not self.watchdog.fed:
            self._enabled_s = [None] * N_JOINTS
            return self._damping
        return self._soft_start(clamp_low_cmd(wanted, self.limits))

    def _soft_start(self, cmd: LowCmd) -> LowCmd:
        """No torque step when a joint is enabled: for soft_start_s after a joint leaves damping
        its torque (the motor law on the measured state) stays within first_torque_nm plus a
        linear rise to its limit; the command's tau, Kp and Kd are scaled down together when
        it would exceed that (typically only the first tick of a glide that does not ramp)."""
        enabled, state = self._enabled_s, self.last_state
        now = self.clock()
        soft_s = self.limits.soft_start_s
        motors = None
        for i in range(N_JOINTS):
            m = cmd.motors[i]
            if m.mode != MODE_SERVO:
                enabled[i] = None
                continue
            if enabled[i] is None:
                enabled[i] = now
            since = now - enabled[i]
            if since >= soft_s or state is None:
                continue
            allowed = self.limits.first_torque_nm + self._soft_slope[i] * since
            s = state.motors[i]
            tau = m.tau
            if m.kp != 0.0 and m.q != POS_STOP_F:
                tau += m.kp * (m.q - s.q)
            if m.kd != 0.0:
                tau += m.kd * ((0.0 if m.dq == VEL_STOP_F else m.dq) - s.dq)
            if abs(tau) > allowed:
                k = allowed / abs(tau)
                if motors is None:
                    motors = list(cmd.motors)
                motors[i] = MotorCmd(m.mode, m.q, m.dq, m.tau * k, m.kp * k, m.kd * k)
        return cmd if motors is None else LowCmd(motors)
