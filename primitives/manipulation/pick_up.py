"""PICK_UP(TARGET): take a book that stands on the desk, held by contact and friction.

From the desk's stand pose PICK_UP first squares the base up to the book
(:mod:`primitives.manipulation.base_square`: the arm has no wrist yaw, so a hand square to the
spine needs the base on the spine's normal — a short drive on odometry, as APPROACH does at a
shelf), then reaches the hand to the pre-grasp pose in front of the spine and takes the book
exactly as PICK_OUT takes one from its board (:data:`PICK_UP_MOTION` is one ``reach``
keyframe followed by :data:`~primitives.manipulation.motions.PICK_OUT_MOTION`: pre-shape, slide
the fingers in beside the book, close until every finger touches and squeeze, raise it off the
desk, pull it back, swing it over the base into the carry posture). The grasp is checked on the
hand's own sensors throughout, as in PICK_OUT, whose implementation this is
(:class:`~primitives.manipulation.pick_out.PickOut` with another motion and book source).

Where the book is comes from the map: a :class:`~primitives.manipulation.base_square.SpineInWorld`
(what the world map says stands on the desk), turned into the base frame by the robot's own
odometry. A book that *lies* on the desk is not taken (the hand pinches across a book's
thickness, which lying is vertical): PICK_UP fails at once and says so.

Which book stands there is checked, not believed: given a
:class:`~primitives.manipulation.spine_check.SpineCheck` (the catalogue spine of the book
asked for), PICK_UP first squares up ``back_off_m`` farther out, brings the hand camera to
APPROACH's viewing distance in front of the spine, matches one frame against the template, and
only then folds the arm back, drives in to the grasp's pose and takes the book. Another book
there (the map out of date), or the right one farther across than the map could be wrong by,
is a Fail before anything is touched. The grasp's pose is squared up to where the spine was
*seen*: on odometry alone the base stood up to 3 cm across the spine in campaigns (wheel slip
since the last landmark), and a grasp 3 cm across misses.

Success: the book is held in the carry posture, the base where the squaring left it. Fail: no
book known, a lying book, the base not squared up, the spine not the one asked for, the grasp
not made or lost, a keyframe out of reach; before handing back the motion is played backwards
(a held book goes back onto the desk where it stood), the arm is brought back to where it
started, then the base is driven back to where PICK_UP started. Only the Robot interface is
used.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

from primitives.base import Call, Status
from primitives.manipulation.base_square import (
    SpineInWorld,
    drive_square,
    spine_in_base,
    square_goal,
    square_tick,
)
from primitives.manipulation.motion_player import BookEstimate
from primitives.manipulation.motions import PICK_OUT_MOTION, Frame, Hand, Keyframe
from primitives.manipulation.pick_out import PickOut
from primitives.manipulation.spine_check import SpineCheck, SpineSeen, look_at_spine, view_joints
from primitives.perception.arm_sweep import ArmMove
from primitives.perception.search import return_arm
from primitives.robot import Robot
from primitives.world_map import Pose2D

__all__ = ["PICK_UP_MOTION", "PickUp"]

#: Tool point to spine at pre-grasp (m): where APPROACH leaves the hand for PICK_OUT.
STANDOFF = 0.077
SQUARE_S = 10.0  # at most this long to square up (and to drive back on a restore)
ARM_TOLERANCE = math.radians(0.3)  # the look's arm moves end this close to their goal

#: PICK_UP(TARGET): reach to the pre-grasp pose, then PICK_OUT's grasp and carry.
PICK_UP_MOTION: tuple[Keyframe, ...] = (
    Keyframe("reach", 2.4, hand=Hand.OPEN, frame=Frame.BOOK, tool=(STANDOFF, 0.0, 0.0)),
) + PICK_OUT_MOTION


class PickUp(PickOut):
    """PICK_UP(TARGET) on ``robot``: see the module docstring.

    Args:
        robot: the robot (interface only).
        book: where the map says the book stands on the desk (None: nothing to pick up).
        check: what the book asked for looks like; None takes whatever stands there unseen.
        motion, dt, max_seconds: as for :class:`PickOut`.

    After a look :attr:`seen` is its verdict.
    """

    def __init__(self, robot: Robot, book: SpineInWorld | None, *,
                 check: SpineCheck | None = None,
                 motion: Sequence[Keyframe] = PICK_UP_MOTION, dt: float = 0.02,
                 max_seconds: float = 60.0) -> None:
        self.desk_book = book
        self.check = check
        self._matcher = check.make_matcher() if check is not None else None
        self.seen: SpineSeen | None = None
        self._phase = "square"
        self._arm_move: ArmMove | None = None
        self._arm0: tuple[float, ...] = ()
        self._wait = 0
        self._square_t0 = 0.0
        self._look_goal: Pose2D | None = None
        self._seen_book: SpineInWorld | None = None
        super().__init__(robot, self._estimate, motion=motion, dt=dt, max_seconds=max_seconds)
        self._call: Call | None = None
        self._origin: Pose2D | None = None
        self._t_start = 0.0
        self._square_goal: Pose2D | None = None

    def _estimate(self) -> BookEstimate | None:
        b = self._book()
        if b is None or not b.standing:
            return None
        return spine_in_base(self.robot, b)

    def _book(self) -> SpineInWorld | None:
        """The book to take: where the look saw it, else where the map has it."""
        return self._seen_book if self._seen_book is not None else self.desk_book

    def start(self, call: Call) -> None:
        r = self.robot
        self._call = call
        self._t_start = r.time
        self._origin = r.odometry()
        self._player = None
        self.held = None
        self.keyframes_done = []
        self._message = ""
        self.seen = None
        self._phase = "square"
        self._arm_move = None
        self._arm0 = tuple(r.arm_state().positions)
        self._wait = 0
        self._square_t0 = r.time
        b = self.desk_book
        self._square_goal = square_goal(b, self._origin) if b is not None else None
        self._look_goal = None
        self._seen_book = None
        if self._square_goal is not None and b is not None and self.check is not None:
            g, back = self._square_goal, self.check.back_off_m
            self._look_goal = Pose2D(g.x + math.cos(b.normal_yaw) * back,
                                     g.y + math.sin(b.normal_yaw) * back, g.yaw)
            self._phase = "square_look"

    def step(self) -> Status:
        b = self.desk_book
        if b is None:
            self._message = "no book on the desk in the map to pick up"
            return Status.FAIL
        if not b.standing:
            self._message = "the book lies on the desk: PICK_UP takes only a standing book"
            return Status.FAIL
        if self._phase in ("square_look", "square"):  # the look's pose, then the grasp's
            goal = self._look_goal if self._phase == "square_look" else self._square_goal
            assert goal is not None
            if self.robot.time - self._square_t0 > SQUARE_S:
                self.robot.set_base_twist(0.0, 0.0, 0.0)
                self._message = "could not square the base up to the book"
                return Status.FAIL
            if square_tick(self.robot, goal, self.dt):
                return self._to_look() if self._phase == "square_look" else self._grasp()
            return Status.RUNNING
        if self._phase in ("view", "back"):
            assert self._arm_move is not None
            if not self._arm_move.tick(self.dt):
                return Status.RUNNING
            if self._phase == "back":  # then in to the grasp's pose
                self._phase, self._square_t0 = "square", self.robot.time
                return Status.RUNNING
            self._phase, self._wait = "look", 0
            return Status.RUNNING
        if self._phase == "look":
            return self._look()
        return super().step()

    def _to_look(self) -> Status:
        b = self.desk_book
        assert b is not None and self.check is not None
        goal = view_joints(self.robot, spine_in_base(self.robot, b), self.check.view_distance_m)
        if goal is None:
            self._message = "the pose to look at the spine from is out of the arm's reach"
            return Status.FAIL
        self._arm_move = ArmMove(self.robot, goal, tol=ARM_TOLERANCE)
        self._phase = "view"
        return Status.RUNNING

    def _look(self) -> Status:
        b, check, matcher = self.desk_book, self.check, self._matcher
        assert b is not None and check is not None and matcher is not None
        seen = look_at_spine(self.robot, spine_in_base(self.robot, b), matcher, check)
        if seen is None:
            self._wait += 1
            if self._wait > check.frame_wait_ticks:
                self._message = "the hand camera delivers no frames"
                return Status.FAIL
            self.robot.step(self.dt)
            return Status.RUNNING
        self.seen = seen
        if not seen.matched:
            self._message = seen.message
            return Status.FAIL
        self._seen_book = _moved_across(b, self.robot.odometry(), seen.lateral_m or 0.0)
        assert self._origin is not None
        self._square_goal = square_goal(self._seen_book, self._origin)
        self._arm_move = ArmMove(self.robot, self._arm0, tol=ARM_TOLERANCE)
        self._phase = "back"
        return Status.RUNNING

    def _grasp(self) -> Status:
        assert self._call is not None
        self._phase = "grasp"
        super().start(self._call)
        return Status.RUNNING

    def feedback(self) -> str:
        if self._phase in ("view", "look", "back"):
            return self._message or f"PICK_UP: looking at the spine ({self._phase})"
        return super().feedback()

    def restore(self) -> Status | None:
        """PICK_OUT's restore (the motion backwards), the arm back from a look, then the base
        back off the squaring. PICK_OUT's Give up (the way back failed) stops where the robot
        stands."""
        verdict: Status | None = None
        if self._player is not None:
            verdict = super().restore()
            if verdict is Status.GIVEUP:
                return verdict
        elif self._phase in ("view", "look", "back"):
            return_arm(self.robot, self._arm0, self.dt, ARM_TOLERANCE)
        if self._origin is not None:
            drive_square(self.robot, self._origin, self.dt, SQUARE_S)
        return verdict

    def elapsed(self) -> float:
        return float(self.robot.time - self._t_start)


def _moved_across(book: SpineInWorld, odo: Pose2D, lateral: float) -> SpineInWorld:
    """``book`` moved ``lateral`` m across its normal, as the look measured it from ``odo``
    (the base frame's ``along``, :class:`~primitives.perception.shelf_frame.ShelfFace`): the
    base squares up to where the spine was seen, not to where the map or odometry put it."""
    n_b = book.normal_yaw - odo.yaw
    ax, ay = math.sin(n_b), -math.cos(n_b)  # along, base frame
    c, s = math.cos(odo.yaw), math.sin(odo.yaw)
    dx, dy = lateral * (c * ax - s * ay), lateral * (s * ax + c * ay)
    return replace(book, spine=(book.spine[0] + dx, book.spine[1] + dy, book.spine[2]))
