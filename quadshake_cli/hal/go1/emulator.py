"""A Go1 on loopback: answers Unitree's low-level UDP protocol from a simulated robot.

``Go1Emulator`` binds a UDP port (127.0.0.1:8007 by default), validates every LowCmd (length,
head, level flag, CRC, bms.off), applies it to a *plant* for one control period and answers one
LowState from the same socket to the sender, as the real robot's board does. Fault injection: drop
rate, delay and jitter, corrupted CRCs, truncated packets, silence after N answers.

``PyBulletPlant`` is the plant of record: the simulator's own PyBullet Go1 (hal/sim/world.py, the
same URDF and stand pose) driven by the motor law each motor applies on the real robot,

    τ = tau + Kp·(q_des − q) + Kd·(dq_des − dq)   (mode 0x0A; PosStopF / VelStopF drop their term)
    τ = −kd_damping·dq                              (mode 0x00, damping)

clamped to the motor limits, with an optional virtual hand (hal/sim/hand.py) that reaches for
the raised paw, grasps it, shakes and lets go.
"""

from __future__ import annotations

import heapq
import math
import select
import socket
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from quadshake_cli.hal.go1.safety import SafetyLimits, violations
from quadshake_cli.hal.go1.wire import (
    LOW_STATE_LENGTH,
    MODE_SERVO,
    N_JOINTS,
    N_MOTORS,
    POS_STOP_F,
    VEL_STOP_F,
    BadCrc,
    BmsState,
    Imu,
    LowCmd,
    LowState,
    MotorState,
    WireError,
    decode_low_cmd,
    encode_low_state,
)
from quadshake_cli.robot_model import go1_model
from quadshake_cli.seeds import EmulatorPurpose, generator

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8007
MOTOR_TORQUE_NM: tuple[float, ...] = go1_model().limits.torque_per_motor_nm  # robots/go1.yaml
EMULATOR_PRIORITY = 40  # SCHED_FIFO priority the emulator asks for (the control process: 50)
# reflected rotor inertia I·N² per joint (hip, thigh, calf), kg·m²: docs/specs/go1-model.md §4
ROTOR_INERTIA_KGM2: tuple[float, float, float] = (0.0045, 0.0045, 0.0101)
DAMPING_KD = (
    1.0  # N·m·s/rad, the emulator's passive damping in mode 0x00 (not documented by Unitree)
)


def motor_torques(
    cmd: LowCmd,
    q: Sequence[float],
    dq: Sequence[float],
    limits: Sequence[float] = MOTOR_TORQUE_NM,
    damping_kd: float = DAMPING_KD,
) -> list[float]:
    """The torque (N·m) each of the 12 motors applies for ``cmd`` at angles q (rad), rates dq."""
    out = []
    for i in range(N_JOINTS):
        m = cmd.motors[i]
        if m.mode == MODE_SERVO:
            t = m.tau
            if m.kp != 0.0 and m.q != POS_STOP_F:
                t += m.kp * (m.q - q[i])
            if m.kd != 0.0:
                t += m.kd * ((0.0 if m.dq == VEL_STOP_F else m.dq) - dq[i])
        else:
            t = -damping_kd * dq[i]
        lim = limits[i]
        out.append(0.0 if t != t else -lim if t < -lim else lim if t > lim else t)
    return out


