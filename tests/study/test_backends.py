from pathlib import Path

import pytest

from quadshake_cli.hal.robot import BackendUnavailable
from quadshake_cli.study.backends import BackendOptions, robot_address, robot_factory
from quadshake_cli.study.protocol import load_protocol


def test_the_go1_backend_has_no_default_address():
    with pytest.raises(BackendUnavailable, match="--robot-ip and --robot-port"):
        robot_factory(load_protocol("chappuis2024"), BackendOptions("go1"))
    with pytest.raises(BackendUnavailable, match="--robot-ip and --robot-port"):
        robot_factory(load_protocol("chappuis2024"), BackendOptions("go1", robot_ip="127.0.0.1"))


def test_the_address_comes_from_the_flags_or_an_explicit_bench_config(tmp_path: Path):
    bench = tmp_path / "bench.yaml"
    bench.write_text("network:\n  robot_ip: 127.0.0.1\n  robot_port: 8007\n")
    assert robot_address(BackendOptions("go1", bench_config=bench)) == ("127.0.0.1", 8007)
    flags = BackendOptions("go1", robot_ip="127.0.0.1", robot_port=9000, bench_config=bench)
    assert robot_address(flags) == ("127.0.0.1", 9000)  # the flags win
    empty = tmp_path / "empty.yaml"
    empty.write_text("network:\n  watchdog_s: 0.05\n")
    with pytest.raises(BackendUnavailable):
        robot_factory(load_protocol("chappuis2024"), BackendOptions("go1", bench_config=empty))


def test_an_unknown_backend_is_refused():
    with pytest.raises(BackendUnavailable, match="choose one of sim, go1"):
        robot_factory(load_protocol("chappuis2024"), BackendOptions("mujoco"))
