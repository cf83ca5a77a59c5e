"""A hidden obstacle switched into the world must not materialise inside the standing robot.

Campaign seed 8, run 62 (`aprim campaign --backend sim --seed 8 --runs 100 --run-index 62
--keep-faults 1`): the 0.4 × 0.4 m box appears at (6.514, 3.967) while the robot stands at
shelf_b's stand running SEARCH; its edge is inside the robot's 0.39 m radius and MuJoCo pushes
the base ~24 cm — a contract violation (`at` shelf -> elsewhere) no primitive could prevent.
The fault model's defect: an appearing obstacle now waits until it is 10 cm clear of the
robot's footprint (`sim.mujoco_robot.OBSTACLE_CLEARANCE`). The control: the same box
appearing at its world-file pose, clear of the robot, does not move it either.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from primitives.world_map import Pose2D
from sim.arm_pose import place_base
from sim.faults import ObstacleAppears, SensorNoise, WheelSlip, WorldFaults
from sim.mujoco_robot import MujocoRobot
from sim.world import World, shelf_stand


def _pushed(office: World, x: float, y: float) -> float:
    """How far (m) the base standing at shelf_b's stand moves in 1.5 s after the box appears
    at ``(x, y)`` 0.2 s in."""
    stand = shelf_stand(office.shelf("shelf_b"))
    faults = dataclasses.replace(WorldFaults.ideal(),
                                 obstacles=(ObstacleAppears("box", 0.2, x, y),))
    robot = MujocoRobot(office, seed=0, faults=faults)
    try:
        place_base(robot, stand)
        robot.set_base_twist(0.0, 0.0, 0.0)
        robot.step(1.7)
        p = robot.true_pose()
        return math.hypot(p.x - stand.x, p.y - stand.y)
    finally:
        robot.close()


def test_control_a_box_clear_of_the_robot_leaves_it_where_it_stands(office: World) -> None:
    assert _pushed(office, 6.3 - 0.3, 3.9) < 0.005  # 1.1 m from the stand: clear


def test_a_box_appearing_on_the_robot_does_not_push_it(office: World) -> None:
    assert _pushed(office, 6.514, 3.967) < 0.005


HERE = Pose2D(1.2, 2.6, 0.0)


def _box_behind(office: World, behind: float) -> tuple[MujocoRobot, int]:
    """The robot standing at HERE, the box due 0.1 s in, ``behind`` m behind its centre."""
    plan = WorldFaults(slip=WheelSlip(), noise=SensorNoise(),
                       obstacles=(ObstacleAppears("box", 0.1, HERE.x - behind, HERE.y, 0.0),))
    robot = MujocoRobot(office, seed=0, faults=plan)
    place_base(robot, HERE)
    return robot, int(robot.model.body("obstacle_box").mocapid[0])


def test_an_obstacle_due_where_the_robot_stands_waits_until_it_is_clear(office: World) -> None:
    robot, box = _box_behind(office, 0.55)
    try:
        parked = robot.data.mocap_pos[box].copy()
        robot.step(0.5)  # due, but 0.55 m behind the centre is inside the base's clearance
        assert np.array_equal(robot.data.mocap_pos[box], parked)
        assert math.hypot(robot.true_pose().x - HERE.x, robot.true_pose().y - HERE.y) < 0.005
        robot.set_base_twist(0.3, 0.0, 0.0)  # drive 0.6 m ahead: now there is room behind
        robot.step(2.0)
        robot.set_base_twist(0.0, 0.0, 0.0)
        robot.step(0.2)
        assert robot.data.mocap_pos[box][0] == pytest.approx(HERE.x - 0.55)
    finally:
        robot.close()


def test_control_an_obstacle_due_clear_of_the_robot_comes_in_on_time(office: World) -> None:
    robot, box = _box_behind(office, 0.9)
    try:
        robot.step(0.2)
        assert robot.data.mocap_pos[box][0] == pytest.approx(HERE.x - 0.9)
    finally:
        robot.close()
