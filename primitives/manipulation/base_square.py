"""Squaring the base up to a book's spine (or the gap a book goes in), on odometry.

The arm has no wrist yaw: a hand square to a spine needs the base on the spine's outward
normal, heading into it. PICK_UP (a book on the desk) and PLACE (a gap on a board) start by
driving the base there from where the map says the spine is — a short proportional drive on
odometry, as APPROACH squares up at a shelf — and then plan their motion from the estimate
:func:`spine_in_base` gives at the pose reached.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from primitives.arm_kinematics import ArmGeometry
from primitives.manipulation.motion_player import BookEstimate
from primitives.robot import Robot
from primitives.world_map import Pose2D

__all__ = ["SpineInWorld", "drive_square", "spine_in_base", "square_goal", "square_tick", "wrap"]

#: Squared up when within these of the goal pose (odometry).
SQUARE_M = 0.002
SQUARE_RAD = math.radians(0.3)
GAIN = 2.0  # 1/s on the position and heading error
SPEED = 0.1  # m/s
YAW_RATE = 0.3  # rad/s
SETTLE_S = 0.3


@dataclass(frozen=True, slots=True)
class SpineInWorld:
    """A spine as the map says: its centre in the world (m), the yaw of its outward normal,
    the book's thickness and height (m), the free space expected beside it (m), and whether
    the book stands (a lying book has no spine to square up to)."""

    spine: tuple[float, float, float]
    normal_yaw: float
    thickness: float
    height: float
    gap: float = 0.04
    standing: bool = True


def wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def square_goal(spine: SpineInWorld, origin: Pose2D, distance: float | None = None) -> Pose2D:
    """The base pose on the spine's normal, heading into it, ``distance`` m from the spine
    (default: as far along the normal as ``origin`` is)."""
    nx, ny = math.cos(spine.normal_yaw), math.sin(spine.normal_yaw)
    along = ((origin.x - spine.spine[0]) * nx + (origin.y - spine.spine[1]) * ny
             if distance is None else distance)
    return Pose2D(spine.spine[0] + nx * along, spine.spine[1] + ny * along,
                  wrap(spine.normal_yaw + math.pi))


def square_tick(robot: Robot, goal: Pose2D, dt: float) -> bool:
    """One tick of a proportional pose controller on odometry; True (base stopped and
    settled) when there."""
    pose = robot.odometry()
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    dx, dy = goal.x - pose.x, goal.y - pose.y
    ex, ey = c * dx + s * dy, -s * dx + c * dy
    eyaw = wrap(goal.yaw - pose.yaw)
    if math.hypot(ex, ey) < SQUARE_M and abs(eyaw) < SQUARE_RAD:
        robot.set_base_twist(0.0, 0.0, 0.0)
        robot.step(SETTLE_S)
        return True
    vx, vy = GAIN * ex, GAIN * ey
    speed = math.hypot(vx, vy)
    if speed > SPEED:
        vx, vy = vx * SPEED / speed, vy * SPEED / speed
    robot.set_base_twist(vx, vy, max(-YAW_RATE, min(YAW_RATE, GAIN * eyaw)))
    robot.step(dt)
    return False


def drive_square(robot: Robot, goal: Pose2D, dt: float, max_seconds: float) -> bool:
    """:func:`square_tick` until there or ``max_seconds`` of robot time; True when there."""
    t_end = robot.time + max_seconds
    while robot.time < t_end:
        if square_tick(robot, goal, dt):
            return True
    robot.set_base_twist(0.0, 0.0, 0.0)
    return False


def spine_in_base(robot: Robot, spine: SpineInWorld) -> BookEstimate:
    """``spine`` in the base frame where the robot believes it stands (odometry), its normal
    turned to pass through the shoulder axis: the hand can only point along a line through it,
    and squaring up leaves the base a millimetre or two off the normal."""
    odo = robot.odometry()
    dx, dy = spine.spine[0] - odo.x, spine.spine[1] - odo.y
    c, s = math.cos(odo.yaw), math.sin(odo.yaw)
    bx, by = c * dx + s * dy, -s * dx + c * dy
    sx, sy = ArmGeometry.from_description(robot.description).shoulder_xy
    return BookEstimate((bx, by, spine.spine[2]), math.atan2(sy - by, sx - bx),
                        spine.thickness, spine.height, spine.gap)
