"""InstantRobot: the Robot lifecycle without a body; every handshake performed at once, recorded empty."""

import pytest

from quadshake_cli.hal.instant import InstantRobot
from quadshake_cli.hal.robot import Robot, RobotFault
from quadshake_cli.handshake.params import Handshake


def test_it_is_a_robot_and_records_nothing_physical(tmp_path):
    robot = InstantRobot()
    assert isinstance(robot, Robot)
    states = []
    with robot:
        robot.prepare()
        rec = robot.perform(Handshake(5.0, 2.0, 100.0), on_state=states.append)
        robot.perform(Handshake(0.0, 0.0, 30.0))
        robot.relax()
    assert robot.performed == 2
    assert states == ["waiting", "shaking", "returning", "done"]
    assert len(rec) == 0 and rec.grasp_s is None and rec.shaking_s == 0.0
    assert rec.meta["physics"] == "none" and rec.meta["synthetic"] is True
    assert rec.meta["handshake"]["amplitude_cm"] == 5.0
    rec.save_csv(tmp_path / "x.csv")
    assert (tmp_path / "x.csv").read_text().count("\n") == 1  # the header, no sample


def test_a_stopped_robot_refuses_to_move_and_perform_needs_prepare():
    robot = InstantRobot()
    with pytest.raises(RobotFault, match="before prepare"):
        robot.perform(Handshake(5.0, 2.0, 100.0))
    robot.prepare()
    robot.stop()
    robot.stop()  # idempotent
    assert robot.stopped
    with pytest.raises(RobotFault, match="stopped"):
        robot.perform(Handshake(5.0, 2.0, 100.0))
    with pytest.raises(RobotFault, match="stopped"):
        robot.prepare()
