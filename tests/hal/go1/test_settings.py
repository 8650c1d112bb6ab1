"""Bench configs are validated like a protocol: against robots/go1.yaml's physical limits and
bench_bounds, one line naming the key (exit 3 in the CLI, see tests/cli)."""

from __future__ import annotations

from pathlib import Path

import pytest

from quadshake_cli.hal.go1.settings import ConfigError, load_go1_settings


def bench(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "bench.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("limits:\n  torque_nm: [1000, 23.7, 35.55]\n", "limits.torque_nm[0] = 1000 is beyond"),
        ("limits:\n  kp_max: 2000\n", "limits.kp_max = 2000 outside [0, 200]"),
        ("limits:\n  joint_min_rad: [-100, -0.663, -2.721]\n", "joint_min_rad[0] = -100 is below"),
        ("limits:\n  joint_max_rad: [1.047, 100, -0.837]\n", "joint_max_rad[1] = 100 is beyond"),
        ("limits:\n  first_torque_nm: 30\n", "first_torque_nm = 30 outside [0, 5]"),
        ("network:\n  watchdog_s: 100\n", "network.watchdog_s = 100 outside [0.002, 1]"),
        ("network:\n  tilt_limit_deg: 720\n", "tilt_limit_deg = 720 outside [1, 30]"),
        ("network:\n  watchdog_s: fast\n", "network.watchdog_s: 'fast' is not a finite number"),
        ("network:\n  watchdog_s: true\n", "network.watchdog_s: True is not a finite number"),
        ("network:\n  rate_hz: 750\n", "500 or 1000 Hz"),
        ("network:\n  encrypt_crc: 'yes'\n", "expected true or false"),
        ("network:\n  robot_port: 70000\n", "robot_port: expected an integer 1–65535"),
        ("network:\n  watchdg_s: 0.05\n", "unknown key network.watchdg_s"),
        ("limits:\n  torque_nm: [20, 20]\n", "expected 3 numbers"),
        ("limits: [1, 2]\n", "limits: must be a mapping"),
        ("safety:\n  x: 1\n", "unknown section 'safety'"),
        ("limits:\n  joint_min_rad: [0.5, -0.663, -2.721]\n  joint_max_rad: [0.4, 2.966, -0.837]\n",
         "limits [0.5, 0.4] rad are empty"),
    ],
)  # fmt: skip
def test_bad_bench_configs_are_refused_in_one_line(tmp_path, text: str, needle: str) -> None:
    with pytest.raises(ConfigError) as info:
        load_go1_settings(bench_config=bench(tmp_path, text))
    message = str(info.value)
    assert needle in message and "\n" not in message


def test_a_bench_config_may_tighten_and_set_its_network(tmp_path) -> None:
    path = bench(
        tmp_path,
        "limits:\n  torque_nm: [10, 10, 20]\n  kp_max: 80\n"
        "network:\n  watchdog_s: 0.05\n  power_factor: null\n  rate_hz: 500\n"
        "  robot_ip: 127.0.0.1\n  robot_port: 8007\n  local_ip: 127.0.0.1\n",
    )
    s = load_go1_settings(bench_config=path)
    assert s.limits.torque_nm == (10.0, 10.0, 20.0) and s.limits.kp_max == 80.0
    assert s.guards.watchdog_s == 0.05 and s.guards.power_factor is None
    assert s.rate_hz == 500.0 and s.local_ip == "127.0.0.1"
