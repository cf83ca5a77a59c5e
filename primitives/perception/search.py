"""SEARCH(TARGET): sweep the hand camera over a shelf and find the target spine.

The primitive owns the arm while it runs; the base stays where it is. Its parameters are the
shelf (from the known :class:`~primitives.world_map.WorldMap`) and the target's catalogue
template and spine size, handed over by whoever builds it — never simulator ground truth.

1. **Measure the shelf.** The range scan gives the shelf front in the base frame
   (:func:`~primitives.perception.shelf_frame.fit_shelf_face`), so a base 5 cm / 5° off its
   planned stop still knows where the face is and how it is turned.
2. **Plan the sweep.** One row of stops per board (aimed at board + half the target's height),
   stops along the face so that every spine position of the region, widened by the base's
   lateral uncertainty, is wholly inside some frame. Each stop puts the camera
   ``scan_distance_m`` from the face, looking at its aim point (closed-form IK,
   :mod:`~primitives.perception.arm_sweep`).
3. **Look.** At each stop, once the arm has settled, the frame is rectified to a virtual
   camera square to the face (the arm pans, it cannot yaw), matched at the scale predicted
   from the measured depth (:class:`~primitives.vision.detection.Matcher`), and each find is
   located on the face. :func:`~primitives.vision.search_scan.decide` clusters the sightings.
4. **Return the arm** to its start pose (within ``home_tolerance_rad`` per joint), then
   Success with :attr:`Search.estimate` (the spine centre in world and base frames) and
   ``located = true``, or Fail (``located = false``) when the shelf holds no match.

Frames the camera does not deliver are waited for a few ticks, then the stop is skipped.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import NDArray

from primitives.arm_kinematics import ArmGeometry, solve_point
from primitives.base import ActionPrimitive, Call, Status
from primitives.perception.arm_sweep import ArmMove, camera_in_base, max_joint_error
from primitives.perception.shelf_frame import (
    RectifiedView,
    ShelfFace,
    face_from_map,
    fit_shelf_face,
    rectify,
)
from primitives.robot import Robot
from primitives.vision.camera import CameraIntrinsics, Vec3
from primitives.vision.detection import HAND_CAMERA_CONFIG, Detection, Matcher, MatcherConfig
from primitives.vision.search_scan import ScanRule, SearchResult, Sighting, decide
from primitives.vision.template_match import Image
from primitives.world_map import Pose2D, Shelf
from spec.expr import Value

__all__ = [
    "FoundBook",
    "Search",
    "SearchConfig",
    "SweepStop",
    "locate_in_view",
    "plan_sweep",
    "return_arm",
    "to_bgr",
]


@dataclass(frozen=True, slots=True)
class SearchConfig:
    """How SEARCH sweeps; see the module docstring."""

    scan_distance_m: float = 0.34
    dt: float = 0.02
    joint_speed: float = 0.8
    frame_wait_ticks: int = 10
    coverage: float = 0.75
    lateral_uncertainty_m: float = 0.08  # the base 5 cm off its stop, the map 3 cm off
    distance_fallbacks_m: tuple[float, ...] = (0.04, -0.04, 0.08)
    size_depth_tolerance: float = 0.08
    home_tolerance_rad: float = math.radians(0.3)
    max_tracking_error: float = 0.1
    rule: ScanRule = field(default_factory=ScanRule)
    keep_views: bool = False  # keep each rectified frame in Search.views (for run reports)


@dataclass(frozen=True, slots=True)
class SweepStop:
    """One camera stop: the arm's joint targets and the face point the camera looks at."""

    joints: tuple[float, ...]
    aim_base: Vec3


@dataclass(frozen=True, slots=True)
class FoundBook:
    """Where SEARCH saw the book: the spine centre, in the world (through odometry) and in the
    base frame at the time; the measured shelf face; the best verified score. (What a grasp
    needs of the book is :class:`~primitives.manipulation.motion_player.BookEstimate`.)"""

    shelf: str
    position_world: Vec3
    position_base: Vec3
    normal_yaw_world: float
    face: ShelfFace
    odometry: Pose2D
    score: float
    sightings: int


