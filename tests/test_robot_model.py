"""The robot model: robots/go1.yaml read once, validated, and the only home of the Go1's facts."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

from quadshake_cli.paths import robots_dir
from quadshake_cli.robot_model import (
    PoseSettings,
    RobotModelError,
    go1_model,
    load_robot_model,
    parse_robot_model,
)

GO1_YAML = robots_dir() / "go1.yaml"
REPO = Path(__file__).resolve().parents[1]


def shipped() -> dict:
    return yaml.safe_load(GO1_YAML.read_text(encoding="utf-8"))


def without(data: dict, dotted: str) -> dict:
    """A deep copy of data with the key at ``a.b.c`` removed."""
    out = yaml.safe_load(yaml.safe_dump(data))
    *parents, last = dotted.split(".")
    node = out
    for key in parents:
        node = node[key]
    del node[last]
    return out


def with_value(data: dict, dotted: str, value: object) -> dict:
    out = yaml.safe_load(yaml.safe_dump(data))
    *parents, last = dotted.split(".")
    node = out
    for key in parents:
        node = node[key]
    node[last] = value
    return out


def parse(data: object) -> object:
    return parse_robot_model(GO1_YAML, yaml.safe_dump(data))


def test_the_kinematics_are_the_yaml_numbers() -> None:
    from quadshake_cli.handshake import kinematics

    k = go1_model().kinematics
    assert (k.hip_offset_m, k.thigh_m, k.calf_m, k.foot_radius_m) == (0.08, 0.213, 0.213, 0.02)
    assert k.hip_origin_m == {
        "FR": (0.1881, -0.04675, 0.0),
        "FL": (0.1881, 0.04675, 0.0),
        "RR": (-0.1881, -0.04675, 0.0),
        "RL": (-0.1881, 0.04675, 0.0),
    }
    data = shipped()["kinematics"]
    assert data["hip_offset_m"] == kinematics.HIP_OFFSET_M
    assert (data["thigh_m"], data["calf_m"]) == (kinematics.THIGH_M, kinematics.CALF_M)
    assert k.hip_origin_m == kinematics.HIP_ORIGIN_M
    # foot_position at q = 0: straight leg, (0, −l1, −(l2 + l3)) from the FR hip
    assert kinematics.foot_position((0.0, 0.0, 0.0), -1.0) == pytest.approx((0.0, -0.08, -0.426))


def test_the_limits_are_the_yaml_numbers_everywhere() -> None:
    from quadshake_cli.hal.emulator.motor import MOTOR_TORQUE_NM
    from quadshake_cli.hal.go1.safety import SafetyLimits
    from quadshake_cli.handshake.settings import ControllerSettings

    limits = go1_model().limits
    assert limits.torque_nm == (23.7, 23.7, 35.55)
    assert limits.joint_min_rad == (-1.047, -0.663, -2.721)
    assert limits.joint_max_rad == (1.047, 2.966, -0.837)
    assert limits.speed_radps == (30.1, 30.1, 20.06)
    assert (limits.kp_max, limits.kd_max) == (200.0, 10.0)
    assert (limits.first_torque_nm, limits.soft_start_s) == (2.0, 0.5)
    assert ControllerSettings().torque_limits_nm == limits.torque_nm
    assert MOTOR_TORQUE_NM == (23.7, 23.7, 35.55) * 4 == limits.torque_per_motor_nm
    assert dataclasses.asdict(SafetyLimits.go1()) == dataclasses.asdict(limits)
    assert SafetyLimits.from_mapping({"kp_max": 80}).torque_nm == limits.torque_nm


def test_the_poses_are_the_yaml_numbers() -> None:
    poses = go1_model().poses
    # the shadow defaults of hal/sim/posture.py said (0.17, 0) and z −0.14: the YAML decides
    assert poses.front_left_foot_xy_m == (0.20, -0.02)
    assert poses.paw_trunk_m == (0.36, -0.16, -0.15)
    assert poses.stand_q_rad == (0.0, 0.8, -1.6)
    assert (poses.sit_height_m, poses.sit_pitch_deg) == (0.24, 30.0)
    assert poses.rear_feet_xy_m == (-0.10, 0.13)
    assert (poses.kp_nm_per_rad, poses.kd_nms_per_rad) == (100.0, 2.0)
    assert poses.min_support_margin_m == 0.04


def test_pose_settings_have_no_defaults() -> None:
    assert all(f.default is dataclasses.MISSING for f in dataclasses.fields(PoseSettings))
    with pytest.raises(TypeError):
        PoseSettings()  # type: ignore[call-arg]


def test_both_backends_take_the_models_poses() -> None:
    from quadshake_cli.hal.go1.robot import Go1Robot
    from quadshake_cli.hal.sim.robot import SimRobot

    sim = SimRobot()  # no PyBullet world until it is used
    go1 = Go1Robot("127.0.0.1", 8007)  # nothing is sent before prepare()
    assert sim.pose_settings is go1_model().poses
    assert go1.pose_settings is go1_model().poses
    assert go1.poses == sim.poses


def test_the_file_is_read_once() -> None:
    assert load_robot_model() is load_robot_model(str(GO1_YAML)) is go1_model()
    roundabout = GO1_YAML.parent / ".." / GO1_YAML.parent.name / "go1.yaml"
    assert load_robot_model(roundabout) is go1_model()


@pytest.mark.parametrize(
    "key",
    [
        "kinematics.thigh_m",
        "kinematics.hip_origin_m",
        "limits.torque_nm",
        "limits.first_torque_nm",
        "poses.sit.front_left_foot_xy_m",
        "poses.paw.foot_trunk_m",
        "poses.gains.kp_nm_per_rad",
        "poses.min_support_margin_m",
        "poses.stand",
        "urdf",
    ],
)
def test_a_missing_key_is_an_error_not_a_default(key: str) -> None:
    with pytest.raises(RobotModelError) as info:
        parse(without(shipped(), key))
    message = str(info.value)
    assert "\n" not in message
    if key != "urdf":
        assert f"{key} is missing; add it" in message
    assert str(GO1_YAML) in message


@pytest.mark.parametrize(
    ("key", "value", "expected"),
    [
        ("limits.torque_nm", [23.7, 23.7], "expected a list of 3 numbers"),
        ("limits.torque_nm", [23.7, "x", 35.55], "'x' is not a finite number"),
        ("limits.kp_max", True, "True is not a finite number"),
        ("limits.kd_max", float("nan"), "nan is not a finite number"),
        ("limits.torque_nm", [23.7, -1.0, 35.55], "-1.0 is below 0"),
        ("kinematics.calf_m", -0.2, "kinematics.calf_m: -0.2 is below 0"),
        ("limits.joint_min_rad", [2.0, -0.663, -2.721], "joint 0: [2, 1.047] rad is empty"),
        ("poses.sit", [1, 2], "poses.sit: expected a mapping"),
    ],
)
def test_a_malformed_value_is_named_in_one_line(key: str, value: object, expected: str) -> None:
    with pytest.raises(RobotModelError) as info:
        parse(with_value(shipped(), key, value))
    assert expected in str(info.value)
    assert "\n" not in str(info.value)


def test_an_unreadable_or_broken_file_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(RobotModelError, match="cannot read the robot model .*nowhere.yaml"):
        load_robot_model(tmp_path / "nowhere.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("kinematics: [\n", encoding="utf-8")
    with pytest.raises(RobotModelError) as info:
        load_robot_model(broken)
    assert "not valid YAML" in str(info.value) and "\n" not in str(info.value)


def test_a_robot_model_error_exits_as_an_invalid_configuration() -> None:
    from quadshake_cli.cli.exit_codes import ExitCode, exit_code_of

    error = RobotModelError("go1.yaml: limits.torque_nm is missing; add it")
    assert exit_code_of(error) is ExitCode.INVALID_CONFIG


def test_every_user_follows_a_changed_yaml(tmp_path: Path) -> None:
    # A Go1 with longer thighs and weaker motors: the kinematics, the controller's clamp, the
    # backend's safety limits and the emulator's motors all change with the file, nothing stays.
    data = with_value(shipped(), "kinematics.thigh_m", 0.25)
    data = with_value(data, "limits.torque_nm", [20.0, 21.0, 30.0])
    data = with_value(data, "poses.paw.foot_trunk_m", [0.35, -0.16, -0.16])
    (tmp_path / "go1.yaml").write_text(yaml.safe_dump(data), encoding="utf-8")
    script = textwrap.dedent(
        f"""
        from pathlib import Path
        import quadshake_cli.robot_model as model
        model.robots_dir = lambda: Path({str(tmp_path)!r})
        from quadshake_cli.handshake.kinematics import THIGH_M, foot_position
        from quadshake_cli.handshake.settings import ControllerSettings
        from quadshake_cli.hal.go1.safety import SafetyLimits
        from quadshake_cli.hal.emulator.motor import MOTOR_TORQUE_NM
        from quadshake_cli.hal.sim.robot import SimRobot
        print(THIGH_M, round(foot_position((0.0, 0.0, 0.0))[2], 6))
        print(ControllerSettings().torque_limits_nm, SafetyLimits.go1().torque_nm)
        print(MOTOR_TORQUE_NM[3:6], SimRobot().pose_settings.paw_trunk_m)
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", script], cwd=REPO, capture_output=True, text=True, check=True
    ).stdout.splitlines()
    assert out == [
        "0.25 -0.463",
        "(20.0, 21.0, 30.0) (20.0, 21.0, 30.0)",
        "(20.0, 21.0, 30.0) (0.35, -0.16, -0.16)",
    ]


def test_the_go1_backend_refuses_a_robot_file_without_its_limits(tmp_path: Path) -> None:
    # before the robot model, a missing limits.torque_nm silently became 23.7/23.7/35.55 N·m
    from quadshake_cli.hal.go1.settings import ConfigError, load_go1_settings

    robot = tmp_path / "go1.yaml"
    robot.write_text(yaml.safe_dump(without(shipped(), "limits.torque_nm")), encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        load_go1_settings(robot_yaml=robot, bench_config="")
    assert "limits.torque_nm is missing" in str(info.value) and "\n" not in str(info.value)
    weaker = with_value(shipped(), "limits.torque_nm", [10.0, 11.0, 12.0])
    robot.write_text(yaml.safe_dump(weaker), encoding="utf-8")
    assert load_go1_settings(robot_yaml=robot, bench_config="").limits.torque_nm == (
        10.0,
        11.0,
        12.0,
    )
