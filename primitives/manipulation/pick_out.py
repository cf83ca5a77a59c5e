"""PICK_OUT(TARGET): take the book out of the shelf with the multi-finger hand.

From the pre-grasp pose APPROACH left the hand in, PICK_OUT plays back the offline-planned
sequence :data:`~primitives.manipulation.motions.PICK_OUT_MOTION` (pre-shape the fingers into
the gaps beside the book, slide in, close until each finger touches and squeeze, raise the book
off its board, pull it out, back the base off, swing the book over the base, drive back) and
checks the grasp on the hand's own sensors after every keyframe and on every tick once it is
made (:class:`~primitives.manipulation.grasp_monitor.GraspMonitor`: thumb and finger contact,
tactile force, finger closure), and once on the hand camera (:class:`SpineView`: the spine
must keep filling the frame while the arm pulls; a book left behind shrinks away from the lens).

Success: the book is held in the carry posture, the base where it started. Fail: the grasp
was not made or was lost, or a keyframe was out of reach; before handing back, the motion is
played backwards (a book still held goes back onto its board; a book that came half out is
pushed home by the palm), the fingers and arm return to where they started, the base to its
start. Only the :class:`~primitives.robot.Robot` interface is used.

The book's pose comes as a :class:`BookEstimate` in the base frame at pre-grasp (from
SEARCH/APPROACH), or as a callable giving it when the primitive starts;
:func:`estimate_ahead` builds one from "the book is straight ahead of the hand", which is what
APPROACH's servo establishes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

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
    PICK_OUT_MOTION,
    Expect,
    Frame,
    HandGeometry,
    Keyframe,
)
from primitives.robot import CameraImage, Robot, RobotDescription
from primitives.world_map import Pose2D
from spec.expr import Value

__all__ = ["BookSource", "PickOut", "SpineView", "estimate_ahead", "view_fill", "view_match"]

BookSource = BookEstimate | Callable[[], BookEstimate | None] | None

#: After the pull the spine must fill at least this share of what it filled when gripped.
CAMERA_FILL_RATIO = 0.45
#: After a hand-empty restore the hand camera's view must match the one the pick started
#: from at least this well (normalised cross-correlation of the frame's centre, blurred grey):
#: the book back in its gap scores 0.99, an empty gap 0.24–0.32 (seed 8's fidelity run 64).
RESTORED_VIEW_MATCH = 0.7
#: A grip whose pads reach less than this behind the spine is not pulled (m). The planned
#: depth is 3.5–5.8 cm; an insertion a finger stopped on the spine's edge grips the corner
#: and the book tips out of it once it leaves the board (seed 8's fidelity run 64: 0.4 cm).
MIN_GRIP_DEPTH = 0.02
COLOUR_DISTANCE = 45.0
SETTLE_S = 0.4
#: Restore: the base is driven back to its start pose (odometry) until within these ...
BASE_AIM = 0.003  # m
BASE_AIM_YAW = math.radians(0.2)
#: ... for at most this long; left farther than the give-up bounds, restore says Give up
#: (a Fail promises the start state: 5 cm / 3° of the base, 1° per joint).
BASE_RETURN_S = 8.0
BASE_GIVEUP = 0.03  # m
BASE_GIVEUP_YAW = math.radians(2.0)
BASE_GAIN = 2.0  # 1/s on the position and heading error
BASE_RETURN_SPEED = 0.12  # m/s
JOINT_RESTORE = math.radians(1.0)  # rad per arm joint and finger joint (give-up bound)
JOINT_AIM = math.radians(0.5)  # settled when every joint is this close (sensor noise margin)
JOINT_SETTLE_S = 1.5  # at most this long for the joints to reach their start
#: Restore with the book still held: while the base drives a distance back, the book is
#: carried this much higher (m) than on the way out. Pushed forward, a book end that sags
#: onto the board catches and tips the book over in the hand; pulled, it only drags.
BOOK_CLEAR_LIFT = 0.012


def estimate_ahead(description: RobotDescription, q: Sequence[float], thickness: float,
                   height: float, standoff: float = 0.077, gap: float = 0.04) -> BookEstimate:
    """The book as APPROACH leaves it: spine centre ``standoff`` m straight ahead of the tool
    point, its normal facing the hand."""
    pose = tool_pose(description, q)
    ahead = pose.r[:, 0].copy()
    ahead[2] = 0.0
    ahead = ahead / float(np.linalg.norm(ahead))
    spine = pose.p + ahead * standoff
    return BookEstimate((float(spine[0]), float(spine[1]), float(pose.p[2])),
                        math.atan2(-float(ahead[1]), -float(ahead[0])), thickness, height, gap)


@dataclass(frozen=True, slots=True)
class SpineView:
    """What the hand camera sees of a gripped book: the spine's colour (the median of the
    image centre) and the share of the frame that has it. Held, the spine stays a few
    centimetres from the lens and fills the frame; left behind while the arm pulls back, it
    shrinks to a narrow strip among its neighbours."""

    colour: tuple[float, float, float]
    fill: float

    @staticmethod
    def of(img: CameraImage) -> SpineView:
        px = img.pixels
        h, w = px.shape[:2]
        centre = px[int(h * 0.35):int(h * 0.65), int(w * 0.35):int(w * 0.65)].reshape(-1, 3)
        med = np.median(centre.astype(np.float64), axis=0)
        colour = (float(med[0]), float(med[1]), float(med[2]))
        return SpineView(colour, view_fill(img, colour))


def view_fill(img: CameraImage, colour: tuple[float, float, float],
              distance: float = COLOUR_DISTANCE) -> float:
    """The share of ``img``'s pixels within ``distance`` (RGB) of ``colour``."""
    diff = img.pixels.astype(np.float64) - np.asarray(colour)
    near: npt.NDArray[np.bool_] = np.linalg.norm(diff, axis=2) < distance
    return float(near.mean())


