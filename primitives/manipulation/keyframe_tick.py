"""One control tick of a keyframe motion, as PICK_OUT and RELEASE step theirs.

Both primitives play a :class:`~primitives.manipulation.motion_player.MotionPlayer` and share
the same rules around each tick: past ``max_seconds`` the motion stops and the primitive gives
up; a segment the arm cannot plan is a Fail (the primitive then restores); while a segment
runs, so does the primitive. What differs is what each checks when a keyframe completes —
that is left to the caller, which gets the finished segment.
"""

from __future__ import annotations

from dataclasses import dataclass

from primitives.base import Status
from primitives.manipulation.motion_player import MotionPlayer, PlannedSegment, TickResult

__all__ = ["KeyframeTick", "tick_motion"]


@dataclass(frozen=True, slots=True)
class KeyframeTick:
    """What one tick gave: a status to return now, or a keyframe that just completed."""

    status: Status | None           # RUNNING, FAIL or GIVEUP to return; None: ``segment`` ended
    segment: PlannedSegment | None = None
    done: bool = False              # the completed segment was the motion's last
    message: str = ""               # why, for FAIL and GIVEUP


def tick_motion(player: MotionPlayer, elapsed: float, max_seconds: float,
                doing: str) -> KeyframeTick:
    """Advance ``player`` one control tick (``doing``: "picking", for the give-up message)."""
    if elapsed > max_seconds:
        player.stop()
        return KeyframeTick(Status.GIVEUP, message=f"still {doing} after {max_seconds:.0f} s")
    result = player.tick()
    if result is TickResult.PLAN_FAILED:
        return KeyframeTick(Status.FAIL, message=player.message)
    if result is TickResult.RUNNING:
        return KeyframeTick(Status.RUNNING)
    segment = player.last
    assert segment is not None
    return KeyframeTick(None, segment, result is TickResult.DONE)
