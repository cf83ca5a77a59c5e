"""RELEASE(TARGET): put the carried book down on the goal desk and take the hand away.

At the desk's stand pose RELEASE plays back the taught motion
:data:`~primitives.manipulation.motions.RELEASE_MOTION`: from the carry posture swing the book
upright ahead of the hand, reach over the desk, lower it until the desk takes its weight (the
lift's effort falls: a guarded move, so a desk higher or lower than taught is found by touch),
open the fingers, back out and up, fold the arm.

Success: the lowering stopped on contact, and afterwards no finger touches anything and the
arm reached its stowed posture (all judged from the interface). Fail: the book was not held to
begin with, the desk was never felt (nothing to put the book on), or the hand is still touching
after backing out; before handing back the motion is played backwards, so a book not yet let go
is carried again in the carry posture. Only the :class:`~primitives.robot.Robot` interface is
used.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

from primitives.base import ActionPrimitive, Call, Status
from primitives.manipulation.grasp_monitor import GraspMonitor
from primitives.manipulation.keyframe_tick import tick_motion
from primitives.manipulation.motion_player import BookEstimate, MotionPlayer, TickResult
from primitives.manipulation.motions import LAND_BAND, RELEASE_MOTION, Expect, Keyframe
from primitives.robot import Robot
from spec.expr import Value

__all__ = ["DEFAULT_DESK_HEIGHT", "Release"]

DEFAULT_DESK_HEIGHT = 0.74  # m: the office's goal desk, where the motion was taught
STOW_TOLERANCE = 0.1  # rad (m for the lift) between the arm and its stowed posture
SETTLE_S = 0.4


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
    """

    def __init__(self, robot: Robot,
                 book: BookEstimate | Callable[[], BookEstimate | None] | None, *,
                 monitor: GraspMonitor | None = None,
                 desk_height: float = DEFAULT_DESK_HEIGHT,
                 motion: Sequence[Keyframe] = RELEASE_MOTION, dt: float = 0.02,
                 max_seconds: float = 60.0, require_landing: bool = True) -> None:
        self.robot = robot
        self.require_landing = require_landing
        self._source = book
        self.grasp_monitor = monitor if monitor is not None else GraspMonitor(robot)
        self.desk_height = desk_height
        self.motion = tuple(motion)
        self.dt = dt
        self.max_seconds = max_seconds
        self.book: BookEstimate | None = None
        self.placed = False
        self._player: MotionPlayer | None = None
        self._message = ""
        self._t0 = 0.0
        self._start_arm: tuple[float, ...] = ()
        self._start_hand: tuple[float, ...] = ()
        self.keyframes_done: list[str] = []

    def start(self, call: Call) -> None:
        r = self.robot
        self._t0 = r.time
        self._message = ""
        self.placed = False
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
            if not seg.landed and self.require_landing:
                self._message = (f"{kf.name}: the desk never took the book's weight "
                                 f"(no surface within {LAND_BAND * 100:.1f} cm below the "
                                 f"taught height)")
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
            return Status.SUCCESS
        return Status.RUNNING

    def monitor(self) -> Status:
        gm = self.grasp_monitor
        if gm.engaged and not self.placed:
            report = gm.check()
            if not report.held:
                self._message = f"lost the book on the way to the desk: {report.reason}"
                return Status.FAIL
        return Status.RUNNING

    def restore(self) -> None:
        player = self._player
        if player is None:
            return
        player.abort()
        player.load(player.reversal())
        for _ in range(int(self.max_seconds / self.dt)):
            if player.tick() is TickResult.DONE:
                break
        player.stop()
        self.robot.set_arm_targets(self._start_arm)
        self.robot.step(SETTLE_S)
        if self.placed:  # the book was put down and taken again on the way back
            self.grasp_monitor.engage()
        self.placed = False

    def learned(self) -> Mapping[str, Value]:
        return {}

    def feedback(self) -> str:
        return self._message

    def elapsed(self) -> float:
        return float(self.robot.time - self._t0)
