"""RELEASE(TARGET): put the carried book down on the goal desk and take the hand away.

At the desk's stand pose RELEASE plays back the taught motion
:data:`~primitives.manipulation.motions.RELEASE_MOTION`: from the carry posture swing the book
upright ahead of the hand, reach over the desk, lower it until the desk takes its weight (the
lift's effort falls: a guarded move, so a desk higher or lower than taught is found by touch),
open the fingers, back out and up, fold the arm.

A retry does not trust the book's place in the hand: a lowering that went down to the bottom of
its band without feeling anything is remembered (the hand's height there and where the base
stood), and a later lowering from the same stand that "lands" with the hand no lower than that
can only have met the surface because the book has slid down in the grasp since (the grasp is
by friction; every swing up and back lets it creep). The surface's height is then unknown and
RELEASE fails rather than let go (issue 16: a desk 4 cm low was "found" on the second retry,
the book having slid 28 mm down in the hand).

Success: the lowering stopped on contact, and afterwards no finger touches anything and the
arm reached its stowed posture (all judged from the interface). Fail: the book was not held to
begin with, the desk was never felt (nothing to put the book on), or the hand is still touching
after backing out; before handing back the motion is played backwards, so a book not yet let go
is carried again in the carry posture. Only the :class:`~primitives.robot.Robot` interface is
used.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace

from primitives.arm_kinematics import tool_pose
from primitives.base import ActionPrimitive, Call, Status
from primitives.manipulation.grasp_monitor import GraspMonitor
from primitives.manipulation.keyframe_tick import tick_motion
from primitives.manipulation.motion_player import (
    BookEstimate,
    MotionPlayer,
    PlannedSegment,
    Step,
    TickResult,
)
from primitives.manipulation.motions import (
    LAND_BAND,
    LET_GO_BAND,
    Expect,
    Hand,
    Keyframe,
    release_motion,
)
from primitives.robot import Robot
from spec.expr import Value

__all__ = ["DEFAULT_DESK_HEIGHT", "Release"]

DEFAULT_DESK_HEIGHT = 0.74  # m: the office's goal desk, where the motion was taught
STOW_TOLERANCE = 0.1  # rad (m for the lift) between the arm and its stowed posture
SETTLE_S = 0.4

#: A Fail's restore after the hand let go: a fresh guarded close and squeeze at the grip (the
#: fingers' old targets do not hold a book that settled a few millimetres away).
RETAKE = Keyframe("retake", 1.0, hand=Hand.CLOSE, expect=Expect.GRASPED)
#: A landing felt with the hand less than this (m) below where an earlier lowering from the
#: same stand found nothing means the book slid in the hand (the lift's own sag is < 1 mm).
SLIP_MARGIN = 0.003
SAME_STAND = (0.03, math.radians(3.0))  # m, rad: the base has not moved since the probe


class Release(ActionPrimitive):
    """RELEASE(TARGET) on ``robot``; see the module docstring.

    Args:
        robot: the robot (interface only).
        book: the held book (PICK_OUT's :attr:`~primitives.manipulation.pick_out.PickOut.held`,
            or a callable returning it at start): its height and where it is gripped.
        monitor: the grasp monitor engaged by PICK_OUT, to check the book is still held
            before putting it down (a fresh one is engaged if not given).
        desk_height: the height of the surface (m) the motion was taught for.
        motion, dt, max_seconds: the keyframes, control period and time limit.
        require_landing: True (RELEASE): the hand opens only once a surface bears the book,
            and no surface within the band is a Fail. False (the ``let_go`` put-down a safe
            give-up routes to): the hand opens at the bottom of the lowering whether or not a
            surface took the weight, so the book is out of the hand wherever the robot stands
            (it may drop as far as the floor).
        band: how far below ``desk_height`` the lowering goes looking for the surface (m; by
            default :data:`~primitives.manipulation.motions.LAND_BAND` when a landing is
            required, :data:`~primitives.manipulation.motions.LET_GO_BAND` when not); ignored
            when ``motion`` is given.
    """

    def __init__(self, robot: Robot,
                 book: BookEstimate | Callable[[], BookEstimate | None] | None, *,
                 monitor: GraspMonitor | None = None,
                 desk_height: float = DEFAULT_DESK_HEIGHT,
                 motion: Sequence[Keyframe] | None = None, dt: float = 0.02,
                 max_seconds: float = 60.0, require_landing: bool = True,
                 band: float | None = None) -> None:
        self.robot = robot
        self.require_landing = require_landing
        self._source = book
        self.grasp_monitor = monitor if monitor is not None else GraspMonitor(robot)
        self.desk_height = desk_height
        if band is None:
            band = LAND_BAND if require_landing else LET_GO_BAND
        self.band = band
        self.motion = tuple(motion) if motion is not None else release_motion(band)
        self.dt = dt
        self.max_seconds = max_seconds
        self.book: BookEstimate | None = None
        self.placed = False
        self._grip_lost = False
        self._player: MotionPlayer | None = None
        self._message = ""
        self._t0 = 0.0
        self._start_arm: tuple[float, ...] = ()
        self._start_hand: tuple[float, ...] = ()
        self.keyframes_done: list[str] = []
        #: The lowest hand height (m) a lowering reached without a landing, and the odometry
        #: pose it was made from (kept across retries; cleared by a success).
        self.clear_probe: tuple[float, float, float, float] | None = None

    def start(self, call: Call) -> None:
        r = self.robot
        self._t0 = r.time
        self._message = ""
        self.placed = False
        self._grip_lost = False
        self.keyframes_done = []
        src = self._source
        self.book = src() if callable(src) else src
        self._start_arm = tuple(r.arm_state().positions)
        self._start_hand = tuple(r.hand_state().positions)
        self._player = MotionPlayer(r, book=self.book, surface_height=self.desk_height,
                                    dt=self.dt)
        self._player.load(self.motion)
        if not self.grasp_monitor.engaged:
            self.grasp_monitor.engage()

    def step(self) -> Status:
        player = self._player
        if player is None or self.book is None:
            self._message = "no book to release: nothing is known to be held"
            return Status.FAIL
        if not self.keyframes_done and player.current is None:
            report = self.grasp_monitor.check() if self.grasp_monitor.engaged else None
            if report is None or not report.held:
                self._message = "no book in the hand to put down"
                return Status.FAIL
        tick = tick_motion(player, self.robot.time - self._t0, self.max_seconds, "releasing")
        if tick.status is not None:
            self._message = tick.message or self._message
            return tick.status
        seg = tick.segment
        assert seg is not None
        kf = seg.keyframe
        self.keyframes_done.append(kf.name)
        if kf.guarded:
            hand_z = float(tool_pose(self.robot.description,
                                     self.robot.arm_state().positions).p[2])
            probe = self._probe_here()
            if not seg.landed and self.require_landing:
                odo = self.robot.odometry()
                lowest = hand_z if probe is None else min(hand_z, probe)
                self.clear_probe = (odo.x, odo.y, odo.yaw, lowest)
                self._message = (f"{kf.name}: the desk never took the book's weight "
                                 f"(no surface within {self.band * 100:.1f} cm below the "
                                 f"taught height)")
                return Status.FAIL
            if self.require_landing and probe is not None and hand_z > probe - SLIP_MARGIN:
                self._message = (
                    f"{kf.name}: a surface took the book with the hand "
                    f"{(hand_z - probe) * 1000:.0f} mm above where an earlier lowering here "
                    f"felt nothing: the book has slid in the hand, the surface's height is "
                    f"not known")
                return Status.FAIL
            self.grasp_monitor.disengage()
            self.placed = True
        if kf.expect is Expect.HELD:
            report = self.grasp_monitor.check() if self.grasp_monitor.engaged else None
            if report is None or not report.held:
                why = report.reason if report is not None else "no grasp"
                self._message = f"book lost during {kf.name}: {why}"
                return Status.FAIL
        elif kf.expect is Expect.CLEAR and any(self.robot.hand_state().finger_contacts):
            self._message = f"the hand still touches something after {kf.name}"
            return Status.FAIL
        if tick.done:
            stowed = self.robot.description.arm_stowed
            q = self.robot.arm_state().positions
            if max(abs(a - b) for a, b in zip(q, stowed)) > STOW_TOLERANCE:
                self._message = "the arm did not reach its stowed posture"
                return Status.FAIL
            self._message = ("book put down on the desk, hand clear" if self.require_landing
                             else "book let go of, hand clear")
            self.clear_probe = None
            return Status.SUCCESS
        return Status.RUNNING

    def _probe_here(self) -> float | None:
        """The clear probe's hand height when the base still stands where it was made."""
        probe = self.clear_probe
        if probe is None:
            return None
        odo = self.robot.odometry()
        moved = math.hypot(odo.x - probe[0], odo.y - probe[1])
        turned = abs(math.remainder(odo.yaw - probe[2], math.tau))
        if moved > SAME_STAND[0] or turned > SAME_STAND[1]:
            self.clear_probe = None
            return None
        return probe[3]

    def monitor(self) -> Status:
        gm = self.grasp_monitor
        if gm.engaged and not self.placed:
            report = gm.check()
            if not report.held:
                self._message = f"lost the book on the way to the desk: {report.reason}"
                self._grip_lost = True
                return Status.FAIL
        return Status.RUNNING

    def restore(self) -> Status | None:
        """The motion backwards. If the hand had already opened on the desk, it goes back as
        far as the grip, takes the book again with a fresh guarded close (:data:`RETAKE`) and
        plays the rest of the way back holding the fingers where that close left them: closing
        them back to their old targets on a book that settled a few millimetres away does not
        hold it (the 50-run campaign, run 47; the same defect PLACE's restore fixes)."""
        player = self._player
        if player is None:
            return None
        player.abort()
        steps = player.reversal()
        if self.placed:
            cut = next((i for i, st in enumerate(steps)
                        if isinstance(st, PlannedSegment) and st.keyframe.name == "undo_open"),
                       None)
            if cut is not None:
                self._play(player, steps[:cut])
                again = MotionPlayer(self.robot, book=self.book,
                                     surface_height=self.desk_height, dt=self.dt)
                self._play(again, (RETAKE,))
                grip = again.hand_target
                rest: list[Step] = [replace(st, hand_before=grip, hand_after=grip)
                                    if isinstance(st, PlannedSegment) else st
                                    for st in steps[cut + 1:]]
                player, steps = again, rest
        self._play(player, steps)
        self.robot.set_arm_targets(self._start_arm)
        self.robot.step(SETTLE_S)
        if self.placed:  # the book was put down and taken again on the way back
            self.grasp_monitor.engage()
        self.placed = False
        # A Fail promises the start state, the book in the hand: when the hand does not feel
        # it after the way back (it slid out, or the retake missed), the run ends in Give up.
        if self._grip_lost:  # a grasp felt slipping is not one to carry on with
            self._message = (f"{self._message}; the grasp was felt slipping, so the book is "
                             f"not known to be held firmly: giving up where the robot stands")
            return Status.GIVEUP
        report = self.grasp_monitor.check() if self.grasp_monitor.engaged else None
        if report is not None and not report.held:
            self._message = (f"{self._message}; after the way back the hand does not hold the "
                             f"book ({report.reason}): giving up")
            return Status.GIVEUP
        return None

    def _play(self, player: MotionPlayer, steps: Sequence[Step]) -> None:
        player.load(steps)
        for _ in range(int(self.max_seconds / self.dt)):
            if player.tick() in (TickResult.DONE, TickResult.PLAN_FAILED):
                break
        player.stop()

    def learned(self) -> Mapping[str, Value]:
        return {}

    def feedback(self) -> str:
        return self._message

    def elapsed(self) -> float:
        return float(self.robot.time - self._t0)
