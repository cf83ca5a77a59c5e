"""Is the book still in the hand? Slip detection from the hand's own sensors, every tick.

A :class:`GraspMonitor` is engaged once a grasp has settled (PICK_OUT does it after the
squeeze); it remembers the tactile forces and finger positions of the good grasp and from then
on compares each :meth:`~GraspMonitor.check` against them:

- **contact**: the thumb and at least one opposing finger must keep touching;
- **force**: the total tactile force must stay above ``lost_force_ratio`` of the engaged one
  (a book sliding out of the pads unloads them before contact is lost);
- **closure**: a finger whose proximal joint closes ``lost_closure`` rad beyond where it held
  the book has nothing left between its pad and the thumb.

Any of these makes the report ``held=False`` with the reason, once it has lasted
``debounce_s`` (checked every tick: a jolt at the lift's turn-around unloaded both fingers
opposite the thumb for one 20 ms tick while the book stayed in the hand, 3 mm lower, and
RELEASE gave up on a book it held: issue 16, campaign seed 8 run 47); until then the report
is ``held=True, slipping=True`` with the reason. A check that follows no recent held one
(further apart than ``debounce_s``) reports the loss at once. Milder drops (force below
``slip_force_ratio``, closure beyond ``slip_closure``) report ``slipping=True`` while still held,
so that a carrier can slow down. MOVE_TO calls ``check()`` once per control tick while the robot
carries a book and ends in Fail when ``held`` turns False; the decision program's monitor then
sees ``holding`` change, and the Fail is never silent.

Only the :class:`~primitives.robot.Robot` interface is used (``hand_state()``).
"""

from __future__ import annotations

from dataclasses import dataclass

from primitives.robot import HandState, Robot

__all__ = ["GraspBaseline", "GraspMonitor", "GraspReport", "grasp_made"]

THUMB = 0  # finger index of the thumb in ``description.finger_names``


@dataclass(frozen=True, slots=True)
class GraspReport:
    """One check: is the book held, is it slipping, why, and the numbers behind it."""

    held: bool
    slipping: bool
    reason: str
    force_ratio: float
    closure: float
    stamp: float


@dataclass(frozen=True, slots=True)
class GraspBaseline:
    """The engaged grasp: total tactile force (N) and proximal finger positions (rad)."""

    force: float
    proximal: tuple[float, ...]
    stamp: float


def _proximal(state: HandState) -> tuple[float, ...]:
    return tuple(state.positions[0::2])


def grasp_made(state: HandState, min_force: float = 1.0) -> tuple[bool, str]:
    """Whether a fresh grasp is there: the thumb and an opposing finger touch, each side
    pressing at least ``min_force`` N. Returns the verdict and a reason when it is not."""
    contacts = state.finger_contacts
    if not contacts[THUMB]:
        return False, "thumb feels nothing"
    others = [i for i in range(len(contacts)) if i != THUMB and contacts[i]]
    if not others:
        return False, "no finger opposite the thumb feels anything"
    if state.pad_forces[THUMB] < min_force:
        return False, f"thumb presses only {state.pad_forces[THUMB]:.2f} N"
    if sum(state.pad_forces[i] for i in others) < min_force:
        return False, "the fingers opposite the thumb press too lightly"
    return True, ""


class GraspMonitor:
    """Watches a grasp through ``robot.hand_state()``; see the module docstring.

    Args:
        robot: the robot whose hand holds the book.
        lost_force_ratio: below this fraction of the engaged force the book is lost.
        slip_force_ratio: below this fraction it is reported slipping.
        lost_closure: a proximal joint closing this far (rad) past the grasp means lost.
        slip_closure: closing this far means slipping.
        min_force: the least total force (N) of a grasp worth engaging.
        debounce_s: how long (s) a loss must last on consecutive checks to be reported.
    """

    def __init__(self, robot: Robot, *, lost_force_ratio: float = 0.3,
                 slip_force_ratio: float = 0.6, lost_closure: float = 0.25,
                 slip_closure: float = 0.08, min_force: float = 1.0,
                 debounce_s: float = 0.06) -> None:
        if not 0.0 < lost_force_ratio <= slip_force_ratio <= 1.0:
            raise ValueError("need 0 < lost_force_ratio <= slip_force_ratio <= 1")
        if not 0.0 < slip_closure <= lost_closure:
            raise ValueError("need 0 < slip_closure <= lost_closure")
        self._robot = robot
        self._lost_ratio = lost_force_ratio
        self._slip_ratio = slip_force_ratio
        self._lost_closure = lost_closure
        self._slip_closure = slip_closure
        self._min_force = min_force
        self._debounce = debounce_s
        self._loss_since: float | None = None
        self._baseline: GraspBaseline | None = None
        self._last: GraspReport | None = None

    @property
    def engaged(self) -> bool:
        return self._baseline is not None

    @property
    def baseline(self) -> GraspBaseline | None:
        return self._baseline

    @property
    def last(self) -> GraspReport | None:
        """The latest report (None before the first check)."""
        return self._last

    def engage(self) -> GraspReport:
        """Take the current grasp as the good one. Returns a report (``held=False`` with the
        reason when there is no grasp worth engaging; the monitor then stays disengaged)."""
        state = self._robot.hand_state()
        ok, why = grasp_made(state, self._min_force / 2)
        total = sum(state.pad_forces)
        if ok and total < self._min_force:
            ok, why = False, f"total grip force {total:.2f} N is too weak"
        stamp = self._robot.time
        self._loss_since = None
        if ok:
            self._baseline = GraspBaseline(total, _proximal(state), stamp)
        else:
            self._baseline = None
        self._last = GraspReport(ok, False, why, 1.0 if ok else 0.0, 0.0, stamp)
        return self._last

    def disengage(self) -> None:
        """Stop watching (the book was put down on purpose)."""
        self._baseline = None

    def check(self) -> GraspReport:
        """Compare the hand now with the engaged grasp.

        Raises:
            RuntimeError: the monitor is not engaged.
        """
        base = self._baseline
        if base is None:
            raise RuntimeError("GraspMonitor.check() before a grasp was engaged")
        state = self._robot.hand_state()
        stamp = self._robot.time
        ratio = sum(state.pad_forces) / base.force
        closure = max(now - then for now, then in zip(_proximal(state), base.proximal))
        made, why = grasp_made(state, 0.0)
        held, slipping, reason = True, False, ""
        if not made:
            held, reason = False, why
        elif ratio < self._lost_ratio:
            held, reason = False, f"grip force fell to {ratio:.0%} of the grasp's"
        elif closure > self._lost_closure:
            held, reason = False, f"a finger closed {closure:.2f} rad past the grasp"
        elif ratio < self._slip_ratio or closure > self._slip_closure:
            slipping = True
            reason = f"slipping: force {ratio:.0%}, closure {closure:.2f} rad"
        if held:
            self._loss_since = None
        else:
            last = self._last
            recent = last is not None and last.held and stamp - last.stamp <= self._debounce
            if self._loss_since is None or not recent:
                self._loss_since = stamp
            if recent and stamp - self._loss_since < self._debounce:
                held, slipping, reason = True, True, f"{reason} (for {stamp - self._loss_since:.2f} s)"
        self._last = GraspReport(held, slipping, reason, ratio, closure, stamp)
        return self._last
