"""The offline-planned and taught motions of PICK_OUT and RELEASE, as data.

A motion is a tuple of :class:`Keyframe` s played one after the other by
:class:`primitives.manipulation.motion_player.MotionPlayer`. Each keyframe says where the tool
point (the grasp centre) goes and in which frame, how the hand is oriented, what the fingers do,
how far the base drives backward meanwhile, how long it takes, and what the hand must feel at
its end. Nothing here runs; the numbers are the plan.

Frames of a keyframe's ``tool`` (x, y, z):

- ``BOOK``: the book's spine frame from the estimate: x out of the shelf along the spine normal
  (toward the robot), y to the robot's left, z up, origin at the grip point on the spine (the
  spine centre raised by the estimate's ``grip_height``). The hand points along -x. With
  ``inserted=True`` x is counted from the insertion depth planned for the book
  (:meth:`HandGeometry.insert_depth`).
- ``DELTA``: a displacement of the tool point from where the keyframe starts (base frame).
- ``BASE``: absolute, in the base frame (x forward, y left, z up from the floor).
- ``PLACE``: the base frame, but ``z`` measured from where the grip point is when the book
  stands upright on the surface it is put on (so ``z = 0`` puts the book's bottom on it).
- ``STOWED``: no tool pose; the arm folds in joint space to the description's stowed posture.

The hand has no wrist yaw: its x axis always lies in the vertical plane through the shoulder
axis, so ``approach_yaw`` is the book normal's (``BOOK``) or 0 (``BASE``, ``PLACE``);
``pitch`` turns the hand's x down about the pinch axis, ``roll`` turns it about its own x.

:class:`HandGeometry` is the hand's datasheet (root spacing, pad inset, finger radius), what the
finger pre-shape is planned from; the values are those of the robot model (tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

__all__ = [
    "CARRY_POSTURE_LIFT",
    "Expect",
    "Frame",
    "Hand",
    "HandGeometry",
    "Keyframe",
    "LAND_BAND",
    "LET_GO_BAND",
    "PICK_OUT_MOTION",
    "PULL_RETURN",
    "RELEASE_MOTION",
    "SqueezePlan",
    "release_motion",
]


class Frame(str, Enum):
    BOOK = "book"
    DELTA = "delta"
    BASE = "base"
    PLACE = "place"
    STOWED = "stowed"  # joint space, to the description's stowed posture


class Hand(str, Enum):
    """What the fingers do during a keyframe."""

    KEEP = "keep"  # hold the current finger targets
    PRESHAPE = "preshape"  # straight fingers, each centred in the gap beside the book
    CLOSE = "close"  # guarded close until each finger touches, then a balanced squeeze
    OPEN = "open"  # the description's open posture


class Expect(str, Enum):
    """What the hand must feel when a keyframe ends (checked on the interface only)."""

    NOTHING = "nothing"
    GRASPED = "grasped"  # thumb and a finger in contact, squeezing: a grasp was made
    HELD = "held"  # the grasp monitor still says held
    CLEAR = "clear"  # no finger touches anything


@dataclass(frozen=True, slots=True)
class Keyframe:
    """One segment of a motion. ``frame=None`` keeps the arm where it is."""

    name: str
    duration: float
    hand: Hand = Hand.KEEP
    frame: Frame | None = None
    tool: tuple[float, float, float] = (0.0, 0.0, 0.0)
    pitch: float = 0.0
    roll: float = 0.0
    base_back: float = 0.0
    inserted: bool = False  # BOOK frame: x is counted from the planned insertion depth
    expect: Expect = Expect.NOTHING
    guarded: bool = False  # stop early when the held weight is taken off the hand (placing)
    stop_on_touch: bool = False  # stop early when a finger touches something (inserting)

    def __post_init__(self) -> None:
        if not self.duration > 0.0:
            raise ValueError(f"keyframe {self.name!r}: duration must be positive")


@dataclass(frozen=True, slots=True)
class HandGeometry:
    """The finger layout the pre-shape is planned from (metres, in the palm frame).

    Fingers are rooted at ``root_x`` along the palm, ``root_y`` either side of the centre
    line, and close toward it; a finger's pad surface is ``pad_inset`` inside its centre line,
    its back ``finger_radius`` outside; the pad centre is ``pad_along`` from the root.
    """

    root_x: float = 0.05
    root_y: float = 0.045
    pad_inset: float = 0.010
    finger_radius: float = 0.008
    pad_along: float = 0.074

    def insert_depth(self, thickness: float, gap: float, *, deepest: float = 0.058,
                     shallowest: float = 0.035, margin: float = 0.008) -> float:
        """How far behind the spine the pad centres may go: as deep as ``deepest`` (the
        closer to the book's centre of mass, the smaller the moment the grip must hold), but
        no deeper than keeps the back of a pre-shaped finger ``margin`` clear of the
        neighbour's face (a thin book's steeply angled fingers enter the gap root first)."""
        a = self.preshape_angle(thickness, gap)
        outer = self.root_y + self.finger_radius  # the finger's back at its root
        room = thickness / 2 + gap - margin  # where the neighbour's face is, less the margin
        if a <= 1e-6:
            along = 0.0 if outer <= room else self.pad_along
        else:
            along = max(0.0, (outer - room) / math.sin(a))
        return max(shallowest, min(deepest, self.pad_along - along))

    def preshape_angle(self, thickness: float, gap: float) -> float:
        """Proximal angle (closing positive) that puts a straight finger's inserted part in the
        middle of the free space beside a book ``thickness`` thick with ``gap`` beside it."""
        centre = thickness / 2 + gap / 2 + (self.pad_inset - self.finger_radius) / 2
        return math.asin(max(-0.5, min(0.5, (self.root_y - centre) / self.pad_along)))


@dataclass(frozen=True, slots=True)
class SqueezePlan:
    """The guarded close: each finger's proximal target sweeps closed at ``close_speed``
    (rad/s) until its touch sensor fires; then every contacted finger is driven ``squeeze`` rad
    past where it stopped (the thumb ``thumb_squeeze``, so that it balances the two fingers
    opposite), distal joints ``distal_squeeze`` past theirs. The squeeze stays below the finger
    actuators' torque limit on purpose: a saturated servo has no stiffness left, and the pinch
    then drifts toward the weaker side at the slightest load.

    The offsets alone do not make a grip: where the book shifts toward one side as the fingers
    close, a finger's offset is taken up and it presses only a few newtons (issue 16: a thumb
    at 15 N and a finger at 4 N let a heavy book slide out during the pull; a finger at 3.7 N
    let another turn in the grip and fall when the hand swung it upright). So each gripping
    finger is then *firmed up*: while its tactile force is below ``thumb_force`` (the thumb)
    or ``finger_force`` (each finger opposite), its proximal target closes ``firm_step`` rad a
    tick, at most ``max_firm`` rad in all, and never while its actuator's effort is already
    ``max_effort`` N·m (the datasheet's 3 N·m less a margin: the servo keeps its stiffness).
    The same firming goes on while a keyframe expects the book held (the grip is kept, not
    just set once)."""

    close_speed: float = 1.5
    squeeze: float = 0.07
    thumb_squeeze: float = 0.14
    distal_squeeze: float = 0.1
    max_close: float = 1.1
    thumb_force: float = 18.0
    finger_force: float = 8.0
    firm_step: float = 0.005
    max_firm: float = 0.2
    max_effort: float = 2.4


#: The carry posture's lift (m): high enough that the hand can point down over the base.
CARRY_POSTURE_LIFT = 0.55

_LIFT = 0.008  # raise the book off its board before pulling
_PULL = 0.14  # the arm's share of the pull-out
PULL_RETURN = 0.14  # the base's share, driven back and then forward again once carried

#: PICK_OUT(TARGET), from the pre-grasp pose: pre-shape the fingers into the gaps beside the
#: book, slide them in, close until every finger touches and squeeze, raise the book off its
#: board, pull it out with the arm, back the base off so the book clears the shelf, swing the
#: book down over the base (pointing the hand down, then rolling it so the book lies along the
#: base's width) and drive the base back to where it stood.
PICK_OUT_MOTION: tuple[Keyframe, ...] = (
    Keyframe("preshape", 0.4, hand=Hand.PRESHAPE),
    Keyframe("insert", 1.0, frame=Frame.BOOK, inserted=True, stop_on_touch=True),
    Keyframe("close", 1.0, hand=Hand.CLOSE, expect=Expect.GRASPED),
    Keyframe("lift", 0.4, frame=Frame.BOOK, tool=(0.0, 0.0, _LIFT), inserted=True,
             expect=Expect.HELD),
    Keyframe("pull", 1.6, frame=Frame.BOOK, tool=(_PULL, 0.0, _LIFT), inserted=True,
             expect=Expect.HELD),
    Keyframe("back_off", 1.6, base_back=PULL_RETURN, expect=Expect.HELD),
    Keyframe("raise", 1.2, frame=Frame.BASE, tool=(0.58, 0.0, 0.94), expect=Expect.HELD),
    Keyframe("tip_down", 1.6, frame=Frame.BASE, tool=(0.40, 0.0, 0.86), pitch=math.pi / 2,
             expect=Expect.HELD),
    Keyframe("carry", 1.6, frame=Frame.BASE, tool=(0.30, 0.0, 0.70), pitch=math.pi / 2,
             roll=math.pi / 2, expect=Expect.HELD),
    Keyframe("return", 1.6, base_back=-PULL_RETURN, expect=Expect.HELD),
)

#: How far below the taught surface height RELEASE's guarded lowering goes looking for the
#: surface (m): a desk lower than that is not found, and RELEASE fails with the book in hand.
LAND_BAND = 0.015

#: How far below the taught height the safe give-up's put-down (``let_go``) goes looking for a
#: surface before it opens the hand anyway (m): deep enough to set the book down on a desk as
#: much as 10 cm low instead of dropping it.
LET_GO_BAND = 0.12

_LOWER_FROM = 0.04  # the reach keyframe leaves the book's bottom this far above the surface
#: The tip-up swings the book from hanging under the hand to upright ahead of it with its bottom
#: this far above the taught surface (m). The swing's lowest corner passes ~20 cm below the
#: tool point: at 12 cm (the first taught value) a 0.26 m book that had slid 10 mm in the grip
#: struck the desk's edge mid-swing and was knocked out of the hand (issue 16, campaign seed 8,
#: run 47).
_TIP_UP_Z = 0.20
_LOWER_SPEED = (_LOWER_FROM + LAND_BAND) / 3.0  # m/s: slow enough to feel the landing


def release_motion(band: float = LAND_BAND) -> tuple[Keyframe, ...]:
    """RELEASE's taught motion, its guarded lowering going down to ``band`` below the taught
    surface height (at the same slow speed whatever the band): roll and swing the book upright
    ahead of the hand, reach over the desk, lower it until the desk takes its weight, open,
    back the hand out and up, and fold the arm."""
    return (
        Keyframe("unroll", 1.6, frame=Frame.BASE, tool=(0.40, 0.0, 1.00), pitch=math.pi / 2,
                 expect=Expect.HELD),
        Keyframe("tip_up", 1.6, frame=Frame.PLACE, tool=(0.58, 0.0, _TIP_UP_Z),
                 expect=Expect.HELD),
        Keyframe("reach", 1.4, frame=Frame.PLACE, tool=(0.70, 0.0, _LOWER_FROM),
                 expect=Expect.HELD),
        Keyframe("lower", (_LOWER_FROM + band) / _LOWER_SPEED, frame=Frame.PLACE,
                 tool=(0.70, 0.0, -band), guarded=True),
        Keyframe("open", 0.6, hand=Hand.OPEN),
        Keyframe("back_out", 1.2, frame=Frame.DELTA, tool=(-0.16, 0.0, 0.0)),
        Keyframe("up", 0.8, frame=Frame.DELTA, tool=(0.0, 0.0, 0.10), expect=Expect.CLEAR),
        Keyframe("stow", 2.0, frame=Frame.STOWED, hand=Hand.OPEN, expect=Expect.CLEAR),
    )


#: RELEASE(TARGET), taught at the goal desk from the carry posture (:func:`release_motion`
#: with :data:`LAND_BAND`).
RELEASE_MOTION: tuple[Keyframe, ...] = release_motion()
