"""MOVE_TO's parameters, its per-run report, and the robot radius it plans with."""

from __future__ import annotations

import math
from dataclasses import dataclass

from primitives.base import Status
from primitives.navigation.landmarks import LookParams, MarkerParams
from primitives.navigation.localisation import OdometryNoise
from primitives.navigation.obstacle_watch import WatchParams
from primitives.navigation.path_query import PathResult
from primitives.navigation.tracking import TrackerParams
from primitives.navigation.wall_heading import WallParams
from primitives.robot import RobotDescription
from primitives.world_map import Box2D, Pose2D

__all__ = ["MoveReport", "MoveToParams", "footprint_radius"]


@dataclass(frozen=True, slots=True)
class MoveToParams:
    """Rates, tolerances and limits of MOVE_TO.

    A leg (outbound or back) may take ``length / (time_speed_factor · v_max) + time_margin``
    seconds before it counts as stuck. ``settle`` seconds of zero command end every leg.
    ``skip_blind_frames``: do not take a base-camera frame that cannot move the estimate (no map
    landmark could give a sighting the EKF would accept: :mod:`~.sighting_gate`).
    """

    dt: float = 0.02
    camera_every: int = 5
    scan_every: int = 5
    tracker: TrackerParams = TrackerParams(pos_tol=0.01, yaw_tol=math.radians(0.75))
    watch: WatchParams = WatchParams(lookahead=1.5)
    markers: MarkerParams = MarkerParams()
    look: LookParams = LookParams()
    look_at_landmarks: bool = True
    walls: WallParams | None = WallParams()
    turn_distance: float = 0.5
    odometry_noise: OdometryNoise = OdometryNoise(frac_trans=0.3, frac_rot=0.1, rot_per_trans=0.3)
    time_speed_factor: float = 0.5
    time_margin: float = 15.0
    settle: float = 0.2
    start_sigma_xy: float = 0.02
    start_sigma_yaw: float = math.radians(1.0)
    remember_obstacles: bool = True
    skip_blind_frames: bool = True

    def __post_init__(self) -> None:
        for name in ("dt", "time_speed_factor", "time_margin", "start_sigma_xy",
                     "start_sigma_yaw"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise ValueError(f"MoveToParams.{name} must be a positive number, got {v!r}")
        if self.camera_every < 1 or self.scan_every < 1:
            raise ValueError("MoveToParams.camera_every and scan_every must be at least 1")
        if not self.settle >= 0.0:
            raise ValueError("MoveToParams.settle must be non-negative")


@dataclass(frozen=True, slots=True)
class MoveReport:
    """What one MOVE_TO run did (for the backend, traces and pictures).

    ``begin``: the estimated pose where it started (what a Fail returns to); ``end``: the
    estimate when it ended. ``path``: the outbound plan; ``back``: the way back after a Fail.
    ``seen``: the obstacle that blocked the path. ``trajectory``: estimated poses, one per
    tick. ``corrections``/``sightings``: landmark fixes accepted / markers seen;
    ``frames_skipped``: camera periods with no frame taken (it could not have corrected).
    """

    param: str | None
    target: Pose2D
    outcome: Status
    reason: str
    begin: Pose2D
    end: Pose2D
    path: PathResult | None
    back: tuple[tuple[float, float], ...]
    seen: Box2D | None
    trajectory: tuple[Pose2D, ...]
    corrections: int
    sightings: int
    frames_skipped: int = 0


def footprint_radius(description: RobotDescription) -> float:
    """The base's circumscribed radius: the clearance that keeps every corner off the map's
    obstacles whatever the heading (0.39 m for the 0.6 × 0.5 m simulated base). Build the RGVG
    with it (``build_rgvg(world_map, robot_radius=footprint_radius(robot.description))``)."""
    hx, hy = description.base_half_extents
    return math.hypot(hx, hy)
