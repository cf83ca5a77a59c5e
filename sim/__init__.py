"""The MuJoCo world and the mobile manipulator behind the Robot interface (issue 4).

Typical use::

    from sim import MujocoRobot, WorldFaults, known_map, target_entry, ground_truth
    robot = MujocoRobot("sim/worlds/office.yaml", seed=1, faults=WorldFaults())
    world_map = known_map(robot.world)      # what the robot is told
    target = target_entry(robot.world)      # the catalogue entry (spine image) of the target
    robot.set_base_twist(0.2, 0.0, 0.0)
    robot.step(0.1)
    truth = ground_truth(robot)             # for the contract monitor only

``sim`` never imports ``planner``; primitives never import ``sim``.
"""

from sim.faults import (
    BookPush,
    CameraFault,
    ObstacleAppears,
    Occlusion,
    OdometryBias,
    SensorNoise,
    TargetFault,
    WheelSlip,
    WorldFaults,
)
from sim.ground_truth import Tolerances, ground_truth
from sim.known_map import CatalogueEntry, known_map, target_entry
from sim.mujoco_robot import MujocoRobot
from sim.recording import FrameRecorder, write_frames
from sim.world import World
from sim.world_loader import DEFAULT_WORLD, load_world, parse_world, shipped_worlds

__all__ = [
    "DEFAULT_WORLD",
    "BookPush",
    "CameraFault",
    "CatalogueEntry",
    "WorldFaults",
    "FrameRecorder",
    "MujocoRobot",
    "ObstacleAppears",
    "Occlusion",
    "OdometryBias",
    "SensorNoise",
    "TargetFault",
    "Tolerances",
    "WheelSlip",
    "World",
    "ground_truth",
    "known_map",
    "load_world",
    "parse_world",
    "shipped_worlds",
    "target_entry",
    "write_frames",
]
