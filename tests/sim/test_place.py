"""PLACE (issue 13): a held book goes back into its gap on the shelf board, let go only once the
board bears it (felt on the wrist force-torque sensor); a board that is not where the gap says is
a Fail with the book still held, the arm and base back; a planted PLACE that opens before the
board bears the book is caught; a Fail after letting go takes the book again, and a retake
that misses it is a Give up, never a Fail claimed restored (planted: a retake closing on
nothing).

Ground truth (from the simulator, never seen by the primitive): the book's lowest corner above
where it stood before it was picked, at the moment the fingers are told to open; its final pose
against the one it had on the board.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import pytest

from primitives.base import Call, Status
from primitives.manipulation.grasp_monitor import GraspMonitor
from primitives.manipulation.motion_player import BookEstimate
from primitives.manipulation.motions import Hand, Keyframe
from primitives.manipulation.pick_out import PickOut
from primitives.manipulation.place import ENTRY_LIFT, PLACE_MOTION, Place
from primitives.world_map import Pose2D
from sim.faults import WorldFaults
from sim.ground_truth import ground_truth
from sim.mujoco_robot import MujocoRobot
from sim.robot_proxy import RobotProxy
from sim.world import World
from tests.sim.grasp_setup import Scene, at_pregrasp

pytestmark = pytest.mark.slow

OPEN_HEIGHT = 0.005  # m: the book's bottom above its board when the hand opens (RELEASE's bar)
BACK_IN_PLACE = 0.02  # m of the book's centre from where it stood before the pick
TURNED = math.radians(6.0)  # and its orientation
ARM_BACK = 0.05  # rad (m for the lift): a Fail's restore puts the arm back this close
BASE_BACK = 0.03  # m: and the base


def _lowest(robot: MujocoRobot) -> float:
    w, d = robot.world, robot.data
    body = robot.book_body(w.target)
    b = w.book(w.target)
    rot = np.array(d.xmat[body]).reshape(3, 3)
    half = np.array([b.depth / 2, b.thickness / 2, b.height / 2])
    return float(d.xpos[body][2] - np.abs(rot[2]) @ half)


class OpenWatcher(RobotProxy):
    """Records the book's height above its board each time the fingers are told to open."""

    def __init__(self, robot: MujocoRobot, board: float) -> None:
        super().__init__(robot)
        self.board = board
        self.opened_at: list[float] = []
        self._grip = sum(robot.hand_state().positions)  # the hand closed on the book
        self._open = False

    def set_hand_targets(self, positions: Sequence[float]) -> None:
        opening = sum(positions) < self._grip - 0.1  # targets well off the grip: opening
        if opening and not self._open:
            self.opened_at.append(_lowest(self.robot) - self.board)
        self._open = opening
        super().set_hand_targets(positions)


@dataclass(frozen=True)
class Before:
    """The book and the base before the pick (ground truth)."""

    pos: np.ndarray
    quat: np.ndarray
    lowest: float
    base: Pose2D


def _picked(world: World, seed: int = 3, faults: WorldFaults | None = None
            ) -> tuple[MujocoRobot, PickOut, Scene, Before]:
    scene = at_pregrasp(world, seed, faults=WorldFaults.ideal() if faults is None else faults)
    r = scene.robot
    d = r.data
    before = Before(d.xpos[scene.body].copy(), d.xquat[scene.body].copy(), _lowest(r),
                    r.true_pose())
    pick = PickOut(r, scene.book)
    result = pick.run(Call(4, "PICK_OUT", "TARGET"))
    assert result.outcome.value == "ok", result.message
    assert ground_truth(r)["holding"] is True
    return r, pick, scene, before


def test_place_puts_the_book_back_into_its_gap(office: World) -> None:
    r, pick, scene, before = _picked(office)
    io = OpenWatcher(r, before.lowest)
    place = Place(io, scene.book, monitor=pick.grasp_monitor)
    result = place.run(Call(5, "PLACE", "TARGET"))
    assert result.outcome.value == "ok", (result.message, place.keyframes_done)
    assert io.opened_at and abs(io.opened_at[0]) <= OPEN_HEIGHT, io.opened_at
    r.step(0.5)
    d, body = r.data, r.book_body(office.target)
    moved = float(np.linalg.norm(d.xpos[body] - before.pos))
    dot = min(1.0, abs(float(np.dot(np.asarray(d.xquat[body]), before.quat))))
    turned = 2 * math.acos(dot)
    print(f"PLACE: opened {io.opened_at[0] * 1000:.1f} mm up; the book stands "
          f"{moved * 1000:.1f} mm / {math.degrees(turned):.1f} deg from where it was")
    assert moved < BACK_IN_PLACE and turned < TURNED
    gt = ground_truth(r)
    assert gt["holding"] is False and gt["fingers_on_target"] == 0
    assert gt["target_on_shelf"] == "shelf_b" and gt["arm_stowed"] is True
    pose, base = r.true_pose(), before.base
    assert math.hypot(pose.x - base.x, pose.y - base.y) < BASE_BACK


