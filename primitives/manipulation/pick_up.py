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

Success: the book is held in the carry posture, the base where the squaring left it. Fail: no
book known, a lying book, the base not squared up, the grasp not made or lost, a keyframe out of
reach; before handing back the motion is played backwards (a held book goes back onto the desk
where it stood), then the base is driven back to where PICK_UP started. Only the Robot
interface is used.
"""

from __future__ import annotations

from collections.abc import Sequence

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
from primitives.robot import Robot
from primitives.world_map import Pose2D

__all__ = ["PICK_UP_MOTION", "PickUp"]

#: Tool point to spine at pre-grasp (m): where APPROACH leaves the hand for PICK_OUT.
STANDOFF = 0.077
SQUARE_S = 10.0  # at most this long to square up (and to drive back on a restore)

#: PICK_UP(TARGET): reach to the pre-grasp pose, then PICK_OUT's grasp and carry.
PICK_UP_MOTION: tuple[Keyframe, ...] = (
    Keyframe("reach", 2.4, hand=Hand.OPEN, frame=Frame.BOOK, tool=(STANDOFF, 0.0, 0.0)),
) + PICK_OUT_MOTION


class PickUp(PickOut):
    """PICK_UP(TARGET) on ``robot``: see the module docstring.

    Args:
        robot: the robot (interface only).
        book: where the map says the book stands on the desk (None: nothing to pick up).
        motion, dt, max_seconds: as for :class:`PickOut`.
    """

    def __init__(self, robot: Robot, book: SpineInWorld | None, *,
                 motion: Sequence[Keyframe] = PICK_UP_MOTION, dt: float = 0.02,
                 max_seconds: float = 60.0) -> None:
        self.desk_book = book
        super().__init__(robot, self._estimate, motion=motion, dt=dt, max_seconds=max_seconds)
        self._call: Call | None = None
        self._origin: Pose2D | None = None
        self._t_start = 0.0
        self._square_goal: Pose2D | None = None

    def _estimate(self) -> BookEstimate | None:
        if self.desk_book is None or not self.desk_book.standing:
            return None
        return spine_in_base(self.robot, self.desk_book)

    def start(self, call: Call) -> None:
        r = self.robot
        self._call = call
        self._t_start = r.time
        self._origin = r.odometry()
        self._player = None
        self.held = None
        self.keyframes_done = []
        self._message = ""
        b = self.desk_book
        self._square_goal = square_goal(b, self._origin) if b is not None else None

    def step(self) -> Status:
        b = self.desk_book
        if b is None:
            self._message = "no book on the desk in the map to pick up"
            return Status.FAIL
        if not b.standing:
            self._message = "the book lies on the desk: PICK_UP takes only a standing book"
            return Status.FAIL
        if self._player is None:  # squaring up, then PICK_OUT's start from there
            goal = self._square_goal
            assert goal is not None and self._call is not None
            if self.robot.time - self._t_start > SQUARE_S:
                self.robot.set_base_twist(0.0, 0.0, 0.0)
                self._message = "could not square the base up to the book"
                return Status.FAIL
            if square_tick(self.robot, goal, self.dt):
                super().start(self._call)
            return Status.RUNNING
        return super().step()

    def restore(self) -> None:
        """PICK_OUT's restore (the motion backwards), then the base back off the squaring."""
        if self._player is not None:
            super().restore()
        if self._origin is not None:
            drive_square(self.robot, self._origin, self.dt, SQUARE_S)

    def elapsed(self) -> float:
        return float(self.robot.time - self._t_start)
