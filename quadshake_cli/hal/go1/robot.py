"""`Go1Robot`: the `Robot` interface over Unitree's low-level UDP protocol.

Composition, not inheritance: a UdpLink (wire + address), a Safety layer (clamps, guards,
watchdog) and a ControlLoop thread; the robot's lifecycle only swaps *behaviours* in the loop:

* ``Glide`` — smooth-step joint targets for all 12 motors, tracked by the motors' own PD
  (q target, Kp, Kd in the command): stand → sit → paw, and back.
* ``PawBehaviour`` — the handshake: the shared core's state machine and Cartesian PD on the FR leg,
  sent as pure torque (Kp = Kd = 0 with the stop sentinels), joint PD holding the sit on the others;
  the grasp detector is fed the FR motors' *measured* torques (tauEst).

State changes are reported to ``on_state`` from the caller's thread, never from the loop.
"""

from __future__ import annotations

import math
import queue
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from quadshake_cli.hal.go1.link import LinkError, RobotAddress, UdpLink
from quadshake_cli.hal.go1.loop import ControlLoop
from quadshake_cli.hal.go1.safety import GuardSettings, Safety, SafetyLimits
from quadshake_cli.hal.go1.wire import (
    MODE_SERVO,
    N_JOINTS,
    N_MOTORS,
    POS_STOP_F,
    VEL_STOP_F,
    LowCmd,
    LowState,
    MotorCmd,
)
from quadshake_cli.hal.recording import STATES, Recording, RecordingBuffer
from quadshake_cli.hal.robot import BackendUnavailable, GraspTimeout, RobotFault, StateListener
from quadshake_cli.handshake.controller import cartesian_pd
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.handshake.settings import ControllerSettings, GraspSettings
from quadshake_cli.handshake.state_machine import DONE, SHAKING, WAITING, HandshakeStateMachine
from quadshake_cli.handshake.trajectory import height_on_axis, smoothstep

_RESERVED = (MotorCmd(),) * (N_MOTORS - N_JOINTS)
_STATE_INDEX = {name: i for i, name in enumerate(STATES)}


def joint_pd_cmd(target: Sequence[float], kp: float, kd: float, first: int = 0) -> list[MotorCmd]:
    """Motor commands holding joints first..11 at ``target`` (rad) with the motors' own PD."""
    return [MotorCmd(MODE_SERVO, target[i], 0.0, 0.0, kp, kd) for i in range(first, N_JOINTS)]


class Glide:
    """Smooth-step all 12 joint targets from ``start`` (None: the measured pose at the first tick)
    to ``end`` over duration_s, then keep holding ``end``. ``done`` is set on arrival."""

    def __init__(
        self, start: Sequence[float] | None, end: Sequence[float], duration_s: float, kp: float,
        kd: float,
    ) -> None:  # fmt: skip
        self.start = None if start is None else tuple(start)
        self.end = tuple(end)
        self.duration_s = max(1e-9, duration_s)
        self.kp, self.kd = kp, kd
        self.t0: float | None = None
        self.done = threading.Event()

    def __call__(self, state: LowState, t_s: float) -> LowCmd:
        if self.t0 is None:
            self.t0 = t_s
            if self.start is None:
                self.start = tuple(m.q for m in state.motors[:N_JOINTS])
        u = (t_s - self.t0) / self.duration_s
        if u >= 1.0:
            self.done.set()
            target = self.end
        else:
            s = smoothstep(u)
            target = tuple(a + (b - a) * s for a, b in zip(self.start, self.end, strict=True))
        return LowCmd(joint_pd_cmd(target, self.kp, self.kd) + list(_RESERVED))