@dataclass(frozen=True)
class MotorModel:
    """The motor between the commanded torque and the joint, and what it reports.

    friction_nm: Coulomb friction (N·m) opposing each joint's motion, smoothed over
    ±friction_speed_radps (rad/s) so that a joint at rest feels none; noise_nm: standard deviation
    (N·m) of Gaussian noise on the reported tauEst (the motor's estimate from its current, not the
    command); seed: the noise's randomness. Zeros (the default) report the applied torque exactly.
    Neither value is a measured Go1 figure: docs/operator.md lists this among the emulator's limits.
    """

    friction_nm: float = 0.0
    friction_speed_radps: float = 0.05
    noise_nm: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        values = (self.friction_nm, self.noise_nm)
        if (
            not all(math.isfinite(v) and v >= 0 for v in values)
            or not self.friction_speed_radps > 0
        ):
            raise ValueError("motor model: friction and noise must be finite and ≥ 0 N·m")

    def at_joint(self, tau: Sequence[float], dq: Sequence[float]) -> list[float]:
        """The torque (N·m) reaching each joint: the motor's minus friction."""
        f, v = self.friction_nm, self.friction_speed_radps
        return [t - f * math.tanh(w / v) for t, w in zip(tau, dq, strict=True)]

    def tau_est(self, tau: Sequence[float], rng: np.random.Generator) -> list[float]:
        """The tauEst (N·m) the motors report for the torques they apply."""
        noise = rng.normal(0.0, self.noise_nm, len(tau))
        return [t + float(n) for t, n in zip(tau, noise, strict=True)]


class Plant(Protocol):
    """Something that takes one LowCmd, advances one control period and reports the LowState."""

    def apply(self, cmd: LowCmd) -> LowState: ...

    def close(self) -> None: ...


class RecordingPlant:
    """A plant that keeps every LowCmd it was given (for tests and for inspecting a session)."""

    def __init__(self, plant: Plant) -> None:
        self.plant = plant
        self.commands: list[LowCmd] = []

    def apply(self, cmd: LowCmd) -> LowState:
        self.commands.append(cmd)
        return self.plant.apply(cmd)

    def close(self) -> None:
        self.plant.close()


