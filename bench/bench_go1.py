"""Go1 wire format and safety layer: µs per packet, measured side by side in one run.

    .venv/bin/python bench/bench_go1.py [--quick]

Prints one table: encode / decode of LowCmd (614 B) and LowState (807 B), the CRC alone (fast zlib
path vs the table-driven reference), the safety clamp, and the client's per-tick total
(clamp + encode LowCmd + decode LowState), each with its share of a 1 kHz period.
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repetitions")
    args = parser.parse_args(argv)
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
    return 0


if __name__ == "__main__":
    sys.exit(main())