class PawBehaviour:
    """The FR leg under the shared core; the other legs hold ``support`` (rad) by joint PD.

    machine: the handshake state machine (None: just hold the paw at p_nom with waiting stiffness
    for ``hold_s`` seconds); buffer: where each step is recorded; timeout_s: waiting limit.
    """

    def __init__(
        self,
        controller: ControllerSettings,
        p_nom: tuple[float, float, float],
        support: Sequence[float],
        kp: float,
        kd: float,
        machine: HandshakeStateMachine | None = None,
        buffer: RecordingBuffer | None = None,
        timeout_s: float = math.inf,
        hold_s: float = math.inf,
    ) -> None:
        self.controller = controller
        self.p_nom = p_nom
        self.support = joint_pd_cmd(support, kp, kd, first=3) + list(_RESERVED)
        self.machine = machine
        self.buffer = buffer
        self.timeout_steps = (
            math.inf if math.isinf(timeout_s) else round(timeout_s / controller.dt_s)
        )
        self.hold_steps = math.inf if math.isinf(hold_s) else round(hold_s / controller.dt_s)
        self.steps = 0
        self.timed_out = False
        self.done = threading.Event()
        self.events: queue.SimpleQueue[str] = queue.SimpleQueue()
        self._axis_pitch: float | None = None
        self.kp, self.kd = kp, kd
        self._last_tau = (0.0, 0.0, 0.0)
        self._hold_cmd: LowCmd | None = None

    def _between(self, q: tuple[float, float, float]) -> LowCmd:
        """Once the handshake is done, until the next behaviour: hold the FR joints where they
        are with the motors' own PD (kp, kd) on top of the last torque (N·m), so the paw stays.

        Holding it by joint PD rather than in torque mode tells a waiting person (and the
        emulator's) that the robot is not waiting for a grasp yet: only ``perform`` waits in
        torque mode, so the grasp detector measures its nominal torques on a free paw.
        """
        if self._hold_cmd is None:
            tau = self._last_tau
            fr = [MotorCmd(MODE_SERVO, q[i], 0.0, tau[i], self.kp, self.kd) for i in range(3)]
            self._hold_cmd = LowCmd(fr + list(self.support))
        return self._hold_cmd

    def __call__(self, state: LowState, t_s: float) -> LowCmd:
        m = state.motors
        q = (m[0].q, m[1].q, m[2].q)
        dq = (m[0].dq, m[1].dq, m[2].dq)
        sm = self.machine
        if sm is not None and self.done.is_set():
            return self._between(q)
        if sm is None:  # holding the paw at its nominal position (prepare)
            p_d, k, name = self.p_nom, self.controller.waiting_stiffness, WAITING
        else:
            target = sm.target()
            p_d, k, name = target.p_d, target.stiffness, target.state
        out = cartesian_pd(q, dq, p_d, k, self.controller)
        t0, t1, t2 = out.tau
        cmd = LowCmd(
            [
                MotorCmd(MODE_SERVO, POS_STOP_F, VEL_STOP_F, t0, 0.0, 0.0),
                MotorCmd(MODE_SERVO, POS_STOP_F, VEL_STOP_F, t1, 0.0, 0.0),
                MotorCmd(MODE_SERVO, POS_STOP_F, VEL_STOP_F, t2, 0.0, 0.0),
                *self.support,
            ]
        )
        if self.done.is_set():
            return cmd
        self._last_tau = (t0, t1, t2)
        self.steps += 1
        if sm is None:
            if self.steps >= self.hold_steps:
                self.done.set()
            return cmd
        pitch = state.imu.rpy[1]
        tau_est = (m[0].tau_est, m[1].tau_est, m[2].tau_est)
        if self.buffer is not None:
            axis = pitch if self._axis_pitch is None else self._axis_pitch
            self.buffer.append(
                (self.steps - 1) * self.controller.dt_s,
                _STATE_INDEX.get(name, 0),
                p_d,
                out.p,
                out.v,
                q,
                dq,
                tau_est,
                height_on_axis(p_d, self.p_nom, axis),
                height_on_axis(out.p, self.p_nom, axis),
                pitch,
            )
        new = sm.advance(tau_est, pitch)
        if new != name:
            if new == SHAKING:
                self._axis_pitch = sm.pitch_rad
            self.events.put(new)
            if new == DONE:
                self.done.set()
        elif name == WAITING and self.steps >= self.timeout_steps:
            self.timed_out = True
            self.done.set()
        return cmd


