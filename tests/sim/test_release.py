"""Carrying and RELEASE: a held book survives a 10 m carry at full speed, a slip is reported,
and the book is put down on the goal desk by the taught motion."""

from __future__ import annotations

import math

import numpy as np
import pytest

from primitives.base import Call
from primitives.manipulation.pick_out import PickOut
from primitives.manipulation.release import Release
from primitives.world_map import Pose2D
from sim.faults import BookPush, WorldFaults
from sim.ground_truth import ground_truth
from sim.world import World, desk_stand
from tests.sim.grasp_setup import at_pregrasp, book_in_hand, drive_to

CARRY_DRIFT = 0.01  # m: the book's centre in the hand frame may move less than this


def _picked(world: World, seed: int = 3, faults: WorldFaults | None = None
            ) -> tuple[PickOut, object]:
    scene = at_pregrasp(world, seed, faults=faults)
    pick = PickOut(scene.robot, scene.book)
    result = pick.run(Call(4, "PICK_OUT", "TARGET"))
    assert result.outcome.value == "ok", result.message
    assert ground_truth(scene.robot)["holding"] is True
    return pick, scene


@pytest.mark.slow  # (a 10 m carry at full speed: the slow tier)
def test_a_held_book_survives_a_10_m_carry_at_full_speed(office: World) -> None:
    pick, scene = _picked(office)
    r = scene.robot
    monitor = pick.grasp_monitor
    start_pos, _ = book_in_hand(r, scene.body)
    worst = [0.0]
    held = [True]

    def watch() -> None:
        pos, _ = book_in_hand(r, scene.body)
        worst[0] = max(worst[0], float(np.linalg.norm(pos - start_pos)))
        held[0] = held[0] and monitor.check().held

    here = r.true_pose()
    far = Pose2D(here.x - 1.9, here.y, here.yaw)
    driven = 0.0
    while driven < 10.0:  # back and forth along the free lane in front of shelf_b
        driven += drive_to(r, far, tick=watch)
        driven += drive_to(r, here, tick=watch)
    assert driven >= 10.0
    assert held[0], monitor.last
    print(f"carry: {driven:.1f} m driven, the book moved {worst[0] * 1000:.1f} mm in the hand")
    assert worst[0] < CARRY_DRIFT, f"the book moved {worst[0] * 100:.2f} cm in the hand"
    assert ground_truth(r)["holding"] is True


def test_a_push_that_tears_the_book_out_is_reported(office: World) -> None:
    # A hard shove on the held book a little after the pick is done (about 13.5 s in).
    faults = WorldFaults.ideal()
    faults = WorldFaults(slip=faults.slip, noise=faults.noise,
                       pushes=(BookPush(at=15.0, duration=0.3, force=(0.0, 0.0, -60.0)),))
    pick, scene = _picked(office, faults=faults)
    r = scene.robot
    monitor = pick.grasp_monitor
    lost_at = None
    while r.time < 17.0:
        r.step(0.02)
        if lost_at is None and not monitor.check().held:
            lost_at = r.time
    assert ground_truth(r)["holding"] is False  # it really fell
    assert lost_at is not None and lost_at < 15.5, "the drop went unnoticed"


@pytest.mark.slow
def test_release_puts_the_book_on_the_desk(office: World) -> None:
    pick, scene = _picked(office)
    r = scene.robot
    stand = desk_stand(office.desk)
    here = r.true_pose()
    for p in (Pose2D(here.x - 0.4, here.y, here.yaw), Pose2D(5.2, 2.2, -math.pi / 2), stand):
        drive_to(r, p, speed=0.4)
    r.reset_odometry(r.true_pose())
    assert ground_truth(r)["at"] == "goal" and ground_truth(r)["holding"] is True
    release = Release(r, lambda: pick.held, monitor=pick.grasp_monitor)
    result = release.run(Call(6, "RELEASE", "TARGET"))
    gt = ground_truth(r)
    assert result.outcome.value == "ok", (result.message, release.keyframes_done)
    assert gt["on_desk"] is True and gt["holding"] is False and gt["arm_stowed"] is True
    r.step(2.0)
    assert ground_truth(r)["on_desk"] is True  # it stays there


def test_release_without_a_desk_fails_and_keeps_the_book(office: World) -> None:
    pick, scene = _picked(office)
    r = scene.robot
    here = r.true_pose()
    drive_to(r, Pose2D(here.x - 0.8, here.y, here.yaw), speed=0.4)  # open floor ahead
    q0 = r.arm_state().positions
    # Taught for a 30 cm "desk": in the open there is nothing under the hand, the lowering
    # never lands, and the book must stay in the hand.
    release = Release(r, pick.held, monitor=pick.grasp_monitor, desk_height=0.30)
    result = release.run(Call(6, "RELEASE", "TARGET"))
    assert result.outcome.value == "fail" and result.restored, result.message
    assert "never took" in result.message or "out of reach" in result.message
    assert ground_truth(r)["holding"] is True
    assert max(abs(a - b) for a, b in zip(r.arm_state().positions, q0)) < 0.05