def view_match(before: CameraImage, after: CameraImage) -> float:
    """How well ``after`` shows what ``before`` did: the best normalised cross-correlation of
    ``before``'s centre (half the height, 30 % of the width; grey, blurred against noise) over
    ``after``'s centre band, so a few pixels' shift from the restore's residual error costs
    nothing. Gain and offset changes (exposure, lighting) do not change it."""
    def grey(img: CameraImage) -> npt.NDArray[np.uint8]:
        g = cv2.cvtColor(np.ascontiguousarray(img.pixels), cv2.COLOR_RGB2GRAY)
        return np.asarray(cv2.GaussianBlur(g, (5, 5), 0), dtype=np.uint8)
    a, b = grey(before), grey(after)
    h, w = a.shape
    patch = a[int(h * 0.25):int(h * 0.75), int(w * 0.35):int(w * 0.65)]
    window = b[int(h * 0.15):int(h * 0.85), int(w * 0.25):int(w * 0.75)]
    if float(patch.std()) < 1.0:  # a featureless view says nothing either way
        return 1.0
    return float(cv2.matchTemplate(window, patch, cv2.TM_CCOEFF_NORMED).max())


def _lift_over_base_moves(steps: Sequence[Step]) -> list[Step]:
    """``steps`` with each base distance wrapped in a small raise and lower of the hand
    (:data:`BOOK_CLEAR_LIFT`), so a held book is not pushed end-on along its board."""
    up = Keyframe("lift_clear", 0.4, frame=Frame.DELTA, tool=(0.0, 0.0, BOOK_CLEAR_LIFT))
    down = Keyframe("lower_back", 0.4, frame=Frame.DELTA, tool=(0.0, 0.0, -BOOK_CLEAR_LIFT))
    out: list[Step] = []
    for st in steps:
        if isinstance(st, PlannedSegment) and st.base_back and not st.arm_path:
            out.extend((up, st, down))
        else:
            out.append(st)
    return out


