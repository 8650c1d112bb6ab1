"""`quadshake robot try | emulate | check`."""

from __future__ import annotations

import json
import time
from dataclasses import replace
from pathlib import Path

import typer

from quadshake_cli.cli.environment import env_of
from quadshake_cli.cli.options import BENCH_CONFIG, ROBOT_IP, ROBOT_PORT

MAX_CHECK_S = 600.0  # s, the longest `robot check --seconds` listens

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
    robot_ip: str = ROBOT_IP,
    robot_port: int = ROBOT_PORT,
    bench_config: Path = BENCH_CONFIG,
) -> None:
    """Perform one handshake (with a virtual hand on the simulator) and report what happened."""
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

        hand = HandParams.of_virtual_subject(subject_seed)
    options = BackendOptions(
        backend, gui, robot_ip, robot_port, hand=hand, seed=subject_seed, bench_config=bench_config
    )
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
    from quadshake_cli.cli.console_tables import uncut

    env.out().print(uncut(table))


@app.command("emulate")
def emulate_cmd(
    ctx: typer.Context,
    host: str = typer.Option("127.0.0.1", "--host", help="Address to listen on (loopback)."),
    port: int = typer.Option(8007, "--port", help="UDP port to listen on (the Go1's is 8007)."),
    drop_rate: float = typer.Option(0.0, "--drop-rate", help="Share of answers not sent, 0–1."),
    delay_ms: float = typer.Option(0.0, "--delay-ms", help="Delay added to every answer, ms."),
    jitter_ms: float = typer.Option(
        0.0, "--jitter-ms", help="Extra delay, uniform in [0, J] ms, per answer."
    ),
    corrupt_crc_rate: float = typer.Option(
        0.0, "--corrupt-crc-rate", help="Share of answers sent with a broken CRC, 0–1."
    ),
    truncate_rate: float = typer.Option(
        0.0, "--truncate-rate", help="Share of answers cut short, 0–1."
    ),
    silence_after: int = typer.Option(
        None, "--silence-after", help="Stop answering after this many answers."
    ),
    subject_seed: int = typer.Option(
        None,
        "--subject-seed",
        help="A person grasps the paw: the hand of `session start --virtual-subject N` (default: nobody).",
    ),
    protocol: str = typer.Option(
        "chappuis2024",
        "--protocol",
        help="The protocol the person was briefed on: when to reach, how long a handshake lasts.",
    ),
    shake_s: float = typer.Option(
        None, "--shake-s", help="s the person expects the robot to shake (default: the protocol's)."
    ),
    gui: bool = typer.Option(False, "--gui", help="Open the PyBullet viewer."),
    lockstep: bool = typer.Option(
        False,
        "--lockstep",
        help="One physics step per command (default: the robot's own 1 kHz clock).",
    ),
    hold_ms: float = typer.Option(
        50.0,
        "--hold-ms",
        help="ms a command is kept when none follows, then the motors go passive.",
    ),
    friction_nm: float = typer.Option(
        0.0, "--friction-nm", help="Coulomb friction opposing each joint's motion, N·m."
    ),
    tau_noise_nm: float = typer.Option(
        0.0, "--tau-noise-nm", help="Standard deviation of the noise on the reported tauEst, N·m."
    ),
    journal: Path = typer.Option(
        None, "--journal", help="Append one JSON line per switch to/from damping (for tests)."
    ),
) -> None:
    """A Go1 on loopback: answer Unitree's low-level UDP protocol from the PyBullet model (Ctrl-C stops)."""
    from quadshake_cli.hal.emulator.motor import MotorModel
    from quadshake_cli.hal.emulator.plant import HandTiming
    from quadshake_cli.hal.emulator.server import Faults, run_emulator
    from quadshake_cli.hal.robot import BackendUnavailable
    from quadshake_cli.study.protocol import load_protocol

    env = env_of(ctx)
    try:
        faults = Faults(
            drop_rate=drop_rate,
            delay_s=delay_ms / 1000.0,
            jitter_s=jitter_ms / 1000.0,
            corrupt_rate=corrupt_crc_rate,
            truncate_rate=truncate_rate,
            silence_after=silence_after,
        )
        if silence_after is not None and silence_after < 0:
            raise ValueError("--silence-after must be ≥ 0")
        if not 0.0 <= hold_ms <= 1000.0:
            raise ValueError(f"--hold-ms {hold_ms:g}: expected 0–1000 ms")
        motor = MotorModel(friction_nm=friction_nm, noise_nm=tau_noise_nm, seed=subject_seed or 0)
        p = load_protocol(protocol)
        timing = HandTiming(
            shake_s=p.ranges.duration_s if shake_s is None else shake_s,
            ready_s=p.grasp.settle_s + p.grasp.nominal_window_s,
        )
    except ValueError as exc:
        if type(exc).__name__ == "ProtocolError":
            raise
        raise typer.BadParameter(str(exc)) from exc
    hand, who = None, "nobody grasps the paw"
    if subject_seed is not None:
        from quadshake_cli.study.responders import VirtualSubject

        hand = VirtualSubject(subject_seed, p.ranges).hand
        who = (
            f"virtual subject {subject_seed} grasps (prefers {hand.amplitude_cm:.1f} cm at "
            f"{hand.preferred_frequency_hz:.2f} Hz), expects {timing.shake_s:g} s shakes"
        )
    on = [
        f"{name} {value}"
        for name, value, active in (
            ("drop", f"{100 * drop_rate:g} %", drop_rate),
            ("delay", f"{delay_ms:g} ms", delay_ms),
            ("jitter", f"{jitter_ms:g} ms", jitter_ms),
            ("corrupt CRC", f"{100 * corrupt_crc_rate:g} %", corrupt_crc_rate),
            ("truncate", f"{100 * truncate_rate:g} %", truncate_rate),
            ("silence after", f"{silence_after} answers", silence_after is not None),
        )
        if active
    ]
    running: list = []

    def ready(emulator) -> None:
        running.append(emulator)
        h, p_ = emulator.address
        env.message(
            f"go1 emulator on {h}:{p_}: {who}; faults: {', '.join(on) or 'none'}; "
            f"{'lock-step' if lockstep else 'own 1 kHz clock'}; Ctrl-C to stop "
            f"({emulator.realtime})"
        )

    journal_file = None if journal is None else open(journal, "a", encoding="utf-8")  # noqa: SIM115
    try:
        run_emulator(
            host, port, faults, hand, seed=subject_seed or 0, gui=gui, timing=timing,
            on_ready=ready, realtime=not lockstep, motor=motor, journal=journal_file,
            hold_s=hold_ms / 1000.0,
        )  # fmt: skip
    except OSError as exc:
        raise BackendUnavailable(f"cannot listen on {host}:{port}: {exc}") from exc
    except KeyboardInterrupt:
        if running:
            st = running[0].stats
            env.message(
                f"go1 emulator stopped: {st.received} commands, {st.rejected} rejected, "
                f"{st.limit_violations} beyond limits, {st.answered} answered, {st.dropped} "
                f"dropped, {st.corrupted} corrupted, {st.truncated} truncated, "
                f"{st.silenced} silenced"
            )
        raise
    finally:
        if journal_file is not None:
            journal_file.close()


