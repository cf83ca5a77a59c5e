"""A MujocoRobot passed through the Robot interface unchanged, for wrappers that watch it.

Subclasses override :meth:`RobotProxy.after_step` to look at the simulation after every
``step`` (recording, ground-truth bookkeeping in tests); the primitives cannot tell a proxy
from the robot.
"""

from __future__ import annotations

from collections.abc import Sequence

from primitives.robot import (
    CameraImage,
    CameraName,
    HandState,
    JointState,
    RangeScan,
    RobotDescription,
    Wrench,
)
from primitives.world_map import Pose2D
from sim.mujoco_robot import MujocoRobot

__all__ = ["RobotProxy"]


class RobotProxy:
    """Forwards every member of :class:`primitives.robot.Robot` to ``robot``."""

    def __init__(self, robot: MujocoRobot) -> None:
        self.robot = robot

    def after_step(self) -> None:
        """Called after every ``step``; the default does nothing."""

    @property
    def description(self) -> RobotDescription:
        return self.robot.description

    @property
    def time(self) -> float:
        return self.robot.time

    def odometry(self) -> Pose2D:
        return self.robot.odometry()

    def reset_odometry(self, pose: Pose2D) -> None:
        self.robot.reset_odometry(pose)

    def range_scan(self) -> RangeScan:
        return self.robot.range_scan()

    def camera_image(self, camera: CameraName) -> CameraImage | None:
        return self.robot.camera_image(camera)

    def arm_state(self) -> JointState:
        return self.robot.arm_state()

    def hand_state(self) -> HandState:
        return self.robot.hand_state()

    def wrist_wrench(self) -> Wrench:
        return self.robot.wrist_wrench()

    def set_base_twist(self, vx: float, vy: float, wz: float) -> None:
        self.robot.set_base_twist(vx, vy, wz)

    def set_arm_targets(self, positions: Sequence[float]) -> None:
        self.robot.set_arm_targets(positions)

    def set_hand_targets(self, positions: Sequence[float]) -> None:
        self.robot.set_hand_targets(positions)

    def step(self, dt: float) -> None:
        self.robot.step(dt)
        self.after_step()
