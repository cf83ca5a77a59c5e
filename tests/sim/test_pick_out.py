"""PICK_OUT over randomised book placements: it picks the book, and every failure is a Fail
with the hand restored and the shelf left as it was — never a book dropped unnoticed.

The campaign draws world variants (``sim.world_variants.grasp_variant``: which book of the row,
book sizes and masses, the gap between books, the target ±1 cm and ±3° off its slot, its
neighbours a little) and an APPROACH error (±5 mm, ±3 mm in height, ±1.5°) for the pre-grasp.
Ground truth (``sim.ground_truth``) judges the outcome here; the primitive sees only the
Robot interface.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from primitives.base import Call
from primitives.manipulation import pick_out
from primitives.manipulation.motions import HandGeometry
from primitives.manipulation.pick_out import PickOut
from sim.faults import TargetFault, WorldFaults
from sim.ground_truth import ground_truth
from sim.injection import ForcedFailure, Injected, Injector
from sim.robot_model import FINGER_Y, PALM_DEPTH, PROX_LEN
from sim.world import World
from sim.world_variants import VariantRanges, grasp_variant
from tests.sim.grasp_setup import ApproachError, Scene, at_pregrasp, shelf_state

JOINT_RESTORE = math.radians(1.0)  # issue 8's restore tolerance per joint, arm and fingers
SHELF_RESTORE = 0.01  # m: after a Fail, every book of the row stands within this ...
SHELF_RESTORE_YAW = math.radians(3.0)  # ... and this of where it stood (ground truth)
HEAD_ON_PUSH = 0.025  # m: how far a head-on insertion stop may push the target (1.8 cm seen)
NEIGHBOUR_MOVE = 0.02  # m: on a Success, no other book moved more than this
TUNING_SEEDS = range(1000, 1040)  # the placements the pick was tuned on
HELD_OUT_SEEDS = range(2000, 2040)  # placements never looked at while tuning


@dataclass(frozen=True)
class Trial:
    seed: int
    outcome: str
    holding: bool
    restored_ok: bool
    shelf_ok: bool
    neighbour_move: float
    message: str


def run_trial(office: World, seed: int, ranges: VariantRanges = VariantRanges()) -> Trial:
    world = grasp_variant(office, seed, ranges)
    scene = at_pregrasp(world, seed, ApproachError.draw(np.random.default_rng(seed)))
    r = scene.robot
    before = shelf_state(r)
    arm0, hand0 = r.arm_state().positions, r.hand_state().positions
    result = PickOut(r, scene.book).run(Call(4, "PICK_OUT", "TARGET"))
    gt = ground_truth(r)
    after = shelf_state(r)
    moved = {k: math.hypot(after[k][0] - before[k][0], after[k][1] - before[k][1])
             for k in before}
    turned = {k: abs(math.remainder(after[k][2] - before[k][2], math.tau)) for k in before}
    neighbours = max(v for k, v in moved.items() if k != world.target)
    restored = (max(abs(a - b) for a, b in zip(r.arm_state().positions, arm0)) < JOINT_RESTORE
                and max(abs(a - b) for a, b in zip(r.hand_state().positions, hand0))
                < JOINT_RESTORE)
    shelf_ok = (max(moved.values()) < SHELF_RESTORE and max(turned.values()) < SHELF_RESTORE_YAW
                and gt["target_on_shelf"] != "")
    return Trial(seed, result.outcome.value, bool(gt["holding"]), restored, shelf_ok,
                 neighbours, result.message)


def check_campaign(trials: list[Trial], min_rate: float) -> None:
    for t in trials:
        if t.outcome == "ok":
            assert t.holding, f"seed {t.seed}: Success without the book in the hand"
            assert t.neighbour_move < NEIGHBOUR_MOVE, f"seed {t.seed}: a neighbour moved"
        else:  # a Fail must be honest and restored: never a book dropped unnoticed
            assert t.outcome == "fail", f"seed {t.seed}: {t.outcome} ({t.message})"
            assert not t.holding and t.restored_ok, f"seed {t.seed}: not restored ({t.message})"
            assert t.shelf_ok, f"seed {t.seed}: the shelf was left disturbed ({t.message})"
    rate = sum(t.outcome == "ok" for t in trials) / len(trials)
    print(f"PICK_OUT campaign: {rate:.0%} of {len(trials)} placements; failures: "
          + "; ".join(f"{t.seed}: {t.message}" for t in trials if t.outcome != "ok"))
    assert rate >= min_rate, f"pick success {rate:.0%} < {min_rate:.0%}"


@pytest.mark.slow  # (test-fast: the forced-Fail and neighbour tests still pick out)
def test_pick_out_a_handful_of_placements(office: World) -> None:
    check_campaign([run_trial(office, s) for s in range(3)], min_rate=2 / 3)


@pytest.mark.slow
@pytest.mark.parametrize("seeds", [TUNING_SEEDS, HELD_OUT_SEEDS], ids=["tuning", "held_out"])
def test_pick_out_campaign_of_40_placements(office: World, seeds: range) -> None:
    check_campaign([run_trial(office, s) for s in seeds], min_rate=0.95)


def test_a_finger_meeting_the_neighbour_gives_way_and_the_grip_stays_deep(office: World) -> None:
    """Seed 1015: a tight gap on the thumb's side, the target 8 mm toward it; the thumb's back
    meets the neighbour's spine edge on the way in. Stopping there (the old guarded insertion)
    gripped the spine's front 1.5 cm and lost the book when its back end left the board. The
    thumb now gives way and the pads reach the planned depth; the book is carried."""
    trial = run_trial(office, 1015)
    assert trial.outcome == "ok" and trial.holding, trial.message
    assert trial.neighbour_move < NEIGHBOUR_MOVE


def test_no_book_there_gives_up_with_the_hand_restored(office: World) -> None:
    """The target is taken away 0.5 s into the pick: the hand closes on nothing and the arm
    and fingers go back where they started. But the start state had the book in front of the
    hand, and the hand camera now sees its gap empty: the Fail cannot claim a restore, so it is
    a Give up (seed 8's fidelity run 64: a book that fell out of the shelf was reported a
    restored Fail). The control is the next test: the book left in its gap, a restored Fail."""
    faults = WorldFaults(slip=WorldFaults.ideal().slip, noise=WorldFaults.ideal().noise,
                         target=TargetFault("absent", at=0.5))
    scene = at_pregrasp(office, 0, faults=faults)
    r = scene.robot
    arm0, hand0 = r.arm_state().positions, r.hand_state().positions
    result = PickOut(r, scene.book).run(Call(4, "PICK_OUT", "TARGET"))
    assert result.outcome.value == "giveup", result.message
    assert "no grasp" in result.message or "feels nothing" in result.message, result.message
    assert "does not see the book back in its gap" in result.message, result.message
    assert max(abs(a - b) for a, b in zip(r.arm_state().positions, arm0)) < JOINT_RESTORE
    assert max(abs(a - b) for a, b in zip(r.hand_state().positions, hand0)) < 0.05
    assert ground_truth(r)["holding"] is False


def test_a_shallow_grip_fails_before_the_pull_and_the_book_is_seen_back(
        office: World, monkeypatch: pytest.MonkeyPatch) -> None:
    """An insertion that stops short of ``MIN_GRIP_DEPTH`` is not gripped and pulled (run 64:
    fingers stopped on the spine's edge gripped its corner, and the book tipped out of them once
    it left the board). Planted here by asking for more depth than any plan reaches: PICK_OUT
    fails before closing, backs out, and sees the book back in its gap, so the Fail is
    restored; no book moved."""
    monkeypatch.setattr(pick_out, "MIN_GRIP_DEPTH", 0.10)
    scene = at_pregrasp(office, 0)
    r = scene.robot
    before = shelf_state(r)
    arm0 = r.arm_state().positions
    result = PickOut(r, scene.book).run(Call(4, "PICK_OUT", "TARGET"))
    assert result.outcome.value == "fail" and result.restored, result.message
    assert "too shallow to grip" in result.message, result.message
    assert "does not see" not in result.message, result.message
    assert max(abs(a - b) for a, b in zip(r.arm_state().positions, arm0)) < JOINT_RESTORE
    after = shelf_state(r)
    for book, (x, y, yaw) in before.items():
        assert math.hypot(after[book][0] - x, after[book][1] - y) < SHELF_RESTORE, book
        assert abs(after[book][2] - yaw) < SHELF_RESTORE_YAW, book


def test_a_head_on_stop_is_not_gripped_and_pulled(office: World) -> None:
    """APPROACH's estimate 12 mm to the side (the appearance gap gave fidelity run 64 8 mm): a
    fingertip meets the spine face head-on and the guarded insertion stops at once. PICK_OUT
    fails before it closes, backs out, sees the book in its gap: a restored Fail, and the
    mission's state is the start's (``near`` by ground truth). Not fixed: before the guard
    stops, the thumb pushes the book 1.8 cm deeper into the shelf (docs/manipulation.md), so
    the target is held to ``HEAD_ON_PUSH`` and its neighbours to ``SHELF_RESTORE``. The
    control is the next test."""
    scene = at_pregrasp(office, 0, ApproachError(left=-0.012))
    r = scene.robot
    before = shelf_state(r)
    result = PickOut(r, scene.book).run(Call(4, "PICK_OUT", "TARGET"))
    assert result.outcome.value == "fail" and result.restored, result.message
    assert "too shallow to grip" in result.message, result.message
    assert ground_truth(r)["near"] is True and ground_truth(r)["holding"] is False
    after = shelf_state(r)
    for book, (x, y, _yaw) in before.items():
        moved = math.hypot(after[book][0] - x, after[book][1] - y)
        assert moved < (HEAD_ON_PUSH if book == office.target else SHELF_RESTORE), book


def test_control_without_the_depth_floor_the_head_on_grip_loses_the_book(
        office: World, monkeypatch: pytest.MonkeyPatch) -> None:
    """The planted bug (the code before the floor): the same scene grips the spine's corner
    and loses the book in the pull; the restore's look sees the gap wrong and gives up."""
    monkeypatch.setattr(pick_out, "MIN_GRIP_DEPTH", 0.0)
    scene = at_pregrasp(office, 0, ApproachError(left=-0.012))
    result = PickOut(scene.robot, scene.book).run(Call(4, "PICK_OUT", "TARGET"))
    assert result.outcome.value == "giveup", result.message
    assert "lost the book" in result.message, result.message