@dataclass(frozen=True)
class Faults:
    """drop_rate: share of answers not sent; delay_s / jitter_s: s added to every answer (jitter
    uniform in [0, jitter_s]); corrupt_rate: share sent with a broken CRC; truncate_rate: share
    cut short; silence_after: stop answering after this many answers (None = never)."""

    drop_rate: float = 0.0
    delay_s: float = 0.0
    jitter_s: float = 0.0
    corrupt_rate: float = 0.0
    truncate_rate: float = 0.0
    silence_after: int | None = None

    def __post_init__(self) -> None:
        for name in ("drop_rate", "corrupt_rate", "truncate_rate"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must lie in [0, 1]")
        if self.delay_s < 0 or self.jitter_s < 0:
            raise ValueError("delay and jitter must be ≥ 0 s")


@dataclass
class EmulatorStats:
    """received: datagrams; rejected: invalid LowCmds (not applied); answered: LowStates sent;
    dropped / corrupted / truncated: fault injection; limit_violations: valid LowCmds that break
    the safety limits (applied anyway, as a robot would); silenced: not answered after N;
    missed_periods: periods of the real-time clock the emulator itself overran."""

    received: int = 0
    rejected: int = 0
    applied: int = 0
    answered: int = 0
    dropped: int = 0
    corrupted: int = 0
    truncated: int = 0
    limit_violations: int = 0
    silenced: int = 0
    missed_periods: int = 0


class Go1Emulator:
    """The UDP side. plant: the simulated robot; host/port: where to listen; faults: injection;
    rng: randomness of the faults; limits: what counts as a limit violation; journal: a text file
    that gets one JSON line ({"t_mono_s", "damping", "received", "answered"}) each time the
    commands switch between damping and not, and one ({"silence": true, ...}) when the injected
    silence begins (time.monotonic(): comparable across processes on one machine).

    Two ways to serve: ``serve`` (lock-step: one physics step per command received, the
    plant stands still while no command comes) and ``serve_realtime`` (the robot's own clock).
    """

    def __init__(
        self,
        plant: Plant,
        host: str = DEFAULT_HOST,
        port: int = DEFAULT_PORT,
        faults: Faults | None = None,
        rng: np.random.Generator | None = None,
        limits: SafetyLimits | None = None,
        accept_encrypted_crc: bool = True,
        journal=None,
    ) -> None:
        self.plant = plant
        self.journal = journal  # a text file: one JSON line per damping on/off change
        self._damping: bool | None = None
        self._driven = False  # a first command other than damping arrived
        self.realtime = ""  # what real-time scheduling the serving process got (run_emulator)
        self.faults = faults or Faults()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.limits = limits or SafetyLimits.go1()
        self.accept_encrypted_crc = accept_encrypted_crc
        self.stats = EmulatorStats()
        self.last_cmd: LowCmd | None = None
        self.last_state: LowState | None = None
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            sock.bind((host, port))
        except OSError:
            sock.close()
            raise
        sock.setblocking(False)
        self._sock = sock
        self._pending: list[tuple[float, int, bytes, tuple[str, int]]] = []
        self._seq = 0
        self._running = threading.Event()
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()

    @property
    def address(self) -> tuple[str, int]:
        return self._sock.getsockname()

    # -- one datagram ---------------------------------------------------------------------------
    def _decode(self, data: bytes) -> LowCmd:
        try:
            return decode_low_cmd(data)
        except BadCrc:
            if not self.accept_encrypted_crc:
                raise
            return decode_low_cmd(data, encrypt_crc=True)

    def accept(self, data: bytes) -> LowCmd | None:
        """Validate one datagram: the LowCmd, or None (counted as rejected)."""
        st = self.stats
        st.received += 1
        try:
            cmd = self._decode(data)
        except WireError:
            st.rejected += 1
            return None
        if violations(cmd, self.limits):
            st.limit_violations += 1
        self._note_damping(cmd)
        return cmd

    def _note_damping(self, cmd: LowCmd) -> None:
        """Journal each change between damping (all 12 leg motors in mode 0x00) and not."""
        damping = all(cmd.motors[i].mode != MODE_SERVO for i in range(N_JOINTS))
        if damping != self._damping:
            self._damping = damping
            self._journal({"damping": damping})

    def _journal(self, record: dict) -> None:
        """One JSON line in the journal: record + t_mono_s (time.monotonic()) and counters."""
        if self.journal is None:
            return
        import json
        import time

        st = self.stats
        record = {"t_mono_s": time.monotonic(), **record, "received": st.received,
                  "answered": st.answered}  # fmt: skip
        self.journal.write(json.dumps(record) + "\n")
        self.journal.flush()

    def handle(self, data: bytes, source: tuple[str, int], now_s: float) -> None:
        """Validate, apply and answer one datagram (the reply may be queued for later)."""
        cmd = self.accept(data)
        if cmd is None:
            return
        with self._lock:
            state = self.plant.apply(cmd)
        self.stats.applied += 1
        self.last_cmd, self.last_state = cmd, state
        self.answer(state, source, now_s)

    def answer(self, state: LowState, source: tuple[str, int], now_s: float) -> None:
        """Send one LowState to source through the fault injection (maybe later, maybe never)."""
        st, faults, rng = self.stats, self.faults, self.rng
        if faults.silence_after is not None and st.answered >= faults.silence_after:
            if st.silenced == 0:
                self._journal({"silence": True})
            st.silenced += 1
            return
        if faults.drop_rate and rng.random() < faults.drop_rate:
            st.dropped += 1
            return
        packet = encode_low_state(state)
        if faults.corrupt_rate and rng.random() < faults.corrupt_rate:
            b = bytearray(packet)
            b[int(rng.integers(22, 800))] ^= 0x5A
            packet = bytes(b)
            st.corrupted += 1
        if faults.truncate_rate and rng.random() < faults.truncate_rate:
            packet = packet[: int(rng.integers(1, LOW_STATE_LENGTH))]
            st.truncated += 1
        delay = faults.delay_s + (faults.jitter_s * rng.random() if faults.jitter_s else 0.0)
        if delay <= 0.0:
            self._send(packet, source)
        else:
            self._seq += 1
            heapq.heappush(self._pending, (now_s + delay, self._seq, packet, source))

    def _send(self, packet: bytes, to: tuple[str, int]) -> None:
        try:
            self._sock.sendto(packet, to)
            self.stats.answered += 1
        except OSError:
            pass

    def _flush_due(self, now_s: float) -> None:
        pending = self._pending
        while pending and pending[0][0] <= now_s:
            _, _, packet, to = heapq.heappop(pending)
            self._send(packet, to)

    # -- serving --------------------------------------------------------------------------------
    def serve(self, clock=None) -> None:
        """Answer datagrams until ``stop()`` (call from the thread that should serve)."""
        import time

        clock = clock or time.perf_counter
        self._running.set()
        sock = self._sock
        while self._running.is_set():
            now = clock()
            timeout = 0.05
            if self._pending:
                timeout = max(0.0, min(timeout, self._pending[0][0] - now))
            readable, _, _ = select.select([sock], [], [], timeout)
            if readable:
                for data, source in self._datagrams():
                    self.handle(data, source, clock())
            self._flush_due(clock())

    def _datagrams(self):
        """Every datagram waiting on the socket, (data, source), without blocking."""
        while True:
            try:
                yield self._sock.recvfrom(4096)
            except (BlockingIOError, InterruptedError, OSError):
                return

    def serve_realtime(self, rate_hz: float = 1000.0, hold_s: float = 0.05) -> None:
        """Serve on the robot's own clock until ``stop()``: every 1/rate_hz s the plant advances
        one step whether or not a command came, as a real robot's physics does.

        Each period the newest valid LowCmd that arrived is applied, and every valid command of
        the period is answered with the new state (one LowState per command, as the robot does,
        through the fault injection); without a new one the last command is kept
        for hold_s (s), then the motors go passive (damping): a dead client is visible, the
        robot sags. A period the emulator itself overran is skipped, not replayed. Until the
        first command that is not damping the robot stands still at its spawn pose, answering
        (physics starts with the first client that drives it; a real Go1 would lie on the floor).
        """
        import time

        from quadshake_cli.hal.go1.loop import PeriodicScheduler
        from quadshake_cli.hal.go1.safety import damping_cmd

        self._running.set()
        sched = PeriodicScheduler(1.0 / rate_hz, spin_s=0.0)  # sleep, never spin
        passive = damping_cmd()
        last_cmd: LowCmd = passive
        last_cmd_s = -math.inf
        while self._running.is_set():
            now = sched.wait_next()
            newest: LowCmd | None = None
            senders: list[tuple[str, int]] = []  # one answer per valid command, as the robot
            for data, source in self._datagrams():
                cmd = self.accept(data)
                if cmd is not None:
                    newest = cmd
                    senders.append(source)
            if newest is not None:
                last_cmd, last_cmd_s = newest, now
                self.last_cmd = newest
                self._driven = self._driven or not self._damping
            if not self._driven:  # no client has driven the motors yet: frozen at the spawn pose
                state = self.last_state or self.plant.apply(passive)
            else:
                applied = last_cmd if now - last_cmd_s <= hold_s else passive
                with self._lock:
                    state = self.plant.apply(applied)
            self.last_state = state
            for source in senders:
                self.stats.applied += 1
                self.answer(state, source, time.perf_counter())
            self._flush_due(time.perf_counter())
        self.stats.missed_periods = sched.missed

    def start(self, realtime: bool = False) -> Go1Emulator:
        """Serve in a background thread (realtime: on the robot's own clock, see serve_realtime)."""
        target = self.serve_realtime if realtime else self.serve
        self._thread = threading.Thread(target=target, name="go1-emulator", daemon=True)
        self._thread.start()
        while not self._running.is_set():
            threading.Event().wait(0.001)
        return self

    def stop(self) -> None:
        self._running.clear()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None

    def close(self) -> None:
        self.stop()
        self._sock.close()
        self.plant.close()

    def __enter__(self) -> Go1Emulator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# ----------------------------------------------------------------------------------- the plant


class PyBulletPlant:
    """The simulator's PyBullet Go1, stepped once per LowCmd (dt_s each), spawned standing.

    hand: a HandParams for a virtual person (None: nobody); the hand is cued once the FR leg has
    been in torque mode (kp = 0) and still for ``cue_quiet_s`` s, and told the robot stopped
    ``hand_hold_s`` s after it grasped (see ``HandTiming``: both follow the protocol); after a
    posture glide (prepare: FR joint targets moving under kp > 0) it also waits out
    ``prepare_hold_s`` (default: poses.paw.hold_s). Between handshakes Go1Robot holds the FR
    joints still by the motors' PD: not torque mode, so the person does not reach then (they
    would grasp before the next wait's detector has measured its nominal torques on a free paw).
    rng: the hand's randomness. gui: PyBullet's viewer. battery_soc: %, reported in every state.
    motor: what the motors add between the commanded torque and the joint (MotorModel: friction
    opposing the motion, noise on the reported tauEst). rotor_inertia_kgm2: the motors' reflected
    rotor inertia added to the links (None: the URDF's links only; its rotors are fixed bodies
    that do not spin, so without this the legs are 3–6× lighter about their joints than a Go1's).
    """

    def __init__(
        self,
        hand=None,
        rng: np.random.Generator | None = None,
        dt_s: float = 0.001,
        gui: bool = False,
        damping_kd: float = DAMPING_KD,
        cue_quiet_s: float = 3.5,
        hand_hold_s: float = 3.3,
        poses=None,
        battery_soc: int = 90,
        prepare_hold_s: float | None = None,
        motor: MotorModel | None = None,
        rotor_inertia_kgm2: Sequence[float] | None = ROTOR_INERTIA_KGM2,
    ) -> None:
        from quadshake_cli.hal.sim.posture import stand_up
        from quadshake_cli.hal.sim.world import SimWorld
        from quadshake_cli.handshake.poses import design

        self.world = SimWorld(gui=gui, dt_s=dt_s)
        self.dt_s = dt_s
        self.pose_settings = poses or go1_model().poses
        self.poses = design(self.pose_settings)
        if rotor_inertia_kgm2 is not None:
            self._add_rotor_inertia(rotor_inertia_kgm2)
        stand_up(self.world, self.poses, self.pose_settings)
        self.hand_params = hand
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.damping_kd = damping_kd
        self.cue_quiet_s = cue_quiet_s
        self.hand_hold_s = hand_hold_s
        self.battery_soc = int(battery_soc)
        self.motor = motor or MotorModel()
        self._motor_rng = np.random.default_rng(self.motor.seed)
        # after a posture glide the paw is held still (poses.paw.hold_s) before waiting starts,
        # and the commands of that hold look exactly like waiting: the person waits it out too
        self.prepare_hold_s = (
            self.pose_settings.paw_hold_s if prepare_hold_s is None else prepare_hold_s
        )
        self._posing = False
        self._fr_q_prev: tuple[float, float, float] | None = None
        self.t_s = 0.0
        self.hand = None
        self.hands_done = 0
        self._quiet_s = 0.0
        self._hand_t0 = 0.0
        self._foot_prev: tuple[float, float, float] | None = None
        self._lin_prev = (0.0, 0.0, 0.0)
        calf = self.world.calf_link["FR"]
        self._calf = calf

    def _add_rotor_inertia(self, per_joint_kgm2: Sequence[float]) -> None:
        """Add each motor's reflected rotor inertia (kg·m², hip/thigh/calf) to the link it drives.

        PyBullet has no joint armature; the inertia is added to all three principal moments of
        the link (a sphere's worth: adding it to one axis alone would break the triangle
        inequality of an inertia tensor, which the solver does not survive). About the joint's
        axis this is exactly the reflected inertia; about the others it overstates the link's.
        """
        w = self.world
        pb, cid = w.pb, w.cid
        for i, joint in enumerate(w.joints):
            info = pb.getDynamicsInfo(w.robot, joint, physicsClientId=cid)
            extra = float(per_joint_kgm2[i % 3])
            inertia = [float(v) + extra for v in info[2]]
            pb.changeDynamics(w.robot, joint, localInertiaDiagonal=inertia, physicsClientId=cid)

    def _fr_foot(self) -> tuple[float, float, float]:
        pb, w = self.world.pb, self.world
        pos, orn = pb.getLinkState(
            w.robot, self._calf, computeForwardKinematics=1, physicsClientId=w.cid
        )[4:6]
        from quadshake_cli.handshake.rotation import quat_to_matrix

        r = quat_to_matrix(orn)
        return (pos[0] - 0.213 * r[0][2], pos[1] - 0.213 * r[1][2], pos[2] - 0.213 * r[2][2])

    def _update_hand(self, cmd: LowCmd) -> tuple | None:
        """Advance the virtual person; the force (N, world) on the foot and its point."""
        if self.hand_params is None:
            return None
        from quadshake_cli.hal.sim.hand import GONE, VirtualHand

        dt = self.dt_s
        foot = self._fr_foot()
        prev = self._foot_prev or foot
        foot_v = tuple((a - b) / dt for a, b in zip(foot, prev, strict=True))
        self._foot_prev = foot
        torque_mode = all(
            cmd.motors[i].mode == MODE_SERVO and cmd.motors[i].kp == 0.0 for i in range(3)
        )
        speed = math.sqrt(sum(v * v for v in foot_v))
        fr_q = (cmd.motors[0].q, cmd.motors[1].q, cmd.motors[2].q)
        gliding = not torque_mode and cmd.motors[0].kp > 0.0 and fr_q != self._fr_q_prev
        self._fr_q_prev = fr_q
        if self.hand is None:
            if gliding:
                self._posing = True  # a posture glide: prepare() ends with the paw hold
            self._quiet_s = self._quiet_s + dt if (torque_mode and speed < 0.05) else 0.0
            needed = self.cue_quiet_s + (self.prepare_hold_s if self._posing else 0.0)
            if self._quiet_s >= needed:
                self._posing = False
                rest = (foot[0] + 0.30, foot[1] - 0.05, foot[2] - 0.25)
                self.hand = VirtualHand(self.hand_params, rest, dt, self.rng)
                self._hand_t0 = self.t_s
                self.hand.cue(0.0)
                self._quiet_s = 0.0
            return None
        hand = self.hand
        t = self.t_s - self._hand_t0
        if hand.grasp_s is not None and t - hand.grasp_s >= self.hand_hold_s:
            hand.robot_stopped(t)  # idempotent: the first call counts
        force = hand.step(t, foot, foot_v)
        if hand.state == GONE:
            self.hand = None
            self.hands_done += 1
        return (force, foot) if force is not None else None

    def apply(self, cmd: LowCmd) -> LowState:
        w = self.world
        q, dq = w.joint_states()
        tau = motor_torques(cmd, q, dq, damping_kd=self.damping_kd)
        push = self._update_hand(cmd)
        if push is not None:
            w.apply_foot_force("FR", push[0], push[1])
        motor = self.motor
        w.step(motor.at_joint(tau, dq) if motor.friction_nm else tau)
        self.t_s += self.dt_s
        return self._state(motor.tau_est(tau, self._motor_rng) if motor.noise_nm else tau)

    def _state(self, tau: list[float]) -> LowState:
        from quadshake_cli.handshake.rotation import quat_to_matrix, roll_pitch

        w = self.world
        q, dq = w.joint_states()
        _, quat = w.trunk_pose()
        lin, ang = w.base_velocity()
        r = quat_to_matrix(quat)
        acc_w = tuple((a - b) / self.dt_s for a, b in zip(lin, self._lin_prev, strict=True))
        self._lin_prev = tuple(lin)
        spec = (acc_w[0], acc_w[1], acc_w[2] + 9.81)

        def body(v) -> tuple[float, float, float]:
            return tuple(r[0][i] * v[0] + r[1][i] * v[1] + r[2][i] * v[2] for i in range(3))

        roll, pitch = roll_pitch(quat)
        x, y, z, qw = quat
        yaw = math.atan2(2 * (qw * z + x * y), 1 - 2 * (y * y + z * z))
        motors = tuple(
            MotorState(MODE_SERVO, q[i], dq[i], 0.0, tau[i], 35) for i in range(N_JOINTS)
        ) + (MotorState(),) * (N_MOTORS - N_JOINTS)
        return LowState(
            motors=motors,
            imu=Imu((qw, x, y, z), body(ang), body(spec), (roll, pitch, yaw), 40),
            bms=BmsState(
                1, 2, 1, self.battery_soc, -2000, 12, (30, 30), (32, 32), (3900,) * 8 + (0, 0)
            ),
            tick=int(self.t_s * 1000) & 0xFFFFFFFF,
        )

    def close(self) -> None:
        self.world.close()


@dataclass(frozen=True)
class HandTiming:
    """When the emulator's person reaches for the paw and when they expect the robot to stop.

    The emulator does not see the protocol, and the commanded motion cannot tell it either: a
    passive handshake (a = f = 0) commands no motion at all, so its start and end are invisible
    in the LowCmds, and the start of an active one is hidden in the detector's latency. Like a
    briefed subject, the person knows the protocol's timing instead:

    shake_s: s the robot shakes (the protocol's handshake duration); ready_s: s the paw must have
    been still in torque mode before the person reaches (the protocol's settle_s +
    nominal_window_s, so that the detector has its nominal torques before the hand arrives);
    latency_s: s from the hand closing to the robot's detection of the grasp (the tug, ~0.15 s,
    and the debounce), added to shake_s to place the robot's stop.
    """

    shake_s: float = 3.0
    ready_s: float = 2.0
    latency_s: float = 0.3
    margin_s: float = 0.25

    def __post_init__(self) -> None:
        if not (self.shake_s >= 0 and self.ready_s >= 0 and self.latency_s >= 0):
            raise ValueError("hand timing: shake_s, ready_s and latency_s must be ≥ 0 s")

    @property
    def cue_quiet_s(self) -> float:
        """s of a still paw in torque mode before the person is cued."""
        return self.ready_s + self.margin_s

    @property
    def hand_hold_s(self) -> float:
        """s from the hand closing to the moment the person is told the robot stopped."""
        return self.shake_s + self.latency_s


def run_emulator(
    host: str = DEFAULT_HOST,
    port: int = DEFAULT_PORT,
    faults: Faults | None = None,
    hand=None,
    seed: int = 0,
    gui: bool = False,
    timing: HandTiming | None = None,
    on_ready: Callable[[Go1Emulator], None] | None = None,
    realtime: bool = True,
    motor: MotorModel | None = None,
    journal=None,
    hold_s: float = 0.05,
) -> EmulatorStats:
    """Serve a PyBullet Go1 on host:port until interrupted; the final counters.

    hand: the person's HandParams (None: nobody grasps); timing: when they reach and let go;
    on_ready: called with the emulator once it listens (the CLI prints its status line there).
    realtime: the robot's own 1 kHz clock (serve_realtime, hold_s) rather than lock-step;
    motor: friction and tauEst noise; journal: a text file for the damping on/off journal.
    Ctrl-C (KeyboardInterrupt) closes the emulator and propagates; read the counters from the
    emulator given to on_ready.
    """
    timing = timing or HandTiming()
    rng = np.random.default_rng(seed)
    plant = PyBulletPlant(
        hand=hand,
        rng=generator(seed, EmulatorPurpose.PLANT),
        gui=gui,
        cue_quiet_s=timing.cue_quiet_s,
        hand_hold_s=timing.hand_hold_s,
        motor=motor,
    )
    # the robot's board is real-time: below the control process, on the first CPU
    from quadshake_cli.hal.go1.control_process import ask_realtime

    emulator_realtime = ask_realtime(True, cpu=0, priority=EMULATOR_PRIORITY, who="emulator")
    try:
        emulator = Go1Emulator(plant, host, port, faults, rng, journal=journal)
        emulator.realtime = emulator_realtime
    except OSError:
        plant.close()
        raise
    try:
        if on_ready is not None:
            on_ready(emulator)
        if realtime:
            emulator.serve_realtime(hold_s=hold_s)
        else:
            emulator.serve()
    finally:
        emulator.close()
    return emulator.stats