def to_bgr(rgb: Image) -> Image:
    """An RGB frame or catalogue image as OpenCV's BGR (the matcher's convention)."""
    return np.ascontiguousarray(cv2.cvtColor(np.asarray(rgb), cv2.COLOR_RGB2BGR), np.uint8)


def plan_sweep(geom: ArmGeometry, face: ShelfFace, shelf: Shelf, spine_size_m: tuple[float, float],
               cam: CameraIntrinsics, cfg: SearchConfig, prefer: tuple[float, ...] | None = None
               ) -> list[SweepStop]:
    """The stops of the sweep, row by row, left to right; unreachable stops are left out."""
    w_t, h_t = spine_size_m
    d = cfg.scan_distance_m
    bottom = shelf.region_center[2] - shelf.region_half[2]
    top = shelf.region_center[2] + shelf.region_half[2]
    if shelf.boards:
        rows = [b + h_t / 2.0 for b in shelf.boards if b + h_t <= top + 1e-6]
    else:  # rows so that a spine standing anywhere in the region is whole in one of them
        half_v = cfg.coverage * d * (cam.height / 2.0) / cam.fy - h_t / 2.0
        n = max(1, math.ceil((top - bottom - h_t) / max(1e-3, 2.0 * half_v)) + 1)
        rows = list(np.linspace(bottom + h_t / 2.0, top - h_t / 2.0, n))
    half_field = d * (cam.width / 2.0) / cam.fy
    reach = cfg.coverage * half_field - w_t / 2.0
    span = face.half_width - w_t / 2.0 + cfg.lateral_uncertainty_m
    n_cols = max(1, math.ceil(2.0 * span / (2.0 * reach)))
    cols = [0.0] if n_cols == 1 else list(np.linspace(-span + reach, span - reach, n_cols))
    stops: list[SweepStop] = []
    q = prefer
    cam_x = geom.description.hand_camera_offset[0]
    for z in rows:
        for lateral in cols:
            aim = face.point(float(lateral))
            # The camera sits on the line from the aim point towards the shoulder axis.
            to_sh = np.subtract(geom.shoulder_xy, aim)
            to_sh /= np.linalg.norm(to_sh)
            cos_t = float(to_sh @ np.asarray(face.normal))
            if cos_t < 0.4:
                continue
            sol = None
            # A base nearer or farther than planned (the map's furniture is off, the base off
            # its stop) can put the stop out of reach: look from a little farther or nearer
            # rather than leave a row unseen (the matcher works at 0.28-0.45 m).
            for dd in (d, *(d + k for k in cfg.distance_fallbacks_m)):
                cam_xy = np.asarray(aim) + to_sh * (dd / cos_t)
                sol = solve_point(geom, (cam_xy[0], cam_xy[1], z), cam_x, prefer=q)
                if sol is not None:
                    break
            if sol is None:
                continue
            q = sol
            stops.append(SweepStop(sol, (aim[0], aim[1], float(z))))
    return stops


def locate_in_view(det: Detection, view: RectifiedView, spine_size_m: tuple[float, float],
                   tolerance: float) -> tuple[NDArray[np.float64], float]:
    """Base-frame spine centre of a detection in a rectified view, and the depth used.

    The depth is the one implied by the box height and the known spine height when it agrees
    with the measured face depth within ``tolerance`` (the spines may stand back from the face
    by a centimetre; the face is what the range ring sees), else the face depth.
    """
    assert det.box is not None and det.centre is not None
    by_size = view.focal_px * spine_size_m[1] / det.box[3]
    depth = by_size if abs(by_size / view.depth_m - 1.0) <= tolerance else view.depth_m
    u, v = det.centre
    return view.point_base(u, v, depth), float(depth)