def test_a_board_not_where_the_gap_says_is_a_fail_with_the_book_still_held(
        office: World) -> None:
    r, pick, scene, _ = _picked(office)
    start_base, start_arm = r.true_pose(), r.arm_state().positions
    est = scene.book
    high = replace(est, spine=(est.spine[0], est.spine[1], est.spine[2] + 0.04))  # 4 cm up
    io = OpenWatcher(r, 0.0)
    place = Place(io, high, monitor=pick.grasp_monitor)
    result = place.run(Call(5, "PLACE", "TARGET"))
    assert result.outcome.value == "fail" and result.restored, result.message
    assert "never took" in result.message
    assert io.opened_at == [], "the hand opened with the book in the air"
    assert ground_truth(r)["holding"] is True
    assert max(abs(a - b) for a, b in zip(r.arm_state().positions, start_arm)) < ARM_BACK
    pose = r.true_pose()
    assert math.hypot(pose.x - start_base.x, pose.y - start_base.y) < BASE_BACK


class OpensInTheAir(Place):
    """The planted bug: a PLACE taught to open where it pushed the book in, without lowering
    it or feeling for the board (a timed put-down); it reports Success."""

    def __init__(self, robot: RobotProxy, gap: BookEstimate, monitor: GraspMonitor) -> None:
        motion = tuple(
            replace(k, guarded=False, tool=(0.0, 0.0, ENTRY_LIFT)) if k.name == "lower"
            else k for k in PLACE_MOTION)
        super().__init__(robot, gap, motion=motion, monitor=monitor)

    def step(self) -> Status:
        status = super().step()
        if self.keyframes_done and self.keyframes_done[-1] == "lower" and not self.placed:
            self.grasp_monitor.disengage()  # "the board has it"
            self.placed = True
        return status


def test_control_a_place_that_opens_before_the_board_bears_the_book_is_caught(
        office: World) -> None:
    r, pick, scene, before = _picked(office)
    io = OpenWatcher(r, before.lowest)
    place = OpensInTheAir(io, scene.book, monitor=pick.grasp_monitor)
    result = place.run(Call(5, "PLACE", "TARGET"))
    assert result.outcome.value == "ok", result.message  # the bug does not show itself ...
    assert io.opened_at and io.opened_at[0] > OPEN_HEIGHT, io.opened_at  # ... the truth does


class FailsAfterLettingGo(Place):
    """A Fail forced once the hand has opened on the board and withdrawn (what the campaign's
    ForcedFailure did in book_return's run 1): the restore must take the book again."""

    def step(self) -> Status:
        status = super().step()
        if "withdraw" in self.keyframes_done and status is Status.RUNNING:
            self._message = "forced Fail after letting go"
            return Status.FAIL
        return status


def test_a_fail_after_letting_go_is_restored_with_the_book_taken_again(office: World) -> None:
    r, pick, scene, _ = _picked(office)
    start_base, start_arm = r.true_pose(), r.arm_state().positions
    place = FailsAfterLettingGo(r, scene.book, monitor=pick.grasp_monitor)
    result = place.run(Call(5, "PLACE", "TARGET"))
    assert result.outcome.value == "fail" and result.restored, result.message
    r.step(1.0)
    gt = ground_truth(r)
    assert gt["holding"] is True and gt["target_on_shelf"] == "", gt
    arm_off = max(abs(a - b) for a, b in zip(r.arm_state().positions, start_arm))
    pose = r.true_pose()
    base_off = math.hypot(pose.x - start_base.x, pose.y - start_base.y)
    print(f"PLACE Fail after letting go: book taken again; arm {math.degrees(arm_off):.2f} deg, "
          f"base {base_off * 1000:.1f} mm from the start")
    assert arm_off < ARM_BACK and base_off < BASE_BACK


class RetakeMisses(FailsAfterLettingGo):
    """The planted bug: the restore's retake closes on nothing (the fingers only go back to
    their straight pre-shape) — what book_return's campaign met when a Fail came just after
    the hand opened and the book had settled away from the fingers."""

    retake_motion = (Keyframe("retake", 1.0, hand=Hand.PRESHAPE),)


def test_a_retake_that_misses_the_book_is_a_give_up_never_a_restored_fail(
        office: World) -> None:
    r, pick, scene, _ = _picked(office)
    place = RetakeMisses(r, scene.book, monitor=pick.grasp_monitor)
    result = place.run(Call(5, "PLACE", "TARGET"))
    print(f"PLACE, retake missed: {result.outcome.value}: {result.message}")
    assert ground_truth(r)["holding"] is False  # the truth: the book is not in the hand ...
    assert result.outcome.value == "giveup", result.message  # ... and PLACE says so
