"""The PyBullet world: a ground plane and robots/go1.urdf, stepped at 1 kHz in torque control.

Joint order everywhere in hal/sim: FR, FL, RR, RL, each (hip, thigh, calf) — the SDK's order.
PyBullet reports the base pose at the trunk's centre of mass; :meth:`SimWorld.trunk_pose` corrects
it to the trunk frame (the frame the leg kinematics use).
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Any

from quadshake_cli.handshake.rotation import quat_to_matrix
from quadshake_cli.robot_model import LEGS, go1_model

JOINTS = tuple(f"{leg}_{part}_joint" for leg in LEGS for part in ("hip", "thigh", "calf"))
GRAVITY_MPS2 = 9.81


@contextlib.contextmanager
def _quiet_stderr():
    """Silence fd 2 (pybullet prints its build time there on import and connect)."""
    try:
        fd = os.dup(2)
    except OSError:  # pragma: no cover - no stderr at all
        yield
        return
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(fd, 2)
        os.close(fd)


def import_pybullet() -> Any:
    """pybullet, imported without its banner on stderr."""
    with _quiet_stderr():
        import pybullet

    return pybullet


class SimWorld:
    """One PyBullet client with the ground and one Go1.

    dt_s: physics step (s); gui: open the viewer; friction: lateral friction of the ground (1);
    contact_breaking_m: gap (m) below which PyBullet keeps a contact point. Bullet's default, 2 cm,
    kept the rear toe hovering 1.5 mm above the ground in the solver as a speculative contact (no
    force): 5 mm drops it, costs ~13 % less per step and gives bit-identical handshakes (a link
    would need to fall faster than 5 m/s to cross 5 mm in one 1 ms step).
    """

    def __init__(
        self,
        gui: bool = False,
        dt_s: float = 0.001,
        urdf: Path | None = None,
        friction: float = 1.0,
        contact_breaking_m: float = 0.005,
    ) -> None:
        pb = import_pybullet()
        self.pb = pb
        self.dt_s = dt_s
        self.gui = gui
        with _quiet_stderr():
            self.cid = pb.connect(pb.GUI if gui else pb.DIRECT)
        if self.cid < 0:
            from quadshake_cli.hal.robot import BackendUnavailable

            raise BackendUnavailable(
                "PyBullet could not open a physics client (GUI needs a display)"
            )
        cid = self.cid
        if gui:
            pb.configureDebugVisualizer(pb.COV_ENABLE_GUI, 0, physicsClientId=cid)
            pb.resetDebugVisualizerCamera(0.9, 140.0, -15.0, (0.15, 0.0, 0.2), physicsClientId=cid)
        pb.setGravity(0, 0, -GRAVITY_MPS2, physicsClientId=cid)
        pb.setTimeStep(dt_s, physicsClientId=cid)
        pb.setPhysicsEngineParameter(
            contactBreakingThreshold=contact_breaking_m, physicsClientId=cid
        )
        plane_shape = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid)
        self.ground = pb.createMultiBody(0, plane_shape, physicsClientId=cid)
        pb.changeDynamics(self.ground, -1, lateralFriction=friction, physicsClientId=cid)
        path = Path(urdf) if urdf is not None else go1_model().urdf_path
        if not path.is_file():
            from quadshake_cli.hal.robot import BackendUnavailable

            raise BackendUnavailable(f"robot model not found: {path}")
        self.robot = pb.loadURDF(
            str(path),
            (0.0, 0.0, 0.4),
            flags=pb.URDF_USE_IMPLICIT_CYLINDER,
            physicsClientId=cid,
        )
        names = {
            pb.getJointInfo(self.robot, j, physicsClientId=cid)[1].decode(): j
            for j in range(pb.getNumJoints(self.robot, physicsClientId=cid))
        }
        self.joints = [names[n] for n in JOINTS]
        #: link index of each leg's calf (the foot sphere is part of it)
        self.calf_link = {leg: names[f"{leg}_calf_joint"] for leg in LEGS}
        pb.setJointMotorControlArray(
            self.robot,
            self.joints,
            pb.VELOCITY_CONTROL,
            forces=[0.0] * 12,
            physicsClientId=cid,
        )
        #: trunk-COM offset in the trunk frame (m): base pose = trunk pose ∘ this offset
        self.com_offset = tuple(pb.getDynamicsInfo(self.robot, -1, physicsClientId=cid)[3])
        self._torque_mode = pb.TORQUE_CONTROL

    # -- state ------------------------------------------------------------------------------
    def reset(self, q: list[float], base_xyz: tuple[float, float, float]) -> None:
        """Teleport: joint angles q (12, rad) at rest, trunk origin at base_xyz (m), level."""
        pb, cid = self.pb, self.cid
        ox, oy, oz = self.com_offset
        pb.resetBasePositionAndOrientation(
            self.robot,
            (base_xyz[0] + ox, base_xyz[1] + oy, base_xyz[2] + oz),
            (0.0, 0.0, 0.0, 1.0),
            physicsClientId=cid,
        )
        pb.resetBaseVelocity(self.robot, (0, 0, 0), (0, 0, 0), physicsClientId=cid)
        for j, angle in zip(self.joints, q, strict=True):
            pb.resetJointState(self.robot, j, angle, 0.0, physicsClientId=cid)

    def joint_states(self) -> tuple[list[float], list[float]]:
        """q (rad) and dq (rad/s) of the 12 joints."""
        states = self.pb.getJointStates(self.robot, self.joints, physicsClientId=self.cid)
        return [s[0] for s in states], [s[1] for s in states]

    def trunk_pose(self) -> tuple[tuple[float, float, float], tuple[float, float, float, float]]:
        """Trunk-frame origin (m, world) and orientation quaternion (x, y, z, w)."""
        pos, quat = self.pb.getBasePositionAndOrientation(self.robot, physicsClientId=self.cid)
        rot = quat_to_matrix(quat)
        ox, oy, oz = self.com_offset
        origin = tuple(
            pos[i] - (rot[i][0] * ox + rot[i][1] * oy + rot[i][2] * oz) for i in range(3)
        )
        return origin, quat  # type: ignore[return-value]

    def base_velocity(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Linear velocity of the trunk COM (m/s) and angular velocity (rad/s), world frame."""
        lin, ang = self.pb.getBaseVelocity(self.robot, physicsClientId=self.cid)
        return lin, ang

    def com_world(self) -> tuple[float, float, float]:
        """Whole-robot centre of mass (m, world)."""
        pb, cid, body = self.pb, self.cid, self.robot
        base = pb.getBasePositionAndOrientation(body, physicsClientId=cid)[0]
        parts = [(pb.getDynamicsInfo(body, -1, physicsClientId=cid)[0], base)]
        for link in self.joints:
            mass = pb.getDynamicsInfo(body, link, physicsClientId=cid)[0]
            parts.append((mass, pb.getLinkState(body, link, physicsClientId=cid)[0]))
        total = sum(m for m, _ in parts)
        return tuple(sum(m * pos[i] for m, pos in parts) / total for i in range(3))  # type: ignore[return-value]

    def ground_contacts(self) -> list[tuple[str, tuple[float, float, float], float]]:
        """(link name, contact point on the ground (m), normal force (N)) for every contact."""
        pb, cid = self.pb, self.cid
        names = {-1: "trunk"}
        for leg in LEGS:
            for part, offset in (("hip", 2), ("thigh", 1), ("calf", 0)):
                names[self.calf_link[leg] - offset] = f"{leg}_{part}"
        return [
            (names.get(c[3], str(c[3])), tuple(c[6]), c[9])
            for c in pb.getContactPoints(self.robot, self.ground, physicsClientId=cid)
        ]

    # -- stepping ---------------------------------------------------------------------------
    def step(self, tau: list[float]) -> None:
        """Apply joint torques tau (12, N·m, already clamped) for one step and advance physics."""
        pb, cid = self.pb, self.cid
        pb.setJointMotorControlArray(
            self.robot, self.joints, self._torque_mode, forces=tau, physicsClientId=cid
        )
        pb.stepSimulation(physicsClientId=cid)

    def apply_foot_force(self, leg: str, force, point) -> None:
        """External force (N, world) at a world point (m) on a leg's foot, for the next step only."""
        self.pb.applyExternalForce(
            self.robot,
            self.calf_link[leg],
            force,
            point,
            self.pb.WORLD_FRAME,
            physicsClientId=self.cid,
        )

    def save(self) -> int:
        """Snapshot of the whole world (in memory); give it to :meth:`restore`."""
        return self.pb.saveState(physicsClientId=self.cid)

    def restore(self, state: int) -> None:
        self.pb.restoreState(stateId=state, physicsClientId=self.cid)

    def close(self) -> None:
        """Disconnect; safe to call twice."""
        if self.cid >= 0:
            with contextlib.suppress(Exception):
                self.pb.disconnect(physicsClientId=self.cid)
            self.cid = -1
