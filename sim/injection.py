"""Forced primitive outcomes: the simulator's way of making a real primitive Fail or Give up.

A forced Fail is not a fake: the wrapped primitive is told to stop by its own ``monitor()``
hook (as if it had seen a structural surprise), and its own ``restore()`` brings the robot
back, with real physics. A forced Give up stops it where it is. Two kinds of plan:

- :class:`ForcedFailure` — whatever primitive is running at simulated time ``at`` ends there
  with ``outcome`` (campaign faults: "a primitive fails at a random time");
- :class:`ForcedPattern` — the k-th primitive run ends in ``outcomes[k]`` (``ok`` = left
  alone), the tail repeating from ``loop_start`` (a counterexample's lasso). A forced Fail or
  Give up happens ``after`` seconds into the run, or when the primitive would have succeeded
  before that, just then (the Success is not reported; the primitive restores instead).

:class:`Injector` holds the plan's progress for one run (not module state); :class:`Injected`
is the :class:`~primitives.base.ActionPrimitive` that wraps a chosen inner primitive. Stopping
all motion after a Give up (forced or not) is the backend's duty, not the wrapper's: see
``backends.mujoco_mission``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Literal

from primitives.base import ActionPrimitive, Call, Status
from spec.expr import Value
from spec.model import Outcome

__all__ = ["ForcedFailure", "ForcedPattern", "Injected", "Injector"]

ForcedKind = Literal["fail", "giveup"]


@dataclass(frozen=True, slots=True)
class ForcedFailure:
    """The primitive running at simulated time ``at`` (s) ends there in ``outcome``."""

    at: float
    outcome: ForcedKind = "fail"


@dataclass(frozen=True, slots=True)
class ForcedPattern:
    """The k-th primitive run ends in ``outcomes[k]`` (``ok``: not forced); after the list,
    runs repeat ``outcomes[loop_start:]`` (None: no more forcing)."""

    outcomes: tuple[Literal["ok", "fail", "giveup"], ...]
    loop_start: int | None = None
    after: float = 1.0

    def at(self, k: int) -> str:
        n = len(self.outcomes)
        if k < n:
            return self.outcomes[k]
        if self.loop_start is None or not 0 <= self.loop_start < n:
            return "ok"
        period = n - self.loop_start
        return self.outcomes[self.loop_start + (k - n) % period]


@dataclass(frozen=True, slots=True)
class _Force:
    outcome: ForcedKind
    at: float
    on_success: bool  # also force instead of a Success that comes first


class Injector:
    """The forced outcomes of one run, and which of them have happened."""

    def __init__(self, clock: Callable[[], float], failures: tuple[ForcedFailure, ...] = (),
                 pattern: ForcedPattern | None = None) -> None:
        self._clock = clock
        self._pending = sorted(failures, key=lambda f: f.at)
        self.pattern = pattern
        self.runs = 0
        self.forced: list[tuple[int, str, float]] = []  # (run, outcome, time) that happened

    def begin(self) -> _Force | None:
        """A primitive run starts: what is forced in it (the pattern's entry, if any)."""
        k = self.runs
        self.runs += 1
        if self.pattern is None:
            return None
        want = self.pattern.at(k)
        if want == "ok":
            return None
        kind: ForcedKind = "fail" if want == "fail" else "giveup"
        return _Force(kind, self._clock() + self.pattern.after, True)

    def due(self, force: _Force | None) -> ForcedKind | None:
        """Called every tick: the forced outcome due now, if any (and mark it happened)."""
        now = self._clock()
        if force is not None and now >= force.at:
            self.forced.append((self.runs - 1, force.outcome, now))
            return force.outcome
        if self._pending and now >= self._pending[0].at:
            f = self._pending.pop(0)
            self.forced.append((self.runs - 1, f.outcome, now))
            return f.outcome
        return None

    def take(self, force: _Force) -> ForcedKind:
        self.forced.append((self.runs - 1, force.outcome, self._clock()))
        return force.outcome


class Injected(ActionPrimitive):
    """``choose(call)`` picks the inner primitive for each run (a shelf's SEARCH, or always the
    same MOVE_TO); forced outcomes from ``injector`` stop it through its own hooks.

    ``fail_knowledge`` is what a forced Fail reports as learned (a SEARCH stopped before it
    decided has not located anything: ``{"located": False}``)."""

    def __init__(self, choose: Callable[[Call], ActionPrimitive], injector: Injector,
                 fail_knowledge: Mapping[str, Value] | None = None) -> None:
        self._choose = choose
        self._injector = injector
        self._fail_knowledge = dict(fail_knowledge or {})
        self.inner: ActionPrimitive | None = None
        self._force: _Force | None = None
        self._forced: ForcedKind | None = None

    def start(self, call: Call) -> None:
        self.inner = None
        self.inner = self._choose(call)
        self._force = self._injector.begin()
        self._forced = None
        self.inner.start(call)

    def step(self) -> Status:
        assert self.inner is not None
        status = self.inner.step()
        if status is Status.SUCCESS and self._force is not None and self._force.on_success:
            self._forced = self._injector.take(self._force)
            return self._status()
        return status

    def monitor(self) -> Status:
        assert self.inner is not None
        due = self._injector.due(self._force)
        if due is not None:
            self._forced = due
            return self._status()
        return self.inner.monitor()

    def _status(self) -> Status:
        return Status.FAIL if self._forced == "fail" else Status.GIVEUP

    def terminate(self, outcome: Outcome) -> None:
        # A forced Give up ends the inner primitive's run like its own would: its terminate
        # stops what it drives; the backend stops the base after every Give up whatever ran.
        if self.inner is not None:  # None: choosing the primitive itself failed
            self.inner.terminate(outcome)

    def restore(self) -> Status | None:
        assert self.inner is not None
        return self.inner.restore()

    def learned(self) -> Mapping[str, Value]:
        assert self.inner is not None
        got = dict(self.inner.learned())
        if self._forced == "fail":
            got.update(self._fail_knowledge)
        return got

    def feedback(self) -> str:
        if self._forced is not None:
            return f"forced {self._forced} (fault plan)"
        return self.inner.feedback() if self.inner is not None else ""

    def elapsed(self) -> float:
        return self.inner.elapsed() if self.inner is not None else 0.0
