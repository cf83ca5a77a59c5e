"""DOCK: drive onto a charging dock in front of a wall marker, and report the alignment.

A dock is a floor marker in front of a known ArUco landmark (:class:`DockTarget`: the pose the
base must reach, facing the landmark). DOCK starts from a pose in front of it (MOVE_TO's job)
and closes the last metre under linear feedback on the pose error in the base frame — the
holonomic base corrects along, sideways and in heading at once — with the pose estimate from
odometry, corrected on every base-camera frame that shows the dock's own marker: the marker's
range and bearing, with the odometry heading, fix the base position (blended in with gain
``fix_gain``). It succeeds when the estimate has been within ``tolerance_m`` and
``tolerance_yaw`` of the dock for ``settle_ticks`` ticks, and reports the alignment it
believes (along / sideways / heading) in its message.

Fail: the dock's marker is not seen in ``find_s`` seconds of looking from the start (wrong
place, something in the way), or
the dock is not reached within ``timeout_s``; the restore drives back to the start estimate
under the same controller. Give up: the restore does not get there either.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from primitives.base import ActionPrimitive, Call, Status
from primitives.navigation.landmarks import MarkerDetector, MarkerSighting
from primitives.robot import Robot
from primitives.world_map import Landmark, Pose2D

__all__ = ["Dock", "DockConfig", "DockTarget", "position_fix"]


@dataclass(frozen=True, slots=True)
class DockTarget:
    """A dock: its name, the base pose on it, and the landmark it faces."""

    name: str
    pose: Pose2D
    landmark: Landmark


@dataclass(frozen=True, slots=True)
class DockConfig:
    dt: float = 0.02
    gain: float = 1.2             # 1/s: velocity per metre (and rad/s per rad) of error
    max_speed: float = 0.25       # m/s
    max_turn: float = 0.6         # rad/s
    tolerance_m: float = 0.005
    tolerance_yaw: float = math.radians(0.7)
    settle_ticks: int = 10
    fix_gain: float = 0.5
    look_every: int = 5           # ticks between base-camera frames looked at (10 Hz)
    find_s: float = 1.0           # standing still, looking for the dock's marker at the start
    timeout_s: float = 25.0


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def position_fix(p: Pose2D, sight: MarkerSighting, offset: tuple[float, float]
                 ) -> tuple[float, float]:
    """The base position that a marker sighting (range and bearing from the camera at
    ``offset`` in the base frame) implies, with the heading of ``p``."""
    lm = sight.landmark
    ox, oy = offset
    r, b = sight.observation.range, sight.observation.bearing
    c, s = math.cos(p.yaw), math.sin(p.yaw)
    return (lm.x - r * math.cos(p.yaw + b) - (c * ox - s * oy),
            lm.y - r * math.sin(p.yaw + b) - (s * ox + c * oy))


class Dock(ActionPrimitive):
    """DOCK(param): ``param`` names the dock (case-insensitive) among ``docks``."""

    def __init__(self, robot: Robot, docks: Mapping[str, DockTarget],
                 config: DockConfig | None = None) -> None:
        self.robot = robot
        self.docks = dict(docks)
        self.cfg = config or DockConfig()
        self.detector = MarkerDetector([d.landmark for d in self.docks.values()],
                                       robot.description)
        self.message = ""
        self.fixes = 0

    # ------------------------------------------------------------ hooks
    def start(self, call: Call) -> None:
        name = (call.param or "").lower()
        if name not in self.docks:
            if len(self.docks) == 1 and call.param in (None, "DOCK"):
                name = next(iter(self.docks))
            else:
                raise ValueError(f"DOCK: no dock {call.param!r} (the map has: "
                                 f"{', '.join(self.docks) or 'none'})")
        self.target = self.docks[name]
        self.t0 = self.robot.time
        self.start_pose = self.robot.odometry()
        self.ticks = 0
        self.settled = 0
        self.fixes = 0
        self.message = ""

    def step(self) -> Status:
        if self.fixes == 0:  # stand and look until a frame shows the dock's marker
            self.robot.set_base_twist(0.0, 0.0, 0.0)
            self._look()
            self.robot.step(self.cfg.dt)
            if self.fixes == 0 and self.robot.time - self.t0 > self.cfg.find_s:
                self.message = (f"dock {self.target.name}: its marker is not in view "
                                f"after {self.cfg.find_s:.1f} s")
                return Status.FAIL
            return Status.RUNNING
        if self._toward(self.target.pose):
            self.robot.set_base_twist(0.0, 0.0, 0.0)
            along, side, yaw = self._alignment()
            self.message = (f"docked on {self.target.name}: {along * 100:+.1f} cm along, "
                            f"{side * 100:+.1f} cm sideways, {math.degrees(yaw):+.2f} deg "
                            f"({self.fixes} marker fixes)")
            return Status.SUCCESS
        return Status.RUNNING

    def monitor(self) -> Status:
        if self.robot.time - self.t0 > self.cfg.timeout_s:
            self.message = f"dock {self.target.name} not reached in {self.cfg.timeout_s:.0f} s"
            return Status.FAIL
        return Status.RUNNING

    def restore(self) -> Status | None:
        self.settled = 0
        deadline = self.robot.time + self.cfg.timeout_s
        while self.robot.time < deadline:
            if self._toward(self.start_pose, look=False):
                self.robot.set_base_twist(0.0, 0.0, 0.0)
                return None
        self.robot.set_base_twist(0.0, 0.0, 0.0)
        self.message = "could not drive back to where DOCK started"
        return Status.GIVEUP

    def feedback(self) -> str:
        return self.message

    def elapsed(self) -> float:
        return self.robot.time - self.t0

    # ------------------------------------------------------------ control
    def _alignment(self) -> tuple[float, float, float]:
        """The estimated offset from the dock pose, in the dock's frame."""
        p, d = self.robot.odometry(), self.target.pose
        c, s = math.cos(d.yaw), math.sin(d.yaw)
        dx, dy = p.x - d.x, p.y - d.y
        return c * dx + s * dy, -s * dx + c * dy, _wrap(p.yaw - d.yaw)

    def _look(self) -> None:
        """Fix the position estimate on the dock's marker, if this frame shows it."""
        lm = self.target.landmark
        for sight in self.detector.detect(self.robot.camera_image("base")):
            if sight.landmark.marker_id != lm.marker_id:
                continue
            p = self.robot.odometry()
            fx, fy = position_fix(p, sight, self.detector.sensor_offset)
            k = self.cfg.fix_gain
            self.robot.reset_odometry(Pose2D(p.x + k * (fx - p.x), p.y + k * (fy - p.y), p.yaw))
            self.fixes += 1

    def _toward(self, goal: Pose2D, look: bool = True) -> bool:
        """One control tick toward ``goal``; True once settled there."""
        cfg = self.cfg
        self.ticks += 1
        if look and self.ticks % cfg.look_every == 0:
            self._look()
        p = self.robot.odometry()
        c, s = math.cos(p.yaw), math.sin(p.yaw)
        dx, dy = goal.x - p.x, goal.y - p.y
        ex, ey = c * dx + s * dy, -s * dx + c * dy       # error in the base frame
        eyaw = _wrap(goal.yaw - p.yaw)
        if math.hypot(ex, ey) <= cfg.tolerance_m and abs(eyaw) <= cfg.tolerance_yaw:
            self.settled += 1
            self.robot.set_base_twist(0.0, 0.0, 0.0)
        else:
            self.settled = 0
            vx, vy = cfg.gain * ex, cfg.gain * ey
            speed = math.hypot(vx, vy)
            if speed > cfg.max_speed:
                vx, vy = vx * cfg.max_speed / speed, vy * cfg.max_speed / speed
            wz = max(-cfg.max_turn, min(cfg.max_turn, cfg.gain * 2 * eyaw))
            self.robot.set_base_twist(vx, vy, wz)
        self.robot.step(cfg.dt)
        return self.settled >= cfg.settle_ticks
