"""Benchmark of the PyBullet backend: a 3 s handshake vs raw stepping of the same model, one run.

    .venv/bin/python bench/bench_sim.py [--quick]

Rows:
* raw stepping — restoreState(sitting), then replay the handshake's logged commands: per step only
  setJointMotorControlArray + applyExternalForce + stepSimulation(). PyBullet is deterministic, so
  this is the physics of exactly the same states and contacts, without control, hand or recording.
* handshake — restoreState(sitting) then SimRobot.perform(): wait for the virtual hand's grasp,
  3 s of shaking, 1 s of return, with the Cartesian PD, grasp detector, hand and Recording.
Both are timed interleaved (median of the repeats), so machine load hits them alike.
Both rows simulate every step (ready_snapshot=False). A third line times one handshake with
restore_between with and without the ready snapshot (the first 2 s of waiting, settle + nominal
window, restored instead of simulated; the Recording is the same).
Without --quick it also performs 33 handshakes spanning the parameter range in one sitting
(no restore between them) and reports the base's tilt and slide, and the grasp-detection latency.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from quadshake_cli.hal.sim.hand import HandParams  # noqa: E402
from quadshake_cli.hal.sim.robot import SimRobot  # noqa: E402
from quadshake_cli.handshake.params import Handshake  # noqa: E402

RTF_TARGET = 10.0  # issue 3: real-time factor of a 3 s handshake
RATIO_TARGET = 0.7  # issue 3: of raw stepping of the same model


def replay_steps_per_s(robot: SimRobot, state: int, log: list[tuple]) -> tuple[float, float]:
    """Raw stepping of the same handshake: restore the sitting state, then per step only send the
    logged torques (and hand force) and call stepSimulation(). PyBullet is deterministic, so this
    retraces the handshake's exact states and contacts. (wall, CPU) steps per second."""
    w = robot.world
    pb, cid, body, joints = w.pb, w.cid, w.robot, w.joints
    calf = w.calf_link["FR"]
    mode, frame = pb.TORQUE_CONTROL, pb.WORLD_FRAME
    set_motors, apply_force, step = (
        pb.setJointMotorControlArray,
        pb.applyExternalForce,
        pb.stepSimulation,
    )
    w.restore(state)
    t0, c0 = time.perf_counter(), time.process_time()
    for tau, force, point in log:
        set_motors(body, joints, mode, forces=tau, physicsClientId=cid)
        if force is not None:
            apply_force(body, calf, force, point, frame, physicsClientId=cid)
        step(physicsClientId=cid)
    return len(log) / (time.perf_counter() - t0), len(log) / (time.process_time() - c0)


def speed(repeats: int) -> dict[str, float]:
    """Every step simulated (no ready snapshot), so both rows step the same states."""
    handshake = Handshake(3.5, 1.53, 115.0)
    robot = SimRobot(hand=HandParams(), seed=0, restore_between=True, ready_snapshot=False)
    robot.prepare()
    raw, raw_cpu, loop, loop_cpu, sim_s = [], [], [], [], []
    for _ in range(repeats):
        robot.command_log = []
        t0, c0 = time.perf_counter(), time.process_time()
        rec = robot.perform(handshake)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        loop.append(len(rec) / wall)
        loop_cpu.append(len(rec) / cpu)
        sim_s.append(len(rec) / rec.rate_hz)
        log, robot.command_log = robot.command_log, None
        assert len(log) == len(rec) and robot.last_start_state is not None
        r_wall, r_cpu = replay_steps_per_s(robot, robot.last_start_state, log)
        raw.append(r_wall)
        raw_cpu.append(r_cpu)
    robot.close()
    med = statistics.median
    return {
        "raw": med(raw),
        "loop": med(loop),
        "raw_cpu": med(raw_cpu),
        "loop_cpu": med(loop_cpu),
        "sim_s": med(sim_s),
    }


def shortcut(repeats: int) -> dict[str, float]:
    """Wall s per handshake with restore_between, without and with the ready snapshot (same
    person, same handshake, interleaved), the CPU s of the latter, and the Recording length."""
    handshake = Handshake(3.5, 1.53, 115.0)
    robots = {
        flag: SimRobot(hand=HandParams(), seed=0, restore_between=True, ready_snapshot=flag)
        for flag in (False, True)
    }
    times: dict[bool, list[float]] = {False: [], True: []}
    cpu: list[float] = []
    for r in robots.values():
        r.prepare()
        r.perform(handshake)  # the first one takes the snapshot
    for _ in range(repeats):
        for flag, r in robots.items():
            t0, c0 = time.perf_counter(), time.process_time()
            rec = r.perform(handshake)
            times[flag].append(time.perf_counter() - t0)
            if flag:
                cpu.append(time.process_time() - c0)
    for r in robots.values():
        r.close()
    med = statistics.median
    return {
        "full_s": med(times[False]),
        "snapshot_s": med(times[True]),
        "snapshot_cpu_s": med(cpu),
        "rec_s": len(rec) / 1000,
    }


