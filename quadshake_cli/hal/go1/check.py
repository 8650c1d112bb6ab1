"""Pre-flight check of a Go1 (or the emulator): is it safe and sensible to start a session?

For ``seconds`` the check sends damping commands only — every leg motor in mode 0x00 with zero
torque and gains (the ``all_damping`` packet): it never moves a joint, it only makes the robot
answer. From the answers it reports the link (states received, answer rate, dropped packets by
kind), the battery's state of charge, every joint's measured angle against its limits, the motor
temperatures and the IMU attitude. Each item is ``ok``, ``warn`` (worth a look, not a reason to
stop) or ``fail``; ``CheckReport.failures`` lists what must be fixed first.

No answer at all raises ``BackendUnavailable`` (wrong address, robot off, not in low-level mode).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from quadshake_cli.hal.go1.link import LinkError, LinkStats, RobotAddress, UdpLink
from quadshake_cli.hal.go1.loop import PeriodicScheduler
from quadshake_cli.hal.go1.safety import JOINT_NAMES, SafetyLimits, damping_cmd
from quadshake_cli.hal.go1.wire import MODE_OVERHEAT, N_JOINTS, LowState, encode_low_cmd
from quadshake_cli.hal.robot import BackendUnavailable

OK, WARN, FAIL = "ok", "warn", "fail"
BMS_STATUS = {
    0: "wakeup",
    1: "discharging",
    2: "charging",
    3: "charger",
    4: "precharge",
    5: "charge error",
    6: "waterfall light",
    7: "self discharge",
    8: "junk",
}


@dataclass(frozen=True)
class CheckThresholds:
    """min_answer_share: share of commands that must be answered; max_drop_share: share of
    received datagrams that may be dropped (bad CRC, length, head, foreign); min_soc / warn_soc:
    battery %, fail / warn below; warn_temp_c / overheat_c: °C, warn / fail at or above;
    position_margin_rad: rad, a joint this close to a limit is a warning; beyond_rad: rad past
    a limit that counts as a failure. The SDK limits are soft: the calf's mechanical stop
    (URDF, docs/specs/go1-model.md §4) lies at −2.818 rad, 0.097 rad past the SDK's −2.721, and a Go1 lying
    down (or collapsing in damping) rests there — normal before standing, so only a warning.
    0.12 rad = that gap plus 0.02 rad of sensor noise; farther out means a calibration fault."""

    min_answer_share: float = 0.95
    max_drop_share: float = 0.01
    min_soc: int = 20
    warn_soc: int = 40
    warn_temp_c: int = 70
    overheat_c: int = 90
    position_margin_rad: float = 0.087
    beyond_rad: float = 0.12


@dataclass(frozen=True)
class CheckItem:
    """One line of the report: what, the measured value, ok / warn / fail, and why."""

    name: str
    value: str
    status: str
    note: str = ""


@dataclass(frozen=True)
class JointReading:
    """One joint over the check: measured angle range (rad), its limits (rad), hottest °C."""

    name: str
    q_min: float
    q_max: float
    lo: float
    hi: float
    temperature_c: int
    overheat_flag: bool

    @property
    def clearance_rad(self) -> float:
        """Smallest distance (rad) of the measured angles to a limit; negative when beyond."""
        return min(self.q_min - self.lo, self.hi - self.q_max)


@dataclass
class CheckReport:
    """The outcome. seconds: s the check ran; sent: commands sent; link: the link's counters;
    joints: 12 JointReading; last: the last accepted LowState; items: the verdicts."""

    address: str
    seconds: float
    sent: int
    link: LinkStats
    joints: list[JointReading]
    last: LowState
    items: list[CheckItem] = field(default_factory=list)

    @property
    def failures(self) -> list[CheckItem]:
        return [i for i in self.items if i.status == FAIL]

    @property
    def ok(self) -> bool:
        return not self.failures

    def reason(self) -> str:
        """One line naming every failure (empty when the check passed)."""
        return "; ".join(f"{i.name}: {i.note or i.value}" for i in self.failures)


def _collect(
    link: UdpLink, seconds: float, rate_hz: float, encrypt_crc: bool, clock: Callable[[], float]
) -> tuple[int, list[float], list[float], list[int], list[bool], float]:
    """Send damping at rate_hz for seconds; per joint q min / max, hottest °C, overheat flag."""
    packet = encode_low_cmd(damping_cmd(), encrypt_crc)  # the only command this check sends
    q_min, q_max = [math.inf] * N_JOINTS, [-math.inf] * N_JOINTS
    temp, hot = [-128] * N_JOINTS, [False] * N_JOINTS
    sched = PeriodicScheduler(1.0 / rate_hz, clock=clock)
    sent = 0
    t0 = clock()
    while clock() - t0 < seconds:
        sched.wait_next()
        link.send_packet(packet)
        sent += 1
        state = link.wait(0.5 / rate_hz)
        if state is None:
            continue
        for i, m in enumerate(state.motors[:N_JOINTS]):
            q = m.q
            if q < q_min[i]:
                q_min[i] = q
            if q > q_max[i]:
                q_max[i] = q
            if m.temperature > temp[i]:
                temp[i] = m.temperature
            if m.mode == MODE_OVERHEAT:
                hot[i] = True
    link.wait(0.02)  # answers still in flight
    link.poll()
    return sent, q_min, q_max, temp, hot, clock() - t0


def run_check(
    address: RobotAddress,
    seconds: float = 2.0,
    rate_hz: float = 1000.0,
    local_port: int = 0,
    local_host: str = "",
    limits: SafetyLimits | None = None,
    thresholds: CheckThresholds | None = None,
    encrypt_crc: bool = False,
    clock: Callable[[], float] = time.perf_counter,
) -> CheckReport:
    """Run the pre-flight check against ``address`` (explicit, never a default) for seconds (s)
    at rate_hz (Hz); the report. BackendUnavailable when the link cannot be set up or nothing
    answers."""
    if not seconds > 0:
        raise ValueError(f"check duration {seconds} s must be > 0")
    limits = limits or SafetyLimits.go1()
    th = thresholds or CheckThresholds()
    try:
        link = UdpLink(address, local_port, local_host, encrypt_crc)
    except LinkError as exc:
        raise BackendUnavailable(str(exc)) from exc
    with link:
        sent, q_min, q_max, temp, hot, elapsed = _collect(
            link, seconds, rate_hz, encrypt_crc, clock
        )
        stats = LinkStats(**vars(link.stats))
        last = link.last_state
    if last is None:
        raise BackendUnavailable(
            f"no valid LowState from {address} in {seconds:g} s ({sent} damping commands sent, "
            f"{stats.received} datagrams back, {stats.dropped} dropped): is the robot on, in "
            "low-level mode, and is this the right address?"
        )
    joints = [
        JointReading(JOINT_NAMES[i], q_min[i], q_max[i], row[0], row[1], temp[i], hot[i])
        for i, row in enumerate(limits.per_motor)
    ]
    report = CheckReport(str(address), elapsed, sent, stats, joints, last)
    report.items = _verdicts(report, th)
    return report


def _verdicts(r: CheckReport, th: CheckThresholds) -> list[CheckItem]:
    s = r.link
    items = [CheckItem("link", f"{s.accepted} LowStates from {r.address}", OK)]
    share = s.accepted / max(1, r.sent)
    rate = s.accepted / max(1e-9, r.seconds)
    items.append(
        CheckItem(
            "packet rate",
            f"{rate:.0f} Hz answered ({100 * share:.1f} % of {r.sent} commands)",
            OK if share >= th.min_answer_share else FAIL,
            ""
            if share >= th.min_answer_share
            else f"only {100 * share:.1f} % of commands answered "
            f"(need ≥ {100 * th.min_answer_share:g} %): lossy link",
        )
    )
    drop_share = s.dropped / max(1, s.received)
    dropped = (
        f"CRC {s.bad_crc}, foreign {s.foreign}, bad length {s.bad_length}, bad head {s.bad_head}"
    )
    items.append(
        CheckItem(
            "dropped packets",
            dropped,
            OK if drop_share <= th.max_drop_share else FAIL,
            ""
            if drop_share <= th.max_drop_share
            else f"{100 * drop_share:.1f} % of datagrams dropped ({dropped})",
        )
    )
    soc = r.last.bms.soc
    status = BMS_STATUS.get(r.last.bms.status, f"status {r.last.bms.status}")
    if soc < th.min_soc:
        items.append(
            CheckItem(
                "battery", f"{soc} % ({status})", FAIL, f"{soc} % < {th.min_soc} %: charge it"
            )
        )
    else:
        low = soc < th.warn_soc
        note = f"below {th.warn_soc} %: enough for a short session only" if low else ""
        items.append(CheckItem("battery", f"{soc} % ({status})", WARN if low else OK, note))
    beyond = [j for j in r.joints if j.clearance_rad < -th.beyond_rad]
    near = [j for j in r.joints if -th.beyond_rad <= j.clearance_rad < th.position_margin_rad]
    worst = min(r.joints, key=lambda j: j.clearance_rad)
    value = f"closest: {worst.name} {worst.clearance_rad:+.3f} rad from a limit"
    if beyond:
        names = ", ".join(f"{j.name} {-j.clearance_rad:.3f} rad" for j in beyond)
        items.append(CheckItem("joint positions", value, FAIL, f"beyond their limits: {names}"))
    elif near:
        names = ", ".join(j.name for j in near)
        note = (
            f"within {th.position_margin_rad:g} rad of (or at most {th.beyond_rad:g} rad past) "
            f"a limit: {names} (normal while lying down)"
        )
        items.append(CheckItem("joint positions", value, WARN, note))
    else:
        items.append(CheckItem("joint positions", value, OK))
    hottest = max(r.joints, key=lambda j: j.temperature_c)
    flagged = [j.name for j in r.joints if j.overheat_flag]
    temp_value = f"hottest: {hottest.name} {hottest.temperature_c} °C"
    if flagged or hottest.temperature_c >= th.overheat_c:
        names = ", ".join(flagged) or hottest.name
        note = f"overheating ({names}; ≥ {th.overheat_c} °C or mode 0x08): let it cool"
        items.append(CheckItem("motor temperatures", temp_value, FAIL, note))
    elif hottest.temperature_c >= th.warn_temp_c:
        items.append(
            CheckItem("motor temperatures", temp_value, WARN, f"≥ {th.warn_temp_c} °C: warm")
        )
    else:
        items.append(CheckItem("motor temperatures", temp_value, OK))
    roll, pitch = r.last.imu.rpy[0], r.last.imu.rpy[1]
    finite = math.isfinite(roll) and math.isfinite(pitch)
    items.append(
        CheckItem(
            "IMU attitude",
            f"roll {math.degrees(roll):+.1f}°, pitch {math.degrees(pitch):+.1f}°"
            if finite
            else f"roll {roll}, pitch {pitch}",
            OK if finite else FAIL,
            "" if finite else "IMU attitude not finite",
        )
    )
    return items
