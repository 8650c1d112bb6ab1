"""Benchmark of the shared control step: what the wiring costs per 1 ms step, beside its bare parts.

    .venv/bin/python bench/bench_control_step.py [--quick]

Rows, timed interleaved on the CPU clock (median of the repeats), over one whole handshake with
synthetic measurements (a fixed leg pose; nominal torques while waiting, doubled once the grasp
detector is armed, so it trips):
* control step — handshake/control_step.py: ControlStep.command + advance into a RecordingBuffer,
  as both backends drive it;
* bare parts — the same work written out in one loop, as SimRobot._run did before the step
  existed: cartesian_pd, the two heights on the shake axis, a 27-field row tuple appended to a list,
  the state machine's advance.
The ratio is the step's overhead; the physics of a step (PyBullet) is ~55–70 µs (bench_sim.py).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from quadshake_cli.hal.recording import RecordingBuffer  # noqa: E402
from quadshake_cli.handshake.control_step import ControlStep  # noqa: E402
from quadshake_cli.handshake.controller import cartesian_pd  # noqa: E402
from quadshake_cli.handshake.kinematics import foot_position  # noqa: E402
from quadshake_cli.handshake.params import Handshake  # noqa: E402
from quadshake_cli.handshake.settings import ControllerSettings, GraspSettings  # noqa: E402
from quadshake_cli.handshake.state_machine import (  # noqa: E402
    DONE,
    SHAKING,
    WAITING,
    HandshakeStateMachine,
)

Q = (-0.1, 0.6, -1.6)  # rad, a raised paw
DQ = (0.01, -0.02, 0.03)  # rad/s
PITCH = -0.45  # rad, sitting nose up
TAU_NOM = (0.6, -1.2, 0.4)  # N·m
TAU_GRASPED = (1.2, -2.4, 0.4)


def machine() -> HandshakeStateMachine:
    p_nom = foot_position((-0.1, 0.7, -1.7))
    return HandshakeStateMachine(
        Handshake(3.5, 1.53, 115.0), p_nom, ControllerSettings(), GraspSettings(), 1.0
    )


def with_step() -> tuple[int, float]:
    """(steps, CPU s) of one handshake through ControlStep."""
    sm = machine()
    step = ControlStep(sm, RecordingBuffer(8000, 1000.0))
    c0 = time.process_time()
    while step.state != DONE:
        step.command(Q, DQ, PITCH)
        step.advance(TAU_GRASPED if step.armed else TAU_NOM)
    return step.steps, time.process_time() - c0


def bare() -> tuple[int, float]:
    """(steps, CPU s) of the same handshake with the parts written out in one loop."""
    sm = machine()
    ctrl, p_nom = sm.controller, sm.p_nom
    pnx, pnz = p_nom[0], p_nom[2]
    dt = ctrl.dt_s
    rows: list[tuple] = []
    add_row = rows.append
    nan = math.nan
    state, state_i, axis, step_i = WAITING, 0, None, 0
    wait_target = sm.target()
    c0 = time.process_time()
    while state != DONE:
        target = wait_target if state == WAITING else sm.target()
        p_d = target.p_d
        out = cartesian_pd(Q, DQ, p_d, target.stiffness, ctrl)
        ax, az = (-math.sin(PITCH), math.cos(PITCH)) if axis is None else axis
        p, v = out.p, out.v
        z_d = ax * (p_d[0] - pnx) + az * (p_d[2] - pnz)
        z = ax * (p[0] - pnx) + az * (p[2] - pnz)
        tq = TAU_GRASPED if sm.detector.ready else TAU_NOM
        add_row(
            (
                step_i * dt, state_i, p_d[0], p_d[1], p_d[2], p[0], p[1], p[2], v[0], v[1], v[2],
                Q[0], Q[1], Q[2], DQ[0], DQ[1], DQ[2], tq[0], tq[1], tq[2], nan, nan, nan,
                z_d, z, nan, PITCH,
            )
        )  # fmt: skip
        step_i += 1
        new = sm.advance(tq, PITCH)
        if new != state:
            if new == SHAKING:
                axis = (-math.sin(sm.pitch_rad), math.cos(sm.pitch_rad))
            state = new
            state_i = {"waiting": 0, "shaking": 1, "returning": 2}.get(state, state_i)
    return step_i, time.process_time() - c0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 repeats instead of 9")
    args = parser.parse_args(argv)
    repeats = 3 if args.quick else 9
    cost: dict[str, list[float]] = {"control step": [], "bare parts": []}
    steps = 0
    for _ in range(repeats):
        for name, run in (("control step", with_step), ("bare parts", bare)):
            steps, cpu = run()
            cost[name].append(1e6 * cpu / steps)
    med = {name: statistics.median(values) for name, values in cost.items()}
    print(f"control step per 1 ms step, CPU clock, median of {repeats} handshakes of {steps} steps")
    for name, us in med.items():
        print(f"{name:<14}{us:>8.1f} µs/step   x{us / med['bare parts']:.2f}")
    print(f"the step's overhead: {med['control step'] - med['bare parts']:.1f} µs/step")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
