"""Go1 wire format and safety layer: µs per packet, measured side by side in one run.

    .venv/bin/python bench/bench_go1.py [--quick]

Prints one table: encode / decode of LowCmd (614 B) and LowState (807 B), the CRC alone (fast zlib
path vs the table-driven reference), the safety clamp, and the client's per-tick total
(clamp + encode LowCmd + decode LowState), each with its share of a 1 kHz period.

Then the control loop itself against the PyBullet emulator, run in its own process on loopback:
period p50 / p99 / max, share of missed deadlines, round trip (``--loop-s`` seconds, 20 by default,
2 with ``--quick``; the robot stands under joint PD).
"""

from __future__ import annotations

import argparse
import sys
import timeit
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from quadshake_cli.hal.go1.safety import SafetyLimits, clamp_low_cmd  # noqa: E402
from quadshake_cli.hal.go1.wire import (  # noqa: E402
    Imu,
    LowCmd,
    LowState,
    MotorCmd,
    MotorState,
    crc32_words,
    crc32_words_reference,
    decode_low_cmd,
    decode_low_state,
    encode_low_cmd,
    encode_low_state,
)


def typical_cmd() -> LowCmd:
    """FR leg in torque mode, the other nine joints under joint PD (the sitting hold)."""
    cmd = LowCmd()
    for i in range(3):
        cmd.motors[i] = MotorCmd(0x0A, 2.146e9, 16000.0, -0.7 + 0.2 * i, 0.0, 0.0)
    for i in range(3, 12):
        cmd.motors[i] = MotorCmd(0x0A, 0.1 * i - 1.0, 0.0, 0.0, 100.0, 2.0)
    return cmd


def typical_state() -> LowState:
    motors = (
        tuple(MotorState(0x0A, 0.1 * i - 1.0, 0.01 * i, 0.0, 0.25 * i - 1.0, 35) for i in range(12))
        + (MotorState(),) * 8
    )
    return LowState(motors=motors, imu=Imu(rpy=(0.01, -0.43, 0.0)), tick=12345)


def per_call_us(fn, number: int, repeat: int) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6


def loop_timing(seconds: float, rate_hz: float) -> dict[str, float]:
    """Run the ControlLoop for ``seconds`` against an emulator subprocess on 127.0.0.1."""
    import socket
    import subprocess
    import time

    from quadshake_cli.hal.go1.link import RobotAddress, UdpLink
    from quadshake_cli.hal.go1.loop import ControlLoop
    from quadshake_cli.hal.go1.safety import GuardSettings, Safety

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    code = (
        "from quadshake_cli.hal.go1.emulator import run_emulator; "
        f"run_emulator('127.0.0.1', {port})"
    )
    root = Path(__file__).resolve().parents[1]
    proc = subprocess.Popen([sys.executable, "-c", code], cwd=root)
    link = UdpLink(RobotAddress("127.0.0.1", port), local_host="127.0.0.1")
    try:
        deadline = time.monotonic() + 30.0
        while link.last_state is None and time.monotonic() < deadline:  # emulator starting
            link.send(LowCmd())
            link.wait(0.05)
        if link.last_state is None:
            raise RuntimeError("the emulator did not answer")
        stand = (0.0, 0.8, -1.6) * 4
        hold = LowCmd([MotorCmd(0x0A, q, 0.0, 0.0, 100.0, 2.0) for q in stand] + [MotorCmd()] * 8)
        safety = Safety(SafetyLimits(), GuardSettings(watchdog_s=0.1), time.perf_counter)
        loop = ControlLoop(link, safety, rate_hz=rate_hz)
        loop.set_behaviour(lambda state, t: hold)
        loop.start()
        time.sleep(seconds)
        loop.stop(damping_ticks=1)
        summary = loop.stats.summary(loop.period_s)
        summary["fault"] = safety.fault or "none"  # type: ignore[assignment]
        return summary
    finally:
        link.close()
        proc.terminate()
        proc.wait(timeout=10)


class _PowerPlant:
    """Wraps the emulator's plant: the PowerProtect measure Σ|tauEst·dq| (W) of every state."""

    def __init__(self, plant) -> None:
        import time

        self.plant, self.clock = plant, time.perf_counter
        self.samples: list[tuple[float, float]] = []

    def apply(self, cmd: LowCmd) -> LowState:
        from quadshake_cli.hal.go1.safety import measured_power_w

        state = self.plant.apply(cmd)
        self.samples.append((self.clock(), measured_power_w(state)))
        return state

    def close(self) -> None:
        self.plant.close()