def posture(count: int, seed: int) -> dict[str, float]:
    """count handshakes spanning the range (corners, centre, random), one sitting, no restore."""
    rng = np.random.default_rng(seed)
    corners = [(a, f, k) for a in (1.0, 10.0) for f in (1.0, 3.5) for k in (30.0, 200.0)]
    shakes = [Handshake(*c) for c in corners]
    shakes += [Handshake(0.0, 0.0, k) for k in (30.0, 115.0, 200.0)]
    while len(shakes) < count:
        shakes.append(
            Handshake(
                float(rng.uniform(1, 10)), float(rng.uniform(1, 3.5)), float(rng.uniform(30, 200))
            )
        )
    robot = SimRobot(hand=HandParams.sample(rng), rng=rng)
    robot.prepare()
    roll0, pitch0 = robot.sit_attitude
    x0 = robot.sit_position
    tilt = slide = 0.0
    latencies = []
    t0 = time.perf_counter()
    for i, hs in enumerate(shakes[:count]):
        robot.hand = HandParams.sample(rng) if i % 3 == 0 else robot.hand
        rec = robot.perform(hs)
        roll_dev = float(np.max(np.abs(rec.pitch - pitch0)))
        tilt = max(tilt, roll_dev)
        origin, quat = robot.world.trunk_pose()
        from quadshake_cli.handshake.rotation import roll_pitch

        r, p = roll_pitch(quat)
        tilt = max(tilt, abs(r - roll0), abs(p - pitch0))
        slide = max(slide, math.dist(origin[:2], x0[:2]))
        if rec.grasp_s is not None and rec.meta.get("hand_grasp_s") is not None:
            latencies.append(rec.grasp_s - rec.meta["hand_grasp_s"])
    wall = time.perf_counter() - t0
    robot.close()
    return {
        "handshakes": float(count),
        "tilt_deg": math.degrees(tilt),
        "slide_mm": 1000 * slide,
        "latency_max_ms": 1000 * max(latencies),
        "latency_median_ms": 1000 * statistics.median(latencies),
        "wall_s": wall,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2 repeats, no 33-handshake run")
    args = parser.parse_args(argv)
    repeats = 2 if args.quick else 5
    s = speed(repeats)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    print(
        f"PyBullet backend, median of {repeats}; load average {load:.2f} on {os.cpu_count()} CPUs"
    )
    print(f"{'case':<36}{'clock':>7}{'steps/s':>9}{'real-time x':>13}{'ratio':>7}")
    label = f"handshake ({s['sim_s']:.1f} s sim, hand, PD)"
    for clock, suffix in (("wall", ""), ("cpu", "_cpu")):
        raw, loop = s["raw" + suffix], s["loop" + suffix]
        print(
            f"{'raw stepping (replay, same states)':<36}{clock:>7}{raw:>9.0f}{raw / 1000:>13.1f}{1:>7.2f}"
        )
        print(f"{label:<36}{clock:>7}{loop:>9.0f}{loop / 1000:>13.1f}{loop / raw:>7.2f}")
    over = 1e6 / s["loop_cpu"] - 1e6 / s["raw_cpu"]
    print(
        f"per-step CPU cost of control + hand + recording: {over:.1f} µs "
        f"(physics {1e6 / s['raw_cpu']:.1f} µs)"
    )
    c = shortcut(repeats + 1)
    print(
        f"one handshake ({c['rec_s']:.1f} s recorded) with restore_between: {c['full_s']:.2f} s wall "
        f"simulating every step, {c['snapshot_s']:.2f} s from the ready snapshot "
        f"(x{c['full_s'] / c['snapshot_s']:.2f})"
    )
    for what, rtf in (
        ("every step simulated", s["loop"] / 1000),
        ("as a session performs it (ready snapshot)", c["rec_s"] / c["snapshot_s"]),
    ):
        verdict = "meets" if rtf >= RTF_TARGET else "MISSES"
        print(f"real-time factor, {what}: {rtf:.1f}   target {RTF_TARGET:g}: {verdict}")
    # on a shared machine the wall clock counts other jobs' time too; the CPU clock does not
    print(f"  the same on the CPU clock: {c['rec_s'] / c['snapshot_cpu_s']:.1f}")
    ratio = s["loop_cpu"] / s["raw_cpu"]
    verdict = "meets" if ratio >= RATIO_TARGET else "MISSES"
    print(f"ratio to raw stepping (CPU): {ratio:.2f}   target {RATIO_TARGET:g}: {verdict}")
    if not args.quick:
        p = posture(33, seed=7)
        print(
            f"33 handshakes in one sitting: tilt {p['tilt_deg']:.2f}° (limit 3), slide "
            f"{p['slide_mm']:.2f} mm (limit 5), grasp latency median {p['latency_median_ms']:.0f} ms, "
            f"max {p['latency_max_ms']:.0f} ms (limit 100), wall {p['wall_s']:.1f} s"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
