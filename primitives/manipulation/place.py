"""PLACE(TARGET): put the carried book back into a gap on a shelf board and take the hand away.

PLACE is PICK_OUT's pull-out played forward in mirror, as a taught motion of its own
(:data:`PLACE_MOTION`): from the carry posture, standing square in front of the gap, back the
base off, swing the book upright ahead of the hand, line it up with the gap a little above the
board, drive the base in (the book's far end enters the gap), push it home with the arm, lower it
until the board bears it — *felt* by the wrist force-torque sensor's landing detector
(:mod:`primitives.manipulation.landing`): the hand opens only then — open the fingers to their
straight pre-shape (they stand in the gaps beside the book), withdraw the hand, fold the arm.

Where the gap is comes from the caller as a :class:`~primitives.manipulation.motion_player.BookEstimate`
of the spine *as it will stand* (base frame, at the pose PLACE starts from): the design is that
the gap is found before PLACE runs (from the map's board height and the slot the book was taken
from, or by APPROACH on the neighbours' spines); PLACE itself only feels for the board.

Success: the board was felt, the hand opened, no finger touches anything after the withdrawal
and the arm reached its stowed posture. Fail: no book held to begin with, the board was never
felt (no surface within :data:`~primitives.manipulation.motions.LAND_BAND` below where the book
should stand), the book was lost on the way, or the hand still touches after withdrawing.
Before handing back the motion is played backwards, so a book not let go is carried again in
the carry posture and the base stands where it started (a book already let go is taken again
on the way back); when the hand does not hold the book after that, the restore says Give up
(a Fail promises the book in the hand). Only the :class:`~primitives.robot.Robot` interface is used.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence

from primitives.base import ActionPrimitive, Call, Status
from primitives.manipulation.base_square import (
    SpineInWorld,
    drive_square,
    spine_in_base,
    square_goal,
    square_tick,
)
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
    PICK_OUT_MOTION,
    PULL_RETURN,
    Expect,
    Frame,
    Hand,
    Keyframe,
)
from primitives.robot import Robot
from primitives.world_map import Pose2D
from spec.expr import Value

__all__ = ["PLACE_MOTION", "RETAKE_MOTION", "GapSource", "Place", "PlaceInGap"]

GapSource = BookEstimate | Callable[[], BookEstimate | None] | None

STOW_TOLERANCE = 0.1  # rad (m for the lift) between the arm and its stowed posture
SETTLE_S = 0.4
#: The book is carried in this much above where it will stand (m): a book end that sags onto
#: the board while pushed catches and tips the book over in the hand (PICK_OUT's restore
#: carries it higher for the same reason). Measured: after the carry the book hangs about
#: 12 mm lower in the hand than where PICK_OUT gripped it, so the book enters ~2 cm up.
ENTRY_LIFT = 0.03
_PULL = 0.14  # PICK_OUT's arm share of the pull, undone by the arm here
WITHDRAW = 0.10  # m in front of the spine the hand backs out to
SQUARE_S = 10.0  # PlaceInGap: at most this long to square up (and to drive back on a restore)

#: PLACE(TARGET) from the carry posture, standing in front of the gap (see the module docstring).
#: The book-frame keyframes are planned in the base frame PLACE starts from, so ``line_up``
#: (taken with the base backed off) is the pose PICK_OUT's pull left the book in, relative to
#: the slot; driving back in brings it to the start of the push.
PLACE_MOTION: tuple[Keyframe, ...] = (
    Keyframe("back_off", 1.6, base_back=PULL_RETURN, expect=Expect.HELD),
    Keyframe("untip", 1.6, frame=Frame.BASE, tool=(0.40, 0.0, 0.86), pitch=math.pi / 2,
             expect=Expect.HELD),
    Keyframe("upright", 1.6, frame=Frame.BASE, tool=(0.58, 0.0, 0.94), expect=Expect.HELD),
    Keyframe("line_up", 1.6, frame=Frame.BOOK, tool=(_PULL, 0.0, ENTRY_LIFT), inserted=True,
             expect=Expect.HELD),
    Keyframe("drive_in", 1.6, base_back=-PULL_RETURN, expect=Expect.HELD),
    Keyframe("push", 1.8, frame=Frame.BOOK, tool=(0.0, 0.0, ENTRY_LIFT), inserted=True,
             expect=Expect.HELD),
    Keyframe("lower", 2.5, frame=Frame.BOOK, tool=(0.0, 0.0, -LAND_BAND), inserted=True,
             guarded=True),
    Keyframe("open", 0.6, hand=Hand.PRESHAPE),
    Keyframe("withdraw", 1.4, frame=Frame.BOOK, tool=(WITHDRAW, 0.0, 0.0)),
    Keyframe("stow", 2.0, frame=Frame.STOWED, hand=Hand.OPEN, expect=Expect.CLEAR),
)


#: A Fail's restore after the hand let go on the board: take the book again as PICK_OUT does,
#: from the grip (a guarded close and squeeze, then PICK_OUT's lift, pull, back-off, swing into
#: the carry posture and return of the base).
RETAKE_MOTION: tuple[Keyframe, ...] = (
    (Keyframe("retake", 1.0, hand=Hand.CLOSE, expect=Expect.GRASPED),)
    + tuple(k for k in PICK_OUT_MOTION
            if k.name in ("lift", "pull", "back_off", "raise", "tip_down", "carry", "return")))


class Place(ActionPrimitive):
    """PLACE(TARGET) on ``robot``; see the module docstring. ``retake_motion``: how a
    restore takes the book again after letting go (:data:`RETAKE_MOTION`).

    Args:
        robot: the robot (interface only).
        gap: where the book's spine will stand in the gap (base frame at start), or a
            callable returning it at start.
        monitor: the grasp monitor PICK_OUT engaged (a fresh one is engaged if not given).
        motion, dt, max_seconds: the keyframes, control period and time limit.
    """

    retake_motion: tuple[Keyframe, ...] = RETAKE_MOTION

    def __init__(self, robot: Robot, gap: GapSource, *, monitor: GraspMonitor | None = None,
                 motion: Sequence[Keyframe] = PLACE_MOTION, dt: float = 0.02,
                 max_seconds: float = 60.0) -> None:
        self.robot = robot
        self._source = gap
        self.grasp_monitor = monitor if monitor is not None else GraspMonitor(robot)
        self.motion = tuple(motion)
        self.dt = dt
        self.max_seconds = max_seconds
        self.gap: BookEstimate | None = None
        self.placed = False
        self._player: MotionPlayer | None = None
        self._message = ""
        self._t0 = 0.0
        self._start_arm: tuple[float, ...] = ()
        self.keyframes_done: list[str] = []

    def start(self, call: Call) -> None:
        r = self.robot
        self._t0 = r.time
        self._message = ""
        self.placed = False
        self.keyframes_done = []
        src = self._source
        self.gap = src() if callable(src) else src
        self._start_arm = tuple(r.arm_state().positions)
        self._player = MotionPlayer(r, book=self.gap, dt=self.dt)
        self._player.load(self.motion)
        if not self.grasp_monitor.engaged:
            self.grasp_monitor.engage()

    def step(self) -> Status:
        player = self._player
        if player is None or self.gap is None:
            self._message = "no gap to put the book in: none was found"
            return Status.FAIL
        if not self.keyframes_done and player.current is None:
            report = self.grasp_monitor.check() if self.grasp_monitor.engaged else None
            if report is None or not report.held:
                self._message = "no book in the hand to put back"
                return Status.FAIL
        tick = tick_motion(player, self.robot.time - self._t0, self.max_seconds, "placing")
        if tick.status is not None:
            self._message = tick.message or self._message
            return tick.status
        seg = tick.segment
        assert seg is not None
        kf = seg.keyframe
        self.keyframes_done.append(kf.name)
        if kf.guarded:
            if not seg.landed:
                self._message = (f"{kf.name}: the board never took the book's weight (no "
                                 f"surface within {LAND_BAND * 100:.1f} cm below the gap)")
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
            self._message = "book put back in its gap on the board, hand clear"
            return Status.SUCCESS
        return Status.RUNNING

    def monitor(self) -> Status:
        gm = self.grasp_monitor
        if gm.engaged and not self.placed:
            report = gm.check()
            if not report.held:
                self._message = f"lost the book on the way into the gap: {report.reason}"
                return Status.FAIL
        return Status.RUNNING

    def restore(self) -> Status | None:
        """The motion backwards. If the hand had already let go on the board, it goes back
        only as far as the grip, and takes the book again *as PICK_OUT does*
        (:data:`RETAKE_MOTION`: a fresh guarded close and squeeze, lift, pull, swing into the
        carry posture): closing the fingers back to their old targets on a book that settled
        a few millimetres away does not hold it (issue 13's campaign, run 1).

        A Fail promises the start state, the book in the hand: when the hand does not feel it
        after the way back (the retake closed on nothing: book_return's campaign, a Fail
        forced just after the hand opened, the book left on the board), PLACE says Give up."""
        player = self._player
        if player is None:
            return None
        player.abort()
        steps = player.reversal()
        if self.placed:
            cut = next((i for i, st in enumerate(steps)
                        if isinstance(st, PlannedSegment) and st.keyframe.name == "undo_open"),
                       len(steps))
            steps = steps[:cut]
        self._play(player, steps)
        if self.placed:
            again = MotionPlayer(self.robot, book=self.gap, dt=self.dt)
            self._play(again, self.retake_motion)
        self.robot.set_arm_targets(self._start_arm)
        self.robot.step(SETTLE_S)
        gm = self.grasp_monitor
        report = gm.engage() if self.placed else (gm.check() if gm.engaged else None)
        self.placed = False
        if report is not None and not report.held:
            self._message = (f"{self._message}; after the way back the hand does not hold the "
                             f"book ({report.reason}): giving up where the robot stands")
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


class PlaceInGap(Place):
    """PLACE(TARGET) into the gap the map says (a book's home slot): square the base up to
    it first (:mod:`primitives.manipulation.base_square`), then :class:`Place` from the
    estimate odometry gives there; a Fail's restore also drives the base back to where PLACE
    started.

    Args:
        robot: the robot (interface only).
        gap: where the map says the book's spine stands in its slot (None: no gap known).
        monitor, motion, dt, max_seconds: as for :class:`Place`.
    """

    def __init__(self, robot: Robot, gap: SpineInWorld | None, *,
                 monitor: GraspMonitor | None = None, motion: Sequence[Keyframe] = PLACE_MOTION,
                 dt: float = 0.02, max_seconds: float = 60.0) -> None:
        self.gap_in_world = gap
        super().__init__(robot, self._estimate, monitor=monitor, motion=motion, dt=dt,
                         max_seconds=max_seconds)
        self._call: Call | None = None
        self._origin: Pose2D | None = None
        self._t_start = 0.0
        self._square_goal: Pose2D | None = None

    def _estimate(self) -> BookEstimate | None:
        g = self.gap_in_world
        return None if g is None else spine_in_base(self.robot, g)

    def start(self, call: Call) -> None:
        r = self.robot
        self._call = call
        self._t_start = r.time
        self._origin = r.odometry()
        self._player = None
        self.placed = False
        self.keyframes_done = []
        self._message = ""
        g = self.gap_in_world
        self._square_goal = square_goal(g, self._origin) if g is not None else None
        if not self.grasp_monitor.engaged:
            self.grasp_monitor.engage()

    def step(self) -> Status:
        if self.gap_in_world is None:
            self._message = "no gap to put the book in: the map has none for it"
            return Status.FAIL
        if self._player is None:  # squaring up, then Place's start from there
            goal = self._square_goal
            assert goal is not None and self._call is not None
            report = self.grasp_monitor.check()
            if not report.held:
                self._message = "no book in the hand to put back"
                return Status.FAIL
            if self.robot.time - self._t_start > SQUARE_S:
                self.robot.set_base_twist(0.0, 0.0, 0.0)
                self._message = "could not square the base up to the gap"
                return Status.FAIL
            if square_tick(self.robot, goal, self.dt):
                super().start(self._call)
            return Status.RUNNING
        return super().step()

    def restore(self) -> Status | None:
        """:class:`Place`'s restore, then the base back off the squaring (a Give up of the
        way back stops where the robot stands)."""
        verdict = super().restore() if self._player is not None else None
        if verdict is Status.GIVEUP:
            return verdict
        if self._origin is not None:
            drive_square(self.robot, self._origin, self.dt, SQUARE_S)
        return None

    def elapsed(self) -> float:
        return float(self.robot.time - self._t_start)