@app.command("check")
def check_cmd(
    ctx: typer.Context,
    robot_ip: str = ROBOT_IP,
    robot_port: int = ROBOT_PORT,
    seconds: float = typer.Option(2.0, "--seconds", help="How long to listen, s (at most 600)."),
    local_ip: str = typer.Option(
        None,
        "--local-ip",
        help="This computer's address to bind (default: the one routed to the robot).",
    ),
    bench_config: Path = BENCH_CONFIG,
) -> None:
    """Pre-flight check: link, packet rate, drops, battery, joints, temperatures (damping only)."""
    from quadshake_cli.hal.go1.check import FAIL, WARN, run_check
    from quadshake_cli.hal.go1.link import LinkError, RobotAddress
    from quadshake_cli.hal.go1.settings import load_go1_settings
    from quadshake_cli.hal.robot import BackendUnavailable, RobotFault

    env = env_of(ctx)
    if bench_config is not None and (robot_ip is None or robot_port is None):
        from quadshake_cli.study.backends import BackendOptions, robot_address

        named = BackendOptions("go1", robot_ip=robot_ip, robot_port=robot_port)
        robot_ip, robot_port = robot_address(replace(named, bench_config=bench_config))
    if robot_ip is None or robot_port is None:
        raise BackendUnavailable(
            "robot check needs the robot's address: give --robot-ip and --robot-port "
            "or a --bench-config naming it "
            "(there is no default address; for the emulator: --robot-ip 127.0.0.1 --robot-port 8007)"
        )
    if not 0 < seconds <= MAX_CHECK_S:
        raise typer.BadParameter(
            f"--seconds {seconds:g}: expected more than 0 and at most {MAX_CHECK_S:g}"
        )
    try:
        address = RobotAddress(robot_ip, robot_port)
    except LinkError as exc:
        raise BackendUnavailable(str(exc)) from exc
    settings = load_go1_settings(bench_config=bench_config)
    report = run_check(
        address,
        seconds,
        rate_hz=settings.rate_hz,
        local_port=settings.local_port,
        local_host=local_ip or settings.local_ip or "",
        limits=settings.limits,
        encrypt_crc=settings.encrypt_crc,
    )
    from rich.table import Table

    verdict = "passed" if report.ok else "FAILED"
    table = Table(title=f"Pre-flight check of {report.address} ({report.seconds:.1f} s): {verdict}")
    for column in ("check", "value", "status", "note"):
        table.add_column(column)
    for item in report.items:
        table.add_row(item.name, item.value, item.status.upper(), item.note)
    joints = Table(title="Joints (measured range, limits, clearance, hottest)")
    for column in ("joint", "q (rad)", "limits (rad)", "clearance (rad)", "°C"):
        joints.add_column(column)
    for j in report.joints:
        measured = (
            f"{j.q_min:+.3f}" if j.q_max - j.q_min < 5e-4 else f"{j.q_min:+.3f}…{j.q_max:+.3f}"
        )
        joints.add_row(
            j.name, measured, f"[{j.lo:+.3f}, {j.hi:+.3f}]", f"{j.clearance_rad:+.3f}",
            f"{j.temperature_c}",
        )  # fmt: skip
    console = env.out()
    from quadshake_cli.cli.console_tables import uncut

    console.print(uncut(table))
    console.print(uncut(joints))
    warnings = [i for i in report.items if i.status == WARN]
    for item in warnings:
        env.message(f"warning: {item.name}: {item.note}")
    if any(i.status == FAIL for i in report.items):
        raise RobotFault(f"pre-flight check failed: {report.reason()}")
