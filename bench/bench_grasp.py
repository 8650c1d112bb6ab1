"""The grasp rule on a noisy robot: false triggers without a hand, latency with one, per detector.

The simulator's waiting torques are small (0.2–0.7 N·m per FR joint), so the paper's 150 % rule
asks for a rise of only 0.1–0.35 N·m, and a real Go1's torque estimate (tauEst) is noisy. This
bench records, on PyBullet, the commanded FR torques of waits without a hand and of waits in which
a virtual hand takes the paw (with a detector that never trips, so the whole wait is kept), then
feeds those traces plus tauEst noise (hal/sim/robot.TorqueEstimate: Gaussian, white or 20 ms
correlated, quantized to 1/256 N·m) through the real GraspDetector for each rule. The noise does
not feed back into the control (it is on the estimate only), so replaying a recorded trace is the
same as simulating it again with noise; one direct noisy simulation is run as a check.

Printed per noise level and rule: false triggers per 10 s wait without a hand, and with a hand the
median / max latency from the hand's grasp to detection, early trips (before the grasp) and misses.

Usage: python bench/bench_grasp.py [--quick]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from quadshake_cli.handshake.grasp import GraspDetector
from quadshake_cli.handshake.params import Handshake
from quadshake_cli.handshake.settings import GraspSettings

DT_S = 1e-3
HANDSHAKE = Handshake(3.5, 1.53, 115.0)
NOISE_NM = (0.0, 0.05, 0.1, 0.2, 0.3)
SHAPES = (("white", 0.0), ("20 ms", 0.02))
RULES = (
    ("ratio 150 % (paper)", GraspSettings()),
    ("ratio + floor 0.2", GraspSettings(ratio_floor_nm=0.2)),
    ("ratio + floor 0.3", GraspSettings(ratio_floor_nm=0.3)),
    ("ratio + floor 0.4", GraspSettings(ratio_floor_nm=0.4)),
    ("deviation, floor 0.05", GraspSettings(detector="deviation")),
    ("deviation, floor 0.4", GraspSettings(detector="deviation", floor_nm=0.4)),
)


def record_traces(n_hands: int, wait_s: float, hand_s: float):
    """(no-hand trace (n, 3), [(hand trace (n, 3), grasp time s)]) of commanded FR torques."""
    from quadshake_cli.hal.robot import GraspTimeout
    from quadshake_cli.hal.sim.hand import HandParams
    from quadshake_cli.hal.sim.robot import SimRobot

    never = GraspSettings(threshold=1e6)  # keeps the whole wait: nothing trips
    with SimRobot(grasp=never, seed=0, restore_between=True) as robot:
        robot.prepare()
        robot.grasp_timeout_s = wait_s
        try:
            robot.perform(HANDSHAKE)
        except GraspTimeout as exc:
            empty = exc.recording.tau.copy()
        traces = []
        robot.grasp_timeout_s = hand_s
        for seed in range(n_hands):
            robot.hand = HandParams.sample(np.random.default_rng([14, seed]))
            try:
                robot.perform(HANDSHAKE)
            except GraspTimeout as exc:
                if robot.last_hand is not None and robot.last_hand.grasp_s is not None:
                    traces.append((exc.recording.tau.copy(), float(robot.last_hand.grasp_s)))
    return empty, traces


def first_trip_s(settings: GraspSettings, tau: np.ndarray) -> float | None:
    """Seconds into the wait at which the detector trips on the torque trace, None if never."""
    detector = GraspDetector(settings, DT_S)
    for i, row in enumerate(tau.tolist()):
        if detector.feed(row):
            return (i + 1) * DT_S
    return None


def noisy(tau: np.ndarray, sigma: float, corr_s: float, seed: list[int]) -> np.ndarray:
    from quadshake_cli.hal.sim.robot import TorqueEstimate

    if sigma == 0.0:
        return tau
    return TorqueEstimate(sigma, np.random.default_rng(seed), corr_s, DT_S).estimates(tau)


def direct_check(sigma: float, corr_s: float, wait_s: float, waits: int) -> int:
    """False trips of the paper's rule in `waits` noisy simulated waits without a hand."""
    from quadshake_cli.hal.robot import GraspTimeout
    from quadshake_cli.hal.sim.robot import SimRobot

    trips = 0
    with SimRobot(
        seed=1, restore_between=True, tau_noise_nm=sigma, tau_noise_corr_s=corr_s
    ) as robot:
        robot.prepare()
        robot.grasp_timeout_s = wait_s
        for _ in range(waits):
            try:
                robot.perform(Handshake(1.0, 1.0, 200.0, 0.2))
                trips += 1
            except GraspTimeout:
                pass
    return trips


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    hands, repeats = (3, 4) if args.quick else (6, 10)
    wait_s, hand_s = 10.0, 6.0
    start = time.perf_counter()
    empty, traces = record_traces(hands, wait_s, hand_s)
    nominal = GraspDetector(GraspSettings(), DT_S)
    for row in empty.tolist():
        nominal.feed(row)
    print(
        f"recorded on PyBullet in {time.perf_counter() - start:.0f} s: one {wait_s:g} s wait "
        f"without a hand, {len(traces)} waits with a virtual hand; waiting torques "
        f"{', '.join(f'{abs(v):.2f}' for v in nominal.nominal)} N·m (hip, thigh, calf)"
    )
    print(
        f"{repeats} noise draws per trace; false = trips per {wait_s:g} s wait without a hand; "
        "latency from the hand's grasp to detection (median / max, ms); early = trips before "
        "the grasp; miss = no trip within the wait"
    )
    print("| noise [N·m] | shape | rule | false / wait | latency ms | early | miss |")
    print("|---|---|---|---|---|---|---|")
    for shape, corr in SHAPES:
        for sigma in NOISE_NM:
            if sigma == 0.0 and corr > 0:
                continue
            for label, rule in RULES:
                false = sum(
                    first_trip_s(rule, noisy(empty, sigma, corr, [1, r])) is not None
                    for r in range(repeats)
                )
                latencies, early, miss = [], 0, 0
                for h, (tau, grasp_s) in enumerate(traces):
                    for r in range(repeats if sigma > 0 else 1):
                        trip = first_trip_s(rule, noisy(tau, sigma, corr, [2, h, r]))
                        if trip is None:
                            miss += 1
                        elif trip < grasp_s:
                            early += 1
                        else:
                            latencies.append(1000 * (trip - grasp_s))
                n_hand = len(traces) * (repeats if sigma > 0 else 1)
                lat = f"{np.median(latencies):.0f} / {np.max(latencies):.0f}" if latencies else "–"
                n_empty = repeats if sigma > 0 else 1
                if sigma == 0.0:
                    false = int(first_trip_s(rule, empty) is not None)
                print(
                    f"| {sigma:g} | {shape if sigma else '–'} | {label} | {false}/{n_empty} | "
                    f"{lat} | {early}/{n_hand} | {miss}/{n_hand} |"
                )
    waits = 2 if args.quick else 4
    for sigma, corr in ((0.2, 0.0), (0.2, 0.02)):
        trips = direct_check(sigma, corr, wait_s=5.0, waits=waits)
        print(
            f"direct check, SimRobot(tau_noise_nm={sigma:g}, tau_noise_corr_s={corr:g}) without "
            f"a hand, paper rule: {trips} false trip(s) in {waits} waits of 5 s"
        )
    print(f"total {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