class PickOut(ActionPrimitive):
    """PICK_OUT(TARGET) on ``robot``; see the module docstring.

    Args:
        robot: the robot (interface only).
        book: the book estimate, a callable returning it at start, or None (then the call
            fails: nothing to pick).
        motion: the keyframes to play (default :data:`PICK_OUT_MOTION`).
        monitor: the grasp monitor to engage (one is made if not given); MOVE_TO gets it from
            :attr:`grasp_monitor` after a Success to watch the carry.
        dt: control period (s).
        camera_check: check on the hand camera that the spine stayed at the lens during the
            pull (skipped when a frame does not come, or the spine was not recognisable).
        max_seconds: give up (all motion stops) after this much robot time.
    """

    def __init__(self, robot: Robot, book: BookSource = None, *,
                 motion: Sequence[Keyframe] = PICK_OUT_MOTION,
                 monitor: GraspMonitor | None = None, dt: float = 0.02,
                 camera_check: bool = True, geometry: HandGeometry = HandGeometry(),
                 max_seconds: float = 60.0) -> None:
        self.robot = robot
        self._source = book
        self.motion = tuple(motion)
        self.grasp_monitor = monitor if monitor is not None else GraspMonitor(robot)
        self.dt = dt
        self.camera_check = camera_check
        self.geometry = geometry
        self.max_seconds = max_seconds
        self.book: BookEstimate | None = None
        self.held: BookEstimate | None = None
        self._player: MotionPlayer | None = None
        self._message = ""
        self._t0 = 0.0
        self._start_arm: tuple[float, ...] = ()
        self._start_hand: tuple[float, ...] = ()
        self._start_pose: Pose2D | None = None
        self._view: SpineView | None = None
        self._start_frame: CameraImage | None = None
        self.keyframes_done: list[str] = []

    # ------------------------------------------------------------------ hooks
    def start(self, call: Call) -> None:
        r = self.robot
        self._t0 = r.time
        self.held = None
        self._message = ""
        self.keyframes_done = []
        self._view = None
        self.grasp_monitor.disengage()
        src = self._source
        self.book = src() if callable(src) else src
        self._start_arm = tuple(r.arm_state().positions)
        self._start_hand = tuple(r.hand_state().positions)
        self._start_pose = r.odometry()
        # what the hand camera sees of the spine from the pre-grasp pose: a hand-empty Fail
        # must see it again there before it claims the start state
        self._start_frame = r.camera_image("hand") if self.camera_check else None
        self._player = MotionPlayer(r, book=self.book, dt=self.dt, geometry=self.geometry)
        self._player.load(self.motion)

    def step(self) -> Status:
        player = self._player
        if player is None or self.book is None:
            self._message = "no estimate of the book's pose to pick from"
            return Status.FAIL
        tick = tick_motion(player, self.robot.time - self._t0, self.max_seconds, "picking")
        if tick.status is not None:
            self._message = tick.message or self._message
            return tick.status
        seg = tick.segment
        assert seg is not None
        self.keyframes_done.append(seg.keyframe.name)
        verdict = self._expect(seg.keyframe)
        if verdict is not Status.RUNNING:
            return verdict
        if tick.done:
            self.held = self.book
            self._message = "book held in the carry posture"
            return Status.SUCCESS
        return Status.RUNNING

    def monitor(self) -> Status:
        gm = self.grasp_monitor
        if gm.engaged:
            report = gm.check()
            if not report.held:
                self._message = f"lost the book during {self._current()}: {report.reason}"
                return Status.FAIL
        return Status.RUNNING

    def restore(self) -> Status | None:
        player = self._player
        if player is None:
            return None
        player.abort()
        gm = self.grasp_monitor
        still_held = gm.engaged and gm.check().held
        push: list[Keyframe] = []
        let_go: tuple[float, ...] | None = None
        if not still_held:
            let_go = player.preshape()
            if any(s.closed for s in player.history):
                palm = self.robot.description.tool_offset[0] - self.geometry.root_x
                push = [Keyframe("push_home", 0.8, frame=Frame.BOOK, tool=(-palm + 0.005, 0, 0)),
                        Keyframe("push_done", 0.6, frame=Frame.BOOK, inserted=True)]
        steps = player.reversal(let_go=let_go, push_back=push)
        if still_held:
            steps = _lift_over_base_moves(steps)
        gm.disengage()
        player.load(steps)
        player.hold_base = True  # the push home must not shove the base
        limit = int(self.max_seconds / self.dt)
        for _ in range(limit):
            res = player.tick()
            if res is TickResult.DONE:
                break
            if res is TickResult.PLAN_FAILED:  # a push out of reach: skip it
                continue
        player.hold_base = False
        player.stop()
        self.robot.set_hand_targets(self._start_hand)
        self.robot.set_arm_targets(self._start_arm)
        self.robot.step(SETTLE_S)
        self.held = None
        # The reversal drives each base distance back, but the base is not held while the arm
        # plays its paths backwards: pushing the book home shoves it off (several cm). Close
        # on the start pose itself.
        base_ok = self._return_base()
        joints_ok = self._settle_joints()
        if not base_ok or not joints_ok:
            self.robot.set_base_twist(0.0, 0.0, 0.0)
            return Status.GIVEUP
        if not still_held and not self._book_back_in_view():
            return Status.GIVEUP
        return None

    def _book_back_in_view(self) -> bool:
        """After a hand-empty restore, back at the pre-grasp pose: does the hand camera see
        what it saw when the pick started? A book that fell out of the shelf leaves its gap
        (seed 8's fidelity run 64): the start state is not restored, so the Fail is a Give up.
        True when there is nothing to compare (camera check off, a dropped frame)."""
        start = self._start_frame
        now = self.robot.camera_image("hand") if start is not None else None
        if start is None or now is None:
            return True
        match = view_match(start, now)
        if match < RESTORED_VIEW_MATCH:
            self._message += (f"; restore: the hand camera does not see the book back in its gap "
                              f"(the view matches the start's {match:.2f}, "
                              f"at least {RESTORED_VIEW_MATCH} needed)")
            return False
        return True

    def _pose_error(self) -> tuple[float, float, float]:
        """The start pose in the base frame now (x forward, y left, m) and the heading error."""
        start = self._start_pose
        assert start is not None
        odo = self.robot.odometry()
        c, s = math.cos(odo.yaw), math.sin(odo.yaw)
        ex, ey = start.x - odo.x, start.y - odo.y
        return (c * ex + s * ey, -s * ex + c * ey, math.remainder(start.yaw - odo.yaw, math.tau))

    def _return_base(self) -> bool:
        """Drive the base back to its start pose on odometry; False (and a message) when it
        stays farther than the give-up bounds."""
        r = self.robot
        vmax = min(BASE_RETURN_SPEED, r.description.max_base_speed)
        for _ in range(int(BASE_RETURN_S / self.dt)):
            bx, by, byaw = self._pose_error()
            if math.hypot(bx, by) < BASE_AIM and abs(byaw) < BASE_AIM_YAW:
                break
            vx, vy = BASE_GAIN * bx, BASE_GAIN * by
            k = min(1.0, vmax / max(math.hypot(vx, vy), 1e-9))
            r.set_base_twist(vx * k, vy * k, BASE_GAIN * byaw)
            r.step(self.dt)
        r.set_base_twist(0.0, 0.0, 0.0)
        r.step(SETTLE_S / 2)
        bx, by, byaw = self._pose_error()
        if math.hypot(bx, by) > BASE_GIVEUP or abs(byaw) > BASE_GIVEUP_YAW:
            self._message = (f"restore: the base stayed {math.hypot(bx, by) * 100:.1f} cm, "
                             f"{math.degrees(abs(byaw)):.1f}° from where the pick started")
            return False
        return True

    def _settle_joints(self) -> bool:
        """Hold the start joint targets until the arm and fingers are within
        :data:`JOINT_RESTORE` of where they started; False (and a message) if they are not."""
        r = self.robot
        r.set_hand_targets(self._start_hand)
        r.set_arm_targets(self._start_arm)
        worst = math.inf
        for _ in range(max(1, int(JOINT_SETTLE_S / self.dt))):
            worst = max(max(abs(a - b) for a, b in zip(r.arm_state().positions,
                                                          self._start_arm)),
                        max(abs(a - b) for a, b in zip(r.hand_state().positions,
                                                          self._start_hand)))
            if worst < JOINT_AIM:
                return True
            r.step(self.dt)
        if worst < JOINT_RESTORE:
            return True
        self._message = (f"restore: a joint stayed {math.degrees(worst):.1f}° from where the "
                         f"pick started")
        return False

    def learned(self) -> Mapping[str, Value]:
        return {}

    def feedback(self) -> str:
        return self._message

    def elapsed(self) -> float:
        return float(self.robot.time - self._t0)

    # ------------------------------------------------------------------ checks
    def _current(self) -> str:
        p = self._player
        kf = p.current if p is not None else None
        return kf.name if kf is not None else "a pause"

    def _expect(self, kf: Keyframe) -> Status:
        gm = self.grasp_monitor
        player = self._player
        if kf.stop_on_touch and player is not None and player.insert_depth() < MIN_GRIP_DEPTH:
            self._message = (f"the fingers stopped {player.insert_depth() * 100:.1f} cm behind "
                             f"the spine after {kf.name}: too shallow to grip "
                             f"(at least {MIN_GRIP_DEPTH * 100:.0f} cm)")
            return Status.FAIL
        if kf.expect is Expect.GRASPED:
            report = gm.engage()
            if not report.held:
                self._message = f"no grasp after {kf.name}: {report.reason}"
                return Status.FAIL
            if self.camera_check:
                img = self.robot.camera_image("hand")
                self._view = SpineView.of(img) if img is not None else None
        elif kf.expect is Expect.HELD:
            check = gm.check() if gm.engaged else None
            if check is None or not check.held:
                why = check.reason if check is not None else "no grasp was made"
                self._message = f"book not held after {kf.name}: {why}"
                return Status.FAIL
        elif kf.expect is Expect.CLEAR:
            if any(self.robot.hand_state().finger_contacts):
                self._message = f"the hand still touches something after {kf.name}"
                return Status.FAIL
        if kf.name == "pull" and self._view is not None and self._view.fill > 0.2:
            now = self.robot.camera_image("hand")
            if now is not None:
                ratio = view_fill(now, self._view.colour) / self._view.fill
                if ratio < CAMERA_FILL_RATIO:
                    self._message = (f"the hand camera shows the book left behind (the spine "
                                     f"fills {ratio:.0%} of what it did when gripped)")
                    return Status.FAIL
        return Status.RUNNING