def test_hand_geometry_matches_the_robot_model() -> None:
    g = HandGeometry()
    assert g.root_x == PALM_DEPTH and g.root_y == FINGER_Y
    assert g.pad_along == pytest.approx(PROX_LEN + 0.024, abs=1e-9)


BASE_RESTORE = 0.05  # m: the contract's tolerance on the base after a Fail (ground truth) ...
BASE_RESTORE_YAW = math.radians(3.0)  # ... and on its heading


def _assert_forced_fail_restores(scene: Scene, at: float) -> None:
    """PICK_OUT forced to Fail ``at`` s in: it reports a restored Fail, and by ground truth the
    base is within 5 cm / 3° and every arm and hand joint within 1° of where it started, with
    no book held."""
    r = scene.robot
    p0 = r.true_pose()
    arm0, hand0 = r.arm_state().positions, r.hand_state().positions
    inner = PickOut(r, scene.book)
    injector = Injector(lambda: r.time, (ForcedFailure(r.time + at),))
    result = Injected(lambda _: inner, injector).run(Call(4, "PICK_OUT", "TARGET"))
    assert result.outcome.value == "fail" and result.restored, result.message
    p1 = r.true_pose()
    assert math.hypot(p1.x - p0.x, p1.y - p0.y) < BASE_RESTORE, (p0, p1)
    assert abs(math.remainder(p1.yaw - p0.yaw, math.tau)) < BASE_RESTORE_YAW, (p0, p1)
    assert max(abs(a - b) for a, b in zip(r.arm_state().positions, arm0)) < JOINT_RESTORE
    assert max(abs(a - b) for a, b in zip(r.hand_state().positions, hand0)) < JOINT_RESTORE
    assert ground_truth(r)["holding"] is False


