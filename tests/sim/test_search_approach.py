"""SEARCH and APPROACH in the MuJoCo world (issue 6, "Must show").

The base is put off its planned stop by up to 5 cm and 5°, while odometry believes it is on
it (what happens after MOVE_TO). SEARCH must find the target on its shelf and report it absent
on the others; APPROACH must bring the tool to the pre-grasp point within 5 mm, checked
against the simulator's ground truth (with the appearance gap on but the camera's model right:
a hand-eye calibration error moves the pre-grasp point by what it explains, checked on its own); every Fail must leave the arm within 1° per joint of its
start.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import numpy.typing as npt
import pytest

from primitives.base import Call
from primitives.manipulation.approach import Approach, ApproachConfig
from primitives.perception.search import FoundBook, Search
from primitives.world_map import Pose2D, Shelf
from sim.appearance import Calibration
from sim.arm_pose import place_base
from sim.faults import CameraFault, Occlusion, WorldFaults
from sim.ground_truth import Tolerances, ground_truth
from sim.known_map import CatalogueEntry, known_map, target_entry
from sim.mujoco_robot import MujocoRobot
from sim.world import World

ONE_DEG = math.radians(1.0)
OFFSETS = [  # (dx, dy) in metres in the world, yaw in degrees, from the planned stop
    pytest.param((0.05, -0.03, 5.0), id="+5cm-3cm+5deg"),
    pytest.param((-0.04, 0.05, -5.0), id="-4cm+5cm-5deg", marks=pytest.mark.slow),
    pytest.param((0.03, 0.05, -3.0), id="+3cm+5cm-3deg", marks=pytest.mark.slow),
]


def _stand_off(robot: MujocoRobot, shelf: Shelf, off: tuple[float, float, float]) -> None:
    st = shelf.stand
    place_base(robot, Pose2D(st.x + off[0], st.y + off[1], st.yaw + math.radians(off[2])))
    robot.reset_odometry(st)  # the robot believes it stopped where planned


def _search(robot: MujocoRobot, shelf: Shelf, entry: CatalogueEntry) -> Search:
    return Search(robot, shelf, entry.image, (entry.thickness, entry.height))


def _arm_error(robot: MujocoRobot, q0: tuple[float, ...]) -> float:
    return float(np.max(np.abs(np.subtract(_true_arm(robot), q0))))


def _true_arm(robot: MujocoRobot) -> npt.NDArray[np.float64]:
    m = robot.model
    return np.array([robot.data.qpos[m.joint(j.name).qposadr[0]]
                     for j in robot.description.arm])


def _spine(robot: MujocoRobot) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """True centre of the target's spine face and its outward normal (world)."""
    book = robot.world.book(robot.world.target)
    body = robot.book_body(book.id)
    n = robot.data.xmat[body].reshape(3, 3)[:, 0].copy()
    return robot.data.xpos[body] + n * book.depth / 2, n


