"""MOVE_TO in MuJoCo, through the Robot interface only (issue 5).

The primitive sees only :class:`primitives.robot.Robot`; ground truth (``true_pose``, MuJoCo
contacts) is read by the tests alone, through :class:`Watched`, a pass-through that records
the true pose and any contact of the robot with the world after every ``step``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import cv2
import mujoco
import numpy as np
import pytest

from planner.registry import PrimitiveImpl
from primitives.base import Call, Status
from primitives.navigation.landmarks import MarkerDetector
from primitives.navigation.localisation import expected_observation
from primitives.navigation.map_geometry import MapGeometry
from primitives.navigation.move_targets import MoveTargets
from primitives.navigation.move_to import MoveTo, MoveToParams, footprint_radius
from primitives.navigation.path_query import plan_path
from primitives.navigation.plan_picture import plan_path_picture
from primitives.navigation.rgvg import Rgvg, build_rgvg
from primitives.navigation.tracking import wrap_angle
from primitives.robot import (
    Robot,
)
from primitives.world_map import Box2D, Pose2D, WorldMap
from sim import MujocoRobot, ObstacleAppears, WheelSlip, WorldFaults, known_map, load_world
from sim.arm_pose import place_base
from sim.robot_model import DESCRIPTION
from sim.robot_proxy import RobotProxy
from sim.world import World
from sim.world_loader import footprints, shipped_worlds
from spec.model import Outcome

R = footprint_radius(DESCRIPTION)  # the base's circumscribed radius, 0.39 m
SLIP = WorldFaults(slip=WheelSlip(0.05))
POS_TOL, YAW_TOL = 0.05, math.radians(3.0)


class Watched(RobotProxy):
    """The robot as the primitive sees it, plus what only the test sees after each step."""

    def __init__(self, robot: MujocoRobot) -> None:
        super().__init__(robot)
        self.truth: list[Pose2D] = [robot.true_pose()]
        self.contacts: list[str] = []
        m = robot.model
        self._root = int(m.body("base").id)

    def after_step(self) -> None:
        self.truth.append(self.robot.true_pose())
        m, d = self.robot.model, self.robot.data
        for c in d.contact[:d.ncon]:
            b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
            mine = [int(m.body_rootid[b]) == self._root for b in (b1, b2)]
            if any(mine) and not all(mine):
                other = c.geom2 if mine[0] else c.geom1
                self.contacts.append(f"t={d.time:.2f} {mujoco.mj_id2name(m, 5, other)}")


def _error(a: Pose2D, b: Pose2D) -> tuple[float, float]:
    return math.hypot(a.x - b.x, a.y - b.y), abs(wrap_angle(a.yaw - b.yaw))


def _true_geometry(world: World, extra: Sequence[Box2D] = ()) -> MapGeometry:
    r = world.room
    boxes = tuple(b for name, b in footprints(world)
                  if not name.startswith("obstacles.") or _present(world, b.name)) + tuple(extra)
    return MapGeometry.from_boxes((r.xmin, r.ymin, r.xmax, r.ymax), boxes)


def _present(world: World, name: str) -> bool:
    return next(o.present for o in world.obstacles if o.name == name)


@pytest.fixture(scope="module")
def office_map(office: World) -> WorldMap:
    return known_map(office)


@pytest.fixture(scope="module")
def office_rgvg(office_map: WorldMap) -> Rgvg:
    return build_rgvg(office_map, robot_radius=R)


# --------------------------------------------------------------------------- planning only


@pytest.mark.parametrize("path", shipped_worlds(), ids=lambda p: p.stem)
def test_paths_between_named_poses_keep_the_robot_radius_on_every_shipped_world(path: Path) -> None:
    world = load_world(path)
    wm = known_map(world)
    rg = build_rgvg(wm, robot_radius=R)
    truth = _true_geometry(world)
    named = {"start": wm.start, "goal": wm.goal, **{s.name: s.stand for s in wm.shelves}}
    assert len(named) >= 3
    for a, pa in named.items():
        for b, pb in named.items():
            if a == b:
                continue
            res = plan_path(rg, pa, pb)
            assert res.ok, f"{path.stem}: {a} -> {b}: {res.reason}"
            pts = np.asarray(res.waypoints)
            # Exact clearance on the known map and on the world as built (present obstacles).
            assert float(MapGeometry.from_map(wm).polyline_clearance(pts)) >= R - 1e-9
            assert float(truth.polyline_clearance(pts)) >= R - 1e-9, f"{a} -> {b}"
            assert res.waypoints[0] == (pa.x, pa.y) and res.waypoints[-1] == (pb.x, pb.y)


def test_plan_path_picture_writes_the_map_and_returns_the_plan(office_map: WorldMap,
                                                               tmp_path: Path) -> None:
    seen = Box2D("seen", 1.6, 3.0, 0.3, 0.3)
    out = tmp_path / "map.png"
    res = plan_path_picture(office_map, office_map.start, office_map.shelves[0].stand, out,
                            obstacles=(seen,), robot_radius=R)
    assert res.ok and res.min_clearance >= R
    # The plan goes round the added box.
    assert MapGeometry.from_boxes((0, 0, 8, 6), (seen,)).polyline_clearance(
        np.asarray(res.waypoints)) >= R

    img = cv2.imread(str(out))
    assert img is not None and img.shape[0] > 400 and img.shape[1] > 600
    assert (np.abs(img.astype(int) - (0, 140, 255)).sum(axis=2) < 30).sum() > 100  # orange box


# --------------------------------------------------------------------------- landmarks


def test_landmark_sightings_match_the_true_geometry(office: World, office_map: WorldMap) -> None:
    robot = MujocoRobot(office, seed=0, faults=WorldFaults.ideal())
    det = MarkerDetector(office_map.landmarks, robot.description)
    rng = np.random.default_rng(5)
    geom = MapGeometry.from_map(office_map)
    errors: list[tuple[float, float, float, float]] = []
    ids: set[int] = set()
    try:
        while len(errors) < 12:
            p = Pose2D(float(rng.uniform(0.6, 7.4)), float(rng.uniform(0.6, 5.4)),
                       float(rng.uniform(-math.pi, math.pi)))
            if float(geom.clearance([(p.x, p.y)])[0]) < R:
                continue
            place_base(robot, p)
            for s in det.detect(robot.camera_image("base")):
                lm = s.landmark
                r, b, _ = expected_observation(p, (lm.x, lm.y), det.sensor_offset)
                errors.append((s.observation.range - r, wrap_angle(s.observation.bearing - b),
                               s.noise.sigma_range, s.noise.sigma_bearing))
                ids.add(lm.marker_id)
    finally:
        robot.close()
    e = np.array(errors)
    assert len(ids) >= 4
    assert np.abs(e[:, 0]).max() < 0.05 and np.sqrt((e[:, 0] ** 2).mean()) < 0.025
    assert np.abs(e[:, 1]).max() < math.radians(0.6)
    # The reported noise is honest: normalised errors are of order one.
    assert np.sqrt(((e[:, 0] / e[:, 2]) ** 2).mean()) < 2.0
    assert np.sqrt(((e[:, 1] / e[:, 3]) ** 2).mean()) < 2.0
    assert det.detect(None) == ()


# --------------------------------------------------------------------------- driving


def _drive(office: World, rgvg: Rgvg, seed: int, legs: Sequence[tuple[str, int | None]],
           faults: WorldFaults = SLIP, params: MoveToParams | None = None
           ) -> list[tuple[str, Outcome, float, float, int]]:
    """Run MOVE_TO legs on one robot; per leg (target, outcome, position and yaw error of the
    true pose against the target, corrections)."""
    robot = MujocoRobot(office, seed=seed, faults=faults)
    watched = Watched(robot)
    assert isinstance(watched, Robot)
    move = MoveTo(watched, rgvg, params=MoveToParams() if params is None else params)
    out = []
    truth_geom = _true_geometry(office)
    try:
        for param, left in legs:
            knowledge = {} if left is None else {"shelves_left": left}
            res = move.run(Call(1, "MOVE_TO", param, knowledge))
            rep = move.last_report
            assert rep is not None
            dp, dy = _error(robot.true_pose(), rep.target)
            out.append((f"{param}:{left}", res.outcome, dp, dy, rep.corrections))
        xy = np.array([(p.x, p.y) for p in watched.truth])
        assert float(truth_geom.clearance(xy).min()) >= R - 0.05
        assert not watched.contacts, watched.contacts[:5]
    finally:
        robot.close()
    return out


TOUR = (("TARGET_POS", 1), ("TARGET_POS", 2), ("GOAL", None), ("START", None))


@pytest.mark.slow  # long: make test runs it, make test-fast skips it
def test_move_to_arrives_within_5_cm_and_3_degrees_under_5_percent_slip(
        office: World, office_rgvg: Rgvg) -> None:
    legs = _drive(office, office_rgvg, seed=1, legs=TOUR)
    for name, outcome, dp, dy, corrections in legs:
        assert outcome is Outcome.OK, name
        assert dp <= POS_TOL and dy <= YAW_TOL, (name, dp, math.degrees(dy))
        assert corrections >= 5, name


def test_without_landmarks_the_same_drive_misses_the_tolerance(office: World,
                                                               office_rgvg: Rgvg) -> None:
    # The control for the test above: odometry alone (one camera frame per 10⁶ ticks) under
    # the same slip ends well outside 5 cm, so the landmark correction is what makes it.
    blind = MoveToParams(camera_every=10**6, look_at_landmarks=False)
    legs = _drive(office, office_rgvg, seed=1, legs=TOUR[:1], params=blind)
    assert legs[0][1] is Outcome.OK and legs[0][2] > 2 * POS_TOL


@pytest.mark.parametrize("seed", [pytest.param(s, marks=pytest.mark.slow) for s in range(2, 9)])
def test_arrival_under_slip_more_seeds(office: World, office_rgvg: Rgvg, seed: int) -> None:
    tour = (("TARGET_POS", 2), ("TARGET_POS", 0), ("TARGET_POS", 1), ("GOAL", None),
            ("START", None))
    for name, outcome, dp, dy, _ in _drive(office, office_rgvg, seed, tour):
        assert outcome is Outcome.OK and dp <= POS_TOL and dy <= YAW_TOL, \
            (seed, name, dp, math.degrees(dy))


# --------------------------------------------------------------------------- obstacles


CART = Box2D("cart", 1.6, 3.0, 0.3, 0.225, 0.3)  # the hidden cart, brought onto the path


def test_obstacle_on_the_path_fails_back_to_start_then_the_replan_goes_round(
        office: World, office_rgvg: Rgvg) -> None:
    first = plan_path(office_rgvg, office.start, known_map(office).shelves[0].stand)
    cart_only = MapGeometry.from_boxes((0, 0, 8, 6), (CART,))
    assert cart_only.polyline_clearance(np.asarray(first.waypoints)) == 0.0
    faults = WorldFaults(slip=WheelSlip(0.05),
                       obstacles=(ObstacleAppears("cart", 1.0, CART.cx, CART.cy, CART.yaw),))
    robot = MujocoRobot(office, seed=1, faults=faults)
    watched = Watched(robot)
    move = MoveTo(watched, office_rgvg)
    call = Call(1, "MOVE_TO", "TARGET_POS", {"shelves_left": 2})
    try:
        one = move.run(call)
        rep = move.last_report
        assert rep is not None and rep.outcome is Status.FAIL
        assert one.outcome is Outcome.FAIL and one.restored and "blocked" in one.message
        dp, dy = _error(robot.true_pose(), office.start)
        assert dp <= POS_TOL and dy <= YAW_TOL, (dp, math.degrees(dy))
        n_first = len(watched.truth)
        xy = np.array([(p.x, p.y) for p in watched.truth])
        assert float(cart_only.clearance(xy).min()) > R  # stopped well short of it
        # What it saw is where the cart is, and the map it plans on now has it.
        seen = rep.seen
        assert seen is not None and math.hypot(seen.cx - CART.cx, seen.cy - CART.cy) < 0.4
        assert move.seen and move.rgvg is not office_rgvg
        two = move.run(call)
        assert two.outcome is Outcome.OK, two.message
        dp, dy = _error(robot.true_pose(), known_map(office).shelves[0].stand)
        assert dp <= POS_TOL and dy <= YAW_TOL, (dp, math.degrees(dy))
        xy2 = np.array([(p.x, p.y) for p in watched.truth[n_first:]])
        assert float(cart_only.clearance(xy2).min()) >= 0.30  # round it, the base never near
        assert not watched.contacts, watched.contacts[:5]
    finally:
        robot.close()


def test_move_to_gives_up_when_the_way_back_is_blocked_too(office: World,
                                                           office_rgvg: Rgvg) -> None:
    ahead = ObstacleAppears("cart", 0.0, 1.9, 4.0, 0.0)
    behind = ObstacleAppears("box", 3.5, office.start.x, office.start.y, 0.0)
    robot = MujocoRobot(office, seed=2, faults=WorldFaults(slip=WheelSlip(0.05),
                                                         obstacles=(ahead, behind)))
    move = MoveTo(robot, office_rgvg)
    try:
        res = move.run(Call(1, "MOVE_TO", "TARGET_POS", {"shelves_left": 2}))
        assert res.outcome is Outcome.GIVEUP and not res.restored, res.message
        assert "way back is blocked" in res.message
        # All motion stopped: the base brakes (the drive's 0.45 m/s², a few mm) and stays.
        before = robot.true_pose()
        robot.step(0.5)
        stopped = robot.true_pose()
        assert _error(stopped, before)[0] < 0.02
        robot.step(0.5)
        assert _error(robot.true_pose(), stopped)[0] < 0.001
    finally:
        robot.close()


def test_no_way_to_the_target_is_give_up_without_moving(office: World,
                                                        office_rgvg: Rgvg) -> None:
    wm = known_map(office)
    inside_table = Pose2D(3.6, 3.0, 0.0)
    targets = MoveTargets(wm.start, inside_table, tuple(s.stand for s in wm.shelves))
    robot = MujocoRobot(office, seed=0, faults=SLIP)
    try:
        move = MoveTo(robot, office_rgvg, targets)
        assert isinstance(move, PrimitiveImpl)  # fits the planner's registry as it is
        res = move.run(Call(5, "MOVE_TO", "GOAL"))
        assert res.outcome is Outcome.GIVEUP and "no way" in res.message
        assert _error(robot.true_pose(), office.start)[0] < 1e-3
        with pytest.raises(ValueError, match="unknown parameter"):
            MoveTo(robot, office_rgvg).run(Call(5, "MOVE_TO", "KITCHEN"))
    finally:
        robot.close()
