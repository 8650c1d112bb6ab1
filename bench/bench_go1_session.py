"""A whole pilot session over UDP against the emulator process, on a quiet machine and with two
CPU-bound processes holding both cores, side by side in one run.

    quadshake robot emulate --subject-seed 7 --protocol pilot --port P
    quadshake session start --subject 07 --backend go1 --robot-ip 127.0.0.1 --robot-port P
        --protocol pilot --virtual-subject 7 --no-input

with robots/go1.yaml as shipped (the 20 ms watchdog). Usage: python bench/bench_go1_session.py
[--runs N] [--quick]. Printed per scenario: sessions completed without a safety trip, handshakes
performed, the wall time, and the trips seen (the session's last line). Only 127.0.0.1 is ever
addressed.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HOG = "while True: pass"


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def _hogs(n: int):
    procs = [subprocess.Popen([sys.executable, "-c", HOG]) for _ in range(n)]
    try:
        yield
    finally:
        for p in procs:
            p.kill()
            p.wait()


def one_session(folder: Path) -> dict:
    """Run the emulator and one pilot session; what happened."""
    port = _free_port()
    quadshake = [sys.executable, "-m", "quadshake_cli"]
    emulator = subprocess.Popen(
        [*quadshake, "robot", "emulate", "--port", str(port), "--subject-seed", "7",
         "--protocol", "pilot"],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    emulator.stderr.readline()  # listening
    t0 = time.perf_counter()
    try:
        done = subprocess.run(
            [*quadshake, "session", "start", "--subject", "07", "--backend", "go1",
             "--robot-ip", "127.0.0.1", "--robot-port", str(port), "--protocol", "pilot",
             "--virtual-subject", "7", "--no-input", "--sessions-dir", str(folder)],
            cwd=ROOT, capture_output=True, text=True, timeout=600,
        )  # fmt: skip
    finally:
        wall_s = time.perf_counter() - t0
        emulator.send_signal(signal.SIGINT)
        try:
            emulator.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            emulator.kill()
            emulator.communicate()
    last = (done.stderr.strip().splitlines() or [""])[-1]
    events = [
        json.loads(line)
        for line in (folder / "07" / "events.jsonl").read_text().splitlines()
        if line.strip()
    ]
    performed = [e for e in events if e["type"] == "performed"]
    return {
        "completed": done.returncode == 0 and events[-1]["type"] == "completed",
        "handshakes": len(performed),
        "wall_s": wall_s,
        "trip": "" if done.returncode == 0 else last.removeprefix("quadshake: "),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=2, help="sessions per scenario")
    parser.add_argument("--quick", action="store_true", help="one session per scenario")
    args = parser.parse_args(argv)
    runs = 1 if args.quick else max(1, args.runs)
    results: dict[str, list[dict]] = {"quiet": [], "two CPU hogs": []}
    with tempfile.TemporaryDirectory(prefix="qs-bench-go1-session-") as tmp:
        for r in range(runs):
            for scenario in results:  # alternating, so a drift of the machine hits both
                folder = Path(tmp) / f"{scenario.replace(' ', '-')}-{r}"
                with _hogs(2 if scenario != "quiet" else 0):
                    results[scenario].append(one_session(folder))
    print(f"pilot session over UDP against the emulator process, {runs} run(s) per scenario")
    print(f"{'scenario':<14}{'completed':>11}{'handshakes':>12}{'wall s':>9}  trips")
    for scenario, rs in results.items():
        ok = sum(r["completed"] for r in rs)
        trips = "; ".join(r["trip"] for r in rs if r["trip"]) or "none"
        hs = "/".join(str(r["handshakes"]) for r in rs)
        wall = sum(r["wall_s"] for r in rs) / len(rs)
        print(f"{scenario:<14}{ok:>7} of {len(rs):<2}{hs:>12}{wall:>9.1f}  {trips}")
    return 0 if all(r["completed"] for rs in results.values() for r in rs) else 1


if __name__ == "__main__":
    sys.exit(main())