def _in_true_base(robot: MujocoRobot, p: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    t = robot.true_pose()
    c, s = math.cos(t.yaw), math.sin(t.yaw)
    dx, dy = p[0] - t.x, p[1] - t.y
    return np.array([c * dx + s * dy, -s * dx + c * dy, p[2]])


def _without_calibration_error() -> WorldFaults:
    """The default appearance gap with a perfectly calibrated camera: no servo can see past a
    wrong camera model, so the servo's own accuracy is measured without one (the same draws
    otherwise: the calibration is drawn and zeroed, nothing else moves)."""
    plan = WorldFaults()
    return dataclasses.replace(plan, appearance=dataclasses.replace(
        plan.appearance, calibration=Calibration(0.0, 0.0, 0.0, 0.0)))


def _calibration_bound(robot: MujocoRobot) -> float:
    """Worst-case offset of the pre-grasp point a camera model this wrong explains: the mount
    shift, plus the mount rotation, the focal error and the principal-point shift each seen at
    the servo's viewing distance (SEARCH's estimate and APPROACH's both come through it)."""
    cal = robot.calibration
    d = ApproachConfig().view_distance_m
    frame = robot.camera_image("hand")
    assert frame is not None
    f_px = frame.focal_px
    return (float(np.linalg.norm(cal.hand_eye_shift))
            + d * float(np.linalg.norm(cal.hand_eye_rotvec))
            + d * abs(cal.focal_scale["hand"] - 1.0)
            + d * float(np.hypot(*cal.principal_shift["hand"])) / f_px)


@pytest.mark.parametrize("off", OFFSETS)
def test_search_then_approach_from_an_off_stop(office: World, off: tuple[float, float, float]
                                               ) -> None:
    robot = MujocoRobot(office, seed=3, faults=_without_calibration_error())
    gap = robot.faults.appearance  # on: the template a photo, noise, lighting, the map off
    entry = target_entry(office, gap, 3)
    told = known_map(office, gap, 3)
    target_shelf = office.target_shelf()
    found: dict[str, bool] = {}
    search: Search | None = None
    for shelf in told.shelves:
        _stand_off(robot, shelf, off)
        q0 = tuple(float(v) for v in _true_arm(robot))
        s = _search(robot, shelf, entry)
        result = s.run(Call(row=2, primitive="SEARCH", param="TARGET"))
        found[shelf.name] = result.outcome.value == "ok"
        assert result.knowledge == {"located": found[shelf.name]}
        assert _arm_error(robot, q0) < ONE_DEG, (shelf.name, result.message)
        if shelf.name == target_shelf:
            assert s.estimate is not None, result.message
            truth, _ = _spine(robot)  # the estimate is good in the frame the robot stands in
            err = np.subtract(s.estimate.position_base, _in_true_base(robot, truth))
            assert float(np.linalg.norm(err)) < 0.01, err
            search = s
            target_stop = shelf
    assert found == {s.name: s.name == target_shelf for s in told.shelves}
    # APPROACH from where SEARCH left the robot on the target's shelf.
    assert search is not None
    error, squareness = _approach_from(robot, target_stop, off, entry, search.estimate)
    assert float(np.linalg.norm(error)) < 0.005, error
    assert squareness < 2.0  # square to the spine
    assert ground_truth(robot)["near"] is True


def _approach_from(robot: MujocoRobot, stop: Shelf, off: tuple[float, float, float],
                   entry: CatalogueEntry, estimate: FoundBook | None
                   ) -> tuple[npt.NDArray[np.float64], float]:
    """APPROACH (asserted Success) from ``off`` the stop, with SEARCH's ``estimate``: the tool's
    true offset from the pre-grasp point, and the hand's angle (degrees) off the spine's normal."""
    _stand_off(robot, stop, off)
    approach = Approach(robot, stop, entry.image, (entry.thickness, entry.height),
                        lambda: estimate)
    result = approach.run(Call(row=3, primitive="APPROACH", param="TARGET"))
    assert result.outcome.value == "ok", result.message
    spine, n = _spine(robot)
    pregrasp = spine + n * Tolerances().pregrasp_standoff
    site = robot.model.site("tool").id
    hand_x = robot.data.site_xmat[site].reshape(3, 3)[:, 0]
    return (robot.data.site_xpos[site] - pregrasp,
            math.degrees(math.acos(min(1.0, float(-hand_x @ n)))))


@pytest.mark.slow  # (test-fast keeps the 5 mm servo test; this one adds the calibration error)
def test_approach_with_the_camera_model_wrong(office: World) -> None:
    """The full default gap, the hand camera's model off by a drawn calibration error (±2 %
    focal, ±3 px, ±3 mm and ±1° of mount): APPROACH still ends at the pre-grasp point within
    the servo's 5 mm plus what that error explains, square to the spine, ``near`` true."""
    robot = MujocoRobot(office, seed=3, faults=WorldFaults())
    assert robot.calibration.hand_eye_rotvec != (0.0, 0.0, 0.0)  # the gap is really on
    gap = robot.faults.appearance
    entry = target_entry(office, gap, 3)
    shelf = next(s for s in known_map(office, gap, 3).shelves
                 if s.name == office.target_shelf())
    _stand_off(robot, shelf, (0.05, -0.03, 5.0))
    s = _search(robot, shelf, entry)
    assert s.run(Call(row=2, primitive="SEARCH", param="TARGET")).outcome.value == "ok"
    offset, squareness = _approach_from(robot, shelf, (0.05, -0.03, 5.0), entry, s.estimate)
    error = float(np.linalg.norm(offset))
    assert error < 0.005 + _calibration_bound(robot), (error, _calibration_bound(robot))
    assert squareness < 2.0
    assert ground_truth(robot)["near"] is True


def _found(robot: MujocoRobot, office: World) -> tuple[Shelf, CatalogueEntry, FoundBook]:
    entry = target_entry(office)
    shelf = next(s for s in known_map(office).shelves if s.name == office.target_shelf())
    _stand_off(robot, shelf, (0.02, -0.03, 3.0))
    s = _search(robot, shelf, entry)
    assert s.run(Call(row=2, primitive="SEARCH")).outcome.value == "ok"
    assert s.estimate is not None
    return shelf, entry, s.estimate


def test_approach_fails_and_restores_when_the_target_is_lost(office: World) -> None:
    robot = MujocoRobot(office, seed=4, faults=WorldFaults())
    shelf, entry, estimate = _found(robot, office)
    q0 = tuple(float(v) for v in _true_arm(robot))
    pose0 = robot.true_pose()
    # From now on the hand camera sees nothing but a grey card over the whole frame.
    robot.faults = dataclasses.replace(robot.faults, cameras=(CameraFault(
        "hand", occlusions=(Occlusion(robot.time, math.inf, 0.0, 0.0, 1.0, 1.0),)),))
    a = Approach(robot, shelf, entry.image, (entry.thickness, entry.height), lambda: estimate)
    result = a.run(Call(row=3, primitive="APPROACH"))
    assert result.outcome.value == "fail" and result.restored
    assert "lost" in result.message
    assert a.detections and not any(d.found for d in a.detections)
    assert _arm_error(robot, q0) < ONE_DEG
    back = robot.true_pose()
    assert math.hypot(back.x - pose0.x, back.y - pose0.y) < 0.01
    assert abs(back.yaw - pose0.yaw) < math.radians(1.0)
    assert ground_truth(robot)["near"] is False


def test_approach_fails_and_restores_when_out_of_reach(office: World) -> None:
    robot = MujocoRobot(office, seed=5, faults=WorldFaults())
    shelf, entry, estimate = _found(robot, office)
    q0 = tuple(float(v) for v in _true_arm(robot))
    x, y, z = estimate.position_world
    far = dataclasses.replace(estimate, position_world=(x, y, z + 1.2))  # above the arm's reach
    a = Approach(robot, shelf, entry.image, (entry.thickness, entry.height), lambda: far)
    result = a.run(Call(row=3, primitive="APPROACH"))
    assert result.outcome.value == "fail" and "reach" in result.message
    assert _arm_error(robot, q0) < ONE_DEG


def test_approach_without_an_estimate_fails_without_moving(office: World) -> None:
    robot = MujocoRobot(office, seed=6, faults=WorldFaults.ideal())
    entry = target_entry(office)
    shelf = known_map(office).shelves[0]
    q0 = tuple(float(v) for v in _true_arm(robot))
    a = Approach(robot, shelf, entry.image, (entry.thickness, entry.height), lambda: None)
    result = a.run(Call(row=3, primitive="APPROACH"))
    assert result.outcome.value == "fail" and "SEARCH" in result.message
    assert _arm_error(robot, q0) < ONE_DEG
