"""Watching a mission run: the Robot interface passed through, with a recording on the side.

:class:`RecordingRobot` is what the primitives of a simulated mission get. It forwards every
member of :class:`primitives.robot.Robot` to the :class:`~sim.mujoco_robot.MujocoRobot`
unchanged and, after each ``step``, samples the true base pose (``poses``, every 0.1 s: the
driven path) and, whenever another ``every`` seconds of simulated time have passed, renders
two views (sensor-quality settings, small frames: a 320×240 frame costs a few ms; at the base
camera's size the robot's own renderer is shared, no second GL context is made):

- ``follow`` — a free camera that keeps the robot in view wherever it drives (issue 17: the
  fixed camera alone did not see the start area). It looks down at a point that trails the
  robot's true base position: the point stays put while the robot is within
  ``FollowView.slack`` of it and is dragged along when the robot goes further, so a short
  drive (out and back after a Fail) shows as the robot moving in the picture, a long one as the
  view travelling with it. It sits on the room-centre side of that point, so no wall stands
  between it and the robot;
- ``overview`` — the world's fixed ``overview`` camera, for where in the room that is.

It also keeps the last hand-camera frame it handed out, so a report can show what the robot
saw. The primitives cannot tell it from the robot.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import mujoco
import numpy as np
import numpy.typing as npt

from primitives.world_map import Pose2D
from sim.mujoco_robot import MujocoRobot
from sim.robot_proxy import RobotProxy

__all__ = ["FOLLOW_VIEW", "FollowView", "RecordedFrame", "RecordingRobot"]

Frame = npt.NDArray[np.uint8]

#: Simulated seconds between samples of the true base pose (the driven path of the map).
POSE_EVERY = 0.1


@dataclass(frozen=True, slots=True)
class FollowView:
    """Where the follow camera sits: metres from the point it looks at and degrees of
    elevation (negative: looking down); ``slack``: how far (m) the robot may be from that point
    before the point is dragged after it. Its bearing is from the room's centre to the point
    (it does not turn with the robot, so the picture does not swing); within ``hold_radius``
    of the centre it keeps its last bearing."""

    distance: float = 3.4
    elevation: float = -52.0
    look_height: float = 0.5
    hold_radius: float = 0.6
    slack: float = 0.7


FOLLOW_VIEW = FollowView()


@dataclass(frozen=True, slots=True)
class RecordedFrame:
    """One instant of the recording: simulated time, the follow view and the overview."""

    time: float
    follow: Frame
    overview: Frame


class RecordingRobot(RobotProxy):
    """``robot`` behind the Robot interface, recording both views every ``every`` s
    (None: no recording). ``frames`` holds :class:`RecordedFrame` in time order."""

    def __init__(self, robot: MujocoRobot, every: float | None = 0.4,
                 size: tuple[int, int] = (320, 240), camera: str = "overview",
                 follow: FollowView = FOLLOW_VIEW) -> None:
        if every is not None and not every > 0:
            raise ValueError(f"recording interval must be positive, got {every}")
        super().__init__(robot)
        self.every = every
        self.camera = camera
        self.follow = follow
        self.frames: list[RecordedFrame] = []
        self.poses: list[Pose2D] = [robot.true_pose()]  # true base pose every POSE_EVERY s
        self._next_pose = robot.time + POSE_EVERY
        self._renderer = robot.renderer(size[0], size[1]) if every else None
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        self._cam.distance = follow.distance
        self._cam.elevation = follow.elevation
        room = robot.world.room
        self._centre = ((room.xmin + room.xmax) / 2, (room.ymin + room.ymax) / 2)
        start = robot.true_pose()
        self._look = (start.x, start.y)
        self._next = robot.time
        self.render_seconds = 0.0
        self._capture()

    def after_step(self) -> None:
        if self.robot.time >= self._next_pose:
            self.poses.append(self.robot.true_pose())
            self._next_pose += POSE_EVERY
        self._capture()

    # ------------------------------------------------------------ recording
    def _capture(self) -> None:
        if self._renderer is None or self.every is None or self.robot.time < self._next:
            return
        t0 = time.perf_counter()
        p = self.robot.true_pose()
        lx, ly = self._look
        gap = math.hypot(p.x - lx, p.y - ly)
        if gap > self.follow.slack:  # drag the point after the robot
            k = (gap - self.follow.slack) / gap
            lx, ly = lx + k * (p.x - lx), ly + k * (p.y - ly)
            self._look = (lx, ly)
        self._cam.lookat[:] = (lx, ly, self.follow.look_height)
        dx, dy = lx - self._centre[0], ly - self._centre[1]
        if math.hypot(dx, dy) > self.follow.hold_radius or not self.frames:
            self._cam.azimuth = math.degrees(math.atan2(dy, dx))
        follow = self._renderer.render(self.robot.data, self._cam)
        overview = self._renderer.render(self.robot.data, self.camera)
        self.frames.append(RecordedFrame(self.robot.time, follow, overview))
        self.render_seconds += time.perf_counter() - t0
        while self._next <= self.robot.time:
            self._next += self.every

    def close(self) -> None:
        """Stop recording (the renderer is the robot's: :meth:`MujocoRobot.close` closes it)."""
        self._renderer = None
