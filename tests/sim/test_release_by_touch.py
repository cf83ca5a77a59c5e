"""RELEASE by touch (issue 16): the hand opens only once the desk bears the book, felt on the
wrist force-torque sensor; a desk lower than the taught height is not found, and RELEASE fails
with the book still in the hand and the arm back where it started.

Ground truth is the book's lowest corner above the desk top at the moment the open targets are
sent (a watcher on the robot; the primitive cannot tell it from the robot).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import pytest

from aprim.sim_run import run_in_sim
from planner.executor import RunStatus
from primitives.base import Call
from primitives.manipulation import motion_player
from primitives.manipulation.landing import GRAVITY, LandingDetector, vertical_load
from primitives.manipulation.motion_player import BookEstimate
from primitives.manipulation.pick_out import PickOut
from primitives.manipulation.release import Release
from primitives.world_map import Pose2D
from sim.faults import WorldFaults
from sim.ground_truth import ground_truth
from sim.mujoco_robot import MujocoRobot
from sim.robot_proxy import RobotProxy
from sim.world import World, desk_stand
from spec.bundled import resolve_mission_path
from spec.loader import load_mission
from tests.sim.grasp_setup import at_pregrasp, drive_to

RELEASE_HEIGHT = 0.005  # m: the bar, book bottom above the surface when the hand opens
ARM_BACK = 0.05  # rad (m for the lift): a Fail's restore puts the arm back this close


class OpenWatcher(RobotProxy):
    """Records the target book's height above the desk each time the hand is told to open."""

    def __init__(self, robot: MujocoRobot) -> None:
        super().__init__(robot)
        self.opened_at: list[float] = []

    def set_hand_targets(self, positions: Sequence[float]) -> None:
        if tuple(positions) == tuple(self.description.hand_open):
            self.opened_at.append(book_above_desk(self.robot))
        super().set_hand_targets(positions)


def book_above_desk(robot: MujocoRobot) -> float:
    """The target's lowest corner above the desk top (m), from the simulator."""
    w, d = robot.world, robot.data
    body = robot.book_body(w.target)
    b = w.book(w.target)
    rot = np.array(d.xmat[body]).reshape(3, 3)
    half = np.array([b.depth / 2, b.thickness / 2, b.height / 2])
    return float(d.xpos[body][2] - np.abs(rot[2]) @ half - w.desk.height)


def _at_desk(world: World, faults: WorldFaults) -> tuple[MujocoRobot, PickOut]:
    scene = at_pregrasp(world, 3, faults=faults)
    r = scene.robot
    pick = PickOut(r, scene.book)
    result = pick.run(Call(4, "PICK_OUT", "TARGET"))
    assert result.outcome.value == "ok", result.message
    here = r.true_pose()
    for p in (Pose2D(here.x - 0.4, here.y, here.yaw), Pose2D(5.2, 2.2, -math.pi / 2),
              desk_stand(world.desk)):
        drive_to(r, p, speed=0.4)
    r.reset_odometry(r.true_pose())
    assert ground_truth(r)["holding"] is True
    return r, pick


def _lowered(world: World, by: float) -> World:
    return replace(world, desk=replace(world.desk, height=world.desk.height - by))


def _held(pick: PickOut) -> BookEstimate:
    assert pick.held is not None
    return pick.held


@pytest.mark.slow
def test_the_nominal_desk_is_felt_and_the_book_is_let_go_on_it(office: World) -> None:
    r, pick = _at_desk(office, WorldFaults())
    io = OpenWatcher(r)
    release = Release(io, _held(pick), monitor=pick.grasp_monitor)
    result = release.run(Call(6, "RELEASE", "TARGET"))
    assert result.outcome.value == "ok", (result.message, release.keyframes_done)
    assert io.opened_at, "the hand never opened"
    print(f"nominal desk: the hand opened with the book {io.opened_at[0] * 1000:.1f} mm up")
    assert io.opened_at[0] <= RELEASE_HEIGHT
    gt = ground_truth(r)
    assert gt["on_desk"] is True and gt["holding"] is False and gt["arm_stowed"] is True


@pytest.mark.slow
@pytest.mark.parametrize("lower_by", [0.04, 0.10])
def test_a_lower_desk_is_not_found_and_the_book_stays_in_the_hand(office: World,
                                                                  lower_by: float) -> None:
    world = _lowered(office, lower_by)
    r, pick = _at_desk(world, WorldFaults())
    io = OpenWatcher(r)
    q0 = r.arm_state().positions
    release = Release(io, _held(pick), monitor=pick.grasp_monitor)  # taught at 0.74 m
    result = release.run(Call(6, "RELEASE", "TARGET"))
    assert result.outcome.value == "fail" and result.restored, result.message
    assert "never took" in result.message
    assert io.opened_at == [], f"the hand opened {io.opened_at[0] * 1000:.0f} mm up"
    assert ground_truth(r)["holding"] is True
    assert max(abs(a - b) for a, b in zip(r.arm_state().positions, q0)) < ARM_BACK


