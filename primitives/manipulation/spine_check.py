"""Which book is that? A look at a spine with the hand camera before a grasp.

PICK_UP takes the book the map says stands on the desk, but the map can be wrong about which
book that is (a book swapped with another, a colleague's book left there). Before the fingers
close, the hand camera is brought ``view_distance_m`` in front of where the spine should be —
APPROACH's viewing distance, so the matcher sees the spine at the size it was tuned for — and
one rendered frame is rectified square to the spine (:func:`~primitives.perception.shelf_frame.rectify`)
and matched against the catalogue template (:class:`~primitives.vision.detection.Matcher`, the
hand camera's thresholds: SEARCH's and APPROACH's). The book passes when the spine is FOUND and
its centre is within ``lateral_tolerance_m`` of where the map has it (odometry and the map are
off by a few centimetres; a matching spine farther across is another book than the one meant).
The offset measured is handed back, so the grasp can be made where the spine was seen.

Only the :class:`~primitives.robot.Robot` interface is used; the frame is what the camera
delivers (a dropped frame is waited for, up to ``frame_wait_ticks``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from primitives.arm_kinematics import ArmGeometry, solve_point
from primitives.manipulation.motion_player import BookEstimate
from primitives.perception.arm_sweep import camera_in_base
from primitives.perception.search import locate_in_view, to_bgr
from primitives.perception.shelf_frame import ShelfFace, rectify
from primitives.robot import Robot
from primitives.vision.camera import CameraIntrinsics
from primitives.vision.detection import HAND_CAMERA_CONFIG, Detection, Matcher, MatcherConfig
from primitives.vision.template_match import Image

__all__ = ["SpineCheck", "SpineSeen", "look_at_spine", "view_joints"]

#: Half the width of the virtual face a desk spine is rectified to (m): only its normal and
#: distance matter to the warp.
FACE_HALF_WIDTH = 0.2


@dataclass(frozen=True, slots=True)
class SpineCheck:
    """What the book to be taken looks like: its catalogue spine (RGB, top up) and its
    ``(thickness, height)`` in metres, with where to look from and how far off a match may be.
    ``back_off_m``: the base looks from this much farther out than it grasps from (at the
    grasp's stand the camera cannot be brought ``view_distance_m`` out: the arm is folded)."""

    template_rgb: Image = field(repr=False)
    spine_size_m: tuple[float, float]
    view_distance_m: float = 0.30
    back_off_m: float = 0.10
    lateral_tolerance_m: float = 0.05
    frame_wait_ticks: int = 10
    matcher: MatcherConfig = HAND_CAMERA_CONFIG

    def make_matcher(self) -> Matcher:
        return Matcher(to_bgr(self.template_rgb), self.spine_size_m, self.matcher)


@dataclass(frozen=True, slots=True)
class SpineSeen:
    """The verdict of one look: ``matched`` (the right book where the grasp will be), a
    message saying why not, the detection, and the lateral offset of the match (m) from
    the spine expected."""

    matched: bool
    message: str
    detection: Detection | None = None
    lateral_m: float | None = None


def _face(book: BookEstimate) -> ShelfFace:
    n = (math.cos(book.normal_yaw), math.sin(book.normal_yaw))
    return ShelfFace((book.spine[0], book.spine[1]), n, FACE_HALF_WIDTH)


def view_joints(robot: Robot, book: BookEstimate, distance: float) -> tuple[float, ...] | None:
    """Arm joints putting the hand camera ``distance`` m out along the spine's normal, level
    with its centre, looking into it (None: out of the arm's reach)."""
    n = np.array([math.cos(book.normal_yaw), math.sin(book.normal_yaw), 0.0])
    cam = np.asarray(book.spine, dtype=np.float64) + n * distance
    return solve_point(ArmGeometry.from_description(robot.description), cam,
                       robot.description.hand_camera_offset[0],
                       prefer=robot.arm_state().positions)


def look_at_spine(robot: Robot, book: BookEstimate, matcher: Matcher,
                  check: SpineCheck) -> SpineSeen | None:
    """Match one hand-camera frame from where the arm stands (:func:`view_joints`) against the
    template: the verdict, or None when the camera delivered no frame (step and ask again)."""
    frame = robot.camera_image("hand")
    if frame is None:
        return None
    h, w = frame.pixels.shape[:2]
    cam = CameraIntrinsics(w, h, frame.fovy_deg)
    pose = camera_in_base(robot.description, robot.arm_state().positions)
    face = _face(book)
    try:
        view = rectify(to_bgr(frame.pixels), cam, pose, face)
    except ValueError:
        return SpineSeen(False, "the hand camera does not look at the spine")
    det = matcher.match(view.image, view.depth_m, cam)
    if not det.found:
        return SpineSeen(False, f"the book there is not the one to take: its spine does not "
                         f"match the catalogue's ({det.reason.value}, score {det.score:.2f})",
                         det)
    p, _ = locate_in_view(det, view, check.spine_size_m, 0.1)
    along = np.array(face.along)
    lateral = float((p[:2] - np.asarray(book.spine[:2])) @ along)
    if abs(lateral) > check.lateral_tolerance_m:
        return SpineSeen(False, f"the matching spine is {lateral * 100:+.1f} cm beside where "
                         f"the book should stand", det, lateral)
    return SpineSeen(True, f"spine matched (score {det.score:.2f}, {lateral * 1000:+.0f} mm "
                     f"across)", det, lateral)