class Go1Robot:
    """A Unitree Go1 (or the loopback emulator) at robot_ip:robot_port — both required.

    controller, grasp: the protocol's settings; return_s: s to glide back; grasp_timeout_s: s of
    waiting before GraspTimeout; local_port / local_host: our UDP end; poses: stand/sit/paw
    settings (robots/go1.yaml); limits, guards, encrypt_crc: the safety layer and the CRC form
    (None: from robots/go1.yaml and the bench config, see hal/go1/settings.py); connect_timeout_s: s to wait for the first LowState; stand_s: s to
    glide from the pose found to standing; release_s: s the paw is held still by joint PD after
    a handshake before the next wait may start (the person notices the end and lets go, ~0.35 s,
    before the grasp detector measures the free paw's nominal torques).
    """

    def __init__(
        self,
        robot_ip: str | None,
        robot_port: int | None,
        local_port: int = 0,
        controller: ControllerSettings | None = None,
        grasp: GraspSettings | None = None,
        return_s: float = 1.0,
        grasp_timeout_s: float = 60.0,
        poses=None,
        limits: SafetyLimits | None = None,
        guards: GuardSettings | None = None,
        encrypt_crc: bool | None = None,
        local_host: str = "",
        connect_timeout_s: float = 1.0,
        stand_s: float = 2.0,
        release_s: float = 0.6,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        if robot_ip is None or robot_port is None:
            raise BackendUnavailable(
                "the go1 backend needs the robot's address: give --robot-ip and --robot-port "
                "(there is no default address)"
            )
        try:
            self.address = RobotAddress(str(robot_ip), int(robot_port))
        except (LinkError, ValueError) as exc:
            raise BackendUnavailable(str(exc)) from exc
        from quadshake_cli.hal.sim.posture import PoseSettings, design
        from quadshake_cli.hal.sim.world import robots_dir

        self.controller = controller or ControllerSettings()
        self.grasp = grasp or GraspSettings()
        self.return_s = return_s
        self.grasp_timeout_s = grasp_timeout_s
        self.local_port, self.local_host = local_port, local_host
        self.pose_settings = poses or PoseSettings.from_yaml(Path(robots_dir()) / "go1.yaml")
        self.poses = design(self.pose_settings)
        if limits is None or guards is None or encrypt_crc is None:
            from quadshake_cli.hal.go1.settings import load_go1_settings

            settings = load_go1_settings()  # robots/go1.yaml, then $QUADSHAKE_GO1_CONFIG
            limits = limits or settings.limits
            guards = guards or settings.guards
            encrypt_crc = settings.encrypt_crc if encrypt_crc is None else encrypt_crc
        self.limits = limits
        self.guards = guards
        self.encrypt_crc = encrypt_crc
        self.connect_timeout_s = connect_timeout_s
        self.stand_s = stand_s
        self.release_s = release_s
        self._ended_s: float | None = None  # time.monotonic() when the last handshake ended
        self.clock = clock
        self.link: UdpLink | None = None
        self.safety: Safety | None = None
        self.loop: ControlLoop | None = None
        self._prepared = False
        self.sit_attitude: tuple[float, float] | None = None

    # -- lifecycle ------------------------------------------------------------------------------
    def __enter__(self) -> Go1Robot:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _open(self) -> None:
        if self.loop is not None and self.loop.running:
            return
        try:
            self.link = UdpLink(
                self.address, self.local_port, self.local_host, self.encrypt_crc, self.clock
            )
        except LinkError as exc:
            raise BackendUnavailable(str(exc)) from exc
        self.safety = Safety(self.limits, self.guards, self.clock)
        self.loop = ControlLoop(self.link, self.safety, self.controller.rate_hz, self.clock)
        self.loop.start()
        deadline = time.monotonic() + self.connect_timeout_s
        while self.link.last_state is None and time.monotonic() < deadline:
            time.sleep(0.005)
        if self.link.last_state is None:
            self.close()
            raise BackendUnavailable(
                f"no LowState from the robot at {self.address} within "
                f"{self.connect_timeout_s:g} s (is it on, in low-level mode, and is this the "
                "right address?)"
            )

    def _run(self, behaviour, done: threading.Event, timeout_s: float | None = None) -> None:
        """Install behaviour and wait for ``done``; RobotFault as soon as the safety layer trips."""
        loop, safety = self.loop, self.safety
        assert loop is not None and safety is not None
        loop.set_behaviour(behaviour)
        deadline = math.inf if timeout_s is None else time.monotonic() + timeout_s
        while not done.wait(0.005):
            if safety.check_link() is not None or safety.fault is not None:
                self._prepared = False
                raise RobotFault(f"{safety.fault}; the legs are damped")
            if not loop.running:
                self._prepared = False
                raise RobotFault(f"the control loop stopped ({loop.error}); the legs are damped")
            if time.monotonic() > deadline:
                raise RobotFault("a posture transition did not finish in time")
        if safety.fault is not None:
            self._prepared = False
            raise RobotFault(f"{safety.fault}; the legs are damped")

    def prepare(self) -> None:
        """Stand up from wherever the robot is, sit on the rear legs, raise the FR paw."""
        self._open()
        safety = self.safety
        assert safety is not None
        if safety.fault is not None:
            raise RobotFault(f"{safety.fault}; call close() and start again")
        ps, poses = self.pose_settings, self.poses
        kp, kd = ps.kp_nm_per_rad, ps.kd_nms_per_rad
        safety.tilt.clear_reference()
        for i, (start, end, duration) in enumerate(
            (
                (None, poses.stand, self.stand_s),
                (poses.stand, poses.stand, ps.stand_settle_s),
                (poses.stand, poses.sit, ps.sit_s),
                (poses.sit, poses.paw, ps.paw_s),
            )
        ):
            glide = Glide(start, end, duration, kp, kd)
            self._run(glide, glide.done, timeout_s=duration + 5.0)
            if i == 1:  # standing and settled: from here on no joint belongs near its limit
                safety.arm_position_protect()
        hold = PawBehaviour(self.controller, poses.p_nom, poses.paw, kp, kd, hold_s=ps.paw_hold_s)
        self._run(hold, hold.done, timeout_s=ps.paw_hold_s + 5.0)
        rpy = self.link.last_state.imu.rpy  # type: ignore[union-attr]
        self.sit_attitude = (rpy[0], rpy[1])
        safety.tilt.set_reference(rpy[0], rpy[1])
        self._prepared = True

    def perform(self, handshake: Handshake, on_state: StateListener | None = None) -> Recording:
        """Wait for a grasp, shake, return to the waiting pose; the 1 kHz Recording."""
        if not self._prepared:
            self.prepare()
        ps = self.pose_settings
        sm = HandshakeStateMachine(
            handshake, self.poses.p_nom, self.controller, self.grasp, self.return_s
        )
        buffer = RecordingBuffer(
            round((self.grasp_timeout_s + handshake.duration_s + self.return_s + 1) * 1000),
            self.controller.rate_hz,
        )
        paw = PawBehaviour(
            self.controller,
            self.poses.p_nom,
            self.poses.paw,
            ps.kp_nm_per_rad,
            ps.kd_nms_per_rad,
            machine=sm,
            buffer=buffer,
            timeout_s=self.grasp_timeout_s,
        )
        loop, safety = self.loop, self.safety
        assert loop is not None and safety is not None
        if self._ended_s is not None:
            # the last handshake's paw is still held by joint PD: let the person let go first
            time.sleep(max(0.0, self._ended_s + self.release_s - time.monotonic()))
        if on_state is not None:
            on_state(WAITING)
        t_wall0 = time.perf_counter()
        self._ended_s = None
        loop.set_behaviour(paw)
        try:
            while not paw.done.wait(0.005):
                self._drain(paw, on_state)
                if safety.check_link() is not None or safety.fault is not None:
                    raise RobotFault(f"{safety.fault}; the legs are damped")
                if not loop.running:
                    raise RobotFault(f"the control loop stopped ({loop.error})")
            self._drain(paw, on_state)
            self._ended_s = time.monotonic()
            if safety.fault is not None:
                raise RobotFault(f"{safety.fault}; the legs are damped")
        except RobotFault:
            self._prepared = False
            raise
        link = self.link
        meta = {
            "backend": "go1",
            "robot": str(self.address),
            "handshake": handshake.as_dict(),
            "grasp_detector": self.grasp.detector,
            "tau_source": "tauEst",
            "wall_s": time.perf_counter() - t_wall0,
            "link": {**vars(link.stats), "dropped": link.stats.dropped} if link is not None else {},
        }
        recording = buffer.recording(sm.grasp_s, meta)
        if paw.timed_out:
            error = GraspTimeout(
                f"no grasp detected in {self.grasp_timeout_s:g} s of waiting "
                f"({self.grasp.detector} rule); the paw is at its waiting pose"
            )
            error.recording = recording  # type: ignore[attr-defined]
            raise error
        return recording

    @staticmethod
    def _drain(paw: PawBehaviour, on_state: StateListener | None) -> None:
        while True:
            try:
                event = paw.events.get_nowait()
            except queue.Empty:
                return
            if on_state is not None:
                on_state(event)

    def relax(self) -> None:
        """Lower the paw and sit with four feet down."""
        if self.loop is None or not self._prepared:
            return
        ps = self.pose_settings
        glide = Glide(None, self.poses.sit, ps.paw_s, ps.kp_nm_per_rad, ps.kd_nms_per_rad)
        self._run(glide, glide.done, timeout_s=ps.paw_s + 5.0)
        self._prepared = False

    def stop(self) -> None:
        """Damp every motor now (any thread, idempotent): the safety layer latches a fault."""
        if self.safety is not None:
            self.safety.trip("stop requested")
        self._prepared = False

    def close(self) -> None:
        """Damp, stop the loop, close the link. Safe to call twice."""
        if self.loop is not None:
            self.loop.set_behaviour(None)
            self.loop.stop()
            self.loop = None
        if self.link is not None:
            self.link.close()
            self.link = None
        self._prepared = False

    # -- figures for the operator -----------------------------------------------------------------
    def timing(self) -> dict[str, float]:
        """The loop's timing so far (see ControlLoop / LoopStats.summary)."""
        if self.loop is None:
            return {}
        return self.loop.stats.summary(self.loop.period_s)
