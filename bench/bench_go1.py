"""Go1 wire format and safety layer: µs per packet, measured side by side in one run.

    .venv/bin/python bench/bench_go1.py [--quick]

Prints one table: encode / decode of LowCmd (614 B) and LowState (807 B), the CRC alone (fast zlib
path vs the table-driven reference), the safety clamp, and the client's per-tick total
(clamp + encode LowCmd + decode LowState), each with its share of a 1 kHz period.

Then the control process (the 1 kHz loop in a process of its own) against the PyBullet emulator,
run in its own process on loopback, the robot held standing, side by side: (a) a quiet machine,
(b) two CPU-bound processes, (c) the session process stalled for 1 s — each without and with
real-time scheduling: period p50 / p99 / max, its error, missed deadlines, watchdog trips
(``--loop-s`` seconds per run, 20 by default, 2 with ``--quick``). Last, the latency from a SIGKILL
of the session process to the first damping command the emulator receives.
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


def _free_port() -> int:
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def _emulator(port: int, journal: Path | None = None):
    """`robot emulate` on its own 1 kHz clock, in its own process, with real-time priority
    where granted (it stands in for the robot, whose board is real-time: the figures below are
    about *our* loop). The process, once it listens."""
    import os
    import shutil
    import subprocess

    root = Path(__file__).resolve().parents[1]
    cmd = [sys.executable, "-m", "quadshake_cli", "robot", "emulate", "--port", str(port)]
    if journal is not None:
        cmd += ["--journal", str(journal)]
    chrt, taskset = shutil.which("chrt"), shutil.which("taskset")
    if chrt is not None and subprocess.run([chrt, "-f", "40", "true"]).returncode == 0:
        cmd = [chrt, "-f", "40", *cmd]
        if taskset is not None and (os.cpu_count() or 1) > 1:
            cmd = [taskset, "-c", "0", *cmd]  # the control process pins itself to the last CPU
    proc = subprocess.Popen(
        cmd, cwd=root, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True,
        env={**os.environ, "PYTHONPATH": str(root)},
    )  # fmt: skip
    proc.stderr.readline()  # the status line: listening
    return proc


def _stop(proc) -> None:
    import signal

    proc.send_signal(signal.SIGINT)
    try:
        proc.communicate(timeout=20)
    except Exception:  # noqa: BLE001
        proc.kill()


def _hogs(n: int) -> list:
    import subprocess

    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]


def _stall_session(seconds: float) -> None:
    """Stall this (the session) process as a large full garbage collection would: the main
    thread holds the interpreter (no other thread of this process runs) for ``seconds``."""
    import gc
    import time

    junk = [[i] for i in range(200_000)]  # a heap with many objects for the collector
    end = time.perf_counter() + seconds
    sys.setswitchinterval(10.0)  # keep the interpreter: the session's threads starve too
    try:
        while time.perf_counter() < end:
            gc.collect()
    finally:
        sys.setswitchinterval(0.005)
        del junk


def control_process_timing(
    seconds: float, scenario: str, realtime: bool, rate_hz: float = 1000.0
) -> dict[str, float | str]:
    """The control process holding the robot standing for ``seconds`` against the emulator
    process; scenario "quiet", "hogs" (two CPU-bound processes) or "stall" (this session
    process stalled for 1 s in the middle). The loop's timing and whether a guard tripped."""
    import time

    from quadshake_cli.hal.go1.control_process import ControlConfig, ControlProcess, GlideSpec
    from quadshake_cli.hal.go1.link import RobotAddress
    from quadshake_cli.hal.go1.settings import load_go1_settings
    from quadshake_cli.handshake.settings import ControllerSettings

    port = _free_port()
    emu = _emulator(port)
    hogs = _hogs(2) if scenario == "hogs" else []
    settings = load_go1_settings(bench_config="")  # the shipped guards: a 20 ms watchdog
    config = ControlConfig(
        RobotAddress("127.0.0.1", port), settings.limits, settings.guards,
        ControllerSettings(rate_hz=rate_hz), local_host="127.0.0.1", realtime=realtime,
    )  # fmt: skip
    control = ControlProcess(config)
    try:
        control.start()
        if not control.wait_status(lambda s: s.state is not None, 30.0):
            raise RuntimeError("the emulator did not answer")
        stand = (0.0, 0.8, -1.6) * 4
        control.run(GlideSpec(None, stand, 1.0, 100.0, 2.0))
        if scenario == "stall":
            time.sleep(seconds / 2)
            _stall_session(1.0)
            time.sleep(max(0.0, seconds / 2 - 1.0))
        else:
            time.sleep(seconds)
        summary: dict[str, float | str] = dict(control.timing(timeout_s=10.0))
        fault = control.fault or ""
        summary["watchdog_trips"] = float("no valid LowState" in fault)
        summary["fault"] = fault or "none"
        summary["realtime"] = control.realtime
    finally:
        control.close()
        for h in hogs:
            h.kill()
            h.wait()
        _stop(emu)
    return summary


