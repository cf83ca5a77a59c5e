"""MOVE_TO(target): the seed's navigation primitive on the Robot interface.

One run: plan on the RGVG from the estimated pose to the target (:func:`plan_path`), then at
the control rate (``dt``, 50 Hz by default)

1. odometry increment from :meth:`Robot.odometry` → EKF :func:`predict`;
2. every ``camera_every`` ticks, the base camera's ArUco landmarks (:class:`MarkerDetector`) →
   EKF :func:`correct` (range and bearing, per-sighting noise, χ² gate);
3. :class:`SegmentFollower` on the estimate → :meth:`Robot.set_base_twist`, :meth:`Robot.step`;
   the heading is the target's yaw from the start (``HeadingMode.GOAL``), so on arrival at a
   shelf the robot, and its hand camera, face the shelf;
4. every ``scan_every`` ticks (the monitor), :func:`watch_path` on the range scan against the
   map and the path still to drive.

Endings (the seed's three):

* **Success** — the follower declares arrival (estimate within ``pos_tol``/``yaw_tol``).
* **Fail** — an obstacle not in the map blocks the path (the monitor), the base strays more
  than ``max_lateral`` from its segment, a leg overruns its time budget, or the start pose is
  inside the inflated map (``START_BLOCKED``: nothing moved; a transient of the estimate or of
  a seen obstacle drawn too large, so the decision program may retry). ``restore`` then stops,
  drives back to the pose where the run began (the EKF's estimate at the start) — along the
  driven path reversed when it is still clear of the map plus the seen obstacle, else on a new
  plan — under the same landmark correction and obstacle watch.
* **Give up** — no path on the known map (``NO_PATH``, ``GOAL_BLOCKED``: the map only grows,
  so retrying cannot help), or ``restore`` cannot get back (no way back, the way back blocked
  too, deviation or timeout on the way back): all motion stops and ``restore`` returns
  :attr:`Status.GIVEUP`, which :class:`~primitives.base.ActionPrimitive` turns into Give up.

What it learned: a seen obstacle is kept as a :class:`~primitives.world_map.Box2D` in
:attr:`MoveTo.last_report` and, with ``remember_obstacles`` (the default), added to the map the
instance plans on (:attr:`MoveTo.rgvg` is replaced by ``rgvg.with_obstacle(box)``, a new frozen
value), so the next MOVE_TO plans around it. A backend that shares the map among primitives
reads :attr:`MoveTo.rgvg` after a run or installs its own with :meth:`MoveTo.replace_map`.
``learned()`` reports no knowledge variables: a box is not a spec value, and the book mission
has no map variable (the message names the obstacle).

The pose estimate (with the learned traction factors) carries over from one run to the next;
at the end of every run the robot's odometry is reset to the corrected estimate, so other
primitives read the best pose too.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from primitives.base import ActionPrimitive, Call, Status
from primitives.navigation.landmarks import MarkerDetector, choose_landmark
from primitives.navigation.localisation import (
    OdometryIncrement,
    PoseEstimate,
    correct,
    correct_heading,
    predict,
)
from primitives.navigation.move_params import MoveReport, MoveToParams, footprint_radius
from primitives.navigation.move_targets import MoveTargets
from primitives.navigation.obstacle_watch import ObstacleReport, watch_path
from primitives.navigation.path_query import PathResult, PathStatus, plan_path
from primitives.navigation.rgvg import Rgvg
from primitives.navigation.sighting_gate import SightingGate
from primitives.navigation.tracking import (
    SegmentFollower,
    TrackerParams,
    TrackerState,
    TrackStatus,
    wrap_angle,
)
from primitives.navigation.wall_heading import wall_heading
from primitives.robot import Robot
from primitives.world_map import Box2D, Pose2D
from spec.expr import Value

__all__ = ["MoveReport", "MoveTo", "MoveToParams", "footprint_radius"]


_DEFAULT_PARAMS = MoveToParams()


@dataclass(frozen=True, slots=True)
class _Leg:
    follower: SegmentFollower
    goal_yaw: float
    deadline: float


class MoveTo(ActionPrimitive):
    """MOVE_TO(TARGET_POS | GOAL | START) on ``robot``, planning on ``rgvg``.

    Args:
        robot: the robot (only the :class:`~primitives.robot.Robot` interface is used).
        rgvg: the RGVG of the known map (:func:`build_rgvg`); its ``robot_radius`` is the
            clearance every path keeps and its map's landmarks are the ones looked for.
        targets: the named poses (default: :meth:`MoveTargets.from_map` of the RGVG's map).
        params: :class:`MoveToParams`.

    Example::

        move = MoveTo(robot, build_rgvg(world_map, robot_radius=0.4))
        result = move.run(Call(1, "MOVE_TO", "TARGET_POS", {"shelves_left": 2}))
        if result.outcome is Outcome.FAIL:   # back at the start; the obstacle is in move.rgvg
            result = move.run(Call(1, "MOVE_TO", "TARGET_POS", {"shelves_left": 2}))
    """

    # Per-run state, reset by start() (see _clear_run).
    _param: str | None
    _target: Pose2D
    _name: str
    _t0: float
    _begin: Pose2D
    _odo: Pose2D
    _traj: list[Pose2D]
    _path: PathResult | None
    _back: tuple[tuple[float, float], ...]
    _leg: _Leg | None
    _track: TrackerState
    _pending: Status | None
    _final: Status | None
    _reason: str
    _seen_now: Box2D | None
    _ticks: int
    _corrections: int
    _sightings: int
    _skipped: int
    _wall_fixes: int
    _final_turn: bool
    _look_id: int | None
    _look_yaw: float | None

    def __init__(self, robot: Robot, rgvg: Rgvg, targets: MoveTargets | None = None,
                 params: MoveToParams = _DEFAULT_PARAMS) -> None:
        if not isinstance(rgvg, Rgvg):
            raise TypeError(f"rgvg must be an Rgvg, not {type(rgvg).__name__}")
        if not isinstance(params, MoveToParams):
            raise TypeError("params must be MoveToParams")
        self.robot = robot
        self.params = params
        self.rgvg = rgvg
        self.targets = MoveTargets.from_map(rgvg.world_map) if targets is None else targets
        self.detector = MarkerDetector(rgvg.world_map.landmarks, robot.description,
                                       params.markers)
        self._gate: SightingGate | None = None  # made from the first frame the camera gives
        self.seen: tuple[Box2D, ...] = ()
        self.last_report: MoveReport | None = None
        self._est: PoseEstimate | None = None
        self._reset_pose: Pose2D | None = None
        self._clear_run()

    # ------------------------------------------------------------------ public helpers

    def replace_map(self, rgvg: Rgvg) -> None:
        """Plan on ``rgvg`` from the next run on (the backend's map, e.g. with obstacles)."""
        if not isinstance(rgvg, Rgvg):
            raise TypeError(f"rgvg must be an Rgvg, not {type(rgvg).__name__}")
        self.rgvg = rgvg
        self.detector = MarkerDetector(rgvg.world_map.landmarks, self.robot.description,
                                       self.params.markers)
        self._gate = None

    @property
    def estimate(self) -> PoseEstimate | None:
        """The current pose estimate (None before the first run)."""
        return self._est

    # ------------------------------------------------------------------ hooks

    def start(self, call: Call) -> None:
        self._clear_run()
        self._param = call.param
        self._target = self.targets.resolve(call.param, call.knowledge)
        self._name = self.targets.describe(call.param, call.knowledge)
        self._t0 = self.robot.time
        est = self._initial_estimate()
        self._est, self._begin = est, est.pose
        self._odo = self.robot.odometry()
        self._traj = [est.pose]
        plan = plan_path(self.rgvg, est.pose, self._target)
        self._path = plan
        if plan.ok:
            self._leg = self._new_leg(plan.waypoints, self._target)
        elif plan.status is PathStatus.START_BLOCKED:
            self._pending, self._reason = Status.FAIL, f"cannot start: {plan.reason}"
        else:
            self._pending, self._reason = Status.GIVEUP, f"no way to {self._name}: {plan.reason}"

    def step(self) -> Status:
        if self._pending is not None:
            return self._pending
        assert self._leg is not None
        status = self._tick(self._leg)
        if status is TrackStatus.ARRIVED:
            self._coast(self.params.settle)
            self._reason, self._final = f"at {self._name}", Status.SUCCESS
            return Status.SUCCESS
        if status is TrackStatus.DEVIATED:
            self._stop()
            self._reason = f"strayed more than {self.params.tracker.max_lateral} m from the path"
            self._final = Status.FAIL
            return Status.FAIL
        if self.robot.time > self._leg.deadline:
            self._stop()
            self._reason, self._final = f"did not reach {self._name} in time", Status.FAIL
            return Status.FAIL
        return Status.RUNNING

    def monitor(self) -> Status:
        if self._ticks % self.params.scan_every or self._leg is None:
            return Status.RUNNING
        rep = self._watch(self._leg, self.rgvg)
        if not rep.blocked or rep.box is None:
            return Status.RUNNING
        self._stop()
        box = rep.box
        self._seen_now, self._final = box, Status.FAIL
        self._reason = (f"path to {self._name} blocked by an obstacle "
                        f"{2 * box.half_x:.2f}×{2 * box.half_y:.2f} m at "
                        f"({box.cx:.2f}, {box.cy:.2f}), {rep.distance_along_path:.2f} m ahead")
        return Status.FAIL

    def restore(self) -> Status | None:
        self._stop()
        rg = self.rgvg
        if self._seen_now is not None:
            box = self._next_seen_box(self._seen_now)
            rg = rg.with_obstacle(box)
            if self.params.remember_obstacles:
                self.rgvg = rg
                self.seen = self.seen + (box,)
        est = self._current()
        goal = self._begin
        if _close(est.pose, goal, self.params.tracker):
            return None
        way = self._way_back(rg, est.pose, goal)
        if way is None:
            self._reason += "; no way back to the start pose: giving up"
            self._final = Status.GIVEUP
            return Status.GIVEUP
        self._back = way
        leg = self._new_leg(way, goal)
        while True:
            status = self._tick(leg)
            if status is TrackStatus.ARRIVED:
                self._coast(self.params.settle)
                return None
            if status is TrackStatus.DEVIATED or self.robot.time > leg.deadline:
                self._stop()
                self._reason += "; lost the way back to the start pose: giving up"
                self._final = Status.GIVEUP
                return Status.GIVEUP
            if self._ticks % self.params.scan_every == 0:
                rep = self._watch(leg, rg)
                if rep.blocked:
                    self._stop()
                    self._reason += "; the way back is blocked too: giving up"
                    self._final = Status.GIVEUP
                    return Status.GIVEUP

    def learned(self) -> Mapping[str, Value]:
        # The driver calls learned() exactly once, after the last hook: close the run here.
        est = self._current()
        self.robot.set_base_twist(0.0, 0.0, 0.0)
        self.robot.reset_odometry(est.pose)
        self._reset_pose = self.robot.odometry()
        outcome = self._pending or self._final or Status.GIVEUP  # GIVEUP: tick limit
        self.last_report = MoveReport(
            self._param, self._target, outcome, self._reason, self._begin, est.pose,
            self._path, self._back, self._seen_now, tuple(self._traj), self._corrections,
            self._sightings, self._skipped)
        return {}

    def feedback(self) -> str:
        return self._reason

    def elapsed(self) -> float:
        return float(self.robot.time - self._t0)

    # ------------------------------------------------------------------ the drive loop

    def _tick(self, leg: _Leg) -> TrackStatus:
        """One control period: predict, maybe correct, control, step."""
        p = self.params
        self._ticks += 1
        est = self._predict(self._current())
        if (self._ticks - 1) % p.camera_every == 0:
            est = self._correct(est)
            if p.look_at_landmarks:
                self._update_look(est.pose)
        self._est = est
        out = self._follower(leg, est.pose).step(est.pose, self._track, p.dt)
        if out.status is TrackStatus.ARRIVED:
            self.robot.set_base_twist(0.0, 0.0, 0.0)
            return out.status
        self._track = out.state
        self.robot.set_base_twist(out.twist.vx, out.twist.vy, out.twist.wz)
        self.robot.step(p.dt)
        self._traj.append(est.pose)
        return out.status

    def _follower(self, leg: _Leg, pose: Pose2D) -> SegmentFollower:
        """The leg's follower, heading for the chosen landmark until ``turn_distance`` from the
        goal, then for the goal yaw (latched: the last stretch always turns to the target)."""
        gx, gy = leg.follower.waypoints[-1]
        if not self._final_turn and math.hypot(gx - pose.x, gy - pose.y) <= self.params.turn_distance:
            self._final_turn = True
        if self._final_turn or self._look_yaw is None:
            return leg.follower
        return replace(leg.follower, goal_yaw=self._look_yaw)

    def _update_look(self, pose: Pose2D) -> None:
        lm = choose_landmark(pose, self.rgvg.world_map.landmarks, self.rgvg.geometry,
                             self._look_id, self.params.look)
        if lm is None:
            self._look_id, self._look_yaw = None, None
        else:
            self._look_id = lm.marker_id
            self._look_yaw = math.atan2(lm.y - pose.y, lm.x - pose.x)

    def _predict(self, est: PoseEstimate) -> PoseEstimate:
        now = self.robot.odometry()
        inc = _increment(self._odo, now)
        self._odo = now
        return predict(est, inc, self.params.odometry_noise)

    def _correct(self, est: PoseEstimate) -> PoseEstimate:
        if self.params.walls is not None:
            scan = self.robot.range_scan()
            wall = wall_heading(scan.angles, scan.ranges, est.pose, self.rgvg.geometry,
                                self.params.walls)
            if wall is not None:
                c = correct_heading(est, wall[0], wall[1])
                est = c.estimate
                self._wall_fixes += int(c.accepted)
        gate = self._gate
        if gate is not None and self.params.skip_blind_frames and not gate.may_correct(est):
            self._skipped += 1  # this frame could not move the estimate (sighting_gate)
            return est
        image = self.robot.camera_image("base")
        if image is not None and (gate is None or not gate.fits(image)):
            self._gate = SightingGate.from_frame(self.detector, image)
        for s in self.detector.detect(image):
            self._sightings += 1
            c = correct(est, s.observation, (s.landmark.x, s.landmark.y), s.noise,
                        sensor_offset=self.detector.sensor_offset)
            est = c.estimate
            self._corrections += int(c.accepted)
        return est

    def _coast(self, duration: float) -> None:
        """Zero command for ``duration`` seconds, still estimating (the base comes to rest)."""
        self.robot.set_base_twist(0.0, 0.0, 0.0)
        for _ in range(int(round(duration / self.params.dt))):
            self._ticks += 1
            self.robot.step(self.params.dt)
            est = self._predict(self._current())
            if self._ticks % self.params.camera_every == 0:
                est = self._correct(est)
            self._est = est
            self._traj.append(est.pose)

    def _stop(self) -> None:
        self._coast(self.params.settle)

    def _watch(self, leg: _Leg, rg: Rgvg) -> ObstacleReport:
        scan = self.robot.range_scan()
        pose = self._current().pose
        remaining = _remaining(leg.follower.waypoints, self._track, pose)
        return watch_path(scan.angles, scan.ranges, pose, rg.geometry, remaining,
                          rg.robot_radius, self.params.watch)

    def _way_back(self, rg: Rgvg, here: Pose2D, goal: Pose2D
                  ) -> tuple[tuple[float, float], ...] | None:
        """The driven path reversed if it is clear of ``rg``'s map, else a new plan, else None."""
        assert self._leg is not None or self._path is not None
        retrace: tuple[tuple[float, float], ...] = ()
        if self._leg is not None:
            wp = self._leg.follower.waypoints
            seg = min(self._track.segment, len(wp) - 1)
            retrace = ((here.x, here.y),) + tuple(reversed(wp[:seg + 1]))
            if len(retrace) >= 2:
                c = rg.geometry.polyline_clearance(np.asarray(retrace))
                if float(np.min(c)) >= rg.robot_radius:
                    return retrace
        plan = plan_path(rg, here, goal)
        return plan.waypoints if plan.ok else None

    # ------------------------------------------------------------------ bookkeeping

    def _clear_run(self) -> None:
        self._param = None
        self._target = Pose2D(0.0, 0.0, 0.0)
        self._name = ""
        self._t0 = 0.0
        self._begin = Pose2D(0.0, 0.0, 0.0)
        self._odo = Pose2D(0.0, 0.0, 0.0)
        self._traj = []
        self._path = None
        self._back = ()
        self._leg = None
        self._track = TrackerState()
        self._pending = None
        self._final = None
        self._reason = ""
        self._seen_now = None
        self._ticks = 0
        self._corrections = 0
        self._sightings = 0
        self._skipped = 0
        self._wall_fixes = 0
        self._final_turn = False
        self._look_id = None
        self._look_yaw = None

    def _current(self) -> PoseEstimate:
        if self._est is None:
            raise RuntimeError("MOVE_TO has no pose estimate before start()")
        return self._est

    def _new_leg(self, waypoints: Sequence[tuple[float, float]], goal: Pose2D) -> _Leg:
        p = self.params
        follower = SegmentFollower.create(waypoints, goal.yaw, p.tracker)
        pts = np.asarray(follower.waypoints)
        length = float(np.hypot(*np.diff(pts, axis=0).T).sum()) if len(pts) > 1 else 0.0
        turn = abs(wrap_angle(goal.yaw - self._current().pose.yaw))
        budget = (length / (p.time_speed_factor * p.tracker.v_max)
                  + turn / (p.time_speed_factor * p.tracker.w_max) + p.time_margin)
        self._track = follower.initial_state()
        self._final_turn = False
        self._look_id, self._look_yaw = None, None
        if self.params.look_at_landmarks:
            self._update_look(self._current().pose)
        return _Leg(follower, goal.yaw, self.robot.time + budget)

    def _next_seen_box(self, box: Box2D) -> Box2D:
        return Box2D(f"seen_{len(self.seen)}", box.cx, box.cy, box.half_x, box.half_y, box.yaw)

    def _initial_estimate(self) -> PoseEstimate:
        """Carry the last estimate over if nothing moved the odometry since; else start at the
        odometry with the learned traction factors."""
        odo = self.robot.odometry()
        prev = self._est
        if prev is not None and self._reset_pose is not None and _same(odo, self._reset_pose):
            return prev
        p = self.params
        fresh = PoseEstimate.create(odo, p.start_sigma_xy, p.start_sigma_yaw)
        if prev is None:
            return fresh
        mean = fresh.mean_array()
        mean[3:] = (prev.k_trans, prev.k_rot)
        cov = fresh.cov_array()
        cov[3:, 3:] = prev.cov_array()[3:, 3:]
        return PoseEstimate.from_arrays(mean, cov)


def _increment(a: Pose2D, b: Pose2D) -> OdometryIncrement:
    """Body-frame odometry step from pose ``a`` to ``b`` (midpoint heading, as :func:`predict`)."""
    dyaw = wrap_angle(b.yaw - a.yaw)
    mid = a.yaw + 0.5 * dyaw
    c, s = math.cos(mid), math.sin(mid)
    dx, dy = b.x - a.x, b.y - a.y
    return OdometryIncrement(c * dx + s * dy, -s * dx + c * dy, dyaw)


def _remaining(waypoints: Sequence[tuple[float, float]], state: TrackerState, pose: Pose2D
               ) -> list[tuple[float, float]]:
    """The path still to drive: the pose's foot on the current segment, then the rest."""
    i = min(state.segment, max(len(waypoints) - 2, 0))
    if len(waypoints) < 2:
        return [(pose.x, pose.y), *waypoints]
    a, b = np.asarray(waypoints[i]), np.asarray(waypoints[i + 1])
    d = b - a
    t = float(np.clip((np.array([pose.x, pose.y]) - a) @ d / max(float(d @ d), 1e-12), 0.0, 1.0))
    foot = a + t * d
    return [(float(foot[0]), float(foot[1])), *waypoints[i + 1:]]


def _same(a: Pose2D, b: Pose2D) -> bool:
    return math.hypot(a.x - b.x, a.y - b.y) < 1e-6 and abs(wrap_angle(a.yaw - b.yaw)) < 1e-6


def _close(a: Pose2D, b: Pose2D, tp: TrackerParams) -> bool:
    return math.hypot(a.x - b.x, a.y - b.y) <= tp.pos_tol and \
        abs(wrap_angle(a.yaw - b.yaw)) <= tp.yaw_tol
