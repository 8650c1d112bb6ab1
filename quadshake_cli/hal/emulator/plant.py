"""The emulator's plant: the simulator's PyBullet Go1, stepped once per control period.

``PyBulletPlant`` is the plant of record: the simulator's own PyBullet Go1 (hal/sim/world.py, the
same URDF and stand pose) driven by the motor law (motor.py), with an optional virtual hand
(hal/sim/hand.py) that reaches for the raised paw, grasps it, shakes and lets go, on the timing of
``HandTiming``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from quadshake_cli.hal.emulator.motor import DAMPING_KD, MotorModel, motor_torques
from quadshake_cli.hal.go1.wire import (
    MODE_SERVO,
    N_JOINTS,
    N_MOTORS,
    BmsState,
    Imu,
    LowCmd,
    LowState,
    MotorState,
)
from quadshake_cli.handshake.kinematics import CALF_M
from quadshake_cli.handshake.rotation import quat_to_matrix, roll_pitch
from quadshake_cli.robot_model import go1_model

# reflected rotor inertia I·N² per joint (hip, thigh, calf), kg·m²: docs/specs/go1-model.md §4
ROTOR_INERTIA_KGM2: tuple[float, float, float] = (0.0045, 0.0045, 0.0101)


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
        r = quat_to_matrix(orn)  # the foot: the calf's length down its link's z axis
        return (pos[0] - CALF_M * r[0][2], pos[1] - CALF_M * r[1][2], pos[2] - CALF_M * r[2][2])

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
