"""A stand-in session process for the control-process tests: a Go1Robot against the emulator.

    python tests/hal/go1/session_script.py PORT [--handshakes N] [--watchdog-s S]

Prints one line per fact, flushed: ``pid <control process pid>``, ``realtime <line>``,
``state <name>`` per handshake state, ``done <shaking_s> <fault>`` per handshake. The tests
stall it (SIGSTOP) or kill it (SIGKILL) from outside.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[3]))

from quadshake_cli.hal.go1.robot import Go1Robot  # noqa: E402
from quadshake_cli.hal.go1.safety import GuardSettings  # noqa: E402
from quadshake_cli.handshake.params import Handshake  # noqa: E402
from quadshake_cli.robot_model import go1_model  # noqa: E402
from quadshake_cli.study.protocol import load_protocol  # noqa: E402

TINY = Path(__file__).resolve().parents[2] / "data" / "tiny.yaml"
FAST = dataclasses.replace(  # robots/go1.yaml's poses, moved through faster
    go1_model().poses, stand_settle_s=0.2, sit_s=1.2, paw_s=0.6, paw_hold_s=0.5
)
SHAKE = Handshake(amplitude_cm=5.0, frequency_hz=2.0, stiffness=115.0, duration_s=1.0)


def say(*words: object) -> None:
    print(*words, flush=True)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("port", type=int)
    parser.add_argument("--handshakes", type=int, default=1)
    parser.add_argument("--watchdog-s", type=float, default=1.0)
    args = parser.parse_args()
    protocol = load_protocol(TINY)
    go1 = Go1Robot(
        "127.0.0.1", args.port, local_host="127.0.0.1", poses=FAST, stand_s=1.5,
        guards=GuardSettings(watchdog_s=args.watchdog_s), grasp=protocol.grasp,
        return_s=protocol.return_s, connect_timeout_s=5.0,
    )  # fmt: skip
    with go1:
        go1.prepare()
        say("pid", go1.control.pid)
        say("realtime", go1.control.realtime)

        for _ in range(args.handshakes):
            rec = go1.perform(SHAKE, on_state=lambda name: say("state", name))
            say("done", f"{rec.shaking_s:.3f}", go1.fault)
        say("timing", go1.timing().get("missed_share"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
