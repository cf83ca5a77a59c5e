"""PASS_DOOR: push through a hinged door, from the place in front of it to the place behind it.

The door opens away from the robot and is held shut by a spring; nothing opens it but the base
pushing the panel. From ``front`` (MOVE_TO's job) the primitive drives the straight line to
``back`` at ``speed`` under linear feedback on the odometry error across the line and in
heading (the holonomic base corrects sideways as the swinging panel pushes it), the heading
re-fixed on the room's walls in the range scan and the position on every map landmark the base
camera shows (the wheels slip as they push, and a slipping mecanum base turns), and succeeds
within ``tolerance_m`` of ``back``. It watches its progress: a door that does not give (locked,
blocked) stalls the base — less than ``stall_m`` along the line in ``stall_s`` — and is a Fail,
as is ``timeout_s``; the restore backs out along the same line to within ``restore_tolerance_m`` (1 cm) of the start
estimate (the spring closes the door behind it): the 3 cm of the way through would leave a
restore up to 3 cm off before any odometry drift, against the campaign's 5 cm bound. Give up: the restore does not get back.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from primitives.base import ActionPrimitive, Call, Status
from primitives.navigation.dock import position_fix
from primitives.navigation.landmarks import MarkerDetector
from primitives.navigation.map_geometry import MapGeometry
from primitives.navigation.wall_heading import wall_heading
from primitives.robot import Robot
from primitives.world_map import Landmark, Pose2D

__all__ = ["DoorPassage", "PassDoor", "PassDoorConfig"]


@dataclass(frozen=True, slots=True)
class DoorPassage:
    name: str
    front: Pose2D
    back: Pose2D


@dataclass(frozen=True, slots=True)
class PassDoorConfig:
    dt: float = 0.02
    speed: float = 0.22          # m/s along the line
    gain: float = 1.5            # 1/s across the line, rad/s per rad in heading
    tolerance_m: float = 0.03
    restore_tolerance_m: float = 0.01  # back to the start estimate: a Fail promises the start
    stall_m: float = 0.02
    stall_s: float = 3.0
    timeout_s: float = 30.0
    look_every: int = 5          # ticks between base-camera frames looked at (10 Hz)
    fix_gain: float = 0.3        # how much of a marker's position fix is taken


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


class PassDoor(ActionPrimitive):
    """PASS_DOOR(param): ``param`` names the door (case-insensitive) among ``doors``."""

    def __init__(self, robot: Robot, doors: Mapping[str, DoorPassage],
                 landmarks: Sequence[Landmark] = (), geometry: MapGeometry | None = None,
                 config: PassDoorConfig | None = None) -> None:
        self.robot = robot
        self.doors = dict(doors)
        self.cfg = config or PassDoorConfig()
        self.detector = MarkerDetector(landmarks, robot.description) if landmarks else None
        self.geometry = geometry
        self.message = ""
        self.ticks = 0
        self.fixes = 0

    def start(self, call: Call) -> None:
        name = (call.param or "").lower()
        if name not in self.doors:
            raise ValueError(f"PASS_DOOR: no door {call.param!r} (the map has: "
                             f"{', '.join(self.doors) or 'none'})")
        self.door = self.doors[name]
        self.t0 = self.robot.time
        self.start_pose = self.robot.odometry()
        self.best = self._along(self.start_pose, self.door.front, self.door.back)
        self.best_t = self.t0
        self.message = ""

    @staticmethod
    def _along(p: Pose2D, a: Pose2D, b: Pose2D) -> float:
        ux, uy = b.x - a.x, b.y - a.y
        n = math.hypot(ux, uy)
        return ((p.x - a.x) * ux + (p.y - a.y) * uy) / n

    def _look(self) -> None:
        """Fix the position estimate on any map landmark this frame shows (the wheels slip
        while they push the door: odometry alone drifts by centimetres per metre)."""
        if self.geometry is not None:  # the heading first: a marker fix leans on it
            p = self.robot.odometry()
            scan = self.robot.range_scan()
            wall = wall_heading(scan.angles, scan.ranges, p, self.geometry)
            if wall is not None:
                yaw = p.yaw + 0.5 * _wrap(wall[0] - p.yaw)
                self.robot.reset_odometry(Pose2D(p.x, p.y, yaw))
        if self.detector is None:
            return
        for sight in self.detector.detect(self.robot.camera_image("base")):
            p = self.robot.odometry()
            fx, fy = position_fix(p, sight, self.detector.sensor_offset)
            k = self.cfg.fix_gain
            self.robot.reset_odometry(Pose2D(p.x + k * (fx - p.x), p.y + k * (fy - p.y), p.yaw))
            self.fixes += 1

    def _drive(self, a: Pose2D, b: Pose2D, tolerance_m: float) -> bool:
        """One tick along the line a→b (towards b); True within ``tolerance_m`` of b."""
        cfg = self.cfg
        self.ticks += 1
        if self.ticks % cfg.look_every == 0:
            self._look()
        p = self.robot.odometry()
        line_yaw = math.atan2(b.y - a.y, b.x - a.x)
        c, s = math.cos(line_yaw), math.sin(line_yaw)
        dx, dy = b.x - p.x, b.y - p.y
        to_go, across = c * dx + s * dy, -s * dx + c * dy
        if math.hypot(dx, dy) <= tolerance_m:
            self.robot.set_base_twist(0.0, 0.0, 0.0)
            self.robot.step(cfg.dt)
            return True
        v_line = max(-cfg.speed, min(cfg.speed, 1.5 * to_go))
        v_across = max(-cfg.speed, min(cfg.speed, cfg.gain * across))
        # in the base frame (the heading is held at the door's yaw, whichever way it drives)
        heading = self.door.front.yaw
        eyaw = _wrap(heading - p.yaw)
        wx, wy = c * v_line - s * v_across, s * v_line + c * v_across   # world frame
        cy, sy = math.cos(p.yaw), math.sin(p.yaw)
        self.robot.set_base_twist(cy * wx + sy * wy, -sy * wx + cy * wy,
                                  max(-0.5, min(0.5, cfg.gain * eyaw)))
        self.robot.step(cfg.dt)
        return False

    def step(self) -> Status:
        if self._drive(self.door.front, self.door.back, self.cfg.tolerance_m):
            self.message = f"through {self.door.name} ({self.fixes} marker fixes)"
            return Status.SUCCESS
        return Status.RUNNING

    def monitor(self) -> Status:
        now = self.robot.time
        along = self._along(self.robot.odometry(), self.door.front, self.door.back)
        if along > self.best + self.cfg.stall_m:
            self.best, self.best_t = along, now
        elif now - self.best_t > self.cfg.stall_s:
            self.message = f"{self.door.name} does not give: stalled {along:.2f} m along"
            return Status.FAIL
        if now - self.t0 > self.cfg.timeout_s:
            self.message = f"not through {self.door.name} in {self.cfg.timeout_s:.0f} s"
            return Status.FAIL
        return Status.RUNNING

    def restore(self) -> Status | None:
        deadline = self.robot.time + self.cfg.timeout_s
        while self.robot.time < deadline:
            if self._drive(self.door.back, self.start_pose, self.cfg.restore_tolerance_m):
                return None
        self.robot.set_base_twist(0.0, 0.0, 0.0)
        self.message = f"could not back out of {self.door.name}"
        return Status.GIVEUP

    def feedback(self) -> str:
        return self.message

    def elapsed(self) -> float:
        return self.robot.time - self.t0
