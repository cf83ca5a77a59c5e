"""PICK_UP (issue 13): a book standing on the desk is taken by contact and friction, from a
base that stopped off the desk's stand pose (squared up on odometry first); where the map has
the book 3 cm off, the grasp is missed and the Fail is restored — book on the desk, arm and
base back where they started, measured; a planted PICK_UP whose restore forgets the base is
caught by the same measurement; a lying book is refused at once. Which book stands there is
checked on the hand camera (real rendered frames, the appearance gap on: the catalogue
template a photo): the right book is matched and taken; a look-alike swapped in at the start
(the campaign's ``TargetFault``) is a Fail before anything is touched, restored — and the
control, the same PICK_UP without the look, takes the wrong book and says Success.

The world is ``spec/missions/worlds/office_return.yaml``: the office with b09 on the desk.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from primitives.base import Call, PrimitiveResult
from primitives.manipulation.base_square import SpineInWorld
from primitives.manipulation.pick_out import PickOut
from primitives.manipulation.pick_up import PickUp
from primitives.manipulation.spine_check import SpineCheck
from primitives.world_map import Pose2D
from sim.appearance import AppearanceGap
from sim.arm_pose import place_base
from sim.faults import TargetFault, WorldFaults
from sim.ground_truth import ground_truth
from sim.known_map import catalogue_entry
from sim.mujoco_robot import MujocoRobot
from sim.world import World, desk_book_placements, desk_stand
from sim.world_loader import load_world

pytestmark = pytest.mark.slow

WORLD = Path(__file__).resolve().parents[2] / "spec" / "missions" / "worlds" / "office_return.yaml"
ARM_BACK = 0.05  # rad (m for the lift): a Fail's restore puts the arm back this close
BASE_BACK = 0.02  # m: and the base
TILT = math.radians(5.0)  # the book still stands: its height axis this close to vertical


@pytest.fixture(scope="module")
def office_return() -> World:
    return load_world(WORLD)


def _desk_book(world: World, lateral: float = 0.0) -> SpineInWorld:
    """What the map says (``lateral`` m of map error across the desk)."""
    p = desk_book_placements(world)[0]
    b = p.book
    c, s = math.cos(p.yaw), math.sin(p.yaw)
    spine = (p.x + c * b.depth / 2 - s * lateral, p.y + s * b.depth / 2 + c * lateral, p.z)
    return SpineInWorld(spine, p.yaw, b.thickness, b.height)


def _robot(world: World, off: float, turned: float,
           faults: WorldFaults | None = None) -> MujocoRobot:
    r = MujocoRobot(world, seed=3, faults=WorldFaults.ideal() if faults is None else faults)
    st = desk_stand(world.desk)
    place_base(r, Pose2D(st.x + off, st.y, st.yaw + turned))
    r.step(0.5)
    return r


def _book_pos(r: MujocoRobot) -> np.ndarray:
    return np.array(r.data.xpos[r.book_body(r.world.target)])


def _tilt(r: MujocoRobot) -> float:
    z = np.array(r.data.xmat[r.book_body(r.world.target)]).reshape(3, 3)[:, 2]
    return math.acos(min(1.0, abs(float(z[2]))))


def test_pick_up_takes_the_standing_book_from_an_off_stand_base(office_return: World) -> None:
    r = _robot(office_return, 0.03, math.radians(1.7))
    pick = PickUp(r, _desk_book(office_return))
    result = pick.run(Call(1, "PICK_UP", "TARGET"))
    assert result.outcome.value == "ok", (result.message, pick.keyframes_done)
    gt = ground_truth(r)
    assert gt["holding"] is True and gt["on_desk"] is False, gt
    r.step(2.0)
    assert ground_truth(r)["holding"] is True  # held by friction, not by a weld


def _missed(world: World, pick_cls: type[PickUp]
            ) -> tuple[MujocoRobot, PickUp, PrimitiveResult, Pose2D, tuple[float, ...], np.ndarray]:
    r = _robot(world, 0.0, 0.0)
    base0, arm0, book0 = r.true_pose(), r.arm_state().positions, _book_pos(r)
    pick = pick_cls(r, _desk_book(world, lateral=0.03))
    return r, pick, pick.run(Call(1, "PICK_UP", "TARGET")), base0, arm0, book0


def test_a_grasp_missed_is_a_fail_restored_and_measured(office_return: World) -> None:
    r, pick, result, base0, arm0, book0 = _missed(office_return, PickUp)
    assert result.outcome.value == "fail" and result.restored, result.message
    pose = r.true_pose()
    base_off = math.hypot(pose.x - base0.x, pose.y - base0.y)
    arm_off = max(abs(a - b) for a, b in zip(r.arm_state().positions, arm0))
    book_off = float(np.linalg.norm(_book_pos(r) - book0))
    print(f"PICK_UP Fail ({result.message}): restored base {base_off * 1000:.1f} mm, arm "
          f"{math.degrees(arm_off):.2f} deg; the book (brushed by a finger) stands "
          f"{book_off * 1000:.1f} mm from where it stood, tilted {math.degrees(_tilt(r)):.1f} deg")
    assert ground_truth(r)["on_desk"] is True and ground_truth(r)["holding"] is False
    assert base_off < BASE_BACK and arm_off < ARM_BACK and _tilt(r) < TILT


class ForgetsTheBase(PickUp):
    """The planted bug: the restore undoes the grasp attempt but not the squaring-up drive."""

    def restore(self) -> None:
        PickOut.restore(self)


def test_control_a_restore_that_forgets_the_base_is_caught(office_return: World) -> None:
    r, pick, result, base0, _, _ = _missed(office_return, ForgetsTheBase)
    assert result.outcome.value == "fail"
    pose = r.true_pose()
    assert math.hypot(pose.x - base0.x, pose.y - base0.y) > BASE_BACK


def test_a_lying_book_is_refused_at_once(office_return: World) -> None:
    r = _robot(office_return, 0.0, 0.0)
    pick = PickUp(r, replace(_desk_book(office_return), standing=False))
    result = pick.run(Call(1, "PICK_UP", "TARGET"))
    assert result.outcome.value == "fail" and "lies" in result.message
    assert ground_truth(r)["on_desk"] is True


def _spine_check(world: World) -> SpineCheck:
    """The target's catalogue spine as the binding hands it over: a photo (appearance gap)."""
    e = catalogue_entry(world, world.target, AppearanceGap(), 3)
    return SpineCheck(e.image, (e.thickness, e.height))


