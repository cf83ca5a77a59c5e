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

from sim.arm_pose import place_base
from sim.faults import ObstacleAppears, WorldFaults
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
