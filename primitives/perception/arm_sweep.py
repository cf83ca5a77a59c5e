"""The hand camera's pose, and joint moves driven one tick at a time.

SEARCH, APPROACH and PICK_UP's look move the arm between joint targets the closed-form IK of
:mod:`primitives.arm_kinematics` solves (:func:`~primitives.arm_kinematics.solve_point`); this
module turns those targets into motion (:class:`ArmMove`: a smooth joint-space line at bounded
speed, one control tick at a time) and says where the camera looks from
(:func:`camera_in_base`, the optical frame on the arm's forward kinematics).

The consequence of an arm with no wrist yaw: the hand's heading is the shoulder yaw, so the
camera always looks along the line from the shoulder axis through itself (a pan-tilt head on
an arm). A camera square to a shelf at a spine needs the shoulder in front of that spine, which
is why APPROACH moves the base as well.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from primitives.arm_kinematics import forward_kinematics
from primitives.robot import Robot, RobotDescription
from primitives.vision.camera import RigidTransform, VecLike

__all__ = [
    "OPTICAL_FROM_LINK",
    "ArmMove",
    "camera_in_base",
    "max_joint_error",
]

#: Columns: the optical frame's x (right), y (down), z (forward) in the last link's frame,
#: whose +x is the viewing direction and +z image up (see ``RobotDescription``).
OPTICAL_FROM_LINK: NDArray[np.float64] = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0],
                                                   [0.0, -1.0, 0.0]])


def camera_in_base(desc: RobotDescription, q: VecLike) -> RigidTransform:
    """``base_from_optical`` of the hand camera for joint values ``q``."""
    pos, rot = forward_kinematics(desc, [float(v) for v in q])
    centre = pos + rot @ np.asarray(desc.hand_camera_offset, dtype=np.float64)
    return RigidTransform.from_arrays(rot @ OPTICAL_FROM_LINK, centre)


def max_joint_error(q: VecLike, goal: VecLike) -> float:
    """Largest per-joint difference (m for the lift, rad for the rest)."""
    return float(np.max(np.abs(np.subtract(q, goal))))


class ArmMove:
    """A joint-space straight line from the joints at ``start`` to ``goal``, at bounded speed,
    advanced one control tick at a time; done when the measured joints are within ``tol`` of
    the goal and nearly still, or after ``timeout`` seconds past the planned end.

    Example (inside a primitive's ``step``)::

        move = ArmMove(robot, goal, speed=0.8)
        while not move.tick(0.02):
            pass
    """

    def __init__(self, robot: Robot, goal: VecLike, speed: float = 0.8,
                 lift_speed: float = 0.25, tol: float = math.radians(0.3),
                 timeout: float = 2.0) -> None:
        self._robot = robot
        self._start = np.asarray(robot.arm_state().positions, dtype=np.float64)
        self._goal = np.asarray(goal, dtype=np.float64)
        limits = np.full(len(self._goal), speed)
        limits[0] = lift_speed
        self._duration = float(np.max(np.abs(self._goal - self._start) / limits))
        self._t0 = robot.time
        self._tol = tol
        self._timeout = timeout
        self.timed_out = False

    @property
    def goal(self) -> tuple[float, ...]:
        return tuple(float(v) for v in self._goal)

    def tick(self, dt: float) -> bool:
        """Command the next point of the line, advance the robot by ``dt``; True when done."""
        t = self._robot.time - self._t0 + dt
        s = 1.0 if self._duration <= 0.0 else min(1.0, t / self._duration)
        s = s * s * (3.0 - 2.0 * s)  # smooth start and stop
        self._robot.set_arm_targets((self._start + s * (self._goal - self._start)).tolist())
        self._robot.step(dt)
        if self._robot.time - self._t0 < self._duration:
            return False
        state = self._robot.arm_state()
        if max_joint_error(state.positions, self._goal) <= self._tol \
                and float(np.max(np.abs(state.velocities))) < 0.02:
            return True
        if self._robot.time - self._t0 > self._duration + self._timeout:
            self.timed_out = True
            return True
        return False