LOOK_ALIKE = "a05"  # "Robot Visions": the target's size, colours and pattern, one letter more
UNTOUCHED = 0.002  # m: a book the hand never touched stands this close to where it stood
TAKEN = 0.10  # m: a book carried off in the carry posture is at least this far from there


def _swapped(world: World, check: SpineCheck | None
             ) -> tuple[MujocoRobot, PrimitiveResult, float, float]:
    """PICK_UP with the look-alike swapped onto the desk: the result, how far (m) the
    look-alike ended from where it stood on the desk, and the base from where it started
    (ground truth, for the test)."""
    r = _robot(world, 0.02, math.radians(1.0),
               WorldFaults(target=TargetFault("moved", 0.0, LOOK_ALIKE)))
    r.step(0.1)  # the swap happens on the first step
    body = r.book_body(LOOK_ALIKE)
    stood, base0 = np.array(r.data.xpos[body]), r.true_pose()
    result = PickUp(r, _desk_book(world), check=check).run(Call(1, "PICK_UP", "TARGET"))
    pose = r.true_pose()
    return (r, result, float(np.linalg.norm(np.array(r.data.xpos[body]) - stood)),
            math.hypot(pose.x - base0.x, pose.y - base0.y))


def test_the_target_is_matched_on_the_hand_camera_and_taken(office_return: World) -> None:
    r = _robot(office_return, 0.02, math.radians(1.0), WorldFaults())
    pick = PickUp(r, _desk_book(office_return), check=_spine_check(office_return))
    result = pick.run(Call(1, "PICK_UP", "TARGET"))
    assert pick.seen is not None and pick.seen.matched, pick.seen
    print(f"PICK_UP look: {pick.seen.message}")
    assert result.outcome.value == "ok", result.message
    assert ground_truth(r)["holding"] is True


def test_a_swapped_book_is_a_fail_before_the_grasp_restored(office_return: World) -> None:
    r, result, moved, base_off = _swapped(office_return, _spine_check(office_return))
    print(f"PICK_UP on {LOOK_ALIKE}: {result.outcome.value}, {result.message}; it moved "
          f"{moved * 1000:.1f} mm, the base is back to {base_off * 1000:.1f} mm")
    assert result.outcome.value == "fail" and result.restored, result.message
    assert "not the one" in result.message
    gt = ground_truth(r)
    assert gt["holding"] is False and gt["arm_stowed"] is True
    assert moved < UNTOUCHED, moved  # never touched
    assert base_off < BASE_BACK, base_off


def test_control_without_the_look_the_wrong_book_is_taken_with_success(
        office_return: World) -> None:
    r, result, moved, _ = _swapped(office_return, None)
    assert result.outcome.value == "ok", result.message  # the contract violation the look stops
    assert ground_truth(r)["holding"] is False and moved > TAKEN, moved


def test_the_look_squares_up_to_where_the_spine_was_seen(office_return: World) -> None:
    """The map (or odometry) 3 cm across: unseen, the grasp misses (the test above); with the
    look, the base squares up to where the spine was seen and the book is taken."""
    r = _robot(office_return, 0.0, 0.0, WorldFaults())
    pick = PickUp(r, _desk_book(office_return, lateral=0.03), check=_spine_check(office_return))
    result = pick.run(Call(1, "PICK_UP", "TARGET"))
    assert pick.seen is not None and pick.seen.lateral_m is not None, pick.seen
    print(f"PICK_UP look with the map 3 cm off: {pick.seen.message}")
    assert abs(abs(pick.seen.lateral_m) - 0.03) < 0.01, pick.seen.lateral_m
    assert result.outcome.value == "ok", result.message
    assert ground_truth(r)["holding"] is True