@pytest.mark.parametrize("at", [2.0, 5.0, 7.0, pytest.param(11.5, marks=pytest.mark.slow)])
def test_a_forced_fail_restores_the_base_and_the_joints(office: World, at: float) -> None:
    """Sim campaign seed 8, run 29: PICK_OUT forced to Fail 11.5 s in left the base 5.6 cm
    off its start (the arm pushing the book home while playing back shoves the unheld base),
    so ``near`` flipped. A forced Fail at any time (in the grip, the pull, after the base
    backed off, in the swing over the base) must leave the base within 5 cm / 3° and every
    joint within 1° of where they started (ground truth), or end in Give up."""
    _assert_forced_fail_restores(at_pregrasp(office, 0), at)


@pytest.mark.parametrize("at", [9.0, pytest.param(11.5, marks=pytest.mark.slow),
                                pytest.param(13.0, marks=pytest.mark.slow)])
def test_a_forced_fail_restores_under_the_nominal_fault_plan(office: World, at: float) -> None:
    """The same with the nominal robot (``WorldFaults()``: 1 % wheel slip, encoder noise; the
    scene's seed fixes the streams). Late Fails used to end in Give up: the reversal let the
    book push shove the base 5-8 cm, and the book still held, pushed end-on back along its
    board while the base drove forward, tipped over in the hand and came out lying on the
    wrist (blocking the closing move). The base is now held on odometry during the reversal,
    the held book carried a little higher over the base moves, and the book must end on its
    board."""
    scene = at_pregrasp(office, 0, faults=WorldFaults())
    before = shelf_state(scene.robot)
    _assert_forced_fail_restores(scene, at)
    # the book held at the Fail went back onto its board
    after = shelf_state(scene.robot)[office.target]
    b0 = before[office.target]
    assert math.hypot(after[0] - b0[0], after[1] - b0[1]) < SHELF_RESTORE, (b0, after)
