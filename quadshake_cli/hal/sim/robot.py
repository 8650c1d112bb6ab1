"""`SimRobot`: the `Robot` interface on PyBullet, with an optional virtual hand.

The FR leg runs the shared control step (handshake/control_step.py: state machine → Cartesian PD
→ record row → grasp detector), fed the commanded torques as the drivers' estimate, since PyBullet
does not report torques in torque mode (or a noisy, quantized estimate of them, TorqueEstimate).
This module keeps the physics around it: stepping PyBullet, the other legs holding the sitting pose
under joint PD, the virtual hand on the foot, the tilt guard, and the "ready point" snapshot that
skips the identical first seconds of every wait. Everything steps at the controller's rate (1 kHz).
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from quadshake_cli.hal.recording import Recording, RecordingBuffer
from quadshake_cli.hal.robot import GraspTimeout, RobotFault, StateListener
from quadshake_cli.hal.sim.hand import GONE, HOLDING, IDLE, HandParams, VirtualHand
from quadshake_cli.hal.sim.posture import (
    glide,
    joint_pd,
    raise_paw,
    sit_down,
    stand_up,
    support_margin,
)
from quadshake_cli.hal.sim.world import SimWorld
from quadshake_cli.handshake.control_step import ControlStep, StepCommand, WaitPoint
from quadshake_cli.handshake.controller import cartesian_pd
from quadshake_cli.handshake.kinematics import HIP_ORIGIN_M
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.handshake.poses import design
from quadshake_cli.handshake.rotation import quat_to_matrix, roll_pitch, rotation_entries
from quadshake_cli.handshake.settings import ControllerSettings, GraspSettings
from quadshake_cli.handshake.state_machine import (
    DONE,
    RETURNING,
    WAITING,
    HandshakeStateMachine,
)
from quadshake_cli.robot_model import PoseSettings, go1_model

#: Where the person's hand rests before reaching, relative to the paw (m, world): in front, lower.
HAND_REST_OFFSET_M = (0.30, -0.05, -0.25)
#: Control steps between two checks of the base roll (the pitch is checked every step).
GUARD_STEPS = 10


@dataclass(frozen=True)
class _ReadyPoint:
    """A wait from the sitting state at the moment the detector has its nominal torques.

    key: the settings it depends on; state: PyBullet saveState id; rows: the Recording rows so far;
    wait: the control step's steps, clock and nominal torques; foot0: the FR foot in the world at
    the start of the wait (m, where the hand's rest is set).
    """

    key: tuple
    state: int
    rows: RecordingBuffer
    wait: WaitPoint
    foot0: tuple[float, float, float]


class _HandContact:
    """The virtual hand on the FR foot, one control step at a time: where the foot is in the world
    (trunk COM + R (hip + p − com), m), the hand's force on it, and the hand seen from the leg.

    com_offset: the trunk's centre of mass in the trunk frame (m).
    """

    def __init__(self, hand: VirtualHand, com_offset) -> None:
        self.hand = hand
        hip = HIP_ORIGIN_M["FR"]
        self._hip_com = (hip[0] - com_offset[0], hip[1] - com_offset[1], hip[2] - com_offset[2])
        self._z0: float | None = None  # the foot's height on the shake axis at the grasp (m)

    def step(self, t_s: float, pos, quat, cmd: StepCommand) -> tuple:
        """(force N or None, foot in the world m or None, hand in the leg frame m or None, hand_z m:
        the person's own intended vertical motion from where the paw was grasped, NaN if none)."""
        hand = self.hand
        hstate = hand.state
        if hstate == GONE or (hstate == IDLE and t_s < hand.reach_start_s):
            return None, None, None, math.nan
        px, py, pz = cmd.p
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = rotation_entries(*quat)
        hcx, hcy, hcz = self._hip_com
        bx, by, bz = hcx + px, hcy + py, hcz + pz
        foot = (
            pos[0] + r00 * bx + r01 * by + r02 * bz,
            pos[1] + r10 * bx + r11 * by + r12 * bz,
            pos[2] + r20 * bx + r21 * by + r22 * bz,
        )
        if hstate == HOLDING:
            # the trunk barely moves: the foot's world velocity is R v
            vx, vy, vz = cmd.v
            foot_v = (
                r00 * vx + r01 * vy + r02 * vz,
                r10 * vx + r11 * vy + r12 * vz,
                r20 * vx + r21 * vy + r22 * vz,
            )
        else:
            foot_v = (0.0, 0.0, 0.0)
        force = hand.step(t_s, foot, foot_v)
        # hand in the leg frame: p + Rᵀ (x − foot)
        hxw = hand.x
        e0, e1, e2 = hxw[0] - foot[0], hxw[1] - foot[1], hxw[2] - foot[2]
        hand_leg = (
            px + r00 * e0 + r10 * e1 + r20 * e2,
            py + r01 * e0 + r11 * e1 + r21 * e2,
            pz + r02 * e0 + r12 * e1 + r22 * e2,
        )
        hand_z = math.nan
        if hand.state == HOLDING:
            if self._z0 is None:
                self._z0 = cmd.z
            hand_z = self._z0 + hand.ref[2] - hand.anchor[2]
        return force, foot, hand_leg, hand_z


class SimRobot:
    """A simulated Go1 that gives its paw.

    controller, grasp: the protocol's settings; return_s: s to glide back after shaking;
    grasp_timeout_s: s of waiting before :class:`GraspTimeout`; hand: the person (None = nobody
    grasps); seed / rng: trial-to-trial variation of the hand (rng wins if both are given);
    gui: open PyBullet's viewer (and run in real time unless realtime=False);
    restore_between: restore the sitting state saved by prepare() before every handshake (faster,
    but hides drift accumulated over a session); tilt_limit_deg: base roll/pitch change from the
    sitting attitude that stops the robot (RobotFault); ready_snapshot: with restore_between, start
    every handshake after the first from a snapshot taken when the grasp detector got its nominal
    torques (settle_s + nominal_window_s into the first wait, before the person is cued). Every wait
    from the sitting state is the same until then (no hand yet, PyBullet is deterministic after a
    restore), so those steps are copied into the Recording instead of simulated again: the
    Recording is the same, the rule and the nominal torques are the same numbers. Default: on
    with restore_between unless running in real time (a viewer would see the wait skipped).
    tau_noise_nm: std (N·m) of white Gaussian noise on each FR joint's torque *estimate*, quantized
    to the Go1's 1/256 N·m (its tauEst): the grasp detector and the recorded tau see the estimate,
    the physics gets the commanded torque. 0 (default) records the commanded torque as before.
    tau_noise_corr_s: the noise's correlation time (s; 0 = white), see TorqueEstimate.
    A noisy estimate differs per wait, so it turns the ready snapshot off.
    """

    def __init__(
        self,
        controller: ControllerSettings | None = None,
        grasp: GraspSettings | None = None,
        return_s: float = 1.0,
        grasp_timeout_s: float = 60.0,
        hand: HandParams | None = None,
        seed: int | None = None,
        rng: np.random.Generator | None = None,
        gui: bool = False,
        realtime: bool | None = None,
        poses: PoseSettings | None = None,
        restore_between: bool = False,
        tilt_limit_deg: float = 15.0,
        urdf: Path | None = None,
        ready_snapshot: bool | None = None,
        tau_noise_nm: float = 0.0,
        tau_noise_corr_s: float = 0.0,
    ) -> None:
        if not (math.isfinite(tau_noise_nm) and 0.0 <= tau_noise_nm <= 5.0):
            raise ValueError(f"tau_noise_nm = {tau_noise_nm!r} N·m, expected 0–5 N·m")
        if not (math.isfinite(tau_noise_corr_s) and 0.0 <= tau_noise_corr_s <= 10.0):
            raise ValueError(f"tau_noise_corr_s = {tau_noise_corr_s!r} s, expected 0–10 s")
        self.tau_noise_nm = float(tau_noise_nm)
        self.tau_noise_corr_s = float(tau_noise_corr_s)
        self.controller = controller or ControllerSettings()
        self.grasp = grasp or GraspSettings()
        self.return_s = return_s
        self.grasp_timeout_s = grasp_timeout_s
        self.hand = hand
        self.rng = rng if rng is not None else np.random.default_rng(seed)
        self.gui = gui
        self.realtime = gui if realtime is None else realtime
        self.pose_settings = poses or go1_model().poses
        self.poses = design(self.pose_settings)
        self.restore_between = restore_between
        self.ready_snapshot = (
            (restore_between and not self.realtime) if ready_snapshot is None else ready_snapshot
        ) and self.tau_noise_nm == 0.0
        self.tilt_limit_rad = math.radians(tilt_limit_deg)
        self._urdf = urdf
        self._world: SimWorld | None = None
        self._stop = threading.Event()
        self._prepared = False
        self._sit_state: int | None = None
        self._ready: _ReadyPoint | None = None
        #: the saved state the last handshake started from (bench/bench_sim.py replays from it)
        self.last_start_state: int | None = None
        self.sit_attitude: tuple[float, float] | None = None
        self.sit_position: tuple[float, float, float] | None = None
        self.support_margin_m: float | None = None
        self.sim_time_s = 0.0
        self.last_hand: VirtualHand | None = None
        #: when a list, _run appends (tau, hand force, force point) per step (bench/bench_sim.py replays it)
        self.command_log: list[tuple] | None = None

    # -- lifecycle ------------------------------------------------------------------------------
    @property
    def world(self) -> SimWorld:
        if self._world is None:
            self._world = SimWorld(gui=self.gui, dt_s=self.controller.dt_s, urdf=self._urdf)
        return self._world

    def __enter__(self) -> SimRobot:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def prepare(self) -> None:
        """Stand, sit on the rear legs, raise the FR paw and hold it under the Cartesian PD."""
        self._stop.clear()
        w, ps, poses = self.world, self.pose_settings, self.poses
        t0 = self._tick()
        stand_up(w, poses, ps)
        sit_down(w, poses, ps)
        raise_paw(w, poses, ps)
        steps = (
            round(ps.stand_settle_s / w.dt_s)
            + round(ps.sit_s / w.dt_s)
            + round(ps.paw_s / w.dt_s)
            + 3
        )
        n = round(ps.paw_hold_s / w.dt_s)
        for _ in range(n):
            self._hold_step(self.poses.p_nom, self.controller.waiting_stiffness)
        self.sim_time_s += (steps + n) * w.dt_s
        self._pace(t0, (steps + n) * w.dt_s)
        origin, quat = w.trunk_pose()
        self.sit_attitude = roll_pitch(quat)
        self.sit_position = origin
        self.support_margin_m = support_margin(w)
        if self.support_margin_m < ps.min_support_margin_m:
            raise RobotFault(
                f"sitting pose unstable: COM {self.support_margin_m * 1000:.0f} mm inside the support "
                f"polygon, need {ps.min_support_margin_m * 1000:.0f} mm"
            )
        self._sit_state = w.save()
        self._ready = None
        self._prepared = True

    def perform(self, handshake: Handshake, on_state: StateListener | None = None) -> Recording:
        """Wait for the grasp, shake, return; the 1 kHz Recording of it (see hal/recording.py).

        Raises GraspTimeout after grasp_timeout_s without a grasp (the paw stays at its waiting
        pose), RobotFault if the base tilts past the limit or stop() was called.
        """
        if not self._prepared:
            self.prepare()
        return self._run(handshake, on_state)

    def perform_free_air(
        self, handshake: Handshake, on_state: StateListener | None = None
    ) -> Recording:
        """Shake without a hand: the shake starts as soon as the grasp detector is armed (its
        nominal torques known), as if it had tripped. For tracking checks and calibration."""
        if not self._prepared:
            self.prepare()
        return self._run(handshake, on_state, free_air=True)

    def relax(self) -> None:
        """Lower the paw to the ground and sit with four feet down."""
        if self._world is None or not self._prepared:
            return
        q, _ = self._world.joint_states()
        glide(self._world, tuple(q), self.poses.sit, self.pose_settings.paw_s, self.pose_settings)
        self._prepared = False

    def stop(self) -> None:
        """Ask the control loop to damp the legs and end the handshake (thread-safe, idempotent)."""
        self._stop.set()

    def close(self) -> None:
        """Disconnect from PyBullet."""
        if self._world is not None:
            self._world.close()
            self._world = None
        self._prepared = False

    # -- the 1 kHz loop -------------------------------------------------------------------------
    def _hold_step(self, p_d, stiffness: float) -> None:
        w = self.world
        q, dq = w.joint_states()
        tau = self._support_torques(q, dq)
        out = cartesian_pd(
            (q[0], q[1], q[2]), (dq[0], dq[1], dq[2]), p_d, stiffness, self.controller
        )
        tau[0], tau[1], tau[2] = out.tau
        w.step(tau)

    def _support_torques(self, q: list[float], dq: list[float]) -> list[float]:
        """Joint PD towards the sitting pose on FL, RR, RL; zeros for FR (N·m, clamped)."""
        ps = self.pose_settings
        held = joint_pd(
            self.poses.paw[3:], q[3:], dq[3:], ps.kp_nm_per_rad, ps.kd_nms_per_rad,
            go1_model().limits.torque_per_motor_nm[3:],
        )  # fmt: skip
        return [0.0, 0.0, 0.0, *held]

    def _damp(self, steps: int = 200) -> None:
        w = self.world
        for _ in range(steps):
            _, dq = w.joint_states()
            w.step([-2.0 * d for d in dq])
        self._prepared = False

    def _tick(self) -> float:
        return time.perf_counter()

    def _pace(self, t0: float, sim_s: float) -> None:
        if self.realtime:
            lag = t0 + sim_s - time.perf_counter()
            if lag > 0:
                time.sleep(lag)

    def _run(
        self, handshake: Handshake, on_state: StateListener | None, free_air: bool = False
    ) -> Recording:
        """Physics around the shared control step (handshake/control_step.py): read the FR joints
        and the trunk, guard the tilt, command, hold the other legs, apply the hand, step."""
        w = self.world
        pb, cid, body = w.pb, w.cid, w.robot
        ctrl = self.controller
        dt = ctrl.dt_s
        p_nom = self.poses.p_nom
        ready, capture = self._start_point(round(self.grasp_timeout_s / dt))
        if ready is not None:
            recorder = ready.rows.copy()  # the steps every wait from the sitting state takes
            foot0 = ready.foot0
        else:
            seconds = self.grasp.settle_s + self.grasp.nominal_window_s + handshake.duration_s
            recorder = RecordingBuffer(round((seconds + self.return_s + 5.0) / dt), ctrl.rate_hz)
            origin, quat = w.trunk_pose()
            foot0 = self._foot_world(origin, quat, p_nom)
        sm = HandshakeStateMachine(handshake, p_nom, ctrl, self.grasp, self.return_s)
        step = ControlStep(sm, recorder, self.grasp_timeout_s, on_state, free_air)
        hand = None
        if self.hand is not None and not free_air:
            rest = (
                foot0[0] + HAND_REST_OFFSET_M[0],
                foot0[1] + HAND_REST_OFFSET_M[1],
                foot0[2] + HAND_REST_OFFSET_M[2],
            )
            hand = VirtualHand(self.hand, rest, dt, self.rng)
        self.last_hand = hand
        contact = None if hand is None else _HandContact(hand, w.com_offset)
        if on_state is not None:
            on_state(WAITING)
        cued = False
        if ready is not None:
            # the same steps as every run from the sitting state up to the detector's nominal
            # torques (PyBullet is deterministic after a restore): taken from the snapshot
            step.resume(ready.wait)
            if hand is not None:
                hand.cue(step.t_s)
            cued = True
        first_step = step.steps

        joints = w.joints
        calf = w.calf_link["FR"]
        torque_mode, world_frame = pb.TORQUE_CONTROL, pb.WORLD_FRAME
        get_states, set_motors = pb.getJointStates, pb.setJointMotorControlArray
        get_pose = pb.getBasePositionAndOrientation
        apply_force, step_sim = pb.applyExternalForce, pb.stepSimulation
        roll0, pitch0 = self.sit_attitude or (0.0, 0.0)
        tilt_limit = self.tilt_limit_rad
        stop = self._stop
        atan2, asin = math.atan2, math.asin
        t_wall0 = time.perf_counter()
        sim0 = self.sim_time_s
        kp_s, kd_s = self.pose_settings.kp_nm_per_rad, self.pose_settings.kd_nms_per_rad
        q_sit, lim = self.poses.paw, go1_model().limits.torque_per_motor_nm
        # supporting joints: (index, target rad, torque limit N·m)
        support = tuple((i, q_sit[i], lim[i]) for i in range(3, 12))
        log = self.command_log
        noise = None
        if self.tau_noise_nm > 0:
            noise = TorqueEstimate(self.tau_noise_nm, self.rng, self.tau_noise_corr_s, dt)
        roll = roll0
        while True:
            if stop.is_set():
                self._damp()
                raise RobotFault("stopped: the legs are damped")
            states = get_states(body, joints, physicsClientId=cid)
            s0, s1, s2 = states[0], states[1], states[2]
            q_fr = (s0[0], s1[0], s2[0])
            dq_fr = (s0[1], s1[1], s2[1])
            pos, quat = get_pose(body, physicsClientId=cid)
            qx, qy, qz, qw = quat
            sp = 2.0 * (qw * qy - qz * qx)
            pitch = asin(-1.0 if sp < -1.0 else (1.0 if sp > 1.0 else sp))
            # tilt guard: pitch every step (it is recorded anyway), roll every GUARD_STEPS
            if step.steps % GUARD_STEPS == 0 or abs(pitch - pitch0) > tilt_limit:
                roll = atan2(2.0 * (qw * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy))
            if abs(roll - roll0) > tilt_limit or abs(pitch - pitch0) > tilt_limit:
                self._damp()
                raise RobotFault(
                    f"base tilted {math.degrees(roll - roll0):.1f}° roll, "
                    f"{math.degrees(pitch - pitch0):.1f}° pitch from sitting: the legs are damped"
                )
            cmd = step.command(q_fr, dq_fr, pitch)
            tau = list(cmd.tau)  # FR, then the supporting legs
            tq = cmd.tau if noise is None else noise.estimate(cmd.tau)  # what the drivers report
            for i, q_t, lm in support:  # posture.joint_pd, inlined: this runs every millisecond
                s = states[i]
                t = kp_s * (q_t - s[0]) - kd_s * s[1]
                tau.append(-lm if t < -lm else (lm if t > lm else t))
            force = foot = hand_leg = None
            hand_z = math.nan
            if contact is not None:
                force, foot, hand_leg, hand_z = contact.step(step.t_s, pos, quat, cmd)
                if force is not None:
                    apply_force(body, calf, force, foot, world_frame, physicsClientId=cid)
            set_motors(body, joints, torque_mode, forces=tau, physicsClientId=cid)
            step_sim(physicsClientId=cid)
            if log is not None:
                log.append((tau, force, foot))

            new = step.advance(tq, hand_leg, hand_z)
            if not cued and step.armed:
                if hand is not None:
                    hand.cue(step.t_s)
                cued = True
                if capture:
                    self._capture_ready(recorder, step.wait_point(), foot0)
                    capture = False
            if new == RETURNING and hand is not None:
                hand.robot_stopped(step.t_s)
            elif new == DONE:
                break
            if step.timed_out:
                self.sim_time_s = sim0 + (step.steps - first_step) * dt
                error = GraspTimeout(
                    f"no grasp detected in {self.grasp_timeout_s:g} s of waiting "
                    f"({self.grasp.detector} rule); the paw is at its waiting pose"
                )
                error.recording = recorder.recording(None, {"backend": "sim"})  # type: ignore[attr-defined]
                raise error
            if self.realtime and step.steps % 20 == 0:
                self._pace(t_wall0, (step.steps - first_step) * dt)
        self.sim_time_s = sim0 + (step.steps - first_step) * dt
        meta = {
            "backend": "sim",
            "handshake": handshake.as_dict(),
            "grasp_detector": self.grasp.detector,
            "wall_s": time.perf_counter() - t_wall0,
            # steps before this one were not simulated again but taken from the ready snapshot
            "ready_snapshot_s": first_step * dt if ready is not None else 0.0,
        }
        if hand is not None:
            meta["hand"] = hand.params.as_dict()
            meta["hand_grasp_s"] = hand.grasp_s
            meta["hand_release_s"] = hand.release_s
        return recorder.recording(sm.grasp_s, meta)

    def _start_point(self, timeout_steps: int) -> tuple[_ReadyPoint | None, bool]:
        """Restore the state this handshake starts from: the "waiting, detector ready" snapshot
        when one matches, else the sitting state (restore_between), else where the robot is.
        The snapshot (None if not used) and whether to capture one during this run."""
        ready = None
        capture = False
        if self.restore_between and self._sit_state is not None:
            ready = self._ready_point()
            if ready is not None and ready.wait.steps < timeout_steps:
                self.world.restore(ready.state)
            else:
                ready = None
                self.world.restore(self._sit_state)
                capture = self.ready_snapshot and self._ready is None
        self.last_start_state = ready.state if ready is not None else self._sit_state
        return ready, capture

    def _ready_key(self) -> tuple:
        """What the steps up to the detector's nominal torques depend on (besides the sit state)."""
        g = self.grasp
        return (self.controller, g.settle_s, g.nominal_window_s, self.tilt_limit_rad)

    def _ready_point(self) -> _ReadyPoint | None:
        """The "waiting, detector ready" snapshot, if one matches the current settings."""
        ready = self._ready
        if not self.ready_snapshot or ready is None or ready.key != self._ready_key():
            return None
        return ready

    def _capture_ready(self, rows: RecordingBuffer, wait: WaitPoint, foot0) -> None:
        """Snapshot the world as the detector gets its nominal torques (at ``wait``)."""
        self._ready = _ReadyPoint(
            key=self._ready_key(), state=self.world.save(), rows=rows.copy(), wait=wait, foot0=foot0
        )

    def _foot_world(self, origin, quat, p_leg) -> tuple[float, float, float]:
        rot = quat_to_matrix(quat)
        hx, hy, hz = HIP_ORIGIN_M["FR"]
        b = (hx + p_leg[0], hy + p_leg[1], hz + p_leg[2])
        return tuple(origin[i] + sum(rot[i][j] * b[j] for j in range(3)) for i in range(3))  # type: ignore[return-value]


class TorqueEstimate:
    """The Go1's tauEst as the simulator models it: the commanded torque plus Gaussian noise of
    std sigma_nm (N·m) per joint, white (corr_s = 0) or first-order low-passed with correlation
    time corr_s (s), quantized to 1/256 N·m (docs/specs/go1-lowlevel-udp.md). The real estimate's
    spectrum is not documented; both shapes bracket it. Draws come in blocks from a Generator
    derived from rng; dt_s: the control period (s)."""

    QUANTUM_NM = 1.0 / 256.0
    BLOCK = 4096

    def __init__(
        self, sigma_nm: float, rng: np.random.Generator, corr_s: float = 0.0, dt_s: float = 1e-3
    ) -> None:
        self.sigma_nm = sigma_nm
        self._rng = np.random.default_rng(rng.integers(2**63))
        self._a = math.exp(-dt_s / corr_s) if corr_s > 0 else 0.0
        self._last = self._rng.normal(0.0, sigma_nm, 3)
        self._block: list[list[float]] = []
        self._i = 0

    def noise(self, n: int) -> np.ndarray:
        """The next n noise samples, (n, 3) N·m (unquantized)."""
        a = self._a
        e = self._rng.normal(0.0, self.sigma_nm * math.sqrt(1.0 - a * a), (n, 3))
        if a == 0.0:
            return e
        from scipy.signal import lfilter

        out, _ = lfilter([1.0], [1.0, -a], e, axis=0, zi=(a * self._last)[None, :])
        self._last = out[-1].copy()
        return out

    def estimate(self, tau: tuple[float, float, float]) -> tuple[float, float, float]:
        """One step's estimate of the commanded torques tau (N·m)."""
        if self._i >= len(self._block):
            self._block = self.noise(self.BLOCK).tolist()
            self._i = 0
        n = self._block[self._i]
        self._i += 1
        q = self.QUANTUM_NM
        return (
            round((tau[0] + n[0]) / q) * q,
            round((tau[1] + n[1]) / q) * q,
            round((tau[2] + n[2]) / q) * q,
        )

    def estimates(self, tau: np.ndarray) -> np.ndarray:
        """The estimates of a whole (n, 3) torque trace (N·m), as estimate() would give them."""
        q = self.QUANTUM_NM
        return np.round((np.asarray(tau, float) + self.noise(len(tau))) / q) * q