class WobbleDetector(LandingDetector):
    """The planted bug: a landing 'felt' on any wobble of the wrist reading, either way, as the
    old lift-effort guard felt one on the lift's damping. (A drop-only threshold is not enough
    to plant it: since the tip-up ends 20 cm up, the wrist load during this lowering stays
    0.2-0.7 N above its tare all the way down, measured, so a tiny drop never comes.)"""

    def update(self) -> bool:
        tared = self.tare is not None
        super().update()
        if tared and abs(self.taken) >= NOISE_FELT:
            self.landed = True
        return self.landed


NOISE_FELT = 0.01  # N: far below the wrist sensor's noise, so the first reading "lands"


@pytest.mark.slow
def test_control_a_detector_that_fires_on_noise_drops_the_book_high(
        office: World, monkeypatch: pytest.MonkeyPatch) -> None:
    """The same measurement must catch the book let go in the air by a detector that fires on
    noise (the guard is what keeps the book in the hand over a lower desk)."""
    world = _lowered(office, 0.04)
    r, pick = _at_desk(world, WorldFaults())
    io = OpenWatcher(r)
    release = Release(io, _held(pick), monitor=pick.grasp_monitor)
    monkeypatch.setattr(motion_player, "LandingDetector", WobbleDetector)
    release.run(Call(6, "RELEASE", "TARGET"))
    assert io.opened_at and io.opened_at[0] > RELEASE_HEIGHT, io.opened_at


def test_the_wrist_sensor_weighs_the_empty_hand(ideal_robot: MujocoRobot) -> None:
    r = ideal_robot
    r.step(0.5)
    load = vertical_load(r)
    want = r.description.hand_mass * GRAVITY
    assert abs(load - want) < 0.05 * want, (load, want)


def _unwrap(robot: object) -> MujocoRobot:
    while not isinstance(robot, MujocoRobot):
        robot = robot.robot
    return robot


@pytest.mark.slow
@pytest.mark.parametrize("lower_by", [0.04, 0.10])
def test_the_mission_with_a_lower_desk_never_lets_go_high_and_gives_up(
        office: World, lower_by: float, monkeypatch: pytest.MonkeyPatch) -> None:
    """The whole book mission: RELEASE(TARGET) never feels the desk and fails (restored, the book
    still held) until its budget is spent; the table's safe give-up then puts the book down
    where the robot stands (row 11, RELEASE(HERE), the binding's ``let_go``, whose lowering
    goes deep enough to find this desk) and gives up with the hand empty; the run is a path of
    the proved model (conformance reads ``holding`` from the world after every step).

    The regression (issue 16): the book slides down in the grasp on every swing up and back
    (28 mm over two retries at the 4 cm lower desk), and the second retry "found" the desk
    and reported the book put down; a landing felt with the hand no lower than an earlier
    empty lowering from the same stand is now a Fail."""
    opened: list[float] = []
    set_hand = MujocoRobot.set_hand_targets

    def watch(self: MujocoRobot, positions: Sequence[float]) -> None:
        if tuple(positions) == tuple(self.description.hand_open) and \
                ground_truth(self)["fingers_on_target"]:
            opened.append(book_above_desk(_unwrap(self)))
        set_hand(self, positions)

    monkeypatch.setattr(MujocoRobot, "set_hand_targets", watch)
    mission = load_mission(resolve_mission_path("book_fetch"))
    run = run_in_sim(mission, _lowered(office, lower_by), seed=0, record_every=None)
    assert run.result.status is RunStatus.GIVEUP, run.result.reason
    assert run.conformance.ok, run.conformance.summary()
    releases = [m for m in run.measures if m.primitive == "RELEASE"]
    at_desk = [m for m in releases if m.param == "TARGET"]
    assert len(at_desk) == 3 and all(m.outcome == "fail" for m in at_desk), releases
    assert all(m.restored is True for m in at_desk), at_desk
    assert all("never took" in m.message or "slid in the hand" in m.message
               for m in at_desk), at_desk
    (let_go,) = [m for m in releases if m.param == "HERE"]
    assert let_go.outcome == "ok", let_go  # and conformance read `not holding` from the world
    assert opened and max(opened) <= RELEASE_HEIGHT, opened  # set down, never dropped
