"""The robot as the action primitives see it: sensors in, actuator commands out.

This Protocol is the whole interface between the primitives and a robot. ``sim.MujocoRobot``
implements it on a MuJoCo model; a real robot would implement it over ROS 2 topics (odometry,
a LaserScan, two Image streams, JointState, a Twist and two JointTrajectory/position command
topics, and the clock) — a few callbacks and publishers, an afternoon's work. Nothing here knows
about MuJoCo, and nothing here gives ground truth: the pose is the *odometry estimate*.

Frames: the base frame has x forward, y left, z up, origin on the floor under the base centre.
Arm joint positions are metres for a prismatic joint and radians for a revolute one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from primitives.world_map import Pose2D

__all__ = [
    "ArmJoint",
    "CameraImage",
    "CameraName",
    "HandState",
    "JointState",
    "RangeScan",
    "Robot",
    "RobotDescription",
    "Wrench",
]

CameraName = Literal["hand", "base"]


@dataclass(frozen=True, slots=True)
class JointState:
    """Measured arm joint positions, velocities and actuator efforts (N or N·m), one per joint."""

    positions: tuple[float, ...]
    velocities: tuple[float, ...]
    efforts: tuple[float, ...]


@dataclass(frozen=True, slots=True)
class HandState:
    """Finger joint positions and efforts, and per finger the normal force its tactile skin
    (pad and proximal link) feels, in N. ``finger_contacts[i]`` is True when finger ``i``
    touches something.
    """

    positions: tuple[float, ...]
    efforts: tuple[float, ...]
    pad_forces: tuple[float, ...]
    finger_contacts: tuple[bool, ...]


@dataclass(frozen=True, slots=True)
class Wrench:
    """What the wrist force-torque sensor reads: the force (N) and torque (N·m) the hand and
    whatever it holds exert on the wrist, in the last arm link's frame (see
    :func:`primitives.arm_kinematics.forward_kinematics`). Holding a book still, ``force`` is
    the weight of hand and book pulling down; a surface taking the book's weight takes that
    share off it.
    """

    stamp: float
    force: tuple[float, float, float]
    torque: tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class RangeScan:
    """A planar range scan taken at ``stamp`` from the base centre at ``height`` above the floor.

    ``angles`` are in the base frame (0 = forward, counter-clockwise positive); ``ranges`` are
    metres, ``math.inf`` where nothing was hit within ``max_range``.
    """

    stamp: float
    angles: tuple[float, ...]
    ranges: tuple[float, ...]
    max_range: float
    height: float


@dataclass(frozen=True, slots=True)
class CameraImage:
    """An RGB frame (H×W×3 uint8, row 0 at the top) with the pinhole model needed to use it."""

    stamp: float
    camera: CameraName
    pixels: npt.NDArray[np.uint8]
    fovy_deg: float

    @property
    def focal_px(self) -> float:
        """Focal length in pixels (square pixels, principal point at the image centre)."""
        return 0.5 * float(self.pixels.shape[0]) / math.tan(math.radians(self.fovy_deg) / 2.0)


@dataclass(frozen=True, slots=True)
class ArmJoint:
    """One joint of the arm chain, in the frame of the previous link (the base frame for the first).

    The link frame of this joint is reached by translating by ``origin``, then moving by the joint
    value along (``slide``) or about (``hinge``) ``axis``.
    """

    name: str
    kind: Literal["slide", "hinge"]
    origin: tuple[float, float, float]
    axis: tuple[float, float, float]
    lower: float
    upper: float


@dataclass(frozen=True, slots=True)
class RobotDescription:
    """What a robot's URDF would tell a primitive: kinematics, limits, cameras, scanner.

    ``tool_offset`` is the grasp centre between the finger pads in the last link's frame;
    ``hand_camera_offset`` is the hand camera's position there (it looks along the link's +x,
    image up = link +z). ``base_camera_offset``/``base_camera_pitch`` place the base camera in
    the base frame (looking forward, pitched up by the given angle). ``hand_mass`` (kg) is
    what hangs below the wrist force-torque sensor with nothing held (its tare).
    ``max_base_accel`` (m/s², ``max_base_accel_loaded`` with a payload at the wrist) and
    ``max_lift_speed`` (m/s) are what the drives deliver at most whatever is commanded: a
    primitive that plans within them is not cut short by them (0 = not stated, no limit).
    """

    arm: tuple[ArmJoint, ...]
    tool_offset: tuple[float, float, float]
    hand_camera_offset: tuple[float, float, float]
    base_camera_offset: tuple[float, float, float]
    base_camera_pitch: float
    finger_names: tuple[str, ...]
    hand_joint_names: tuple[str, ...]
    hand_lower: tuple[float, ...]
    hand_upper: tuple[float, ...]
    hand_open: tuple[float, ...]
    hand_closed: tuple[float, ...]
    arm_stowed: tuple[float, ...]
    base_half_extents: tuple[float, float]
    max_base_speed: float
    max_base_yaw_rate: float
    hand_mass: float = 0.0
    max_base_accel: float = 0.0
    max_base_accel_loaded: float = 0.0
    max_lift_speed: float = 0.0


@runtime_checkable
class Robot(Protocol):
    """The interface every action primitive uses, and the only one.

    Commands hold until replaced; nothing moves until :meth:`step` advances time.
    """

    @property
    def description(self) -> RobotDescription: ...

    @property
    def time(self) -> float:
        """Robot clock in seconds (simulated time in simulation)."""
        ...

    def odometry(self) -> Pose2D:
        """The base pose *estimated* from wheel encoders, in the world frame; it drifts."""
        ...

    def reset_odometry(self, pose: Pose2D) -> None:
        """Replace the odometry estimate (after localising on a landmark, say)."""
        ...

    def range_scan(self) -> RangeScan: ...

    def camera_image(self, camera: CameraName) -> CameraImage | None:
        """The latest frame of ``camera``, or None when the camera delivered no frame."""
        ...

    def arm_state(self) -> JointState: ...

    def hand_state(self) -> HandState: ...

    def wrist_wrench(self) -> Wrench:
        """The wrist force-torque sensor's latest reading (see :class:`Wrench`)."""
        ...

    def set_base_twist(self, vx: float, vy: float, wz: float) -> None:
        """Command the base velocity in its own frame (m/s, m/s, rad/s); clipped to the limits."""
        ...

    def set_arm_targets(self, positions: Sequence[float]) -> None:
        """Command arm joint position targets, one per joint of ``description.arm``."""
        ...

    def set_hand_targets(self, positions: Sequence[float]) -> None:
        """Command finger joint position targets, one per ``description.hand_joint_names``."""
        ...

    def step(self, dt: float) -> None:
        """Advance the robot (and the world) by ``dt`` seconds under the current commands."""
        ...
