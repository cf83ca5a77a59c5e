"""Playing a keyframe motion on the robot, one control tick at a time, and playing it back.

:class:`MotionPlayer` turns each :class:`~primitives.manipulation.motions.Keyframe` into
commands when the keyframe starts: a joint trajectory for the arm (the tool path interpolated
in Cartesian space, solved by damped least squares, each waypoint seeded by the last), finger
targets, a base distance. Then every :meth:`MotionPlayer.tick` sends one set of commands and
advances time by ``dt``. Feedback is linear on sensed error, as in the seed: the arm's joint
targets carry an integral term on the measured joint error (a held book makes the position
servos sag), the base drives its distance on odometry with heading and lateral correction.

Every executed segment is recorded, so :meth:`MotionPlayer.reversal` can build the way back:
the same joint paths backwards, the base distances driven the other way, the fingers returned
to what they had (a guarded close undone by re-opening to the pre-shape). That is what a Fail
restores with.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
import numpy.typing as npt

from primitives.arm_kinematics import (
    HandPose,
    hand_frame,
    interpolate,
    solve_ik,
    tool_pose,
)
from primitives.manipulation.landing import LandingConfig, LandingDetector
from primitives.manipulation.motions import (
    Expect,
    Frame,
    Hand,
    HandGeometry,
    Keyframe,
    SqueezePlan,
)
from primitives.robot import HandState, Robot

__all__ = ["BookEstimate", "MotionPlayer", "PlannedSegment", "TickResult", "plan_failure"]

SHOULDER_ABOVE_WRIST = 0.20  # the IK's posture: shoulder this high above the wrist
BASE_SPEED_MARGIN = 1.6  # base cruise speed = distance / duration × this
#: The share of the drives' limits (``RobotDescription.max_*``) a motion is planned to: a
#: base distance ramps up and brakes at this share of the loaded acceleration, a joint path
#: is stretched in time until its lift moves at most this share of the lift's speed.
LIMIT_SHARE = 0.8
BASE_ACCEL = 0.2  # m/s², a base distance's ramp on a robot that states no limit
TRAJECTORY_SHARE = 0.85
MAX_JOINT_STEP = 0.15  # rad between waypoints: more means the IK changed branch
#: Guarded insertion: a touching finger deflected more than this (rad) from its target was
#: pushed sideways (its back on a neighbour's edge, or its pad on the book's face) ...
SIDE_DEFLECTION = 0.004
COMPLY_STEP = 0.01  # ... so its target follows the push by this much per tick (rad),
COMPLY_LIMIT = 0.15  # up to this far from the pre-shape (rad), while the arm waits,
COMPLY_WAIT = 25  # for at most this many ticks per keyframe
#: Base hold (:attr:`MotionPlayer.hold_base`): gain on the odometry error (1/s) and the
#: largest correcting speed (m/s, rad/s).
HOLD_GAIN = 3.0
HOLD_SPEED = 0.08
HOLD_YAW_RATE = 0.3


@dataclass(frozen=True, slots=True)
class BookEstimate:
    """Where the book is, as SEARCH/APPROACH estimated it, in the base frame at pre-grasp: what
    the hand's motions need of it (SEARCH's own find, with its score and the shelf face, is
    :class:`~primitives.perception.search.FoundBook`).

    ``spine`` is the centre of the spine face (m), ``normal_yaw`` the direction of the spine's
    outward normal (toward the robot, rad), ``thickness`` and ``height`` come from the catalogue,
    ``gap`` is the free space expected beside it (the shelf's nominal spacing), ``grip_height``
    where to grip above the spine centre.
    """

    spine: tuple[float, float, float]
    normal_yaw: float
    thickness: float
    height: float
    gap: float = 0.04
    grip_height: float = 0.0

    def to_base(self, local: Sequence[float] | npt.NDArray[np.float64]
                ) -> npt.NDArray[np.float64]:
        """A point of the book frame (x out along the normal, y left, z up, origin at the grip
        point) in the base frame."""
        c, s = math.cos(self.normal_yaw), math.sin(self.normal_yaw)
        x, y, z = (float(v) for v in local)
        sx, sy, sz = self.spine
        return np.array([sx + c * x - s * y, sy + s * x + c * y, sz + self.grip_height + z])

    @property
    def approach_yaw(self) -> float:
        """Azimuth the hand points along to go into the spine."""
        return math.atan2(-math.sin(self.normal_yaw), -math.cos(self.normal_yaw))


class TickResult(str, Enum):
    RUNNING = "running"  # the current step goes on
    SEGMENT_DONE = "segment_done"  # a step just ended; check its expectation
    DONE = "done"  # the queue is empty
    PLAN_FAILED = "plan_failed"  # the next keyframe cannot be planned (out of reach)


@dataclass(frozen=True, slots=True)
class PlannedSegment:
    """What a keyframe became: the joint path from ``q_start``, the finger targets at its start
    and end, the base distance driven backward (m), and what happened."""

    keyframe: Keyframe
    q_start: tuple[float, ...]
    arm_path: tuple[tuple[float, ...], ...]
    hand_before: tuple[float, ...]
    hand_after: tuple[float, ...]
    base_back: float
    closed: bool = False  # a guarded close happened here
    landed: bool = False  # a guarded lowering stopped on contact


Step = Keyframe | PlannedSegment


@dataclass
class _Live:
    """The running step's mutable state."""

    keyframe: Keyframe
    q_start: tuple[float, ...]
    arm_path: list[tuple[float, ...]]
    hand_before: tuple[float, ...]
    base_goal: float
    n_ticks: int
    ticks: int = 0
    base_from: tuple[float, float, float] = (0.0, 0.0, 0.0)
    base_done: bool = True
    base_speed: float = 0.0  # the base distance's commanded speed (m/s), ramped
    close_targets: list[float] = field(default_factory=list)
    close_stopped: list[bool] = field(default_factory=list)
    squeezing: bool = False
    firm: bool = False  # keep the grip firm (a keyframe that expects the book held)
    guarded: bool = False
    landing: LandingDetector | None = None  # a guarded lowering's touch-down sensing
    landed: bool = False
    touches: int = 0
    held: int = 0  # ticks the arm waited (guarded insertion) without advancing its path
    complied: list[float] = field(default_factory=list)  # each finger's give, rad
    hold: tuple[float, float, float] | None = None  # odometry pose the base is held at

    @property
    def progress(self) -> int:
        """Ticks along the planned path (the arm does not advance while it waits)."""
        return self.ticks - self.held


def plan_failure(message: str) -> str:
    return f"plan: {message}"


def _smoothstep(s: float) -> float:
    """3s² − 2s³ of ``s`` clamped to [0, 1]: 0 to 1 with zero slope at both ends."""
    s = min(1.0, max(0.0, s))
    return s * s * (3.0 - 2.0 * s)


def _stow_path(a: npt.NDArray[np.float64], b: npt.NDArray[np.float64], n: int
               ) -> list[tuple[float, ...]]:
    """A joint-space move to the folded arm in ``n`` waypoints, folded at the higher of the
    two lift heights: lowering, the arm folds first and the lift goes down after; rising,
    the lift goes up first. Folding while the lift goes down swept the hand down through
    the desk in front (the demo's RELEASE: the lift held up 4 cm by the desk, then falling
    at 0.33 m/s when the hand slid off). The first joint is the lift."""
    down = b[0] < a[0]
    out = []
    for k in range(1, n + 1):
        s = k / n
        fold, lift = (_smoothstep(2 * s), _smoothstep(2 * s - 1)) if down else \
            (_smoothstep(2 * s - 1), _smoothstep(2 * s))
        q = a + fold * (b - a)
        q[0] = a[0] + lift * (b[0] - a[0])
        out.append(tuple(float(v) for v in q))
    return out


def _pinch(touching: Sequence[bool]) -> tuple[bool, ...]:
    """The fingers to firm up, given which touch the book: all that touch when the thumb
    (finger 0) and a finger opposite both do, else none. Fingers pressing on a book with
    nothing opposite them (a grasp missed across the spine: the thumb in the air) push it
    over instead of gripping it (issue 16: a book on the desk tipped 90°)."""
    flags = tuple(bool(t) for t in touching)
    return flags if flags and flags[0] and any(flags[1:]) else ()


class MotionPlayer:
    """Plays steps on ``robot``; see the module docstring.

    Args:
        robot: the robot (only its interface is used).
        book: the book estimate (needed by ``BOOK``/``PLACE`` keyframes and the pre-shape).
        surface_height: the height of the surface a ``PLACE`` keyframe puts the book on.
        dt: control period (s).
        geometry, squeeze: the hand's datasheet and the guarded-close plan.
        integral_gain, integral_limit: the arm's integral action on joint error (1/s, rad).
        hold_base: servo the base, on odometry, to where it stood when each step began (or
            where a base distance brought it) while the arm moves, instead of leaving it free:
            an arm pushing on the shelf then cannot shove it (the reversal sets this).
        landing: when a guarded lowering has landed: the wrist force-torque sensor must feel
            the surface take the held weight (:mod:`~primitives.manipulation.landing`).
    """

    def __init__(self, robot: Robot, *, book: BookEstimate | None = None,
                 surface_height: float | None = None, dt: float = 0.02,
                 geometry: HandGeometry = HandGeometry(), squeeze: SqueezePlan = SqueezePlan(),
                 integral_gain: float = 4.0, integral_limit: float = 0.06,
                 hold_base: bool = False, landing: LandingConfig = LandingConfig()) -> None:
        self.robot = robot
        self.landing = landing
        self.hold_base = hold_base
        self.book = book
        self.surface_height = surface_height
        self.dt = dt
        self.geometry = geometry
        self.squeeze = squeeze
        self._ki = integral_gain
        self._i_limit = integral_limit
        desc = robot.description
        self._n_arm = len(desc.arm)
        self._shoulder_z0 = sum(j.origin[2] for j in desc.arm[:3])
        self._wrist_back = desc.tool_offset[0] + desc.arm[-1].origin[0]
        self._queue: list[Step] = []
        self._live: _Live | None = None
        self._history: list[PlannedSegment] = []
        self._planned_q: tuple[float, ...] = tuple(robot.arm_state().positions)
        self._hand_target: tuple[float, ...] = tuple(robot.hand_state().positions)
        self._bias = np.zeros(self._n_arm)
        self._depth: float | None = None  # the insertion depth reached, when cut short
        self._hold: tuple[float, float, float] | None = None  # where the held base belongs
        #: The fingers the last guarded close gripped with, and how far (rad) each has been
        #: firmed up since (:class:`SqueezePlan`); empty when the hand holds nothing.
        self._grip: tuple[bool, ...] = ()
        self._firmed: list[float] = []
        self.message = ""

    # ------------------------------------------------------------------ public
    @property
    def history(self) -> tuple[PlannedSegment, ...]:
        """The steps executed since the last :meth:`load` (the running one not included)."""
        return tuple(self._history)

    @property
    def current(self) -> Keyframe | None:
        return None if self._live is None else self._live.keyframe

    @property
    def last(self) -> PlannedSegment | None:
        return self._history[-1] if self._history else None

    @property
    def hand_target(self) -> tuple[float, ...]:
        return self._hand_target

    def load(self, steps: Sequence[Step]) -> None:
        """Queue steps to play (replacing anything queued); the history starts afresh."""
        self._queue = list(steps)
        self._history = []
        self._live = None
        self._planned_q = tuple(self.robot.arm_state().positions)
        self._bias[:] = 0.0
        self._hold = None

    def set_hand_target(self, q: Sequence[float]) -> None:
        self._hand_target = tuple(float(v) for v in q)
        self.robot.set_hand_targets(self._hand_target)

    def tick(self) -> TickResult:
        """Send one tick of commands and advance time; start the next step when due."""
        if self._live is None:
            if not self._queue:
                return TickResult.DONE
            if not self._begin(self._queue.pop(0)):
                return TickResult.PLAN_FAILED
        live = self._live
        assert live is not None
        self._command(live)
        self.robot.step(self.dt)
        live.ticks += 1
        if (live.progress >= live.n_ticks and live.base_done) or live.landed:
            self._finish(live)
            return TickResult.SEGMENT_DONE if self._queue else TickResult.DONE
        return TickResult.RUNNING

    def stop(self) -> None:
        """Hold still: zero base twist, the arm held where it is measured."""
        self.robot.set_base_twist(0.0, 0.0, 0.0)
        q = tuple(self.robot.arm_state().positions)
        self._planned_q = q
        self._bias[:] = 0.0
        self.robot.set_arm_targets(q)

    def abort(self) -> None:
        """Drop the queue; a step cut short is recorded with what of it was sent."""
        live = self._live
        if live is not None:
            k = min(live.progress, len(live.arm_path))
            self._history.append(PlannedSegment(
                live.keyframe, live.q_start, tuple(live.arm_path[:k]), live.hand_before,
                self._hand_target, self._base_travelled(live) if not live.base_done else
                live.base_goal, bool(live.close_targets)))
            self._live = None
        self._queue = []
        self.robot.set_base_twist(0.0, 0.0, 0.0)

    def reversal(self, *, let_go: Sequence[float] | None = None,
                 push_back: Sequence[Keyframe] = ()) -> list[Step]:
        """The way back through the history (call :meth:`abort` first): the joint paths
        backwards, base distances the other way, finger targets as they were before each step.
        ``let_go`` opens the hand to those targets first (the book is not held) and replaces
        the targets a guarded close started from; ``push_back`` (keyframes, planned when they
        start) is played where the way back has undone the close, to slide a half-pulled book
        home before the hand leaves it.
        """
        out: list[Step] = []
        hand_now = self._hand_target
        if let_go is not None:
            out.append(PlannedSegment(Keyframe("let_go", 0.5), self._planned_q, (), hand_now,
                                      tuple(let_go), 0.0))
            hand_now = tuple(let_go)
        for seg in reversed(self._history):
            path: tuple[tuple[float, ...], ...] = ()
            if seg.arm_path:
                path = tuple(reversed(seg.arm_path[:-1])) + (seg.q_start,)
            hand_to = tuple(let_go) if (seg.closed and let_go is not None) else seg.hand_before
            back = Keyframe(f"undo_{seg.keyframe.name}", seg.keyframe.duration)
            out.append(PlannedSegment(back, seg.arm_path[-1] if seg.arm_path else seg.q_start,
                                      path, hand_now, hand_to, -seg.base_back))
            hand_now = hand_to
            if seg.closed:
                out.extend(push_back)
        return out

    def insert_depth(self) -> float:
        """How far behind the spine the pads go for this book (see ``HandGeometry``)."""
        if self.book is None:
            return 0.0
        if self._depth is not None:
            return self._depth
        return self.geometry.insert_depth(self.book.thickness, self.book.gap)

    def preshape(self) -> tuple[float, ...]:
        """Finger targets that slide straight fingers into the gaps beside the book."""
        if self.book is None:
            return tuple(self.robot.description.hand_open)
        a = self.geometry.preshape_angle(self.book.thickness, self.book.gap)
        n = len(self.robot.description.hand_joint_names)
        return tuple(a if i % 2 == 0 else 0.0 for i in range(n))

    def goal_pose(self, kf: Keyframe, start: HandPose) -> HandPose | None:
        """Where ``kf`` takes the tool (None: the arm holds).

        Raises:
            ValueError: the keyframe's frame needs a book or surface the player was not given.
        """
        if kf.frame is None or kf.frame is Frame.STOWED:
            return None
        if kf.frame is Frame.BOOK:
            if self.book is None:
                raise ValueError(f"keyframe {kf.name!r} is in the book frame but no book is known")
            local = np.asarray(kf.tool, dtype=float)
            if kf.inserted:
                local[0] -= self.insert_depth()
            p = self.book.to_base(local)
            return HandPose.of(p, hand_frame(self.book.approach_yaw, kf.pitch, kf.roll))
        if kf.frame is Frame.DELTA:
            return HandPose.of(start.p + np.asarray(kf.tool, dtype=float), start.r)
        p = np.asarray(kf.tool, dtype=float)
        if kf.frame is Frame.PLACE:
            if self.surface_height is None or self.book is None:
                raise ValueError(f"keyframe {kf.name!r} needs a surface height and the book")
            p = p + np.array([0.0, 0.0, self.surface_height + self.book.height / 2
                              + self.book.grip_height])
        return HandPose.of(p, hand_frame(0.0, kf.pitch, kf.roll))

    def plan_arm(self, kf: Keyframe, q0: Sequence[float]) -> list[tuple[float, ...]] | None:
        """The joint path of ``kf`` from ``q0``; None (and :attr:`message`) when out of reach.
        A path whose lift would outrun :data:`LIMIT_SHARE` of the lift's rated speed is planned
        again over more waypoints (the keyframe then takes longer than its duration)."""
        n = max(1, int(TRAJECTORY_SHARE * kf.duration / self.dt))
        path = self._plan_arm(kf, q0, n)
        limit = LIMIT_SHARE * self.robot.description.max_lift_speed * self.dt
        if path and limit > 0.0:
            fastest = max(abs(b[0] - a[0]) for a, b in zip([tuple(q0)] + path, path))
            if fastest > limit:
                path = self._plan_arm(kf, q0, math.ceil(n * fastest / limit))
        return path

    def _plan_arm(self, kf: Keyframe, q0: Sequence[float], n: int
                  ) -> list[tuple[float, ...]] | None:
        desc = self.robot.description
        if kf.frame is Frame.STOWED:
            return _stow_path(np.asarray(q0, dtype=float),
                              np.asarray(desc.arm_stowed, dtype=float), n)
        start = tool_pose(desc, q0)
        goal = self.goal_pose(kf, start)
        if goal is None:
            return []
        posture = self._posture(goal)
        weights = [1.0] + [0.0] * (self._n_arm - 1)
        path: list[tuple[float, ...]] = []
        q = tuple(q0)
        for k in range(1, n + 1):
            s = _smoothstep(k / n)  # no jerk at either end
            last = k == n
            sol = solve_ik(desc, interpolate(start, goal, s), q, posture=posture,
                           posture_weights=weights, posture_gain=0.05, settle_posture=False,
                           max_iterations=400 if last else 40)
            if not sol.converged and (last or sol.position_error > 0.01):
                self.message = plan_failure(
                    f"{kf.name}: waypoint {k}/{n} out of reach "
                    f"({sol.position_error * 100:.1f} cm, {sol.rotation_error:.2f} rad off)")
                return None
            jump = max(abs(a - b) for a, b in zip(sol.q, q))
            if jump > MAX_JOINT_STEP:
                self.message = plan_failure(
                    f"{kf.name}: the arm would jump {jump:.2f} rad at waypoint {k}/{n}")
                return None
            q = sol.q
            path.append(q)
        return path

    # ------------------------------------------------------------------ internals
    def _posture(self, goal: HandPose) -> list[float]:
        wrist = goal.p - goal.r[:, 0] * self._wrist_back
        lift = self.robot.description.arm[0]
        pref = min(max(float(wrist[2]) + SHOULDER_ABOVE_WRIST - self._shoulder_z0, lift.lower),
                   lift.upper)
        return [pref] + [0.0] * (self._n_arm - 1)

    def _ticks(self, kf: Keyframe, path: Sequence[tuple[float, ...]]) -> int:
        """A step's ticks: its keyframe's duration, or longer when its path was stretched
        (the path is :data:`TRAJECTORY_SHARE` of the step, the rest lets the arm settle)."""
        return max(1, round(kf.duration / self.dt), math.ceil(len(path) / TRAJECTORY_SHARE))

    def _begin(self, step: Step) -> bool:
        if isinstance(step, PlannedSegment):
            kf = step.keyframe
            live = _Live(kf, self._planned_q, list(step.arm_path), self._hand_target,
                         step.base_back, self._ticks(kf, step.arm_path))
            if not step.arm_path and not step.base_back and step.hand_after == step.hand_before:
                live.n_ticks = 1
            if step.hand_after != self._hand_target:
                self.set_hand_target(step.hand_after)
        else:
            kf = step
            path = self.plan_arm(kf, self._planned_q)
            if path is None:
                return False
            live = _Live(kf, self._planned_q, path, self._hand_target, kf.base_back,
                         self._ticks(kf, path))
            if kf.hand is Hand.OPEN:
                self._grip = ()
                self.set_hand_target(self.robot.description.hand_open)
            elif kf.hand is Hand.PRESHAPE:
                self._grip = ()
                self.set_hand_target(self.preshape())
            elif kf.hand is Hand.CLOSE:
                self._grip = ()
                live.close_targets = list(self._hand_target)
                live.close_stopped = [False] * (len(self._hand_target) // 2)
            elif kf.hand is Hand.KEEP and kf.expect is Expect.HELD:
                live.firm = bool(self._grip)
            if kf.guarded:
                live.guarded = True
                live.landing = LandingDetector(self.robot, self.landing)
        odo = self.robot.odometry()
        if self.hold_base and self._hold is None:
            self._hold = (odo.x, odo.y, odo.yaw)
        if live.base_goal:
            live.base_done = False
            # Held, a distance is driven from where the base belongs, not where it drifted.
            live.base_from = self._hold if self._hold is not None else (odo.x, odo.y, odo.yaw)
        elif self._hold is not None:
            live.hold = self._hold
        self._live = live
        return True

    def _command(self, live: _Live) -> None:
        robot = self.robot
        if live.keyframe.stop_on_touch:
            self._guard_insertion(live)
        if live.arm_path and not live.landed:
            k = min(live.progress, len(live.arm_path) - 1)
            planned = np.asarray(live.arm_path[k], dtype=float)
            measured = np.asarray(robot.arm_state().positions, dtype=float)
            if not live.guarded:  # pressing on a surface is not an error to integrate away
                self._bias = np.clip(self._bias + self._ki * self.dt * (planned - measured),
                                     -self._i_limit, self._i_limit)
            self._planned_q = tuple(float(v) for v in planned)
            robot.set_arm_targets((planned + self._bias).tolist())
        if not live.base_done:
            self._drive_base(live)
        elif self.hold_base and live.hold is not None:
            self._hold_base(live.hold)
        if live.close_targets:
            self._close_tick(live)
        elif live.firm:
            targets = list(self._hand_target)
            if self._firm_up(targets, robot.hand_state()):
                self.set_hand_target(targets)
        if live.landing is not None and not live.landed and live.landing.update():
            # The surface bears the book: the arm stops where it is (the rest of the path is
            # not played, so the way back starts here).
            live.landed = True
            del live.arm_path[min(live.progress, len(live.arm_path) - 1) + 1:]
            # The surface holds the weight the integral term was lifting: the arm is held
            # where it is measured, so the hand opening later does not let the servos spring
            # up by that term (0.33 m/s at the lift in the demo's RELEASE).
            q = tuple(float(v) for v in robot.arm_state().positions)
            live.arm_path[-1:] = [q]
            self._planned_q = q
            self._bias[:] = 0.0
            robot.set_arm_targets(q)

    def _guard_insertion(self, live: _Live) -> None:
        """Slide the fingers in beside the book without pushing anything. A finger pushed
        sideways (its back on a neighbour's edge, its pad on the book's face) gives way: its
        target follows the push a step per tick while the arm waits. A touch that does not
        give (head-on on an edge), or too much give, ends the insertion where it is, so
        nothing is pushed into the shelf."""
        robot = self.robot
        state = robot.hand_state()
        if not any(state.finger_contacts):
            live.touches = 0
            return
        n = len(state.finger_contacts)
        if not live.complied:
            live.complied = [0.0] * n
        targets = list(self._hand_target)
        gave = False
        for f, touching in enumerate(state.finger_contacts):
            if not touching:
                continue
            push = state.positions[2 * f] - targets[2 * f]  # > 0: pushed closed
            if abs(push) < SIDE_DEFLECTION:
                continue
            step = math.copysign(COMPLY_STEP, push)
            if abs(live.complied[f] + step) > COMPLY_LIMIT:
                continue
            live.complied[f] += step
            targets[2 * f] += step
            gave = True
        if gave and live.held < COMPLY_WAIT:
            live.held += 1
            live.touches = 0
            self.set_hand_target(targets)
            return
        live.touches += 1
        if live.touches >= 2:  # a finger met a book edge: go no deeper, push nothing
            live.landed = True
            k = min(live.progress, len(live.arm_path) - 1)
            held = live.arm_path[max(0, k - 2)] if live.arm_path else self._planned_q
            del live.arm_path[max(1, k - 1):]
            self._planned_q = tuple(held)
            robot.set_arm_targets((np.asarray(held) + self._bias).tolist())
            if self.book is not None:  # later keyframes grip at the depth reached
                tool = tool_pose(robot.description, held).p
                c, s = math.cos(self.book.normal_yaw), math.sin(self.book.normal_yaw)
                out = c * (tool[0] - self.book.spine[0]) + s * (tool[1] - self.book.spine[1])
                self._depth = max(0.0, -float(out))

    def _base_travelled(self, live: _Live) -> float:
        odo = self.robot.odometry()
        x0, y0, yaw0 = live.base_from
        return -(math.cos(yaw0) * (odo.x - x0) + math.sin(yaw0) * (odo.y - y0))

    def _drive_base(self, live: _Live) -> None:
        goal = live.base_goal
        odo = self.robot.odometry()
        x0, y0, yaw0 = live.base_from
        c, s = math.cos(yaw0), math.sin(yaw0)
        dx, dy = odo.x - x0, odo.y - y0
        along = -(c * dx + s * dy)  # distance driven backward
        lateral = -s * dx + c * dy
        dyaw = math.atan2(math.sin(odo.yaw - yaw0), math.cos(odo.yaw - yaw0))
        remaining = goal - along
        if (abs(remaining) < 0.002 and live.base_speed < 0.01  # braked: no step to rest
                and live.ticks >= live.n_ticks // 2) \
                or live.ticks > 3 * live.n_ticks:  # stuck: end it, the checks will tell
            self.robot.set_base_twist(0.0, 0.0, 0.0)
            live.base_done = True
            # Held from here on where the distance should have brought it, on its line.
            live.hold = (x0 - c * goal, y0 - s * goal, yaw0)
            if self.hold_base:
                self._hold = live.hold
            return
        vmax = BASE_SPEED_MARGIN * abs(goal) / live.keyframe.duration
        # ramped up and braked on the square-root law within the loaded acceleration limit
        accel = LIMIT_SHARE * (self.robot.description.max_base_accel_loaded or BASE_ACCEL)
        speed = min(vmax, live.base_speed + accel * self.dt,
                    math.sqrt(2.0 * accel * abs(remaining)))
        live.base_speed = speed
        v = math.copysign(speed, remaining)
        self.robot.set_base_twist(-v, -2.0 * lateral, -2.0 * dyaw)

    def _hold_base(self, pose: tuple[float, float, float]) -> None:
        """One tick of the base servo toward ``pose`` (odometry), in the base frame."""
        odo = self.robot.odometry()
        c, s = math.cos(odo.yaw), math.sin(odo.yaw)
        ex, ey = pose[0] - odo.x, pose[1] - odo.y
        bx, by = c * ex + s * ey, -s * ex + c * ey
        vx, vy = HOLD_GAIN * bx, HOLD_GAIN * by
        k = min(1.0, HOLD_SPEED / max(math.hypot(vx, vy), 1e-9))
        w = HOLD_GAIN * math.remainder(pose[2] - odo.yaw, math.tau)
        self.robot.set_base_twist(vx * k, vy * k, max(-HOLD_YAW_RATE, min(HOLD_YAW_RATE, w)))

    def _close_tick(self, live: _Live) -> None:
        plan = self.squeeze
        state = self.robot.hand_state()
        targets = live.close_targets
        if not live.squeezing:
            step = plan.close_speed * self.dt
            for f in range(len(live.close_stopped)):
                if live.close_stopped[f]:
                    continue
                # A touch stops a finger only when it resists closing: a finger whose back
                # still rests on a neighbour (pushed closed) sweeps on, off it, to the book.
                pushed_closed = state.positions[2 * f] - targets[2 * f] > SIDE_DEFLECTION
                if state.finger_contacts[f] and not pushed_closed:
                    live.close_stopped[f] = True
                    targets[2 * f] = state.positions[2 * f]
                    targets[2 * f + 1] = state.positions[2 * f + 1]
                else:
                    targets[2 * f] = min(targets[2 * f] + step, plan.max_close)
                    targets[2 * f + 1] = min(targets[2 * f + 1] + 0.5 * step, plan.max_close)
            if all(live.close_stopped) or live.ticks >= live.n_ticks // 2:
                live.squeezing = True
                self._grip = _pinch(live.close_stopped)
                self._firmed = [0.0] * len(self._grip)
                for f, stopped in enumerate(live.close_stopped):
                    if stopped:
                        extra = plan.thumb_squeeze if f == 0 else plan.squeeze
                        targets[2 * f] = state.positions[2 * f] + extra
                        targets[2 * f + 1] = state.positions[2 * f + 1] + plan.distal_squeeze
        else:
            self._firm_up(targets, state)
        self.set_hand_target(targets)

    def _firm_up(self, targets: list[float], state: HandState) -> bool:
        """Close each gripping finger that presses less than its force floor one
        :attr:`SqueezePlan.firm_step` further (see :class:`SqueezePlan`), while the thumb and
        a finger opposite both touch; True if any moved."""
        plan = self.squeeze
        moved = False
        if not _pinch(state.finger_contacts):  # nothing opposes a finger: it would only push
            return False
        for f, gripping in enumerate(self._grip):
            floor = plan.thumb_force if f == 0 else plan.finger_force
            if (not gripping or state.pad_forces[f] >= floor
                    or abs(state.efforts[2 * f]) >= plan.max_effort
                    or self._firmed[f] + plan.firm_step > plan.max_firm + 1e-9):
                continue
            targets[2 * f] = min(targets[2 * f] + plan.firm_step, plan.max_close)
            self._firmed[f] += plan.firm_step
            moved = True
        return moved

    def _finish(self, live: _Live) -> None:
        driven = live.base_goal
        if live.base_goal:
            driven = self._base_travelled(live)
            self.robot.set_base_twist(0.0, 0.0, 0.0)
        self._history.append(PlannedSegment(
            live.keyframe, live.q_start, tuple(live.arm_path), live.hand_before,
            self._hand_target, driven, bool(live.close_targets), live.landed))
        self._live = None
