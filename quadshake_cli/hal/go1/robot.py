"""`Go1Robot`: the `Robot` interface over Unitree's low-level UDP protocol.

Composition, not inheritance: the 1 kHz loop, the UDP link and the safety layer (clamps, guards,
watchdog) live in a control process of their own (control_process.py), started by ``prepare``
and spoken to through one pipe; the robot's lifecycle only sends it *behaviours*
(behaviours.py): glides stand → sit → paw and back, the paw hold, and each handshake. The session
process may stall (screen, learner, garbage collector) without the robot noticing; if it dies,
the control process damps the legs and exits.

State changes are reported to ``on_state`` from the caller's thread, never from the loop.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import time
from pathlib import Path

from quadshake_cli.hal.go1.control_process import (
    ControlConfig,
    ControlProcess,
    ControlProcessGone,
    GlideSpec,
    HandshakeResult,
    HandshakeSpec,
    PawHoldSpec,
    recording_seconds,
)
from quadshake_cli.hal.go1.link import LinkError, LinkStats, RobotAddress
from quadshake_cli.hal.go1.safety import GuardSettings, SafetyLimits
from quadshake_cli.hal.recording import Recording
from quadshake_cli.hal.robot import BackendUnavailable, GraspTimeout, RobotFault, StateListener
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.handshake.settings import ControllerSettings, GraspSettings
from quadshake_cli.handshake.state_machine import WAITING
from quadshake_cli.records.layout import utc_stamp

STAND_RAMP_S = 0.0  # s of Kp/Kd ramp before the first glide (0: the soft start of Safety suffices)


class Go1Robot:
    """A Unitree Go1 (or the loopback emulator) at robot_ip:robot_port — both required.

    controller, grasp: the protocol's settings; return_s: s to glide back; grasp_timeout_s: s of
    waiting before GraspTimeout; local_port / local_host: our UDP end; poses: stand/sit/paw
    settings (robots/go1.yaml); limits, guards, encrypt_crc: the safety layer and the CRC form
    (None: from robots/go1.yaml and the bench config, see hal/go1/settings.py);
    connect_timeout_s: s to wait for the first LowState; stand_s: s to glide from the pose found
    to standing; release_s: s the paw is held still by joint PD after a handshake before the
    next wait may start (the person notices the end and lets go, ~0.35 s, before the grasp
    detector measures the free paw's nominal torques); realtime: let the control process ask for
    real-time scheduling (control_process.ask_realtime; never needed for safety).
    local_host: the interface to bind ("": the one the OS routes to the robot, never all).
    rate_hz: the loop's rate, Hz (500 or 1000; None: the controller's), as network.rate_hz.
    raw_log_dir: a folder for the raw log of every LowCmd/LowState (rawlog.py), one
    ``go1-raw-<UTC time>.npy`` per connection (None: no raw log).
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
        realtime: bool = True,
        raw_log_dir: Path | str | None = None,
        rate_hz: float | None = None,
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
        from quadshake_cli.handshake.poses import design
        from quadshake_cli.robot_model import go1_model

        self.controller = controller or ControllerSettings()
        if rate_hz is not None:  # the robot's network rate (robots/go1.yaml network.rate_hz)
            if float(rate_hz) not in (500.0, 1000.0):
                raise BackendUnavailable(f"rate {rate_hz} Hz: the Go1 loop runs at 500 or 1000 Hz")
            self.controller = dataclasses.replace(self.controller, rate_hz=float(rate_hz))
        self.grasp = grasp or GraspSettings()
        self.return_s = return_s
        self.grasp_timeout_s = grasp_timeout_s
        self.local_port, self.local_host = local_port, local_host
        self.pose_settings = poses or go1_model().poses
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
        self._realtime = realtime
        self.raw_log_dir = None if raw_log_dir is None else Path(raw_log_dir)
        self.raw_log_path: Path | None = None  # the raw log of the control process running
        self.control: ControlProcess | None = None
        self._prepared = False
        self.sit_attitude: tuple[float, float] | None = None

    # -- lifecycle ------------------------------------------------------------------------------
    def __enter__(self) -> Go1Robot:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _open(self) -> None:
        if self.control is not None and self.control.alive:
            return
        self.close()
        if self.raw_log_dir is not None:
            self.raw_log_path = self.raw_log_dir / f"go1-raw-{utc_stamp()}.npy"
        config = ControlConfig(
            address=self.address,
            limits=self.limits,
            guards=self.guards,
            controller=self.controller,
            local_host=self.local_host,
            local_port=self.local_port,
            encrypt_crc=self.encrypt_crc,
            realtime=self.realtime,
            raw_log_path=None if self.raw_log_path is None else str(self.raw_log_path),
            # the wait, the handshake and the way back: the buffers are allocated up front
            recording_s=recording_seconds(self.grasp_timeout_s),
        )
        control = ControlProcess(config)
        try:
            control.start()
        except ControlProcessGone as exc:
            raise BackendUnavailable(str(exc)) from exc
        self.control = control
        if not control.wait_status(lambda s: s.state is not None, self.connect_timeout_s):
            self.close()
            raise BackendUnavailable(
                f"no LowState from the robot at {self.address} within "
                f"{self.connect_timeout_s:g} s (is it on, in low-level mode, and is this the "
                "right address?)"
            )

    def _control(self) -> ControlProcess:
        if self.control is None:
            raise RobotFault("the control process is not running; the legs are damped")
        return self.control

    def _fault_check(self, control: ControlProcess) -> None:
        """RobotFault when the control process reports a fault or has ended."""
        if control.fault is not None:
            self._prepared = False
            raise RobotFault(f"{control.fault}; the legs are damped")
        if not control.alive:
            self._prepared = False
            raise RobotFault("the control process ended; the legs are damped")

    def _send(self, *msg) -> None:
        try:
            self._control().send(*msg)
        except ControlProcessGone as exc:
            self._prepared = False
            raise RobotFault(f"{exc}; the legs are damped") from exc

    def _start(self, spec) -> int:
        try:
            return self._control().run(spec)
        except ControlProcessGone as exc:
            self._prepared = False
            raise RobotFault(f"{exc}; the legs are damped") from exc

    def _run(self, spec, timeout_s: float | None = None) -> None:
        """Run a behaviour and wait for it; RobotFault as soon as the control process faults."""
        control = self._control()
        ident = self._start(spec)
        done = control.done(ident)
        deadline = math.inf if timeout_s is None else time.monotonic() + timeout_s
        while not done.wait(0.005):
            self._fault_check(control)
            if time.monotonic() > deadline:
                raise RobotFault("a posture transition did not finish in time")
        control.result(ident)
        if control.fault is not None:
            self._fault_check(control)

    def prepare(self) -> None:
        """Stand up from wherever the robot is, sit on the rear legs, raise the FR paw."""
        self._open()
        control = self._control()
        if control.fault is not None:
            raise RobotFault(f"{control.fault}; call close() and start again")
        ps, poses = self.pose_settings, self.poses
        kp, kd = ps.kp_nm_per_rad, ps.kd_nms_per_rad
        self._send("tilt_reference", None)
        steps = (
            (None, poses.stand, self.stand_s, STAND_RAMP_S),
            (poses.stand, poses.stand, ps.stand_settle_s, 0.0),
            (poses.stand, poses.sit, ps.sit_s, 0.0),
            (poses.sit, poses.paw, ps.paw_s, 0.0),
        )
        for i, (start, end, duration, ramp) in enumerate(steps):
            spec = GlideSpec(_floats(start), _floats(end), duration, kp, kd, ramp)
            self._run(spec, timeout_s=ramp + duration + 5.0)
            if i == 1:  # standing and settled: from here on no joint belongs near its limit
                self._send("arm_position", True)
        hold = PawHoldSpec(_floats(poses.p_nom), _floats(poses.paw), kp, kd, ps.paw_hold_s)
        self._run(hold, timeout_s=ps.paw_hold_s + 5.0)
        control.wait_status(lambda s: s.host_s > time.monotonic() - 0.01, 0.2)
        state = control.last_state
        if state is None:
            raise RobotFault("no LowState after preparing; the legs are damped")
        rpy = state.imu.rpy
        self.sit_attitude = (rpy[0], rpy[1])
        self._send("tilt_reference", (rpy[0], rpy[1]))
        self._prepared = True

    def perform(self, handshake: Handshake, on_state: StateListener | None = None) -> Recording:
        """Wait for a grasp, shake, return to the waiting pose; the 1 kHz Recording."""
        if not self._prepared:
            self.prepare()
        ps = self.pose_settings
        spec = HandshakeSpec(
            handshake,
            _floats(self.poses.p_nom),
            _floats(self.poses.paw),
            ps.kp_nm_per_rad,
            ps.kd_nms_per_rad,
            self.grasp,
            self.return_s,
            self.grasp_timeout_s,
        )
        control = self._control()
        if self._ended_s is not None:
            # the last handshake's paw is still held by joint PD: let the person let go first
            time.sleep(max(0.0, self._ended_s + self.release_s - time.monotonic()))
        if on_state is not None:
            on_state(WAITING)
        t_wall0 = time.perf_counter()
        self._ended_s = None
        ident = self._start(spec)
        done = control.done(ident)
        try:
            while not done.wait(0.005):
                self._drain(control, ident, on_state)
                self._fault_check(control)
            self._drain(control, ident, on_state)
            self._ended_s = time.monotonic()
            self._fault_check(control)
        except RobotFault:
            self._prepared = False
            raise
        result = control.result(ident)
        assert isinstance(result, HandshakeResult)
        recording = result.recording
        recording.meta = {
            "backend": "go1",
            "robot": str(self.address),
            "handshake": handshake.as_dict(),
            "grasp_detector": self.grasp.detector,
            "tau_source": "tauEst",
            "wall_s": time.perf_counter() - t_wall0,
            "link": result.link,
            "realtime": control.realtime,
        }
        if result.timed_out:
            error = GraspTimeout(
                f"no grasp detected in {self.grasp_timeout_s:g} s of waiting "
                f"({self.grasp.detector} rule); the paw is at its waiting pose"
            )
            error.recording = recording  # type: ignore[attr-defined]
            raise error
        return recording

    @staticmethod
    def _drain(control: ControlProcess, ident: int, on_state: StateListener | None) -> None:
        for event in control.events(ident):
            if on_state is not None:
                on_state(event)

    def relax(self) -> None:
        """Lower the paw and sit with four feet down."""
        if self.control is None or not self._prepared:
            return
        ps = self.pose_settings
        glide = GlideSpec(None, _floats(self.poses.sit), ps.paw_s, ps.kp_nm_per_rad,
                          ps.kd_nms_per_rad)  # fmt: skip
        self._run(glide, timeout_s=ps.paw_s + 5.0)
        self._prepared = False

    def stop(self) -> None:
        """Damp every motor now (any thread, idempotent): the control process latches a fault."""
        if self.control is not None:
            # a control process that has ended sent damping on its way out
            with contextlib.suppress(ControlProcessGone):
                self.control.send("trip", "stop requested")
        self._prepared = False

    def close(self) -> None:
        """Damp, end the control process. Safe to call twice."""
        if self.control is not None:
            self.control.close()
            self.control = None
        self._prepared = False

    # -- figures for the operator -----------------------------------------------------------------
    @property
    def fault(self) -> str | None:
        """The control process's latched fault (None: none, or not running)."""
        return None if self.control is None else self.control.fault

    @property
    def link_stats(self) -> LinkStats | None:
        """The link's counters as last reported by the control process."""
        status = None if self.control is None else self.control.status
        return None if status is None else status.link

    @property
    def realtime(self) -> bool:
        return self._realtime

    def timing(self) -> dict[str, float]:
        """The loop's timing so far (LoopStats.summary), from the control process."""
        return {} if self.control is None else self.control.timing()


def _floats(values) -> tuple[float, ...] | None:
    return None if values is None else tuple(float(v) for v in values)