def kill_latency_ms(repeat: int) -> list[float]:
    """SIGKILL a session process whose control process holds the robot standing: ms from the
    kill to the first damping command the emulator received, ``repeat`` times."""
    import signal
    import subprocess
    import tempfile
    import time

    root = Path(__file__).resolve().parents[1]
    sys.path.insert(0, str(root / "tests" / "cli"))
    from emulator_process import read_journal

    session = (
        "import sys, time\n"
        "from quadshake_cli.hal.go1.control_process import ControlConfig, ControlProcess, GlideSpec\n"
        "from quadshake_cli.hal.go1.link import RobotAddress\n"
        "from quadshake_cli.hal.go1.settings import load_go1_settings\n"
        "from quadshake_cli.handshake.settings import ControllerSettings\n"
        "s = load_go1_settings(bench_config='')\n"
        "c = ControlProcess(ControlConfig(RobotAddress('127.0.0.1', int(sys.argv[1])), s.limits,"
        " s.guards, ControllerSettings(), local_host='127.0.0.1'))\n"
        "c.start(); c.wait_status(lambda st: st.state is not None, 30)\n"
        "c.run(GlideSpec(None, (0.0, 0.8, -1.6) * 4, 0.5, 100.0, 2.0))\n"
        "time.sleep(1.0); print('holding', flush=True); time.sleep(60)\n"
    )
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(repeat):
            journal = Path(tmp) / f"journal-{i}.jsonl"
            port = _free_port()
            emu = _emulator(port, journal)
            try:
                proc = subprocess.Popen(
                    [sys.executable, "-c", session, str(port)], cwd=root,
                    stdout=subprocess.PIPE, text=True,
                )  # fmt: skip
                proc.stdout.readline()
                killed = time.monotonic()
                proc.send_signal(signal.SIGKILL)
                proc.wait()
                time.sleep(1.0)
            finally:
                _stop(emu)
            switches = read_journal(journal)
            before = [e for e in switches if e["t_mono_s"] < killed]
            if before and before[-1]["damping"]:
                out.append(-1.0)  # already damping when killed (a guard had tripped)
                continue
            damped = [e for e in switches if e["damping"] and e["t_mono_s"] >= killed]
            out.append(1000 * (damped[0]["t_mono_s"] - killed) if damped else float("nan"))
    return out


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

    from quadshake_cli.hal.emulator.plant import PyBulletPlant
    from quadshake_cli.hal.emulator.server import Go1Emulator
    from quadshake_cli.hal.go1.robot import Go1Robot
    from quadshake_cli.hal.go1.safety import GuardSettings
    from quadshake_cli.hal.sim.hand import HandParams
    from quadshake_cli.handshake.params import Handshake

    hand = HandParams.of_virtual_subject(seed).with_preference(8.0, 3.0)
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

    cmd, state, limits = typical_cmd(), typical_state(), SafetyLimits.go1()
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
        print(
            f"\ncontrol process at {args.rate:g} Hz, {seconds:g} s per run, robot held standing, "
            "against the emulator process (own 1 kHz clock); shipped 20 ms watchdog"
        )
        head = (
            f"{'scenario':22s} {'real-time':>9s} {'p50 µs':>8s} {'p99 µs':>8s} {'max µs':>9s} "
            f"{'err p99':>8s} {'missed %':>9s} {'no-reply %':>10s} {'trips':>5s}  fault"
        )
        print(head)
        lines = []
        for scenario, label in (
            ("quiet", "(a) quiet"), ("hogs", "(b) two CPU hogs"), ("stall", "(c) session stall 1 s"),
        ):  # fmt: skip
            for realtime in (False, True):
                r = control_process_timing(seconds, scenario, realtime, args.rate)
                lines.append(r["realtime"])
                print(
                    f"{label:22s} {'asked' if realtime else 'no':>9s} {r['period_p50_us']:8.0f} "
                    f"{r['period_p99_us']:8.0f} {r['period_max_us']:9.0f} "
                    f"{r['period_error_p99_us']:8.0f} {100 * r['missed_share']:9.3f} "
                    f"{100 * r['no_reply_share']:10.2f} {r['watchdog_trips']:5.0f}  {r['fault']}",
                    flush=True,
                )
        print("targets with real-time in (b), (c): err p99 <= 200 µs, missed <= 0.1 %, no trip")
        for line in sorted(set(lines)):
            print(f"  {line}")
        kills = kill_latency_ms(3 if args.quick else 10)
        finite = sorted(k for k in kills if k == k and k >= 0)
        already = sum(1 for k in kills if k < 0)
        never = sum(1 for k in kills if k != k)
        if finite:
            print(
                f"session SIGKILLed → damping at the robot: median {finite[len(finite) // 2]:.1f} ms, "
                f"max {finite[-1]:.1f} ms over {len(finite)} kills ({already} already damping "
                f"when killed, {never} never damped)"
            )
        else:
            print(f"session SIGKILLed → damping at the robot: never seen in {len(kills)} kills")
    return 0


if __name__ == "__main__":
    sys.exit(main())
