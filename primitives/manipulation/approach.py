"""APPROACH(TARGET): visual servo of the hand to the pre-grasp pose in front of the spine.

A motion (it moves the base and the arm to where PICK_OUT starts), so it lives with the
motions; what it sees with is SEARCH's: the shelf face (:mod:`primitives.perception.shelf_frame`)
and the matcher (:mod:`primitives.vision`).

The base never stops exactly where planned, and SEARCH's estimate of the book is only as
good as the odometry and the depth it was measured at. APPROACH corrects on what the hand
camera sees, relative to the camera, until the error is under tolerance:

1. **Square up the base.** The arm has no wrist yaw, so a hand square to the spine needs the
   shoulder on the spine's normal. The shelf face is measured again from the range ring and
   the base is driven (on odometry, a few centimetres) so that the shoulder stands on the
   normal through SEARCH's estimate, its heading along the face normal.
2. **Servo at a viewing pose.** The camera is brought ``view_distance_m`` in front of the
   spine. Each cycle: a frame, rectified square to the face, the spine matched and its depth
   measured from its image height (refined to a pixel; the spine height is known), the book
   centre in the camera frame fed to :func:`~primitives.vision.servo.servo_step`, the
   commanded camera motion turned into joints (closed-form IK). Converged when the camera is
   within ``servo_tolerance_m`` of where it should be.
3. **Move in** along the normal: the tool point to ``standoff_m`` in front of the spine
   centre, hand level (the pre-grasp pose PICK_OUT starts from). Success; ``near = true``.

Fail, after restoring arm (within 1° per joint) and base (on odometry): no estimate to start
from, the target lost for more than ``max_lost`` frames, the pose out of the arm's reach, or
the servo not converging in ``max_cycles``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from primitives.arm_kinematics import ArmGeometry, solve_point
from primitives.base import ActionPrimitive, Call, Status
from primitives.perception.arm_sweep import ArmMove, camera_in_base
from primitives.perception.search import FoundBook, return_arm, to_bgr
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
from primitives.vision.servo import (
    ServoGains,
    ServoGoal,
    ServoMeasurement,
    ServoState,
    ServoStatus,
    servo_step,
)
from primitives.vision.template_match import Image, to_gray
from primitives.world_map import Pose2D, Shelf
from spec.expr import Value

__all__ = ["Approach", "ApproachConfig", "refine_height"]


@dataclass(frozen=True, slots=True)
class ApproachConfig:
    view_distance_m: float = 0.30
    standoff_m: float = 0.06
    dt: float = 0.02
    base_speed: float = 0.08
    base_yaw_rate: float = 0.25
    base_tolerance_m: float = 0.002
    base_tolerance_rad: float = 0.003
    servo_tolerance_m: float = 0.001
    servo_gain: float = 0.8
    max_lost: int = 3
    max_cycles: int = 12
    frame_wait_ticks: int = 10
    home_tolerance_rad: float = math.radians(0.3)


def refine_height(gray: Image, template_gray: Image, box: tuple[int, int, int, int],
                  steps: int = 4, window: int = 3) -> float:
    """The spine's image height to a fraction of a pixel: the template re-matched at each
    height within ``steps`` pixels of the box's, near its place, with a parabola through the
    best correlation and its neighbours."""
    x, y, w, h = box
    aspect = w / h
    scores: list[float] = []
    heights = list(range(h - steps, h + steps + 1))
    for hh in heights:
        ww = max(4, int(round(hh * aspect)))
        cx, cy = x + w / 2.0, y + h / 2.0
        x0, y0 = max(0, int(cx - ww / 2.0) - window), max(0, int(cy - hh / 2.0) - window)
        x1 = min(gray.shape[1], int(math.ceil(cx + ww / 2.0)) + window)
        y1 = min(gray.shape[0], int(math.ceil(cy + hh / 2.0)) + window)
        if hh < 8 or x1 - x0 < ww or y1 - y0 < hh:
            scores.append(-1.0)
            continue
        templ = cv2.resize(template_gray, (ww, hh), interpolation=cv2.INTER_AREA)
        res = cv2.matchTemplate(gray[y0:y1, x0:x1], templ, cv2.TM_CCOEFF_NORMED)
        scores.append(float(res.max()))
    k = int(np.argmax(scores))
    if 0 < k < len(scores) - 1:
        a, b, c = scores[k - 1], scores[k], scores[k + 1]
        den = a - 2.0 * b + c
        if den < 0.0:
            return float(heights[k] + 0.5 * (a - c) / den)
    return float(heights[k])


def _vec(v: NDArray[np.float64]) -> Vec3:
    return (float(v[0]), float(v[1]), float(v[2]))


def _wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


class Approach(ActionPrimitive):
    """APPROACH(TARGET) for the spine of ``template_rgb`` (``spine_size_m`` = width, height),
    starting from ``estimate()`` (usually ``lambda: search.estimate``).

    After a Success :attr:`tool_target_base` is the pre-grasp tool point the arm was sent to
    (base frame) and :attr:`book_base` the last measured spine centre; ``learned()`` reports
    nothing (``near`` is physical, the decision program reads it from the world).
    """

    def __init__(self, robot: Robot, shelf: Shelf, template_rgb: Image,
                 spine_size_m: tuple[float, float],
                 estimate: Callable[[], FoundBook | None],
                 config: ApproachConfig | None = None,
                 matcher_config: MatcherConfig = HAND_CAMERA_CONFIG) -> None:
        self.robot = robot
        self.shelf = shelf
        self.spine_size_m = (float(spine_size_m[0]), float(spine_size_m[1]))
        self.config = config if config is not None else ApproachConfig()
        self._template = to_bgr(template_rgb)
        self._template_gray = to_gray(self._template)
        self.matcher = Matcher(self._template, self.spine_size_m, matcher_config)
        self.geometry = ArmGeometry.from_description(robot.description)
        self._estimate = estimate
        self.book_base: NDArray[np.float64] | None = None
        self.tool_target_base: NDArray[np.float64] | None = None
        self.detections: list[Detection] = []

    # ------------------------------------------------------------------ hooks
    def start(self, call: Call) -> None:
        self._t0 = self.robot.time
        self._q0 = tuple(float(v) for v in self.robot.arm_state().positions)
        self._pose0 = self.robot.odometry()
        self._message = ""
        self._move: ArmMove | None = None
        self._servo = ServoState()
        self._cycles = 0
        self._wait = 0
        self._cam: CameraIntrinsics | None = None
        self.detections = []
        self.book_base, self.tool_target_base = None, None
        est = self._estimate()
        self._phase = "align" if est is not None else "none"
        if est is not None:
            self._book_world = est.position_world
            self._base_goal = self._aligned_pose(est)

    def step(self) -> Status:
        cfg = self.config
        if self._phase == "none":
            self._message = "no estimate of the book to approach (run SEARCH first)"
            return Status.FAIL
        if self._phase == "align":
            if self._drive_base(self._base_goal):
                self._face = self._measure_face()
                goal = self._view_joints(self._book_in_base())
                if goal is None:
                    return self._fail("the viewing pose is out of the arm's reach")
                self._start_move(goal, "view")
            return Status.RUNNING
        if self._phase in ("view", "insert"):
            assert self._move is not None
            if not self._move.tick(cfg.dt):
                return Status.RUNNING
            if self._phase == "insert":
                self._message = "at the pre-grasp pose"
                return Status.SUCCESS
            self._phase, self._wait = "look", 0
            return Status.RUNNING
        return self._look()

    def restore(self) -> None:
        cfg = self.config
        if self._cam is not None and self.book_base is not None:  # back out of the shelf first
            back = self._view_joints(self.book_base)
            if back is not None:
                return_arm(self.robot, back, cfg.dt, math.radians(1.0))
        return_arm(self.robot, self._q0, cfg.dt, cfg.home_tolerance_rad)
        self._drive_base_blocking(self._pose0)

    def learned(self) -> Mapping[str, Value]:
        return {}

    def feedback(self) -> str:
        return self._message or f"APPROACH: {self._phase}, cycle {self._cycles}"

    def elapsed(self) -> float:
        return self.robot.time - self._t0

    # ------------------------------------------------------------------ phases
    def _fail(self, why: str) -> Status:
        self._message = why
        return Status.FAIL

    def _start_move(self, goal: tuple[float, ...], phase: str) -> None:
        self._move = ArmMove(self.robot, goal, tol=math.radians(0.2))
        self._phase = phase

    def _look(self) -> Status:
        cfg = self.config
        frame = self.robot.camera_image("hand")
        if frame is None:
            self._wait += 1
            if self._wait > cfg.frame_wait_ticks:
                return self._fail("the hand camera delivers no frames")
            self.robot.step(cfg.dt)
            return Status.RUNNING
        h, w = frame.pixels.shape[:2]
        self._cam = CameraIntrinsics(w, h, frame.fovy_deg)
        q = self.robot.arm_state().positions
        cam_pose = camera_in_base(self.robot.description, q)
        view = rectify(to_bgr(frame.pixels), self._cam, cam_pose, self._face)
        det = self.matcher.match(view.image, view.depth_m, self._cam)
        self.detections.append(det)
        self._cycles += 1
        measurement: ServoMeasurement | None = None
        if det.found and det.box is not None and det.centre is not None:
            p = self._locate(det, view)
            self.book_base = p
            r = cam_pose.matrix()
            c = np.asarray(cam_pose.translation)
            n3 = np.array([self._face.normal[0], self._face.normal[1], 0.0])
            measurement = ServoMeasurement(_vec(r.T @ (p - c)), _vec(r.T @ n3),
                                           _vec(r.T @ np.array([0.0, 0.0, -1.0])))
        gains = ServoGains(gain=cfg.servo_gain, tolerance_m=cfg.servo_tolerance_m,
                           tolerance_rad=math.radians(2.0), max_lost_steps=cfg.max_lost)
        goal = ServoGoal((0.0, 0.0, cfg.view_distance_m))
        cmd = servo_step(measurement, goal, gains, self._servo)
        self._servo = cmd.state
        if cmd.status is ServoStatus.LOST:
            return self._fail(f"target lost ({cfg.max_lost + 1} frames without it)")
        if measurement is None:  # briefly unseen: look again
            self.robot.step(cfg.dt)
            return Status.RUNNING
        if cmd.status is ServoStatus.CONVERGED or cmd.position_error_m < cfg.servo_tolerance_m:
            assert self.book_base is not None
            n3 = np.array([self._face.normal[0], self._face.normal[1], 0.0])
            tool = self.book_base + n3 * cfg.standoff_m
            self.tool_target_base = tool
            sol = solve_point(self.geometry, tool, self.robot.description.tool_offset[0],
                              prefer=q)
            if sol is None:
                return self._fail("the pre-grasp pose is out of the arm's reach")
            self._start_move(sol, "insert")
            return Status.RUNNING
        if self._cycles >= cfg.max_cycles:
            return self._fail(f"servo did not converge in {cfg.max_cycles} cycles "
                              f"({cmd.position_error_m * 1e3:.1f} mm left)")
        nxt = cam_pose.compose(cmd.camera_motion)
        sol = solve_point(self.geometry, nxt.translation, self.robot.description.hand_camera_offset[0],
                          prefer=q)
        if sol is None:
            return self._fail("the servo's next pose is out of the arm's reach")
        self._start_move(sol, "view")
        return Status.RUNNING

    # ------------------------------------------------------------------ geometry
    def _locate(self, det: Detection, view: RectifiedView) -> NDArray[np.float64]:
        assert det.box is not None and det.centre is not None
        h = refine_height(to_gray(view.image), self._template_gray, det.box)
        depth = view.focal_px * self.spine_size_m[1] / h
        if abs(depth / view.depth_m - 1.0) > 0.1:
            depth = view.depth_m
        u, v = det.centre
        return view.point_base(u, v, depth)

    def _book_in_base(self) -> NDArray[np.float64]:
        pose = self.robot.odometry()
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        dx, dy = self._book_world[0] - pose.x, self._book_world[1] - pose.y
        return np.array([c * dx + s * dy, -s * dx + c * dy, self._book_world[2]])

    def _measure_face(self) -> ShelfFace:
        prior = face_from_map(self.shelf, self.robot.odometry())
        return fit_shelf_face(self.robot.range_scan(), prior)

    def _aligned_pose(self, est: FoundBook) -> Pose2D:
        """The world pose (in odometry's frame) with the shoulder on the spine's normal, at the
        stand's distance from the face, heading into the shelf."""
        face = self._measure_face()
        pose = self.robot.odometry()
        book = self._book_in_base()
        n = np.asarray(face.normal)
        yaw_b = math.atan2(-n[1], -n[0])  # base heading wanted, in the current base frame
        sx = self.geometry.shoulder_xy[0]
        shoulder_dist = face.distance((sx, 0.0)) if abs(face.distance((sx, 0.0))) > 0.3 else 0.6
        foot = book[:2] - n * face.distance(book)  # the spine centre's foot on the face
        shoulder = foot + n * shoulder_dist
        base_b = shoulder - np.array([math.cos(yaw_b), math.sin(yaw_b)]) * sx
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        return Pose2D(pose.x + c * base_b[0] - s * base_b[1], pose.y + s * base_b[0] + c * base_b[1],
                      _wrap(pose.yaw + yaw_b))

    def _view_joints(self, book: NDArray[np.float64]) -> tuple[float, ...] | None:
        n3 = np.array([self._face.normal[0], self._face.normal[1], 0.0])
        cam = book + n3 * self.config.view_distance_m
        return solve_point(self.geometry, cam, self.robot.description.hand_camera_offset[0],
                           prefer=self.robot.arm_state().positions)

    def _drive_base(self, goal: Pose2D) -> bool:
        """One tick of a proportional pose controller on odometry; True when there."""
        cfg = self.config
        pose = self.robot.odometry()
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        dx, dy = goal.x - pose.x, goal.y - pose.y
        ex, ey = c * dx + s * dy, -s * dx + c * dy
        eyaw = _wrap(goal.yaw - pose.yaw)
        if math.hypot(ex, ey) < cfg.base_tolerance_m and abs(eyaw) < cfg.base_tolerance_rad:
            self.robot.set_base_twist(0.0, 0.0, 0.0)
            self.robot.step(cfg.dt)
            return True
        k = 2.0
        vx, vy, wz = k * ex, k * ey, k * eyaw
        speed = math.hypot(vx, vy)
        if speed > cfg.base_speed:
            vx, vy = vx * cfg.base_speed / speed, vy * cfg.base_speed / speed
        wz = max(-cfg.base_yaw_rate, min(cfg.base_yaw_rate, wz))
        self.robot.set_base_twist(vx, vy, wz)
        self.robot.step(cfg.dt)
        return False

    def _drive_base_blocking(self, goal: Pose2D, max_seconds: float = 20.0) -> None:
        t_end = self.robot.time + max_seconds
        while not self._drive_base(goal) and self.robot.time < t_end:
            pass
        self.robot.set_base_twist(0.0, 0.0, 0.0)
