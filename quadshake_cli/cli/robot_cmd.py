"""`quadshake robot try | emulate | check`."""

from __future__ import annotations

import json
import time

import typer

from quadshake_cli.cli.environment import env_of

app = typer.Typer(help="Drive the robot backends directly.", no_args_is_help=True)


@app.command("try")
def try_cmd(
    ctx: typer.Context,
    backend: str = typer.Option("sim", "--backend", help="sim (PyBullet) or go1 (UDP)."),
    amplitude: float = typer.Option(3.5, "--amplitude", help="Amplitude a, cm."),
    frequency: float = typer.Option(1.53, "--frequency", help="Frequency f, Hz."),
    stiffness: float = typer.Option(115.0, "--stiffness", help="Cartesian stiffness k, N/m."),
    subject_seed: int = typer.Option(
        0, "--subject-seed", help="Seed of the virtual person's hand."
    ),
    protocol: str = typer.Option("chappuis2024", "--protocol", help="Protocol name or YAML file."),
    gui: bool = typer.Option(False, "--gui", help="Open the PyBullet viewer."),
    as_json: bool = typer.Option(False, "--json", help="Print exactly one JSON object."),
    robot_ip: str = typer.Option(None, "--robot-ip", help="The Go1's address (go1; no default)."),
    robot_port: int = typer.Option(None, "--robot-port", help="The Go1's UDP port (go1)."),
) -> None:
    """Perform one handshake (with a virtual hand on the simulator) and report what happened."""
    import numpy as np

    from quadshake_cli.analysis.handshake_metrics import handshake_metrics
    from quadshake_cli.handshake.params import Handshake
    from quadshake_cli.study.backends import BackendOptions, robot_factory
    from quadshake_cli.study.protocol import load_protocol

    env = env_of(ctx)
    p = load_protocol(protocol)
    handshake = Handshake(amplitude, frequency, stiffness, p.ranges.duration_s).validated(p.ranges)
    hand = None
    if backend == "sim":
        from quadshake_cli.hal.sim.hand import HandParams

        hand = HandParams.sample(np.random.default_rng([subject_seed, 0x4A1D]))
    options = BackendOptions(backend, gui, robot_ip, robot_port, hand=hand, seed=subject_seed)
    make_robot = robot_factory(p, options)
    start = time.perf_counter()
    with make_robot() as robot:
        robot.prepare()
        recording = robot.perform(handshake)
        robot.relax()
    wall_s = time.perf_counter() - start
    metrics = handshake_metrics(recording.to_frame(), recording.rate_hz, handshake.is_passive)
    waiting_start = float(recording.t[0])
    result = {
        "grasp_detected_after_s": None
        if recording.grasp_s is None
        else round(recording.grasp_s - waiting_start, 4),
        "amplitude_cm": round(100 * metrics["amplitude_measured_m"], 3),
        "frequency_hz": round(metrics["frequency_measured_hz"], 3),
        "mean_abs_torque_nm": round(metrics["mean_abs_torque_nm"], 4),
        "sim_s": round(len(recording) / recording.rate_hz, 3),
        "wall_s": round(wall_s, 3),
    }
    if as_json:
        env.data(json.dumps(result))
        return
    from rich.table import Table

    table = Table(title=f"One handshake on {backend}: {handshake.label()}")
    table.add_column("measure")
    table.add_column("value")
    table.add_row("grasp detected after", f"{result['grasp_detected_after_s']} s of waiting")
    touched = recording.meta.get("hand_grasp_s")
    if touched is not None and recording.grasp_s is not None:
        latency_ms = 1000 * (recording.grasp_s - touched)
        table.add_row("detection latency", f"{latency_ms:.0f} ms after the hand closed")
    table.add_row(
        "achieved amplitude", f"{result['amplitude_cm']:.2f} cm (commanded {amplitude:g})"
    )
    table.add_row(
        "achieved frequency", f"{result['frequency_hz']:.2f} Hz (commanded {frequency:g})"
    )
    table.add_row("mean absolute torque", f"{result['mean_abs_torque_nm']:.2f} N·m")
    table.add_row("robot time / wall time", f"{result['sim_s']:.2f} s / {result['wall_s']:.2f} s")
    if hand is not None:
        table.add_row(
            "virtual hand",
            f"prefers {hand.amplitude_cm:.1f} cm at {hand.preferred_frequency_hz:.2f} Hz",
        )
    env.out().print(table)