def power_profile(seed: int = 3) -> list[tuple[str, float, float]]:
    """Peak measured power (W) per phase of stand → sit → paw and three handshakes, on the
    emulator with a virtual hand and the robots/go1.yaml poses: (phase, peak, peak sustained
    over 6 consecutive states — what trips the SDK's PowerProtect counter)."""
    import time

    import numpy as np

    from quadshake_cli.hal.go1.emulator import Go1Emulator, PyBulletPlant
    from quadshake_cli.hal.go1.robot import Go1Robot
    from quadshake_cli.hal.go1.safety import GuardSettings
    from quadshake_cli.hal.sim.hand import HandParams
    from quadshake_cli.handshake.params import Handshake

    hand = HandParams.sample(np.random.default_rng([seed, 0x4A1D])).with_preference(8.0, 3.0)
    plant = _PowerPlant(
        PyBulletPlant(hand, np.random.default_rng(seed), cue_quiet_s=2.5, hand_hold_s=3.3)
    )
    emu = Go1Emulator(plant, "127.0.0.1", 0, rng=np.random.default_rng(seed)).start()
    guards = GuardSettings(watchdog_s=0.25, power_factor=None)  # measure, do not trip
    marks: list[tuple[str, float]] = []
    shakes = [
        ("handshake 5 cm, 2 Hz, k 115", Handshake(5.0, 2.0, 115.0, 3.0)),
        ("handshake 10 cm, 3.5 Hz, k 200", Handshake(10.0, 3.5, 200.0, 3.0)),
        ("passive handshake, k 30", Handshake(0.0, 0.0, 30.0, 3.0)),
    ]
    try:
        with Go1Robot("127.0.0.1", emu.address[1], local_host="127.0.0.1", guards=guards) as go1:
            go1._open()  # the loop damps until told otherwise: the robot collapses to the floor
            time.sleep(2.0)
            lying = go1.link.last_state.motors[2].q  # type: ignore[union-attr]
            marks.append(
                (f"lying (FR calf {lying:.2f} rad) → stand → sit → paw", time.perf_counter())
            )
            go1.prepare()
            for name, shake in shakes:
                marks.append((name, time.perf_counter()))
                go1.perform(shake)
            marks.append(("paw down (relax)", time.perf_counter()))
            go1.relax()
            marks.append(("end", time.perf_counter()))
    finally:
        emu.close()
    t = np.array([a for a, _ in plant.samples])
    w = np.array([b for _, b in plant.samples])
    rows = []
    for (name, t0), (_, t1) in zip(marks[:-1], marks[1:], strict=True):
        sel = w[(t >= t0) & (t < t1)]
        if sel.size < 6:
            continue
        sustained = np.lib.stride_tricks.sliding_window_view(sel, 6).min(axis=1).max()
        rows.append((name, float(sel.max()), float(sustained)))
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions")
    parser.add_argument("--loop-s", type=float, default=None, help="s of loop timing (0: skip)")
    parser.add_argument("--rate", type=float, default=1000.0, help="loop rate, Hz (1000 or 500)")
    parser.add_argument(
        "--power", action="store_true", help="peak PowerProtect power per phase, then exit"
    )
    args = parser.parse_args(argv)
    if args.power:
        rows = power_profile()
        print(f"{'phase':48s} {'peak W':>8s} {'6-state W':>10s}")
        for name, peak, sustained in rows:
            print(f"{name:48s} {peak:8.1f} {sustained:10.1f}")
        top = max(r[2] for r in rows)
        print(f"largest sustained: {top:.1f} W; PowerProtect limit = factor × 100 W")
        return 0
    number, repeat = (500, 3) if args.quick else (5000, 7)

    cmd, state, limits = typical_cmd(), typical_state(), SafetyLimits()
    cmd_bytes, state_bytes = encode_low_cmd(cmd), encode_low_state(state)
    _ = limits.per_motor

    def client_tick() -> None:
        encode_low_cmd(clamp_low_cmd(cmd, limits))
        decode_low_state(state_bytes)

    def emulator_tick() -> None:
        decode_low_cmd(cmd_bytes)
        encode_low_state(state)

    rows = [
        ("encode_low_cmd (614 B)", lambda: encode_low_cmd(cmd), number),
        ("decode_low_cmd", lambda: decode_low_cmd(cmd_bytes), number),
        ("encode_low_state (807 B)", lambda: encode_low_state(state), number),
        ("decode_low_state", lambda: decode_low_state(state_bytes), number),
        ("crc32_words, 152 words (zlib)", lambda: crc32_words(cmd_bytes, 152), number),
        ("crc32_words_reference (table)", lambda: crc32_words_reference(cmd_bytes, 152), 50),
        ("clamp_low_cmd (safety)", lambda: clamp_low_cmd(cmd, limits), number),
        ("client tick: clamp+enc cmd+dec state", client_tick, number),
        ("emulator tick: dec cmd+enc state", emulator_tick, number),
    ]
    results = [(name, per_call_us(fn, n, repeat)) for name, fn, n in rows]
    fast = results[4][1]
    print(f"{'operation':40s} {'µs/call':>9s} {'% of 1 ms':>10s}  note")
    for name, us in results:
        note = ""
        if name.startswith("crc32_words_reference"):
            note = f"{us / fast:.0f}× the zlib path"
        print(f"{name:40s} {us:9.2f} {us / 10:9.2f}%  {note}")
    seconds = args.loop_s if args.loop_s is not None else (2.0 if args.quick else 20.0)
    if seconds > 0:
        s = loop_timing(seconds, args.rate)
        period = 1e6 / args.rate
        print(f"\ncontrol loop at {args.rate:g} Hz for {seconds:g} s against the emulator process")
        print(f"{'figure':40s} {'value':>12s}  target")
        print(f"{'ticks':40s} {s['ticks']:12.0f}")
        print(f"{'period p50 (µs)':40s} {s['period_p50_us']:12.1f}  {period:g}")
        print(f"{'period p99 (µs)':40s} {s['period_p99_us']:12.1f}")
        print(f"{'period max (µs)':40s} {s['period_max_us']:12.1f}")
        print(f"{'period error p99 (µs)':40s} {s['period_error_p99_us']:12.1f}  <= 200")
        print(f"{'missed deadlines (%)':40s} {100 * s['missed_share']:12.3f}  <= 0.1")
        print(f"{'no answer within the tick (%)':40s} {100 * s['no_reply_share']:12.3f}")
        print(f"{'round trip p50 (µs)':40s} {s['round_trip_p50_us']:12.1f}")
        print(f"{'round trip p99 (µs)':40s} {s['round_trip_p99_us']:12.1f}")
        print(f"{'safety fault':40s} {s['fault']:>12s}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