def return_arm(robot: Robot, goal: tuple[float, ...], dt: float, tol: float,
               max_seconds: float = 20.0) -> bool:
    """Drive the arm to ``goal`` and hold until within ``tol`` per joint (blocking; for
    ``restore``). Returns whether it got there."""
    move = ArmMove(robot, goal, tol=tol)
    t_end = robot.time + max_seconds
    while not move.tick(dt):
        if robot.time > t_end:
            break
    return max_joint_error(robot.arm_state().positions, goal) <= max(tol, math.radians(1.0))


def _world(pose: Pose2D, p: NDArray[np.float64] | tuple[float, ...]) -> Vec3:
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return (pose.x + c * p[0] - s * p[1], pose.y + s * p[0] + c * p[1], float(p[2]))


class Search(ActionPrimitive):
    """SEARCH(TARGET) on ``shelf`` for the spine in ``template_rgb`` of size ``spine_size_m``
    (width, height in metres) — see the module docstring.

    After :meth:`run`, :attr:`estimate` holds the :class:`FoundBook` (None after a Fail),
    :attr:`result` the sweep's :class:`~primitives.vision.search_scan.SearchResult` and
    :attr:`detections` every frame's answer; with ``config.keep_views`` :attr:`views` holds
    the rectified BGR frame each detection's box refers to. ``learned()`` reports ``located``.

    Raises:
        ValueError: the template is flat or not an RGB image, or the arm is not the chain
            :mod:`~primitives.perception.arm_sweep` solves.
    """

    def __init__(self, robot: Robot, shelf: Shelf, template_rgb: Image,
                 spine_size_m: tuple[float, float], config: SearchConfig | None = None,
                 matcher_config: MatcherConfig = HAND_CAMERA_CONFIG) -> None:
        self.robot = robot
        self.shelf = shelf
        self.spine_size_m = (float(spine_size_m[0]), float(spine_size_m[1]))
        self.config = config if config is not None else SearchConfig()
        self.matcher = Matcher(to_bgr(template_rgb), self.spine_size_m, matcher_config)
        self.geometry = ArmGeometry.from_description(robot.description)
        self.estimate: FoundBook | None = None
        self.result: SearchResult | None = None
        self.detections: list[Detection] = []
        self.views: list[Image] = []
        self.look_seconds: list[float] = []  # wall time of each look: render, rectify, match
        self._reset()

    def _reset(self) -> None:
        self._phase = "intrinsics"
        self._stops: list[SweepStop] = []
        self._k = 0
        self._wait = 0
        self._move: ArmMove | None = None
        self._sightings: list[Sighting] = []
        self._frames = 0
        self._cam: CameraIntrinsics | None = None
        self._message = ""

    # ------------------------------------------------------------------ hooks
    def start(self, call: Call) -> None:
        self._reset()
        self.estimate, self.result, self.detections, self.look_seconds = None, None, [], []
        self.views = []
        self._t0 = self.robot.time
        self._q0 = tuple(float(v) for v in self.robot.arm_state().positions)
        self._pose = self.robot.odometry()
        prior = face_from_map(self.shelf, self._pose)
        self.face = fit_shelf_face(self.robot.range_scan(), prior)

    def step(self) -> Status:
        cfg = self.config
        if self._phase == "intrinsics":
            frame = self.robot.camera_image("hand")
            if frame is None:
                return self._no_frame("no hand-camera frame to start from")
            h, w = frame.pixels.shape[:2]
            self._cam = CameraIntrinsics(w, h, frame.fovy_deg)
            self._stops = plan_sweep(self.geometry, self.face, self.shelf, self.spine_size_m,
                                     self._cam, cfg, self._q0)
            if not self._stops:
                self._message = "no sweep stop is within the arm's reach"
                return Status.FAIL
            self._next_move(self._stops[0].joints, "move")
            return Status.RUNNING
        if self._phase in ("move", "home"):
            assert self._move is not None
            if not self._move.tick(cfg.dt):
                return Status.RUNNING
            if self._phase == "home":
                return self._finish()
            self._phase, self._wait = "look", 0
            return Status.RUNNING
        # look
        t0 = time.perf_counter()
        frame = self.robot.camera_image("hand")
        if frame is None:
            self._wait += 1
            if self._wait <= cfg.frame_wait_ticks:
                self.robot.step(cfg.dt)
                return Status.RUNNING
        else:
            self._look(to_bgr(frame.pixels))
            self.look_seconds.append(time.perf_counter() - t0)
        self._k += 1
        if self._k < len(self._stops):
            self._next_move(self._stops[self._k].joints, "move")
        else:
            self._decide()
            self._next_move(self._q0, "home", tol=cfg.home_tolerance_rad)
        return Status.RUNNING

    def monitor(self) -> Status:
        if self._move is not None and self._move.timed_out:
            err = max_joint_error(self.robot.arm_state().positions, self._move.goal)
            if err > self.config.max_tracking_error:
                self._message = f"the arm did not reach its stop (off by {err:.3f})"
                return Status.FAIL
        return Status.RUNNING

    def restore(self) -> None:
        return_arm(self.robot, self._q0, self.config.dt, self.config.home_tolerance_rad)

    def learned(self) -> Mapping[str, Value]:
        return {"located": self.estimate is not None}

    def feedback(self) -> str:
        return self._message or f"SEARCH {self.shelf.name}: {self._phase}, stop {self._k}"

    def elapsed(self) -> float:
        return self.robot.time - self._t0

    # ------------------------------------------------------------------ internals
    def _no_frame(self, why: str) -> Status:
        self._wait += 1
        if self._wait > self.config.frame_wait_ticks:
            self._message = why
            return Status.FAIL
        self.robot.step(self.config.dt)
        return Status.RUNNING

    def _next_move(self, goal: tuple[float, ...], phase: str, tol: float | None = None) -> None:
        cfg = self.config
        self._move = ArmMove(self.robot, goal, speed=cfg.joint_speed,
                             tol=tol if tol is not None else math.radians(0.3))
        self._phase = phase

    def _look(self, bgr: Image) -> None:
        assert self._cam is not None
        q = self.robot.arm_state().positions
        view = rectify(bgr, self._cam, camera_in_base(self.robot.description, q), self.face)
        det = self.matcher.match(view.image, view.depth_m, self._cam)
        self.detections.append(det)
        if self.config.keep_views:
            self.views.append(view.image)
        self._frames += 1
        if not det.found:
            return
        p_base, depth = locate_in_view(det, view, self.spine_size_m,
                                       self.config.size_depth_tolerance)
        p_cam = view.base_from_virtual.inverse().apply(p_base.tolist())
        self._sightings.append(Sighting(self._frames - 1, det, p_cam, _world(self._pose, p_base),
                                        depth))

    def _decide(self) -> None:
        res = decide(self._sightings, self._frames, self.config.rule)
        self.result = res
        if not res.found or res.position_world is None or res.best is None:
            self._message = f"no match on {self.shelf.name} ({res.reason}, {res.n_frames} frames)"
            return
        pose = self._pose
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        dx, dy = res.position_world[0] - pose.x, res.position_world[1] - pose.y
        base = (c * dx + s * dy, -s * dx + c * dy, res.position_world[2])
        normal_yaw = pose.yaw + math.atan2(self.face.normal[1], self.face.normal[0])
        n_best = sum(1 for x in res.sightings if math.dist(x.position_world, res.position_world)
                     <= self.config.rule.cluster_radius_m)
        self.estimate = FoundBook(self.shelf.name, res.position_world, base,
                                     math.atan2(math.sin(normal_yaw), math.cos(normal_yaw)),
                                     self.face, pose, res.best.detection.score, n_best)
        self._message = f"found on {self.shelf.name} (score {res.best.detection.score:.3f})"

    def _finish(self) -> Status:
        err = max_joint_error(self.robot.arm_state().positions, self._q0)
        if err > math.radians(1.0):
            self._message += f"; arm {math.degrees(err):.2f} deg from its start"
            return Status.FAIL
        return Status.SUCCESS if self.estimate is not None else Status.FAIL
